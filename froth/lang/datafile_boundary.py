"""Surface Evolver's parametric boundaries in a datafile, read for ``froth.lang.datafile``'s
loader (``BoundaryParts``, a mixin beside ``froth.lang.datafile_header.HeaderParts``)::

    boundary 1 parameters 1
    x1: ox + radius*cos(p1)
    x2: oy + radius*sin(p1)
    content:            (optional: the loops of faces close along the curve, as for constraints)
    c1: ...

    vertices
    5  0.0     boundary 1        (a vertex on a boundary gives its parameter p1, not x and y)
    edges
    4  5 6  boundary 1  density 0   (a wall piece along the curve)

A boundary becomes a constraint curve of froth (``froth.mesh.constraints``, an OP_CURVE row:
its value at a point the signed distance to the foot point, its gradient the unit normal), so
everything a constraint does it does: film ends slide along it, wall pieces bound bubbles
(their arcs' areas from the parametrisation, ``curve_arc_area``), and a parameter changed by
``NAME := EXPR`` moves it. A boundary is addressed as a constraint (``constraint[N].fx``) by
its own number, unless a constraint has that number: then by the next free one (said on load).
"""

from __future__ import annotations

import math
import re

import numpy as np

from froth.errors import FrothError
from froth.lang.datafile_syntax import SECTIONS
from froth.lang.expr import parse as parse_expr
from froth.lang.formula import compile_curve
from froth.mesh import constraints as C
from froth.mesh.build import VertexSpec

BOUNDARY_LINE = re.compile(r"\s*boundary\b\s*(\d+)?\s*(?:(parameters?)\s*(\d+)?)?(.*)$", re.I)
COORD_LINE = re.compile(r"\s*(x1|x2|x3|y1)\s*:", re.I)
PERIOD_TOL = 1e-12  # relative to the curve's size: X(p + 2 pi) = X(p), a closed curve


class BoundaryParts:
    """Reading of a datafile's boundaries (see the module)."""

    def read_boundaries(self, mesh_lines: list[str], words: list[str | None]) -> None:
        """The ``boundary N parameters 1`` blocks of the header (their lines blanked), each
        kept with its x1 and x2 texts for ``compile_boundaries``; the numbers they take among
        the constraints' (``boundary_ids``)."""
        self.boundary_specs: list[dict] = []
        self.boundary_ids: dict[int, int] = {}
        self.boundary_p: dict[int, float] = {}  # vertex id -> its parameter
        header_end = next((i for i, w in enumerate(words) if w in SECTIONS), len(mesh_lines))
        starts = [i for i in range(min(header_end, len(mesh_lines))) if words[i] == "boundary"]
        numbers = {int(m.group(1)) for i in starts if (m := BOUNDARY_LINE.match(mesh_lines[i]))
                   and m.group(1) is not None}  # fmt: skip
        taken = {c[0] for c in self.constraint_specs}
        for i in starts:
            spec = self.read_boundary(mesh_lines, i, header_end)
            n = spec["id"]
            internal = n if n not in taken else max(taken | numbers) + 1
            taken.add(internal)
            self.boundary_ids[n] = internal
            if internal != n:
                self.ignore(
                    spec["line"],
                    f"boundary {n} is constraint {internal} in froth (constraint {n} is "
                    f"another curve): constraint[{internal}].fx reads its force",
                )
            if spec["content"] is not None:
                self.content_cons[internal] = spec["content"]
            if spec["energy"] is not None:  # (its e1, compiled with the curve)
                self.energy_specs[internal] = spec["energy"]
            self.boundary_specs.append(spec)

    def read_boundary(self, mesh_lines: list[str], i: int, header_end: int) -> dict:
        line = mesh_lines[i]
        m = BOUNDARY_LINE.match(line)
        if m.group(1) is None or m.group(2) is None or m.group(3) is None:
            raise FrothError(
                "expected `boundary N parameters 1` (its id and its one parameter p1), then "
                "`x1: EXPR` and `x2: EXPR`",
                self.line_loc(i + 1, 1),
            )
        bid = int(m.group(1))
        if bid == 0:
            raise FrothError("boundary ids start at 1", self.line_loc(i + 1, m.start(1) + 1))
        if any(s["id"] == bid for s in self.boundary_specs):
            raise FrothError(
                f"boundary {bid} is defined twice", self.line_loc(i + 1, m.start(1) + 1)
            )
        k = int(m.group(3))
        if k != 1:
            raise FrothError(
                f"boundary {bid} has {k} parameters: a boundary of two is a surface, in 3D; "
                "froth's boundaries are curves in the plane (parameters 1)",
                self.line_loc(i + 1, m.start(3) + 1),
            )
        for flag in re.finditer(r"[A-Za-z_]+", m.group(4)):
            word = flag.group(0).lower()
            where = self.line_loc(i + 1, m.start(4) + flag.start() + 1)
            if word == "convex":
                raise FrothError(
                    "convex boundaries (a gap energy) are not supported by froth", where
                )
            raise FrothError(f"unknown boundary attribute '{flag.group(0)}'", where)
        mesh_lines[i] = ""
        spec = {"id": bid, "line": i + 1, "col": m.start(1) + 1, "content": None}
        j = i + 1
        while j < header_end:
            text = mesh_lines[j]
            if not text.strip():
                j += 1
                continue
            cm = COORD_LINE.match(text)
            if cm is None:
                break
            name = cm.group(1).lower()
            if name == "x3":
                raise FrothError(
                    f"boundary {bid} has a third coordinate (x3:): a curve in 3D space; froth "
                    "reads only 2D files",
                    self.line_loc(j + 1, cm.start(1) + 1),
                )
            key = "x" if name == "x1" else "y"
            if key in spec:
                raise FrothError(
                    f"boundary {bid}: {cm.group(1)} is given twice",
                    self.line_loc(j + 1, cm.start(1) + 1),
                )
            spec[key] = (text[cm.end() :], j + 1, cm.end())
            mesh_lines[j] = ""
            j += 1
        for key, name in (("x", "x1"), ("y", "x2")):
            if key not in spec:
                raise FrothError(
                    f"boundary {bid} needs its coordinates `x1: EXPR` and `x2: EXPR` in p1 "
                    f"(its {name} is missing)",
                    self.line_loc(min(j, len(mesh_lines) - 1) + 1 if j < header_end else i + 1),
                )
        if not hasattr(self, "energy_specs"):
            self.energy_specs = {}
        before = set(self.content_cons)
        self.read_integrals(mesh_lines, j, -bid, f"boundary {bid}")  # (blanked; keyed below)
        if -bid in self.content_cons and -bid not in before:
            spec["content"] = self.content_cons.pop(-bid)
        spec["energy"] = self.energy_specs.pop(-bid, None)
        return spec

    def boundary_internal(self, tok, element: str, eid: int) -> int:
        """The constraint id of boundary ``tok`` named on an element."""
        n = int(tok)
        if n not in self.boundary_ids:
            raise FrothError(f"{element} {eid}: there is no boundary {n}", self.loc(tok))
        return self.boundary_ids[n]

    def boundary_vertex(self, node):
        """A vertex line ``id p boundary N [attributes]``: its spec, placed on the curve once
        the boundaries are compiled (``place_on_boundaries``)."""
        id_tok, pn, _, btok, *attr_nodes = node.children
        vid = self.element_id(id_tok, "vertex")
        p = self.number(pn, f"the parameter p1 of vertex {vid}")
        internal = self.boundary_internal(btok, "vertex", vid)
        attr_nodes, cons = self.constraint_attrs(attr_nodes, "vertex", vid)
        if cons:
            raise FrothError(
                f"vertex {vid} is on boundary {int(btok)} and on constraint {cons[0]}: a "
                "vertex on a boundary cannot also have constraints (as in Surface Evolver)",
                self.loc(btok),
            )
        a = self.attrs(attr_nodes, "vertex", {"fixed": "fixed"}, vid)
        self.boundary_p[vid] = p
        return VertexSpec(vid, math.nan, math.nan, fixed="fixed" in a, loc=self.loc(id_tok),
                          constraints=(internal,))  # fmt: skip

    def refuse_coordinates_on_boundary(self, vid: int, xn, yn, attr_nodes) -> None:
        """A vertex given x and y and said to be on a boundary, or given no parameter before
        `boundary N` (read as a name): refused, asking for its parameter."""
        if (
            str(getattr(xn, "data", "")).endswith("name")
            and str(xn.children[0]).lower() == "boundary"
        ):
            raise FrothError(
                f"vertex {vid} is on a boundary: give its parameter p1 first (`id p1 boundary N`)",
                self.loc(xn),
            )
        for a in attr_nodes:
            if getattr(a, "data", None) == "boundary_attr":
                n = int(a.children[1])
                raise FrothError(
                    f"vertex {vid} is on boundary {n}, which has one parameter: give its "
                    "parameter p1 alone (`id p1 boundary N`), not x and y",
                    self.loc(yn) or self.loc(a.children[0]),
                )

    def compile_boundaries(self, vertices, items: list, par_names: list[str]) -> None:
        """The boundaries compiled (``compile_curve``) and appended to the constraints
        ``items``, each its sampling range from its vertices' parameters (a closed curve, X(p
        + 2 pi) = X(p): one turn from the least); the vertices on them placed at X(p1)."""
        if not self.boundary_specs:
            return
        on: dict[int, list[float]] = {}
        for v in vertices:
            if v.id in self.boundary_p:
                on.setdefault(v.constraints[0], []).append(self.boundary_p[v.id])
        for spec in self.boundary_specs:
            internal = self.boundary_ids[spec["id"]]
            nodes = [self.coordinate_tree(spec, key) for key in ("x", "y")]
            ps = on.get(internal, [0.0])
            span = self.boundary_span(nodes, par_names, spec, min(ps), max(ps))
            code, val = compile_curve(nodes[0], nodes[1], par_names, self.env, span)
            xt, yt = (" ".join(spec[k][0].split()) for k in ("x", "y"))
            items.append(C.Constraint(internal, f"x1: {xt}; x2: {yt}", code, val))
            self.attach_energy(items[-1], par_names, f"boundary {spec['id']}")
        code, val, par = self.curve_program(items, par_names)
        row = {c.id: r for r, c in enumerate(items)}
        for v in vertices:
            if v.id not in self.boundary_p:
                continue
            p = float(self.boundary_p[v.id])
            x, y, *_ = C.curve_at(code, val, par, row[v.constraints[0]], p)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise FrothError(
                    f"vertex {v.id}: its boundary's coordinates at p1 = {p:g} are not finite "
                    f"({x:g}, {y:g})",
                    v.loc,
                )
            v.x, v.y = float(x), float(y)

    def curve_program(self, items, names):
        """The kernels' (code, val, par) of constraints ``items`` reading parameters ``names``."""
        par = np.array([self.env[n] for n in names], float)
        cons = C.Constraints(items, names, par, np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
        code, val = cons.program()
        return code, val, par

    def coordinate_tree(self, spec: dict, key: str):
        """A boundary's x1 (``key`` "x") or x2 ("y") parsed, and checked alone (its names),
        so that an error points into its own text."""
        text, line, col = spec[key]
        name = "x1" if key == "x" else "x2"
        try:
            node = parse_expr(text)
            compile_curve(node, node, [], self.env, (0.0, 1.0))
        except FrothError as err:
            msg = err.message if err.loc is not None else "not an arithmetic expression"
            where = err.loc.column if err.loc is not None and err.loc.column else None
            if where is None:
                where = len(text) - len(text.lstrip()) + 1
                msg = f"{msg}: {text.strip()!r}"
            raise FrothError(
                f"boundary {spec['id']}: its {name}: {msg}", self.line_loc(line, col + where)
            ) from None
        return node

    def boundary_span(self, nodes, par_names, spec, lo: float, hi: float):
        """The range of p1 a boundary's sampling table covers: one turn from ``lo`` if the
        curve closes after 2 pi (cos and sin of p1), else its vertices' range and half as much
        again on either side (1 where they are at one p1)."""
        names = list(par_names)
        code, val = compile_curve(nodes[0], nodes[1], names, self.env, (lo, hi))
        prog, pval, par = self.curve_program([C.Constraint(0, "", code, val)], names)
        a = C.curve_at(prog, pval, par, 0, lo)
        b = C.curve_at(prog, pval, par, 0, lo + 2 * math.pi)
        m = C.curve_at(prog, pval, par, 0, lo + math.pi)
        size = math.hypot(a[0] - m[0], a[1] - m[1])
        if size > 0 and math.hypot(a[0] - b[0], a[1] - b[1]) <= PERIOD_TOL * size:
            return lo, lo + 2 * math.pi
        w = 0.5 * (hi - lo) if hi > lo else 1.0
        return lo - w, hi + w
