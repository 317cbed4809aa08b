"""The parts of a datafile besides its elements, read for ``froth.lang.datafile``'s loader:
Surface Evolver's read section and the SE-only header settings (skipped and listed, or
refused), ``#define`` macros, user attributes and named quantities (``define ... attribute``,
``quantity``), constraints (compiled for the kernels; points snapped onto them) and froth's own
``// froth:`` comments and parameters in a ``.fe`` dump. ``HeaderParts`` is a mixin of the
loader (it uses its lines, loc, number and ignore).
"""

from __future__ import annotations

import re

import numpy as np
from lark import Tree

from froth.errors import FrothError
from froth.lang import quantities as Q
from froth.lang.datafile_syntax import (
    CLOCK,
    FIRST_WORD,
    FROTH_COMMENT,
    FROTH_DUMPED,
    FROTH_PARAMETER,
    HEADER_KEYWORDS,
    MAX_DATAFILE_LINE_CHARS,
    MAX_MACRO_DEPTH,
    NUMERIC_ROW,
    SE_IGNORED,
    SE_KEPT,
    SE_UNSUPPORTED,
    SECTIONS,
    SNAP_NOTE,
    SNAP_REFUSE,
    blank_comments,
    first_word,
    parses_as_commands,
)
from froth.lang.expr import parse as parse_expr
from froth.lang.formula import compile_expr, compile_formula
from froth.mesh.build import EdgeSpec, VertexSpec
from froth.mesh.constraints import Constraint, point_con, snap_all
from froth.mesh.foam import Foam
from froth.settings import REGISTRY, coerce


class HeaderParts:
    """Reading of the non-element parts of a datafile (see the module)."""

    def se_commands(self, read_at: int, rest_clean: str) -> tuple[str, int]:
        """The read section of a Surface Evolver file: the statements froth has with the same
        meaning (SE_KEPT: print, foreach, quit, in froth's syntax, which SE's overlaps) are
        kept as commands at their line numbers; every other line is listed as ignored. A
        `{ ... }` spanning lines is one statement."""
        raw_lines = self.raw_lines
        if rest_clean.strip():
            self.ignore(
                read_at + 1, f"{' '.join(rest_clean.split())} (Surface Evolver command, ignored)"
            )
        clean, _, _ = blank_comments(raw_lines[read_at + 1 :], stop_at_read=False)
        kept = [""] * len(clean)
        k = 0
        while k < len(clean):
            if not clean[k].strip():
                k += 1
                continue
            first, depth = k, 0
            while True:  # a statement: up to the line where its braces close
                depth += clean[k].count("{") - clean[k].count("}")
                k += 1
                if depth <= 0 or k >= len(clean):
                    break
            unit = clean[first:k]
            if first_word(unit[0]) in SE_KEPT and parses_as_commands("\n".join(unit)):
                kept[first:k] = raw_lines[read_at + 1 + first : read_at + 1 + k]
                continue
            for j, line in enumerate(unit):
                if line.strip():
                    what = " ".join(line.split())
                    self.ignore(
                        read_at + 2 + first + j, f"{what} (Surface Evolver command, ignored)"
                    )
        if not any(line.strip() for line in kept):
            return "", 0
        return "\n".join(kept), read_at + 2

    def skip_se_only(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """Blank the lines froth has no use for, each listed once as ignored with its line.

        Anywhere: the settings of SE_IGNORED. In a Surface Evolver file's header, also every
        line froth does not know (VIEW_MATRIX and its rows, slice_coeff, SCALE: ... FIXED,
        vertices_predicted, an ideal-gas PRESSURE p, #define, ...): what SE's `dump` writes
        loads. The rows of a matrix and the lines of a { } block go with their keyword."""
        header_end = next((i for i, w in enumerate(words) if w in SECTIONS), len(mesh_lines))
        header_end = min(header_end, len(mesh_lines))
        known = set(HEADER_KEYWORDS) | set(REGISTRY) | set(CLOCK) | {"torus_filled"}
        i = 0
        rows_of_periods = 0  # the lines after `periods` are its rows, whatever they start with
        while i < len(mesh_lines):
            line = mesh_lines[i]
            w = words[i]
            stripped = " ".join(line.split())
            what = None
            if rows_of_periods and stripped:
                rows_of_periods -= 1
                i += 1
                continue
            if w == "periods":
                rows_of_periods = max(0, 2 - len(stripped.split()[1:]) // 2)
            if w in SE_IGNORED and w not in REGISTRY:  # a froth setting of that name wins
                m_own = re.fullmatch(
                    r"define\s+edge\s+attribute\s+(surfactant|froth_edge)\s+real", stripped, re.I
                )
                if w == "define" and m_own is not None:
                    # the surfactant mass froth writes into .fe files, and the segment id
                    # that tells the halves of an edge SE's refine split apart
                    mesh_lines[i] = ""
                    if m_own.group(1).lower() == "surfactant":
                        self.froth_surfactant = True
                    else:
                        self.froth_edge_declared = True
                    i += 1
                    continue
                what = "Surface Evolver setting, ignored"
            elif self.se and i < header_end and stripped:
                if w == "pressure" and re.match(r"pressure\s*:?\s*[-+.\d]", stripped, re.I):
                    what = (
                        "Surface Evolver ideal-gas ambient pressure, ignored; froth's gas law "
                        "is `pressure gas` with C_w"
                    )
                elif w is None and stripped.startswith("#"):
                    what = "Surface Evolver macro, ignored"
                elif w is not None and w not in known and w not in SE_UNSUPPORTED:
                    what = "Surface Evolver setting, ignored"
            if what is None:
                i += 1
                continue
            first = i
            mesh_lines[i] = ""
            depth = line.count("{") - line.count("}")
            i += 1
            while i < len(mesh_lines) and (
                depth > 0 or (i < header_end and NUMERIC_ROW.match(mesh_lines[i]))
            ):
                depth += mesh_lines[i].count("{") - mesh_lines[i].count("}")
                mesh_lines[i] = ""
                i += 1
            shown = stripped if len(stripped) <= 70 else stripped[:67] + "..."
            rows = sum(1 for k in range(first + 1, i) if self.raw_lines[k].strip())
            if rows:
                shown += f" and the {rows} line{'s' if rows > 1 else ''} after it"
            self.ignore(first + 1, f"{shown} ({what})")

    def expand_macros(self, lines: list[str]) -> None:
        """Surface Evolver's `#define NAME TEXT` (SE's simple macros): NAME is replaced by
        TEXT wherever it stands as a word in the lines after it, rescanned (a macro may use
        an earlier one), in the header, the elements and the read section alike; the
        `#define` line itself is blanked. A macro that expands without end is an error."""
        macros: dict[str, str] = {}
        pattern = None
        for i in range(len(self.raw_lines)):
            clean = lines[i] if i < len(lines) else None
            text = clean if clean is not None else self.raw_lines[i]
            m = re.match(
                r"[ \t\f]*#define[ \t\f]+([A-Za-z_]\w*)[ \t\f]*(.*?)[ \t\f\r]*$", text, re.I
            )
            if m is not None:
                macros[m.group(1)] = m.group(2)
                pattern = re.compile(r"\b(" + "|".join(map(re.escape, macros)) + r")\b")
                if clean is not None:
                    lines[i] = ""
                self.raw_lines[i] = ""
                continue
            if pattern is None:
                continue
            for k, src in ((0, clean), (1, self.raw_lines[i])):
                if src is None or not pattern.search(src):
                    continue
                out = src
                for _ in range(MAX_MACRO_DEPTH):
                    nxt = pattern.sub(lambda mm: macros[mm.group(1)], out)
                    if nxt == out:
                        break
                    out = nxt
                else:
                    raise FrothError(
                        f"the macros on this line expand more than {MAX_MACRO_DEPTH} times (a "
                        "macro that uses itself?)",
                        self.line_loc(i + 1),
                    )
                if len(out) > MAX_DATAFILE_LINE_CHARS:
                    raise FrothError(
                        f"this line is longer than {MAX_DATAFILE_LINE_CHARS} characters once "
                        "its macros are expanded",
                        self.line_loc(i + 1),
                    )
                if k == 0:
                    lines[i] = out
                else:
                    self.raw_lines[i] = out
        if macros:
            self.raw = "\n".join(self.raw_lines)

    def read_user_data(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """`define KIND attribute NAME real|integer` (a user attribute of vertices, edges,
        facets or bodies: its values are read from the element lines, `NAME value`) and
        `quantity NAME energy|info_only [modulus M] method METHOD global` with the method's
        `scalar_integrand:` or `vector_integrand:` `q1:` `q2:` lines after it; the lines are
        blanked. froth's own `define edge attribute surfactant real` is left to
        ``skip_se_only`` (the surfactant mass)."""
        i = 0
        while i < len(mesh_lines):
            w = words[i]
            line = mesh_lines[i]
            stripped = " ".join(line.split())
            if w == "define":
                m = re.fullmatch(
                    r"define\s+(\w+)\s+attribute\s+([A-Za-z_]\w*)\s+(\w+)(\s*\[.*\])?"
                    r"(?:\s+(\S+))?",
                    stripped,
                    re.I,
                )
                if m is not None and not (
                    m.group(1).lower() == "edge" and m.group(2) in ("surfactant", "froth_edge")
                ):
                    col = line.lower().find("define") + 1
                    loc = self.line_loc(i + 1, col)
                    kind, name, typ = m.group(1).lower(), m.group(2), m.group(3).lower()
                    if kind not in Q.ATTRIBUTE_KINDS:
                        raise FrothError(
                            f"froth has no {kind} attributes (Surface Evolver's kinds: vertex, "
                            "edge, facet, body)",
                            loc,
                        )
                    if typ not in Q.ATTRIBUTE_TYPES or m.group(4):
                        raise FrothError(
                            f"froth's user attributes are one real number; `{typ}"
                            f"{m.group(4) or ''}` is not",
                            loc,
                            hint=f"define {kind} attribute {name} real",
                        )
                    if (kind, name) in self.user_attrs:
                        raise FrothError(f"the {kind} attribute {name} is defined twice", loc)
                    default = 0.0
                    if m.group(5) is not None:
                        try:
                            default = float(m.group(5))
                        except ValueError:
                            raise FrothError(
                                f"the default of {name} must be a number, not '{m.group(5)}'",
                                loc,
                            ) from None
                    self.user_attrs[(kind, name)] = default
                    mesh_lines[i] = ""
                    words[i] = None
            elif w == "quantity" and not re.fullmatch(r"quantity\s+\w+\s*;", stripped, re.I):
                # (`quantity NAME;`: SE's forward declaration in its dumps, skipped)
                col = line.lower().find("quantity") + 1
                loc = self.line_loc(i + 1, col)
                m = re.fullmatch(
                    r"quantity\s+([A-Za-z_]\w*)\s+(\w+)(?:\s*=\s*\S+)?"
                    r"(?:\s+(?:lagrange_multiplier|tolerance)\s+\S+)*"
                    r"(?:\s+modulus\s+(\S+))?\s+(?:global_)?method\s+(\w+)(\s+global)?"
                    r"(?:\s+(scalar_integrand\s*:.*))?",
                    stripped,
                    re.I,
                )
                if m is None:
                    raise FrothError(
                        "froth reads a quantity as `quantity NAME energy|info_only [modulus M] "
                        "method METHOD global` (one method; no `function`)",
                        loc,
                        hint=f"methods: {Q.method_list()}",
                    )
                global_ = bool(m.group(5)) or "global_method" in stripped.lower()
                mesh_lines[i] = ""
                words[i] = None
                integrand: list[str] = []
                iloc = None
                tail = [m.group(6)] if m.group(6) else []
                k = i + 1
                while True:  # the integrand lines after it
                    if tail:
                        text = tail.pop()
                    elif k < len(mesh_lines) and re.match(
                        r"\s*(scalar_integrand|vector_integrand|q[123])\s*:", mesh_lines[k], re.I
                    ):
                        text = mesh_lines[k].strip()
                        iloc = self.line_loc(k + 1, mesh_lines[k].find(text[0]) + 1)
                        mesh_lines[k] = ""
                        words[k] = None
                        k += 1
                    else:
                        break
                    key, _, rest = text.partition(":")
                    key = key.strip().lower()
                    if key != "vector_integrand" and rest.strip():
                        integrand.append(rest.strip())
                    if key == "q3":
                        raise FrothError("froth is 2D: a vector integrand has q1 and q2", iloc)
                if not global_:
                    raise FrothError(
                        f"quantity {m.group(1)} applies to the elements that name it: froth "
                        "applies a quantity to every element only",
                        loc,
                        hint="add `global` after the method",
                    )
                self.quantity_specs.append(
                    {
                        "name": m.group(1),
                        "type": m.group(2),
                        "modulus": m.group(3),
                        "method": m.group(4),
                        "integrand": tuple(integrand),
                        "loc": loc,
                        "iloc": iloc,
                    }
                )
                i = k
                continue
            i += 1

    def apply_user_data(self, foam: Foam) -> None:
        """The user attributes' values and the quantities, onto the built foam (ids of the
        file mapped to froth's indices: vertices in file order, a face's bubble, edges by
        their ends and wrap)."""
        for spec in self.quantity_specs:
            mod = 1.0
            if spec["modulus"] is not None:
                mod = self.number(parse_expr(spec["modulus"], self.file), "modulus")
            locs = {"name": spec["loc"], "type": spec["loc"], "method": spec["loc"]}
            locs["integrand"] = spec["iloc"]
            q = Q.make(
                spec["name"], spec["type"], spec["method"], spec["integrand"], mod, self.env, locs
            )
            if any(o["name"] == q["name"] for o in foam.quantities):
                raise FrothError(f"quantity {q['name']} is defined twice", spec["loc"])
            try:
                Q.value(foam, q)  # refused now, at its line, rather than when printed
            except FrothError as err:
                raise err.with_loc(spec["loc"]) from None
            foam.quantities.append(q)
        if not self.user_attrs:
            return
        counts = {"vertex": foam.n_points, "edge": foam.n_segments}
        for (kind, name), default in self.user_attrs.items():
            n = counts.get(kind, foam.n_bubbles)
            col = np.full(n, default, dtype=float)
            for eid, v in self.user_values.get((kind, name), {}).items():
                index = self.index_of(foam, kind, eid)
                if index is not None:
                    col[index] = v
            foam.attributes[(kind, name)] = col

    def index_of(self, foam: Foam, kind: str, eid: int) -> int | None:
        """froth's index of the element the file calls ``eid`` (None: dropped on load)."""
        if not hasattr(self, "_id_maps"):
            self._id_maps = self.id_maps(foam)
        return self._id_maps[kind].get(eid)

    def id_maps(self, foam: Foam) -> dict[str, dict[int, int]]:
        vid = {v.id: k for k, v in enumerate(self.vertex_specs)}
        faces = {f.id: k for k, f in enumerate(self.face_specs)}
        body = {b: faces[f] for b, f in self.body_face.items() if f in faces}
        ends: dict[tuple[int, int], list[int]] = {}
        for s_ in range(foam.n_segments):
            key = (int(foam.seg_a[s_]), int(foam.seg_b[s_]))
            ends.setdefault(key, []).append(s_)
            ends.setdefault(key[::-1], []).append(s_)
        edge: dict[int, int] = {}
        used: set[int] = set()
        for e in self.edge_specs:
            if e.a not in vid or e.b not in vid:
                continue
            cands = [s_ for s_ in ends.get((vid[e.a], vid[e.b]), []) if s_ not in used]
            same = [
                s_
                for s_ in cands
                if tuple(int(x) for x in foam.seg_wrap[s_])
                in (tuple(e.wrap), tuple(-np.array(e.wrap)))
            ]
            pick = (same or cands or [None])[0]
            if pick is not None:
                used.add(pick)
                edge[e.id] = pick
        return {"vertex": vid, "edge": edge, "facet": faces, "body": body}

    def read_constraints(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """Surface Evolver's ``constraint N`` blocks of the header: the id and the formula
        (``formula: LHS = RHS``, also spelled ``function:``, on the same line or the next),
        kept for ``build`` (which compiles them once the parameters are known); the lines
        blanked; their content and energy integrals (``read_integrals``). One-sided constraints
        are refused by name."""
        header_end = next((i for i, w in enumerate(words) if w in SECTIONS), len(mesh_lines))
        i = 0
        while i < min(header_end, len(mesh_lines)):
            if words[i] != "constraint":
                i += 1
                continue
            line = mesh_lines[i]
            m = re.match(r"\s*constraint\s+(\d+)\b(.*)$", line, re.I)
            if m is None:
                raise FrothError(
                    "expected `constraint N` (its id), then `formula: LHS = RHS`",
                    self.line_loc(i + 1, 1),
                )
            cid = int(m.group(1))
            if cid == 0:
                raise FrothError("constraint ids start at 1", self.line_loc(i + 1, m.start(1) + 1))
            if any(c[0] == cid for c in self.constraint_specs):
                raise FrothError(
                    f"constraint {cid} is defined twice", self.line_loc(i + 1, m.start(1) + 1)
                )
            start = i
            rest_col = m.start(2)
            rest = m.group(2)
            for flag in re.finditer(r"[A-Za-z_]+", rest.split(":")[0]):
                word = flag.group(0).lower()
                if word in ("formula", "function"):
                    break
                if word in ("nonnegative", "nonpositive"):
                    raise FrothError(
                        f"one-sided constraints ({word}) are not supported by froth yet",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                        hint="a wall the foam stays on: drop the word",
                    )
                if word not in ("global", "convex"):
                    raise FrothError(
                        f"unknown constraint attribute '{flag.group(0)}'",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                    )
                if word == "convex":
                    raise FrothError(
                        "convex constraints (a gap energy) are not supported by froth",
                        self.line_loc(i + 1, rest_col + flag.start() + 1),
                    )
            mesh_lines[i] = ""
            fm = re.search(r"(formula|function)\s*:", rest, re.I)
            j = i
            if fm is None:
                j = i + 1
                while j < len(mesh_lines) and not mesh_lines[j].strip():
                    j += 1
                fm = (
                    re.match(r"\s*(formula|function)\s*:", mesh_lines[j])
                    if j < len(mesh_lines)
                    else None
                )
                if fm is None:
                    raise FrothError(
                        f"constraint {cid} needs a formula (`formula: LHS = RHS`)",
                        self.line_loc(j + 1 if j < len(mesh_lines) else i + 1, 1),
                    )
                text, col = mesh_lines[j][fm.end() :], fm.end()
                mesh_lines[j] = ""
            else:
                text, col = rest[fm.end() :], rest_col + fm.end()
            self.constraint_specs.append((cid, text, j + 1, col, start + 1))
            i = j + 1
            while i < len(mesh_lines) and not mesh_lines[i].strip():
                i += 1
            i = self.read_integrals(mesh_lines, i, cid)

    def read_integrals(self, mesh_lines: list[str], i: int, cid: int, what: str = "") -> int:
        """A constraint's (or boundary's) ``content:`` and ``energy:`` blocks from line i, in
        either order, each at most once; returns the index of the line after them."""
        seen: set[str] = set()
        while True:
            while i < len(mesh_lines) and not mesh_lines[i].strip():
                i += 1
            m = (
                re.match(r"\s*(content|energy)\s*:", mesh_lines[i], re.I)
                if i < len(mesh_lines)
                else None
            )
            if m is None:
                return i
            kind = m.group(1).lower()
            if kind in seen:
                raise FrothError(
                    f"{what or f'constraint {cid}'} has two {kind} integrals",
                    self.line_loc(i + 1, m.start(1) + 1),
                )
            seen.add(kind)
            if kind == "content":
                i = self.read_content(mesh_lines, i, cid, what)
            else:
                i = self.read_energy(mesh_lines, i, cid, what)

    def read_energy(self, mesh_lines: list[str], i: int, cid: int, what: str = "") -> int:
        """A constraint's ``energy:`` integral in Surface Evolver's string model: ``e1: EXPR``
        (on the same line or the next), a potential in x, y and the parameters evaluated at
        each vertex on the curve (compiled in ``compile_constraints``: ``energy_specs``). An
        ``e2:``/``e3:`` is refused by name: with two components Surface Evolver integrates
        e1 dx + e2 dy along the curve's edges instead (measured in SE 2.70a: a fixed edge
        of length 2 under e1: 1, e2: 0 adds 2, and refine leaves it 2), which froth does not
        have. Returns the index of the line after the block."""
        name = what or f"constraint {cid}"
        if not hasattr(self, "energy_specs"):
            self.energy_specs = {}
        head = i
        m = re.match(r"\s*energy\s*:", mesh_lines[i], re.I)
        rest, base = mesh_lines[i][m.end() :], m.end()
        mesh_lines[i] = ""
        found = None
        while True:
            cm = re.match(r"\s*(e[1-9])\s*:", rest, re.I)
            if cm is not None:
                comp = cm.group(1).lower()
                if comp != "e1":
                    raise FrothError(
                        f"{name}'s energy has a component {cm.group(1)}: in the string model "
                        "an energy integral is e1 alone, evaluated at each vertex on the "
                        "curve (with e2 Surface Evolver integrates e1 dx + e2 dy along the "
                        "curve's edges instead, which froth does not have)",
                        self.line_loc(i + 1, base + cm.start(1) + 1),
                        hint="give `e1: EXPR` alone: a potential at the curve's vertices",
                    )
                if found is not None:
                    raise FrothError(
                        f"{name}'s energy gives e1 twice",
                        self.line_loc(i + 1, base + cm.start(1) + 1),
                    )
                found = (rest[cm.end() :], i + 1, base + cm.end())
            elif rest.strip():
                if found is None:
                    raise FrothError(
                        f"{name}'s energy integral: expected `e1: EXPR`",
                        self.line_loc(i + 1, base + len(rest) - len(rest.lstrip()) + 1),
                    )
                break
            if i != head:
                mesh_lines[i] = ""
            i += 1
            while i < len(mesh_lines) and not mesh_lines[i].strip():
                i += 1
            if i >= len(mesh_lines) or not re.match(r"\s*e[1-9]\s*:", mesh_lines[i], re.I):
                break
            rest, base = mesh_lines[i], 0
        if found is None:
            raise FrothError(
                f"{name}'s energy integral needs its integrand (`e1: EXPR`)",
                self.line_loc(head + 1, 1),
            )
        self.energy_specs[cid] = found
        return i

    def read_content(self, mesh_lines: list[str], i: int, cid: int, what: str = "") -> int:
        """A constraint's `content:` integral (Surface Evolver's area of a body along the curve
        where its facet has no edge there: `c1: EXPR`, `c2: EXPR`, on the same line or the
        next ones): the lines blanked and the constraint marked, so that a face's loop that
        breaks between two vertices on it is closed by a wall piece along the curve
        (``close_on_content``), whose area froth takes from the curve itself (exact for lines
        and circles, fifth order in the chord otherwise); the integrand is not evaluated.
        Returns the index of the line after the block."""
        self.content_cons[cid] = i + 1
        rest = re.sub(r"^\s*content\s*:", "", mesh_lines[i], flags=re.I)
        mesh_lines[i] = ""
        seen = bool(re.match(r"\s*c[12]\s*:", rest, re.I))
        i += 1
        while i < len(mesh_lines):
            line = mesh_lines[i]
            if not line.strip():
                i += 1
                continue
            if not re.match(r"\s*c[12]\s*:", line, re.I):
                break
            seen = True
            mesh_lines[i] = ""
            i += 1
        if not seen:
            raise FrothError(
                f"{what or f'constraint {cid}'}'s content integral needs its integrand "
                "(`c1: EXPR`)",
                self.line_loc(self.content_cons[cid], 1),
            )
        return i

    def close_on_content(self, vertices: list, edges: list, faces: list) -> None:
        """Close each face's loop where it breaks between two vertices on a constraint with a
        content integral (Surface Evolver's way of bounding a body by a curve with no edge
        along it): a wall piece (tension 0, on the constraint) from the end of one edge to the
        start of the next, as froth writes a wall (docs/scenes.md)."""
        if not self.content_cons:
            return
        on = {v.id: set(v.constraints) for v in vertices}
        ends = {e.id: (e.a, e.b) for e in edges}
        content = set(self.content_cons)
        next_id = max((e.id for e in edges), default=0) + 1
        for face in faces:
            loop = list(face.edges)
            closed = []
            for se, nxt in zip(loop, loop[1:] + loop[:1], strict=True):
                closed.append(se)
                if abs(se) not in ends or abs(nxt) not in ends:
                    continue  # an unknown edge: build_foam names it
                end = ends[abs(se)][1 if se > 0 else 0]
                start = ends[abs(nxt)][0 if nxt > 0 else 1]
                if end == start:
                    continue
                common = sorted(on.get(end, set()) & on.get(start, set()) & content)
                if not common:
                    continue  # a loop that does not close: build_foam says where
                edges.append(EdgeSpec(next_id, end, start, tension=0.0, loc=face.loc,
                                      constraints=(common[0],)))  # fmt: skip
                ends[next_id] = (end, start)
                closed.append(next_id)
                next_id += 1
            face.edges = closed

    def compile_constraints(self) -> tuple[list, list[str], np.ndarray]:
        """The constraints read by ``read_constraints``, compiled (``froth.lang.formula``)."""
        items, par_names = [], []
        for cid, text, line, col, _ in self.constraint_specs:
            loc = self.line_loc(line, col + 1)
            if text.count("=") != 1:
                raise FrothError(f"constraint {cid}: a formula is one equation, LHS = RHS", loc)
            left, right = text.split("=")
            sides = []
            for part, offset in ((left, col), (right, col + len(left) + 1)):
                try:
                    sides.append(parse_expr(part))
                except FrothError:
                    raise FrothError(
                        f"constraint {cid}: not an arithmetic expression: {part.strip()!r}",
                        self.line_loc(line, offset + len(part) - len(part.lstrip()) + 1),
                    ) from None
            try:
                code, val = compile_formula(sides[0], sides[1], par_names, self.env)
            except FrothError as err:
                raise FrothError(f"constraint {cid}: {err.message}", loc) from None
            formula = " ".join(left.split()) + " = " + " ".join(right.split())
            items.append(Constraint(cid, formula, code, val))
            self.attach_energy(items[-1], par_names)
        par = np.array([self.env[n] for n in par_names], float)
        return items, par_names, par

    def attach_energy(self, item: Constraint, par_names: list[str], what: str = "") -> None:
        """Constraint ``item``'s energy integrand e1 (``read_energy``), if it has one, compiled
        (``froth.lang.formula.compile_expr``: x, y and the parameters) into its ``energy``,
        ``ecode`` and ``evals``; an unknown name or a bad expression is refused where it is."""
        spec = getattr(self, "energy_specs", {}).get(item.id)
        if spec is None:
            return
        text, line, col = spec
        name = what or f"constraint {item.id}"
        lead = len(text) - len(text.lstrip())
        try:
            node = parse_expr(text)
        except FrothError:
            raise FrothError(
                f"{name}'s energy e1: not an arithmetic expression: {text.strip()!r}",
                self.line_loc(line, col + lead + 1),
            ) from None
        try:
            code, val = compile_expr(node, par_names, self.env)
        except FrothError as err:
            where = err.loc.column if err.loc is not None and err.loc.column else lead + 1
            raise FrothError(
                f"{name}'s energy e1: {err.message}", self.line_loc(line, col + where)
            ) from None
        item.energy = " ".join(text.split())
        item.ecode, item.evals = code, val

    def read_froth_comments(self, lines: list[str], read_at: int | None) -> None:
        """Settings and clock that froth writes into a Surface Evolver file as comments,
        `// froth: E_hat 0` and `// froth: time T strain S` (in the `read` section, which SE
        runs and froth lists; older dumps had them in the header): read back, so that a
        `.fe` dump resumes where it stopped."""
        self.froth_clock: dict[str, float] = {}
        if not self.se:
            return
        found = False
        for i, raw in enumerate(self.raw_lines):
            m = FROTH_COMMENT.match(raw)
            if m is None:
                continue
            found = True
            items = m.group(1).split()
            col = m.start(1) + 1
            if len(items) % 2:
                self.ignore(i + 1, f"froth comment '{m.group(1).strip()}' (not NAME VALUE pairs)")
                continue
            for name, value in zip(items[::2], items[1::2], strict=True):
                key = name.lower()
                at = self.line_loc(i + 1, raw.find(value, col - 1) + 1)
                if key == "free":  # a free body that is not SE's reference body (writers)
                    self.froth_free = int(value) if value.isdigit() else None
                    continue
                if key in CLOCK:
                    try:
                        v = float(value)
                    except ValueError:
                        raise FrothError(f"froth comment: {key} needs a number", at) from None
                    if not np.isfinite(v):
                        raise FrothError(f"froth comment: {key} needs a finite number", at)
                    self.froth_clock[key] = v
                    continue
                setting = REGISTRY.get(key)
                if setting is None:
                    self.ignore(i + 1, f"froth comment setting '{name}' (unknown, ignored)")
                    continue
                try:
                    self.settings[setting.name] = coerce(setting, value)
                except FrothError as err:
                    raise err.with_loc(at) from None
        if not found:
            found = self.read_froth_parameters()
        head = "\n".join(self.raw_lines[:3])
        if not found and getattr(self, "froth_surfactant", False) and "Dump of structure" in head:
            # froth's .fe dump, loaded and dumped by Surface Evolver, which drops comments
            self.ignore(
                1,
                "a Surface Evolver dump of a froth file, without froth's `// froth:` lines "
                f"(SE's dump drops comments): froth's settings ({', '.join(FROTH_DUMPED)}) "
                "and clock (time, strain) were not found; the settings keep the session's "
                "values (the defaults unless set) and the clock starts at 0",
            )

    def read_froth_parameters(self) -> bool:
        """froth's settings and clock from the `parameter froth_NAME = V` lines froth's `.fe`
        dumps write beside the `// froth:` comments (froth.mesh.writers): what is left of them
        once Surface Evolver has loaded and dumped the file (SE keeps parameters, to 15
        digits). True if there were any."""
        found = False
        for i, raw in enumerate(self.raw_lines):
            m = FROTH_PARAMETER.match(raw)
            if m is None:
                continue
            name, text = m.group(1), m.group(2)
            key = name.lower()
            at = self.line_loc(i + 1, m.start(2) + 1)
            try:
                v = float(text)
            except ValueError:
                continue  # (an expression: a parameter of the user's own)
            if key in CLOCK:
                self.froth_clock[key] = v
                found = True
                continue
            setting = REGISTRY.get(key)
            if setting is None:
                continue
            if v == -1.0 and setting.kind == "float_or_auto":
                word = "auto"
            elif setting.kind == "bool":
                word = "on" if v else "off"
            elif setting.kind == "choice":
                k = int(v)
                if k != v or not 0 <= k < len(setting.choices):
                    raise FrothError(
                        f"froth_{setting.name} = {text}: not the index of one of "
                        f"{', '.join(setting.choices)}",
                        at,
                    )
                word = setting.choices[k]
            else:
                word = repr(int(v)) if setting.kind == "int" else repr(v)
            try:
                self.settings[setting.name] = coerce(setting, word)
            except FrothError as err:
                raise err.with_loc(at) from None
            found = True
        return found

    def check_supported(self, mesh_lines: list[str]) -> None:
        """Refuse 3D files and SE features froth lacks before parsing, so that the message
        names the feature, not a stray token further on."""
        for i, s in enumerate(mesh_lines):
            w = first_word(s)
            if w in SE_UNSUPPORTED and w not in REGISTRY:
                raise FrothError(
                    f"{SE_UNSUPPORTED[w]} are not supported by froth",
                    self.line_loc(i + 1, FIRST_WORD.match(s).start(1) + 1),
                    hint="froth foams live on a torus or in the open plane, with fixed vertices",
                )
            if w == "soapfilm":
                raise FrothError(
                    "SOAPFILM is a 3D Surface Evolver model; froth reads only 2D STRING models",
                    self.line_loc(i + 1, FIRST_WORD.match(s).start(1) + 1),
                )
            if w == "space_dimension":
                m = re.match(r"\s*space_dimension\s+(\S+)\s*$", s, re.I)
                if m and m.group(1) != "2":
                    raise FrothError(
                        f"space_dimension {m.group(1)}: froth reads only 2D files",
                        self.line_loc(i + 1, m.start(1) + 1),
                    )
            if w in SECTIONS:
                break
        if self.se and not any(first_word(s) == "string" for s in mesh_lines):
            first = next((i for i, s in enumerate(mesh_lines) if s.strip()), 0)
            raise FrothError(
                "a Surface Evolver file without STRING is a 3D soapfilm model; froth reads "
                "only 2D STRING models",
                self.line_loc(first + 1),
                hint="add STRING and SPACE_DIMENSION 2 to the header if the file is 2D",
            )

    def snap_to_constraints(self, foam: Foam, vertices: list[VertexSpec]) -> None:
        """Put every point said to be on a constraint on it: within SNAP_NOTE x the foam's
        size silently (rounding in the file), within SNAP_REFUSE with a note, beyond it an
        error naming the vertex."""
        cons = foam.constraints
        pc = point_con(
            cons.vertex_con, cons.film_con, foam.is_vertex, foam.seg_a, foam.seg_b, foam.film_start
        )
        code, val = cons.program()
        new = foam.pos.copy()
        snap_all(pc, code, val, cons.par, new)
        lo, hi = foam.pos.min(axis=0), foam.pos.max(axis=0)
        size = float(np.hypot(*(hi - lo))) or 1.0
        moved = np.hypot(*(new - foam.pos).T)
        bad = ~np.isfinite(moved) | (moved > SNAP_REFUSE * size)
        if bad.any():
            p = int(np.flatnonzero(bad)[0])
            v = vertices[p] if p < len(vertices) else None
            c = cons.items[int(pc[p, 0])]
            raise FrothError(
                f"vertex {v.id if v else p + 1} is {moved[p]:.3g} from constraint {c.id} "
                f"({c.formula}), which it is said to be on",
                v.loc if v else None,
                hint=f"froth puts a point on its constraint if it is within {SNAP_REFUSE:g} of "
                "the foam's size; move the vertex onto the curve",
            )
        far = moved > SNAP_NOTE * size
        if far.any():
            self.ignore(
                vertices[int(np.flatnonzero(far)[0])].loc.line,
                f"{int(far.sum())} point(s) moved onto their constraints (at most "
                f"{moved.max():.3g})",
            )
        foam.pos = new
        self.refuse_inner_energy(foam, pc, vertices)

    def refuse_inner_energy(self, foam: Foam, pc: np.ndarray, vertices: list) -> None:
        """Refuse a vertex of the file inside a wall piece on a curve with an energy (a
        vertex whose two edges both lie on it): Surface Evolver's string-model energy sums e1
        over every vertex on the curve, those too, but froth's over the foam's vertices on it
        (film ends and corners) alone, since its remesher adds and removes a wall piece's
        interior points (docs/physics.md, "Constraint energy"); with none such the two sums
        are the same."""
        items = foam.constraints.items
        has = np.array([k.ecode is not None for k in items] + [False])
        inner = np.flatnonzero(~foam.is_vertex & (pc[:, 0] >= 0) & has[pc[:, 0]])
        if not len(inner):
            return
        p = int(inner[0])
        v = vertices[p] if p < len(vertices) else None
        k = items[int(pc[p, 0])]
        raise FrothError(
            f"vertex {v.id if v else p + 1} lies inside a wall piece on constraint {k.id}, "
            f"which has an energy (e1: {k.energy}): Surface Evolver sums e1 over it too, froth "
            "over the film ends and corners on the curve alone (its remesher adds and removes "
            "a wall piece's interior points), so the two would differ",
            v.loc if v else None,
            hint="join the wall piece's edges into one edge between the film ends and "
            'corners (docs/physics.md, "Constraint energy")',
        )

    def constraint_attrs(self, attr_nodes: list, element: str, eid: int) -> tuple[list, tuple]:
        """The attributes other than ``constraint N [M]``, and the constraint ids named."""
        rest, ids = [], []
        for a in attr_nodes:
            if isinstance(a, Tree) and str(a.data) == "constraint_attr":
                for tok in a.children[1:]:
                    c = int(tok)
                    if not any(spec[0] == c for spec in self.constraint_specs):
                        raise FrothError(
                            f"{element} {eid}: there is no constraint {c}", self.loc(tok)
                        )
                    ids.append(c)
            elif isinstance(a, Tree) and str(a.data) == "boundary_attr":
                ids.append(self.boundary_internal(a.children[1], element, eid))
            else:
                rest.append(a)
        return rest, tuple(ids)
