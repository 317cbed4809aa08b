"""Datafiles: load ``.froth`` and Surface Evolver 2D ``.fe`` files (the writers are in
``froth.mesh.writers``: ``dump``/``dumps_froth``/``dumps_fe``, whose output loads back here to
the same foam exactly, ``Foam.same_as``).

``load``/``loads`` parse with ``grammar/datafile.lark``, evaluate expressions with
``froth.lang.expr``, and assemble and check the foam with ``froth.mesh.build.build_foam``; every
error is a FrothError with file:line:col and a caret. The loader's elements and the file as a
whole are here; the text before it is read (limits, keyword tables, the parser, sniffing, the
syntax examples, the fast path's patterns) is froth.lang.datafile_syntax, and the parts
besides the elements (SE-only settings and read section, macros, user attributes and
quantities, constraints, froth's comments) froth.lang.datafile_header. Their names are
importable from here, as before the split.

A file is a mesh part, then optionally ``read`` and command text. For ``.froth`` files the
command text is returned unparsed (with the line it starts on) for the interpreter; for
Surface Evolver files it is listed as ignored, with the SE-only settings of the header.
"""

from __future__ import annotations

import difflib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from froth.errors import FrothError, SourceLoc
from froth.lang.datafile_boundary import BoundaryParts
from froth.lang.datafile_header import HeaderParts
from froth.lang.datafile_syntax import (
    ATTRIBUTES,
    CLOCK,
    DATAFILE_KEYWORDS,
    EDGE_KEYS,
    FAST_ATTR,
    FAST_BODY,
    FAST_EDGE,
    FAST_FACE,
    FAST_VERTEX,
    FIRST_WORD,
    HEADER_KEYWORDS,
    LINE_FORMS,
    MAX_DATAFILE_LINE_CHARS,
    MAX_WRAP,
    SE_COLOR_ATTRS,
    SE_IGNORED,
    SECTIONS,
    WRAP_SYMBOL,
    SlowLine,
    blank_comments,
    datafile_parser,
    example_label,
    fast_match,
    fast_number,
    first_word,
    is_datafile,
    is_se_name,
)
from froth.lang.expr import evaluate, tree_position
from froth.lang.lines import line_text, long_line
from froth.mesh.build import EdgeSpec, FaceSpec, VertexSpec, build_foam
from froth.mesh.foam import Foam
from froth.mesh.geometry import bubble_areas
from froth.settings import REGISTRY, coerce

# the fast path for plain element lines (froth.lang.datafile_syntax's patterns); off, every
# line goes to the grammar (tests/test_se_files.py reads every form both ways)
FAST = True


@dataclass
class LoadResult:
    """What a datafile gave: the foam, the settings it sets (registered name -> coerced value,
    ready for ``Settings(**settings)``), what it ignored (human-readable, with line numbers),
    the command text after ``read`` (unparsed; "" if none) and the 1-based line it starts on,
    and the parameters it defined."""

    foam: Foam
    settings: dict[str, object] = field(default_factory=dict)
    ignored: list[str] = field(default_factory=list)
    commands: str = ""
    commands_line: int = 0
    parameters: dict[str, float] = field(default_factory=dict)
    format: str = "froth"  # "froth" or "fe"


# ------------------------------------------------------------------ loading


def load(path: str | os.PathLike, E_hat: float | None = None) -> LoadResult:
    """Load a ``.froth`` or Surface Evolver ``.fe`` datafile. Raises FrothError. ``E_hat``
    is the value in force where the file sets none (a Session's): every edge's tension at
    the E_hat the foam will have must be positive (with neither, only a file's own E_hat
    is checked)."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")  # a BOM is not part of the text
    except FileNotFoundError:
        raise FrothError(f"no such file: {name}") from None
    except UnicodeDecodeError as err:
        raise FrothError(f"{name} is not a text file ({err.reason} at byte {err.start})") from None
    except OSError as err:
        raise FrothError(f"cannot read {name}: {err.strerror or err}") from None
    return loads(text, name, E_hat)


def loads(text: str, filename: str = "<string>", E_hat: float | None = None) -> LoadResult:
    """Load a datafile from text. Surface Evolver format if the name ends in ``.fe`` or the
    header says ``STRING``; ``.froth`` otherwise. ``E_hat`` as for ``load``."""
    loader = _Loader(text, filename)
    loader.session_E_hat = E_hat
    return loader.run()


class _Loader(HeaderParts, BoundaryParts):
    session_E_hat: float | None = None  # E_hat where the file sets none (loads)

    def __init__(self, text: str, file: str):
        number = long_line(text, MAX_DATAFILE_LINE_CHARS)  # before any copy of the text
        if number is not None:
            raise FrothError(
                f"line {number} is longer than {MAX_DATAFILE_LINE_CHARS} characters (the "
                "limit on one line of a datafile; comments count)",
                SourceLoc(file, number, 1, line_text(text, number)),
                hint="a face's edges may go on on the next line after a backslash",
            )
        self.raw = text.replace("\r\n", "\n")
        self.raw_lines = self.raw.split("\n")
        self.file = file
        self.ignored: list[str] = []
        self.env: dict[str, float] = {}
        self.settings: dict[str, object] = {}
        self.ignored_attrs: set[tuple[str, str]] = set()
        self.constraint_specs: list[tuple[int, str, int, int, int]] = []  # id, text, line, col, end
        self.content_cons: dict[int, int] = {}  # constraint id -> the line of its `content:`
        self.notes: list[str] = []
        # user attributes: (SE kind, name) -> default; values read: (SE kind, name) -> {id: v}
        self.user_attrs: dict[tuple[str, str], float] = {}
        self.user_values: dict[tuple[str, str], dict[int, float]] = {}
        self.quantity_specs: list[dict] = []
        self.body_face: dict[int, int] = {}
        self.froth_edge_declared = False  # `define edge attribute froth_edge real` (dumps)
        self.froth_edge_of: dict[int, float] = {}  # edge id -> the froth segment it was

    # -- helpers
    def loc(self, node: Tree | Token | None) -> SourceLoc | None:
        if node is None:
            return None
        if isinstance(node, Token):
            line, col = node.line, node.column
        else:
            line, col = tree_position(node)
            if line is None:
                return None
        return self.line_loc(line, col)

    def line_loc(self, line: int, col: int = 1) -> SourceLoc:
        text = self.raw_lines[line - 1] if 0 < line <= len(self.raw_lines) else None
        return SourceLoc(self.file, line, col, text)

    def number(self, node: Tree | Token, what: str) -> float:
        try:
            return evaluate(node, self.env, self.file, source=self.raw)
        except FrothError as err:
            err.message = f"{what}: {err.message}"
            raise

    def ignore(self, line: int, what: str) -> None:
        self.ignored.append(f"{self.file}:{line}: {what}")

    # -- the file as a whole
    def run(self) -> LoadResult:
        lines, read_at, open_at = blank_comments(self.raw_lines, stop_at_read=True)
        if open_at is not None:
            line, col = open_at
            raise FrothError("this /* comment is never closed", self.line_loc(line + 1, col + 1))
        if not is_se_name(self.file) and not is_datafile(self.raw):
            first = next(
                (i for i, s in enumerate(self.raw.splitlines(), 1) if s.strip()), 1
            )  # first non-blank line
            raise FrothError(
                "this is a command script, not a datafile (a datafile starts with torus, "
                "periods, parameter, a setting, vertices, edges, faces or bodies)",
                self.line_loc(first, 1),
                hint="run it with `froth run FILE`, or `include` it",
            )
        self.expand_macros(lines)
        words = [first_word(s) for s in lines]
        mesh_lines = lines if read_at is None else lines[:read_at]
        self.se = is_se_name(self.file) or any(
            w in ("string", "space_dimension") for w in words[: len(mesh_lines)]
        )
        self.fmt = "fe" if self.se else "froth"
        self.check_supported(mesh_lines)
        self.read_constraints(mesh_lines, words)
        self.read_boundaries(mesh_lines, words)
        self.read_user_data(mesh_lines, words)

        # SE-only settings: blank them (positions of the rest stay put) and list them
        self.skip_se_only(mesh_lines, words)
        self.read_froth_comments(lines, read_at)
        self.fast = self.fast_lines(mesh_lines, words)

        commands, commands_line = "", 0
        if read_at is not None:
            raw_lines = self.raw_lines
            m = re.search(r"read", lines[read_at], re.I)
            rest_clean = lines[read_at][m.end() :]
            if rest_clean.strip():
                after = [" " * m.end() + raw_lines[read_at][m.end() :]] + raw_lines[read_at + 1 :]
                commands_line = read_at + 1
            else:
                after = raw_lines[read_at + 1 :]
                commands_line = read_at + 2
            if self.se:
                commands, commands_line = self.se_commands(read_at, rest_clean)
            elif rest_clean.strip() or any(line.strip() for line in raw_lines[read_at + 1 :]):
                commands = "\n".join(after)  # comments and all: the interpreter reads them
            if not commands:
                commands_line = 0

        mesh_text = "\n".join(mesh_lines) + "\n"
        try:
            tree = datafile_parser().parse(mesh_text)
        except UnexpectedInput as err:
            raise self.syntax_error(err, mesh_text) from None
        foam = self.build(tree)
        self.apply_user_data(foam)
        if self.froth_clock:
            foam.time = self.froth_clock.get("time", foam.time)
            foam.strain = self.froth_clock.get("strain", foam.strain)
        by_line = sorted(self.ignored, key=lambda s: int(s[len(self.file) + 1 :].split(":")[0]))
        return LoadResult(
            foam=foam,
            settings=self.settings,
            ignored=by_line,
            commands=commands,
            commands_line=commands_line,
            parameters=dict(self.env),
            format=self.fmt,
        )

    def fast_lines(self, mesh_lines: list[str], words: list[str | None]) -> dict[str, list]:
        """Read the plain element lines with the fast patterns and blank them (the grammar
        then sees the rest, at the same line numbers). Returns the specs by section."""
        out: dict[str, list] = {name: [] for name in SECTIONS}
        if not FAST:
            return out
        section = None
        continued = False  # the line before ended with a backslash
        for i, line in enumerate(mesh_lines):
            w = words[i] if i < len(words) else None
            ends_continued = line.rstrip().endswith("\\")
            if continued or ends_continued:
                continued = ends_continued
                continue
            if w in SECTIONS:
                section = w
                continue
            if section is None or not line.strip():
                continue
            spec = self.fast_spec(section, line, i + 1)
            if spec is not None:
                out[section].append(spec)
                mesh_lines[i] = ""
        return out

    def fast_spec(self, section: str, line: str, n: int):
        """The spec of element line ``n`` of ``section`` read by its fast pattern, or None
        (left to the grammar)."""
        try:
            return getattr(self, "fast_" + section)(line, n)
        except SlowLine:
            return None

    def fast_loc(self, line: int, m: re.Match) -> SourceLoc:
        return self.line_loc(line, m.start(1) + 1)

    # the fast readers of one section's line: its spec, or SlowLine
    def fast_vertices(self, line: str, n: int) -> VertexSpec:
        m = fast_match(FAST_VERTEX, line)
        x, y = fast_number(m.group(2)), fast_number(m.group(3))
        return VertexSpec(
            int(m.group(1)), x, y, fixed=m.group(4) is not None, loc=self.fast_loc(n, m)
        )

    def fast_edges(self, line: str, n: int) -> EdgeSpec:
        m = fast_match(FAST_EDGE, line)
        if m.group(4) is not None:
            wrap = (WRAP_SYMBOL[m.group(4)], WRAP_SYMBOL[m.group(5)])
        elif m.group(6) is not None:
            wrap = (int(m.group(6)), int(m.group(7)))
            if max(abs(wrap[0]), abs(wrap[1])) > MAX_WRAP:
                raise SlowLine
        else:
            wrap = (0, 0)
        values: dict[str, float] = {}
        for a in FAST_ATTR.finditer(m.group(8)):
            key = EDGE_KEYS[a.group(1).lower()]
            v = fast_number(a.group(2))
            if key in values:
                raise SlowLine  # given twice: the grammar path says so
            values[key] = v
        if "froth_edge" in values:
            if not self.froth_edge_declared:
                raise SlowLine  # the grammar path lists it as an attribute froth does not know
            self.froth_edge_of[int(m.group(1))] = values["froth_edge"]
        return EdgeSpec(
            int(m.group(1)),
            int(m.group(2)),
            int(m.group(3)),
            wrap,
            values.get("tension", 1.0),
            values.get("mass"),
            loc=self.fast_loc(n, m),
        )

    def fast_faces(self, line: str, n: int) -> FaceSpec:
        m = fast_match(FAST_FACE, line)
        loop = [int(t) for t in m.group(2).split()]
        if 0 in loop:
            raise SlowLine
        return FaceSpec(int(m.group(1)), loop, fast_number(m.group(3)), loc=self.fast_loc(n, m))

    def fast_bodies(self, line: str, n: int):
        m = fast_match(FAST_BODY, line)
        if int(m.group(2)) == 0:
            raise SlowLine
        return int(m.group(1)), int(m.group(2)), fast_number(m.group(3)), self.fast_loc(n, m)

    # -- syntax errors
    def syntax_error(self, err: UnexpectedInput, mesh_text: str) -> FrothError:
        lines = mesh_text.split("\n")
        line = err.line if err.line and err.line > 0 else len(lines)
        col = err.column if err.column and err.column > 0 else 1
        if isinstance(err, UnexpectedToken) and err.token.type == "$END":
            line = max((i + 1 for i, s in enumerate(lines) if s.strip()), default=1)
            col = 1
        section = None
        for s in lines[: line - 1]:
            w = first_word(s)
            if w in SECTIONS:
                section = w
        text = lines[line - 1] if 0 < line <= len(lines) else ""
        word = first_word(text)
        m = FIRST_WORD.match(text)
        known = set(DATAFILE_KEYWORDS) | set(REGISTRY) | set(CLOCK)
        if word is not None and word not in known and word != "read":
            close = difflib.get_close_matches(word, sorted(known | SE_IGNORED | ATTRIBUTES), n=3)
            hint = f"did you mean {', '.join(close)}?" if close else None
            where = f"in {section}" if section else "in the header"
            return FrothError(
                f"unknown keyword '{m.group(1)}' {where}",
                self.line_loc(line, m.start(1) + 1),
                hint=hint,
            )
        if section is not None and (word in HEADER_KEYWORDS or word in REGISTRY or word in CLOCK):
            return FrothError(
                f"'{m.group(1)}' belongs in the header, before the first section",
                self.line_loc(line, m.start(1) + 1),
            )
        if section is None and re.match(r"\s*[-+]?\d", text):
            first = len(text) - len(text.lstrip()) + 1
            return FrothError(
                "an element line before any section",
                self.line_loc(line, first),
                hint="is the `vertices`, `edges` or `faces` line above it missing?",
            )
        label = example_label(err)
        if isinstance(err, UnexpectedCharacters):
            found = f"unexpected character {text[col - 1 : col]!r}"
        elif isinstance(err, UnexpectedToken) and err.token.type == "$END":
            found = "the mesh ends here"
        elif isinstance(err, UnexpectedToken) and err.token.type == "_NL":
            found = "the line ends too soon"
        elif isinstance(err, UnexpectedToken):
            found = f"unexpected {str(err.token)!r}"
        else:
            found = "cannot read this"
        message = f"{found}; {label}" if label else f"{found}; expected {LINE_FORMS[section]}"
        return FrothError(message, self.line_loc(line, col))

    # -- the tree
    def build(self, tree: Tree) -> Foam:
        torus = periods = periods_node = torus_node = None
        clock = {"time": 0.0, "strain": 0.0}
        vertices: list[VertexSpec] = []
        edges: list[EdgeSpec] = []
        faces: list[FaceSpec] = []
        bodies: list[tuple[int, int, float | None, SourceLoc]] = []
        faces_loc = None
        first_loc = None
        for node in tree.children:
            kind = str(node.data)
            kw = node.children[0]
            if first_loc is None:
                first_loc = self.loc(kw)
            if kind == "torus":
                torus, torus_node = True, kw
            elif kind == "periods":
                rows = [self.number(v, "periods") for v in node.children[1:]]
                periods, periods_node = np.array(rows, dtype=float).reshape(2, 2), kw
            elif kind == "parameter":
                name = str(node.children[1])
                self.env[name] = self.number(node.children[2], f"parameter {name}")
            elif kind in ("string", "soapfilm"):
                pass  # checked before parsing (check_supported)
            elif kind == "space_dimension":
                dim = self.number(node.children[1], "space_dimension")
                if dim != 2:
                    raise FrothError(
                        f"space_dimension {dim:g}: froth reads only 2D files",
                        self.loc(node.children[1]),
                    )
            elif kind == "setting":
                self.setting(kw, node.children[1], clock)
            elif kind == "vertices":
                vertices += [self.vertex(v) for v in node.children[1:]]
            elif kind == "edges":
                edges += [self.edge(e) for e in node.children[1:]]
            elif kind == "faces":
                faces_loc = faces_loc or self.loc(kw)
                faces += [self.face(f) for f in node.children[1:]]
            elif kind == "bodies":
                bodies += [self.body(b) for b in node.children[1:]]
        fast = getattr(self, "fast", None)
        if fast:  # the lines the fast path read, merged in file order
            by_line = lambda spec: spec.loc.line  # noqa: E731
            vertices = sorted(vertices + fast["vertices"], key=by_line)
            edges = sorted(edges + fast["edges"], key=by_line)
            faces = sorted(faces + fast["faces"], key=by_line)
            bodies = sorted(bodies + fast["bodies"], key=lambda b: b[3].line)
        if torus and periods is None:
            raise FrothError("torus needs periods (two rows of two numbers)", self.loc(torus_node))
        if periods is not None:
            if not torus:
                raise FrothError(
                    "periods given but this is not a torus", self.loc(periods_node), "add `torus`"
                )
            with np.errstate(all="ignore"):
                det = np.linalg.det(periods)
            if not (np.isfinite(det) and abs(det) >= 1e-300):
                raise FrothError(
                    "the torus periods must be two independent vectors", self.loc(periods_node)
                )
        items, par_names, par = self.compile_constraints()
        self.compile_boundaries(vertices, items, par_names)  # (and places their vertices)
        par = np.array([self.env[n] for n in par_names], float)
        self.apply_bodies(bodies, faces)
        self.close_on_content(vertices, edges, faces)
        self.vertex_specs, self.edge_specs, self.face_specs = vertices, edges, faces
        self.share_split_masses(vertices, edges, periods)
        try:
            foam = build_foam(
                vertices,
                edges,
                faces,
                periods,
                E_hat=self.E_hat(),
                constraints=items,
                par_names=par_names,
                par=par,
            )
        except FrothError as err:
            raise err.with_loc(faces_loc or first_loc) from None
        if foam.constraints is not None:
            self.snap_to_constraints(foam, vertices)
        self.hold_reference_body(foam, faces)
        foam.time = clock["time"]
        foam.strain = clock["strain"]
        return foam

    def hold_reference_body(self, foam, faces: list[FaceSpec]) -> None:
        """One body without volume among held ones, where the bubbles tile the box (a torus,
        a closed box of walls), is held at its area (apply_bodies)."""
        unheld = getattr(self, "unheld", [])
        if len(unheld) != 1 or foam.n_bubbles < 2 or getattr(self, "froth_free", None):
            return  # (`// froth: free B`: froth's dump of one free bubble, kept free)
        walled = foam.constraints is not None and foam.periods is None
        if walled:
            outside = (foam.film_left < 0) | (foam.film_right < 0)
            walled = bool(np.all(foam.constraints.film_con[outside] >= 0))
        if foam.periods is None and not walled:
            return
        b = next(i for i, f in enumerate(faces) if f is unheld[0])
        foam.target_area[b] = abs(float(bubble_areas(foam)[b]))

    def share_split_masses(self, vertices, edges, periods) -> None:
        """Edges of a froth `.fe` dump that SE's refine split carry the same `froth_edge` (the
        segment they were) and each a copy of its surfactant mass (SE copies an attribute to
        both halves): the mass is shared among them in proportion to their lengths, so the
        total is conserved and the concentration is the segment's. An edge alone with its
        `froth_edge` keeps its mass exactly."""
        if not self.froth_edge_of:
            return
        groups: dict[float, list[EdgeSpec]] = {}
        for e in edges:
            k = self.froth_edge_of.get(e.id)
            if k is not None and e.mass is not None:
                groups.setdefault(k, []).append(e)
        pos = {v.id: (v.x, v.y) for v in vertices}
        split = 0
        for group in groups.values():
            if len(group) < 2:
                continue
            lengths = []
            for e in group:
                if e.a not in pos or e.b not in pos:
                    return  # (an undefined vertex: build_foam says so)
                d = np.subtract(pos[e.b], pos[e.a])
                if periods is not None:
                    d = d + np.asarray(e.wrap, float) @ periods
                lengths.append(float(np.hypot(d[0], d[1])))
            total = sum(lengths)
            mass = group[0].mass
            if total <= 0 or any(e.mass != mass for e in group):
                continue  # not copies of one mass: left as they are (the checks see them)
            for e, ln in zip(group, lengths, strict=True):
                e.mass = mass * ln / total
            split += 1
        if split:
            self.ignore(
                1,
                f"{split} froth segment{'s' if split > 1 else ''} split by Surface Evolver "
                "(edges with the same froth_edge): each one's surfactant mass shared among its "
                "pieces by length (SE copies it to both halves)",
            )

    def setting(self, name_tok: Token, value: Tree, clock: dict[str, float]) -> None:
        name = str(name_tok)
        key = name.lower()
        if key in CLOCK:
            clock[key] = self.number(value, name)
            return
        s = REGISTRY.get(key)
        if s is None:
            known = [r.name for r in REGISTRY.values()] + list(DATAFILE_KEYWORDS) + list(CLOCK)
            close = difflib.get_close_matches(name, known, n=3)
            hint = f"did you mean {', '.join(close)}?" if close else "`help set` lists the settings"
            raise FrothError(f"unknown keyword or setting '{name}'", self.loc(name_tok), hint=hint)
        word = None
        if isinstance(value, Tree) and str(value.data).endswith("name"):
            word = str(value.children[0])
        if word is not None and (s.kind in ("choice", "bool") or word.lower() == "auto"):
            raw: object = word
        elif word is not None and word not in self.env and s.kind in ("float", "int"):
            raise FrothError(f"setting {s.name} needs a number, not '{word}'", self.loc(value))
        else:
            raw = self.number(value, f"setting {s.name}")
        try:
            self.settings[s.name] = coerce(s, raw)
        except FrothError as err:
            raise err.with_loc(self.loc(value)) from None

    def attrs(
        self, node_attrs: list, element: str, allowed: dict[str, str], eid: int | None = None
    ) -> dict:
        """Element attributes: name -> (value node or True, node). Unknown ones are errors in
        .froth files and listed as ignored in Surface Evolver files. A user attribute (`define
        KIND attribute NAME real` above) is read into ``user_values``."""
        out: dict[str, tuple[object, object]] = {}
        node_attrs = list(node_attrs)
        se_kind = {"face": "facet"}.get(element, element)
        while node_attrs:
            a = node_attrs.pop(0)
            kind = str(a.data)
            name_tok = a.children[0]
            name = str(name_tok).lower()
            user = (se_kind, str(name_tok))
            if kind == "other_attr" and eid is not None and user in self.user_attrs:
                if a.children[1] is None:
                    raise FrothError(
                        f"the {se_kind} attribute {name_tok} needs a value", self.loc(name_tok)
                    )
                values = self.user_values.setdefault(user, {})
                if eid in values:
                    raise FrothError(f"{name_tok} is given twice", self.loc(name_tok))
                values[eid] = self.number(a.children[1], f"{name_tok} of {element} {eid}")
                continue
            if name in SE_COLOR_ATTRS and kind == "other_attr" and a.children[1] is None:
                nxt = node_attrs[0] if node_attrs else None
                if nxt is not None and str(nxt.data) == "other_attr" and nxt.children[1] is None:
                    node_attrs.pop(0)  # `color red`: the colour is a word
            canonical = allowed.get(name)
            if canonical is None:
                if self.se and name not in ("tension", "density", "mass", "area", "volume"):
                    if (element, name) not in self.ignored_attrs:
                        self.ignored_attrs.add((element, name))
                        self.ignore(name_tok.line, f"{element} attribute {name} (ignored)")
                    continue
                ok = ", ".join(sorted(set(allowed))) or "none"
                raise FrothError(
                    f"unknown {element} attribute '{name_tok}' (allowed: {ok})",
                    self.loc(name_tok),
                )
            if canonical in out:
                raise FrothError(f"{canonical} is given twice", self.loc(name_tok))
            if kind == "flag":
                out[canonical] = (True, a)
            else:
                val = a.children[1] if len(a.children) > 1 else None
                if val is None:
                    raise FrothError(f"{name} needs a value", self.loc(name_tok))
                out[canonical] = (val, a)
        return out

    def element_id(self, tok: Token, element: str) -> int:
        v = int(tok)
        if v == 0:
            raise FrothError(f"{element} ids start at 1", self.loc(tok))
        return v

    def vertex(self, node: Tree) -> VertexSpec:
        if str(node.data) == "boundary_vertex":
            return self.boundary_vertex(node)
        id_tok, xn, yn, *attr_nodes = node.children
        loc = self.loc(id_tok)
        vid = self.element_id(id_tok, "vertex")
        self.refuse_coordinates_on_boundary(vid, xn, yn, attr_nodes)
        x = self.number(xn, f"x of vertex {vid}")
        y = self.number(yn, f"y of vertex {vid}")
        attr_nodes, cons = self.constraint_attrs(attr_nodes, "vertex", vid)
        a = self.attrs(attr_nodes, "vertex", {"fixed": "fixed"}, vid)
        return VertexSpec(vid, x, y, fixed="fixed" in a, loc=loc, constraints=cons)

    def edge(self, node: Tree) -> EdgeSpec:
        id_tok, a_tok, b_tok, wrap_node, *attr_nodes = node.children
        eid = self.element_id(id_tok, "edge")
        wrap = (0, 0)
        if wrap_node is not None:
            wrap = tuple(self.wrap_part(w) for w in wrap_node.children)
        allowed = {"tension": "tension", "density": "tension", "mass": "mass", "surfactant": "mass"}
        if self.froth_edge_declared:
            allowed["froth_edge"] = "froth_edge"
        attr_nodes, cons = self.constraint_attrs(attr_nodes, "edge", eid)
        a = self.attrs(attr_nodes, "edge", allowed, eid)
        if "froth_edge" in a:
            self.froth_edge_of[eid] = self.number(a["froth_edge"][0], f"froth_edge of edge {eid}")
        tension = self.number(a["tension"][0], f"tension of edge {eid}") if "tension" in a else 1.0
        mass = self.number(a["mass"][0], f"surfactant mass of edge {eid}") if "mass" in a else None
        return EdgeSpec(
            eid, int(a_tok), int(b_tok), wrap, tension, mass, loc=self.loc(id_tok), constraints=cons
        )

    def wrap_part(self, w: Tree) -> int:
        kind = str(w.data)
        if kind == "wrap_symbol":
            return {"*": 0, "+": 1, "-": -1}[str(w.children[0])]
        n = int(w.children[0])
        if n > MAX_WRAP:
            raise FrothError(
                f"a wrap of {n} periods is beyond any foam (at most {MAX_WRAP})", self.loc(w)
            )
        return -n if kind == "negative_int" else n

    def signed_ids(self, nodes: list) -> tuple[list[int], list]:
        ids, rest = [], []
        for n in nodes:
            if isinstance(n, Tree) and str(n.data) in ("signed_int", "negative_int"):
                v = int(n.children[0])
                if v == 0:
                    raise FrothError("edge ids start at 1; 0 is no edge", self.loc(n))
                ids.append(-v if str(n.data) == "negative_int" else v)
            else:
                rest.append(n)
        return ids, rest

    def face(self, node: Tree) -> FaceSpec:
        id_tok, *items = node.children
        fid = self.element_id(id_tok, "face")
        loop, attr_nodes = self.signed_ids(items)
        free = None  # `free`: a bubble with no target area (froth's dump of one)
        for n in attr_nodes:
            if str(n.data) == "other_attr" and str(n.children[0]).lower() == "free":
                if n.children[1] is not None or free is not None:
                    raise FrothError(
                        "`free` takes no value and is given once", self.loc(n.children[0])
                    )
                free = n
        attr_nodes = [n for n in attr_nodes if n is not free]
        a = self.attrs(attr_nodes, "face", {"area": "area"}, fid)
        area = self.number(a["area"][0], f"area of face {fid}") if "area" in a else None
        if free is not None and area is not None:
            raise FrothError(
                f"face {fid} is `free` (no target area) and has `area`: give one",
                self.loc(free.children[0]),
            )
        return FaceSpec(fid, loop, area, loc=self.loc(id_tok), free=free is not None)

    def body(self, node: Tree) -> tuple[int, int, float | None, SourceLoc]:
        id_tok, *items = node.children
        bid = self.element_id(id_tok, "body")
        face_ids, attr_nodes = self.signed_ids(items)
        loc = self.loc(id_tok)
        if not face_ids:  # SE keeps a body whose facets all vanished (a grain that shrank away)
            return bid, None, None, loc
        if len(face_ids) != 1:
            raise FrothError(
                f"body {bid} has {len(face_ids)} faces; a froth bubble is one face", loc
            )
        if face_ids[0] < 0:
            raise FrothError(f"body {bid} uses face {-face_ids[0]} reversed", loc)
        for node in attr_nodes:  # a body's density is its weight under SE's gravity
            name_tok = node.children[0]
            if str(name_tok).lower() == "density":
                raise FrothError(
                    f"body {bid} has a density: Surface Evolver's gravity (a body's weight, "
                    "its gravitational energy) is not supported by froth",
                    self.loc(name_tok),
                    hint="froth's foams are weightless (the paper's horizontal 2D foam): drop "
                    "the density",
                )
        a = self.attrs(attr_nodes, "body", {"volume": "volume"}, bid)
        self.body_face[bid] = face_ids[0]
        volume = self.number(a["volume"][0], f"volume of body {bid}") if "volume" in a else None
        return bid, face_ids[0], volume, loc

    def E_hat(self) -> float | None:
        """The E_hat the foam will have: as this file sets it (a setting or a `// froth:`
        line), else the loader's (the session's value), else None (no check). The tensions
        on load are checked at it."""
        value = self.settings.get(REGISTRY["e_hat"].name, self.session_E_hat)
        return None if value is None else float(value)

    def apply_bodies(self, bodies: list, faces: list[FaceSpec]) -> None:
        by_id = {f.id: f for f in faces}
        seen: dict[int, int] = {}
        used: dict[int, int] = {}
        empty = []
        unheld: list[FaceSpec] = []
        for bid, fid, volume, loc in bodies:
            if bid in seen:
                raise FrothError(f"duplicate body id {bid}", loc)
            seen[bid] = fid
            if fid is None:
                empty.append((bid, loc))
                continue
            if fid not in by_id:
                raise FrothError(f"body {bid} uses undefined face {fid}", loc)
            if fid in used:
                raise FrothError(f"body {bid} uses face {fid}, already body {used[fid]}", loc)
            used[fid] = bid
            if volume is None and self.se and by_id[fid].area is None:
                # Surface Evolver: a body without `volume` keeps its area free (no pressure)
                unheld.append(by_id[fid])
            if volume is not None:
                face = by_id[fid]
                if face.area is not None:
                    raise FrothError(
                        f"body {bid} sets the area of face {fid}, which already has `area`", loc
                    )
                face.area = volume
        # One body without volume among held ones is SE's reference body, whose area the
        # others fix where the bubbles tile the box (a torus, a closed box of walls: SE
        # needs it there, its constraints being dependent otherwise): froth holds it at its
        # area, as before free bubbles. Otherwise (open foams, grain growth) each is free.
        # (the check is made once the foam is built: _hold_reference_body)
        for face in unheld:
            face.free = True
        self.unheld = unheld
        if empty:
            ids = ", ".join(str(b) for b, _ in empty)
            self.ignore(
                empty[0][1].line,
                f"{'bodies' if len(empty) > 1 else 'body'} {ids} "
                f"{'have' if len(empty) > 1 else 'has'} no face (grains that vanished in "
                "Surface Evolver): dropped",
            )
