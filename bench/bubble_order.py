"""Experiment: a dump with its bubbles numbered along a Hilbert curve, to time against the
dump as froth wrote it (does an order of the bubbles in space make K's assembly cheaper?).

    python bench/bubble_order.py foam10000.froth foam10000_hilbert.froth
    python bench/k_assemble.py --start foam10000.froth --reps 60 --json
    python bench/k_assemble.py --start foam10000_hilbert.froth --reps 60 --json

The faces (bubbles) are sorted by the Hilbert key of a point of each (the first point of its
first segment, in the torus's fractional coordinates, ``froth.mesh.order.hilbert_keys``),
the films grouped by the lower new number of their bubbles (each film's segments kept
together and in their order), the points numbered in the order the new segments first reach
them. The foam is the same one (energy and stress equal); only its numbering changes. Plain
torus dumps only (no walls).
"""

from __future__ import annotations

import argparse

import numpy as np

from froth.mesh.order import hilbert_keys


def _sections(lines: list[str]) -> tuple[int, int, int, int]:
    return tuple(lines.index(k) for k in ("vertices", "edges", "faces", "read"))


def renumber(text: str) -> str:
    """The dump ``text`` with its bubbles, films and points renumbered in space."""
    lines = text.split("\n")
    iv, ie, iface, iread = _sections(lines)
    head = lines[:iv]
    k = head.index("periods")
    periods = np.array([float(x) for x in " ".join(head[k + 1 : k + 3]).split()]).reshape(2, 2)
    verts = {}
    for ln in lines[iv + 1 : ie]:
        if ln.strip():
            p = ln.split()
            verts[int(p[0])] = (p[1], p[2], p[3:])
    edges = [(int(p[1]), int(p[2]), p[3:]) for p in map(str.split, lines[ie + 1 : iface]) if p]
    faces = []
    for p in map(str.split, lines[iface + 1 : iread]):
        if p:
            at = p.index("area")
            faces.append(([int(x) for x in p[1:at]], p[at:]))
    degree: dict[int, int] = {}
    for a, b, _ in edges:
        degree[a] = degree.get(a, 0) + 1
        degree[b] = degree.get(b, 0) + 1
    films, run = [], []
    for i, (_, b, _) in enumerate(edges):  # a film: the segments from a junction to the next
        run.append(i)
        if degree[b] != 2:
            films.append(run)
            run = []
    inv = np.linalg.inv(periods)
    first = np.array(
        [[float(c) for c in verts[edges[abs(loop[0]) - 1][0]][:2]] for loop, _ in faces]
    )
    frac = first @ inv
    order = np.argsort(hilbert_keys(frac - np.floor(frac)), kind="stable")
    new_face = np.empty(len(faces), dtype=int)
    new_face[order] = np.arange(len(faces))
    faces_of: dict[int, int] = {}
    for f, (loop, _) in enumerate(faces):
        for e in loop:
            faces_of[abs(e) - 1] = min(faces_of.get(abs(e) - 1, len(faces)), new_face[f])
    by_film = np.argsort([min(faces_of[i] for i in film) for film in films], kind="stable")
    new_edge, out_edges = {}, []
    for f in by_film:
        for i in films[f]:
            new_edge[i] = len(out_edges)
            out_edges.append(edges[i])
    new_vertex: dict[int, int] = {}
    for a, b, _ in out_edges:
        for v in (a, b):
            new_vertex.setdefault(v, len(new_vertex) + 1)
    out = [*head, "vertices"]
    for v in sorted(new_vertex, key=new_vertex.get):
        x, y, rest = verts[v]
        out.append(" ".join([str(new_vertex[v]), x, y, *rest]))
    out += ["", "edges"]
    for j, (a, b, rest) in enumerate(out_edges):
        out.append(" ".join([str(j + 1), str(new_vertex[a]), str(new_vertex[b]), *rest]))
    out += ["", "faces"]
    for j, f in enumerate(order):
        loop, rest = faces[f]
        named = [("-" if e < 0 else "") + str(new_edge[abs(e) - 1] + 1) for e in loop]
        out.append(" ".join([str(j + 1), *named, *rest]))
    return "\n".join([*out, "", "read", ""])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("source", help="a froth dump of a plain torus foam")
    ap.add_argument("target", help="the renumbered dump to write")
    args = ap.parse_args(argv)
    with open(args.source) as f:
        text = f.read()
    with open(args.target, "w") as f:
        f.write(renumber(text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
