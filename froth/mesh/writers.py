"""Writers: a foam as a ``.froth`` or Surface Evolver ``.fe`` datafile (no parser needed).

``dump``/``dumps_froth``/``dumps_fe`` write a foam so that loading it back
(``froth.lang.datafile``) gives the same foam exactly (``Foam.same_as``).
"""

from __future__ import annotations

import os

import numpy as np

from froth import fileio
from froth.errors import FrothError
from froth.mesh.constraints import foot, point_con, shifted_formula
from froth.mesh.foam import Foam
from froth.settings import MACHINE, REGISTRY, Settings


def _f(x: float) -> str:
    """A float written so that reading it back gives the same float."""
    return repr(float(x))


def _setting_text(value: object) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return _f(value)
    return str(value)


def _face_loops(foam: Foam) -> list[list[int]]:
    """Each bubble's loop as signed 1-based segment ids, starting at its first film."""
    loops = []
    for b in range(foam.n_bubbles):
        loop: list[int] = []
        for k in range(foam.bubble_start[b], foam.bubble_start[b + 1]):
            f, sign = int(foam.bubble_film[k]), int(foam.bubble_sign[k])
            segs = range(foam.film_start[f], foam.film_start[f + 1])
            if sign > 0:
                loop += [s + 1 for s in segs]
            else:
                loop += [-(s + 1) for s in reversed(segs)]
        loops.append(loop)
    return loops


def _check_dumpable(foam: Foam) -> None:
    # points the builder would not see as film ends, or would: its rule is fixed or deg != 2
    deg = np.bincount(np.concatenate([foam.seg_a, foam.seg_b]), minlength=foam.n_points)
    seen_as_vertex = foam.fixed | (deg != 2)
    # where two segments of different tension meet, or a film's point is on a constraint
    tension = np.repeat(foam.film_tension, np.diff(foam.film_start))
    two = np.flatnonzero(deg == 2)
    if len(two) and foam.n_segments:
        t_at = [[] for _ in range(foam.n_points)]
        for s_ in range(foam.n_segments):
            t_at[foam.seg_a[s_]].append(tension[s_])
            t_at[foam.seg_b[s_]].append(tension[s_])
        cons = foam.constraints
        wall = cons.film_con[foam.seg_film()] if cons is not None else None
        w_at = [[] for _ in range(foam.n_points)]
        if wall is not None:
            for s_ in range(foam.n_segments):
                w_at[foam.seg_a[s_]].append(wall[s_])
                w_at[foam.seg_b[s_]].append(wall[s_])
        for p in two:
            t1, t2 = t_at[p]
            held = cons is not None and cons.vertex_con[p, 0] >= 0
            corner = cons is not None and cons.vertex_con[p, 1] >= 0
            differ = wall is not None and w_at[p][0] != w_at[p][1]
            seen_as_vertex[p] |= t1 != t2 or (held and t1 != 0) or corner or differ
    loop_starts = set()
    for f in range(foam.n_films):
        a = foam.seg_a[foam.film_start[f]]
        b = foam.seg_b[foam.film_start[f + 1] - 1]
        if a == b and deg[a] == 2:
            loop_starts.add(int(a))
    expected = seen_as_vertex.copy()
    expected[list(loop_starts)] = True
    bad = np.nonzero(expected != foam.is_vertex)[0]
    if len(bad):
        p = int(bad[0])
        raise FrothError(
            f"point {p + 1} is {'a' if foam.is_vertex[p] else 'not a'} film end but has "
            f"{deg[p]} segments{' and is fixed' if foam.fixed[p] else ''}; a datafile cannot "
            "say that, so this foam cannot be written exactly"
        )


def _settings_dict(settings: Settings | None) -> dict[str, object]:
    if settings is None:
        return {}
    return {k: v for k, v in settings.changed().items() if k not in MACHINE}


# froth's settings and clock as Surface Evolver parameters too (`parameter froth_E_hat =
# 0.5`): SE's own dump keeps parameters (it drops the `// froth:` comments), so a froth `.fe`
# dump that SE loads and dumps again still carries them, to SE's 15 digits. A word is its
# index among the setting's choices, on/off 1/0, `auto` -1 (no such number is a value).
SE_PARAMETER_PREFIX = "froth_"


def se_parameter_value(setting, value: object) -> float:
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    if isinstance(value, str):
        if value == "auto":
            return -1.0
        return float(setting.choices.index(value))
    return float(value)


def _froth_parameter_lines(foam: Foam, settings: Settings | None) -> list[str]:
    out = []
    if foam.time != 0.0 or foam.strain != 0.0:
        out += [f"parameter {SE_PARAMETER_PREFIX}time = {_f(foam.time)}"]
        out += [f"parameter {SE_PARAMETER_PREFIX}strain = {_f(foam.strain)}"]
    for name, value in _settings_dict(settings).items():
        v = se_parameter_value(REGISTRY[name.lower()], value)
        out.append(f"parameter {SE_PARAMETER_PREFIX}{name} = {_f(v)}")
    return out


def _periods_lines(foam: Foam, keyword: str, periods_keyword: str) -> list[str]:
    if foam.periods is None:
        return []
    p = foam.periods
    rows = [f"{_f(p[0, 0])} {_f(p[0, 1])}", f"{_f(p[1, 0])} {_f(p[1, 1])}"]
    return [keyword, periods_keyword, *rows]


def _point_constraints(foam: Foam) -> list[str]:
    """Each point's ` constraint N [M]` (its curves' ids; a wall piece's interior points its
    piece's), or ''."""
    c = foam.constraints
    if c is None:
        return [""] * foam.n_points
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    out = []
    for p in range(foam.n_points):
        ids = [str(c.items[int(k)].id) for k in point[p] if k >= 0]
        curve = [int(k) for k in point[p] if k >= 0 and c.items[int(k)].is_curve()]
        if curve and len(ids) > 1:
            raise FrothError(
                f"point {p + 1} is on boundary {c.items[curve[0]].id} and on another "
                "constraint: a corner a Surface Evolver datafile cannot write (a vertex on a "
                "boundary has no constraints)",
            )
        if curve:
            out.append(f" boundary {ids[0]}")
        else:
            out.append(f" constraint {' '.join(ids)}" if ids else "")
    return out


def _boundary_parameters(foam: Foam) -> dict[int, float]:
    """Each point on a boundary's parameter p1 (its foot point's, the curve where it is at
    the foam's time)."""
    c = foam.constraints
    if c is None or not any(k.is_curve() for k in c.items):
        return {}
    point = point_con(c.vertex_con, c.film_con, foam.is_vertex, foam.seg_a, foam.seg_b,
                      foam.film_start)  # fmt: skip
    code, val = c.program(foam.time)
    par = np.asarray(c.par, float)
    out = {}
    for p in np.flatnonzero(point[:, 0] >= 0):
        k = int(point[p, 0])
        if c.items[k].is_curve():
            x, y = foam.pos[p] - c.items[k].shift(foam.time)
            out[int(p)] = float(foot(code, val, par, k, float(x), float(y)))
    return out


def _constraint_lines(foam: Foam) -> list[str]:
    """The parameters the constraints read and the constraints (both formats)."""
    c = foam.constraints
    if c is None:
        return []
    out = [f"parameter {n} = {_f(v)}" for n, v in zip(c.par_names, c.par, strict=True)]
    for k in c.items:  # (a translated wall: its curve where it is now)
        if k.is_curve():
            sx, sy = k.shift(foam.time)
            x1, x2 = k.formula[len("x1: ") :].split("; x2: ")
            x1 = f"({x1}) + {sx!r}" if sx != 0.0 else x1
            x2 = f"({x2}) + {sy!r}" if sy != 0.0 else x2
            out += ["", f"boundary {k.id} parameters 1", f"x1: {x1}", f"x2: {x2}"]
            out += ["energy:", f"e1: {k.energy}"] if k.energy else []
            continue
        text = shifted_formula(k.formula, *k.shift(foam.time))
        out += ["", f"constraint {k.id}", f"formula: {text}"]
        out += ["energy:", f"e1: {k.energy}"] if k.energy else []  # (x, y as written)
    return out + [""]


def _enclosed(foam: Foam) -> bool:
    """Whether walls close the foam in: every segment with the outside on a side is a wall
    piece (and there are bubbles)."""
    c = foam.constraints
    if c is None or not foam.n_bubbles or foam.periods is not None:
        return False
    outside = (foam.film_left < 0) | (foam.film_right < 0)
    return bool(np.all(c.film_con[outside] >= 0))


def _user_lines(foam: Foam) -> list[str]:
    """The user attributes' `define` lines, the parameters the quantities' integrands read
    (those the constraints do not write already) and the quantities (both formats)."""
    out = [f"define {kind} attribute {name} real" for kind, name in foam.attributes]
    written = set(foam.constraints.par_names) if foam.constraints is not None else set()
    params: dict[str, float] = {}
    for q in foam.quantities:
        params.update({k: v for k, v in q.get("params", {}).items() if k not in written})
    out += [f"parameter {k} = {_f(v)}" for k, v in params.items()]
    for q in foam.quantities:
        mod = f" modulus {_f(q['modulus'])}" if q["modulus"] != 1.0 else ""
        out.append(f"quantity {q['name']} {q['type']}{mod} method {q['method']} global")
        if len(q["integrand"]) == 1:
            out.append(f"scalar_integrand: {q['integrand'][0]}")
        elif len(q["integrand"]) == 2:
            out += ["vector_integrand:", f"q1: {q['integrand'][0]}", f"q2: {q['integrand'][1]}"]
    return out


def _user_values(foam: Foam, kind: str, n: int) -> list[str]:
    """Each element's ` NAME value` of the user attributes of ``kind`` (n elements)."""
    cols = [(name, v) for (k, name), v in foam.attributes.items() if k == kind]
    if not cols:
        return [""] * n
    return ["".join(f" {name} {_f(v[i])}" for name, v in cols) for i in range(n)]


def _vertex_lines(foam: Foam) -> list[str]:
    """Points in index order with ids 1..P (both formats)."""
    cons = _point_constraints(foam)
    user = _user_values(foam, "vertex", foam.n_points)
    on_curve = _boundary_parameters(foam)  # (a point on a boundary: its p1, not x and y)
    return [
        (f"{p + 1} {_f(on_curve[p])}" if p in on_curve else
         f"{p + 1} {_f(foam.pos[p, 0])} {_f(foam.pos[p, 1])}")
        + f"{' fixed' if foam.fixed[p] else ''}{cons[p]}{user[p]}"
        for p in range(foam.n_points)
    ]  # fmt: skip


def _edge_lines(foam: Foam, wrap_text, mass_keyword: str) -> list[str]:
    """Segments in segment order with ids 1..S; ``wrap_text(wrap)`` writes a wrap."""
    tension = np.repeat(foam.film_tension, np.diff(foam.film_start))  # each segment's film's
    wall = np.full(foam.n_segments, -1, np.int64)
    if foam.constraints is not None:
        wall = foam.constraints.film_con[foam.seg_film()]
    out = []
    user = _user_values(foam, "edge", foam.n_segments)
    for s in range(foam.n_segments):
        t = f" tension {_f(tension[s])}" if tension[s] != 1.0 else ""
        if wall[s] >= 0:
            k = foam.constraints.items[int(wall[s])]
            t += f" {'boundary' if k.is_curve() else 'constraint'} {k.id}"
        out.append(
            f"{s + 1} {foam.seg_a[s] + 1} {foam.seg_b[s] + 1}{wrap_text(foam.seg_wrap[s])}{t} "
            f"{mass_keyword} {_f(foam.seg_mass[s])}{user[s]}"
        )
    return out


def _froth_wrap(w: np.ndarray) -> str:
    return f" {int(w[0])} {int(w[1])}" if w.any() else ""


_SE_WRAP = {0: "*", 1: "+", -1: "-"}


def _se_wrap(w: np.ndarray) -> str:
    return f" {_SE_WRAP[int(w[0])]} {_SE_WRAP[int(w[1])]}"


def dumps_froth(foam: Foam, settings: Settings | None = None) -> str:
    """The foam (and the settings that differ from their defaults) as a ``.froth`` datafile
    that loads back to the same foam exactly."""
    _check_dumpable(foam)
    out = [
        "// froth datafile: points, segments and bubbles in the foam's own order",
        f"// {foam.n_bubbles} bubbles, {foam.n_films} films, {foam.n_vertices} vertices",
    ]
    out += _periods_lines(foam, "torus", "periods")
    out += _constraint_lines(foam)
    out += _user_lines(foam)
    if foam.time != 0.0 or foam.strain != 0.0:
        out += [f"time {_f(foam.time)}", f"strain {_f(foam.strain)}"]
    for name, value in _settings_dict(settings).items():
        out.append(f"{name} {_setting_text(value)}")
    out += ["", "vertices", *_vertex_lines(foam)]
    out += ["", "edges", *_edge_lines(foam, _froth_wrap, "mass")]
    out += ["", "faces"]
    facet = _user_values(foam, "facet", foam.n_bubbles)
    for b, loop in enumerate(_face_loops(foam)):
        ids = " ".join(str(i) for i in loop)
        held = f"area {_f(foam.target_area[b])}" if foam.target_area[b] > 0 else "free"
        out.append(f"{b + 1} {ids} {held}{facet[b]}")
    if any(k == "body" for k, _ in foam.attributes):
        body = _user_values(foam, "body", foam.n_bubbles)
        out += ["", "bodies", *[f"{b + 1} {b + 1}{body[b]}" for b in range(foam.n_bubbles)]]
    out += ["", "read", ""]
    return "\n".join(out)


def dumps_fe(foam: Foam, settings: Settings | None = None) -> str:
    """The foam as a Surface Evolver 2D string-model datafile (``.fe``). Surfactant masses go
    in a declared edge attribute ``surfactant``; froth's clock and settings go in ``// froth:``
    comments after ``read``, which froth's loader reads back (a reload resumes exactly)."""
    _check_dumpable(foam)
    if foam.n_segments and np.abs(foam.seg_wrap).max() > 1:
        s = int(np.nonzero(np.abs(foam.seg_wrap).max(axis=1) > 1)[0][0])
        raise FrothError(
            f"segment {s + 1} crosses the box {tuple(int(x) for x in foam.seg_wrap[s])} times; "
            "Surface Evolver wraps (* + -) cross it at most once",
            hint="dump to .froth, which writes wraps as integers",
        )
    out = [
        "// Surface Evolver 2D datafile written by froth",
        "STRING",
        "SPACE_DIMENSION 2",
        "define edge attribute surfactant real",
        "define edge attribute froth_edge real",
    ]
    out += _periods_lines(foam, "TORUS", "PERIODS")
    if settings is not None and float(settings.diffusion) > 0:  # SE's own keyword: SE diffuses
        out.append(f"DIFFUSION {_f(float(settings.diffusion))}")
    out += _constraint_lines(foam)
    out += _froth_parameter_lines(foam, settings)
    out += _user_lines(foam)
    out += ["", "VERTICES", *_vertex_lines(foam)]
    wrap = _se_wrap if foam.periods is not None else (lambda w: "")
    out += ["", "EDGES"]
    out += [
        f"{ln} froth_edge {s + 1}" for s, ln in enumerate(_edge_lines(foam, wrap, "surfactant"))
    ]
    out += ["", "FACES"]
    loops = _face_loops(foam)
    facet = _user_values(foam, "facet", foam.n_bubbles)
    body = _user_values(foam, "body", foam.n_bubbles)
    for b, loop in enumerate(loops):
        out.append(f"{b + 1} " + " ".join(str(i) for i in loop) + facet[b])
    out += ["", "BODIES"]
    # bubbles that fill a closed box of walls: their areas sum to the box's, so one volume
    # constraint too many; Evolver's constraint matrix would be singular (its error 3005), so
    # the last body is left free, as an SE user writes it (froth gives it its area on load)
    free = len(loops) - 1 if _enclosed(foam) else -1
    for b in range(len(loops)):
        held = b != free and foam.target_area[b] > 0  # (a free bubble: no volume, as SE's)
        volume = f" volume {_f(foam.target_area[b])}" if held else ""
        out.append(f"{b + 1} {b + 1}{volume}{body[b]}")
    # froth's clock and settings: comments to Evolver, read back by froth's loader
    out += ["", "read"]
    if foam.time != 0.0 or foam.strain != 0.0:
        out.append(f"// froth: time {_f(foam.time)} strain {_f(foam.strain)}")
    unheld = np.flatnonzero(foam.target_area == 0.0)
    if len(unheld) == 1 and free < 0:  # (one free body alone would load as SE's reference body)
        out.append(f"// froth: free {int(unheld[0]) + 1}")
    for name, value in _settings_dict(settings).items():
        out.append(f"// froth: {name} {_setting_text(value)}")
    out.append("")
    return "\n".join(out)


def dump(foam: Foam, settings: Settings | None, path: str | os.PathLike) -> None:
    """Write the foam to ``path`` as ``.froth`` or ``.fe`` (from the extension), atomically
    (``froth.fileio``): a failure leaves any existing file as it was, an existing file keeps
    its mode, a symlink is written through."""
    name = str(path)
    ext = os.path.splitext(name)[1].lower()
    if ext == ".froth":
        text = dumps_froth(foam, settings)
    elif ext == ".fe":
        text = dumps_fe(foam, settings)
    else:
        raise FrothError(
            f"cannot tell the format of '{name}' from its extension",
            hint="use .froth (froth datafile) or .fe (Surface Evolver)",
        )
    fileio.write_text(name, text)
