"""Write tests/data/lozenge.froth: the smallest foam with a T2 beside a three-sided bubble.

    python scripts/coarsening/lozenge.py > tests/data/lozenge.froth

`honeycomb 2 2 area 0.09` (four hexagons on a torus), with its film between hexagons 2 and 4
(film 7, vertices 7 -> 6) replaced by a lozenge of two three-sided bubbles sharing a film:
the film runs A -> P2 and P4 -> B, the lozenge's corners P2, P4 at 0.3 and 0.8 of the way
and P1, P3 at 0.4 of the way, 0.022 either side; bubble 5 is P2 P3 P1 (area 4.1e-4), bubble 6
is P1 P3 P4 (1.6e-3), their shared film P1 P3. Each film is one straight edge; the targets
are the areas as loaded. With diffusion, bubble 5 goes first, leaving bubble 6 a lens of two
films (docs/coarsening.md, T2s).
"""

import numpy as np

from froth.mesh.generate import honeycomb


def main() -> None:
    foam, _ = honeycomb(2, 2, area=0.09)
    first, last = foam.film_vertices()
    F = 6  # vertex 6 -> 5 (0-based), between bubbles 1 and 3, no wrap
    a, b = foam.pos[first[F]], foam.pos[last[F]]
    L = float(np.linalg.norm(b - a))
    t = (b - a) / L
    n = np.array([-t[1], t[0]])
    h = 0.022
    verts = [tuple(p) for p in foam.pos]
    i1, i2, i3, i4 = range(len(verts), len(verts) + 4)
    verts += [a + 0.4 * L * t + h * n, a + 0.3 * L * t, a + 0.4 * L * t - h * n, a + 0.8 * L * t]
    wraps = [
        foam.seg_wrap[foam.film_start[f] : foam.film_start[f + 1]].sum(axis=0)
        for f in range(foam.n_films)
    ]
    edges = [(first[f], last[f], tuple(wraps[f])) for f in range(foam.n_films) if f != F]
    A, B = first[F], last[F]
    new = [(A, i2), (i2, i1), (i1, i4), (i2, i3), (i3, i4), (i1, i3), (i4, B)]
    eid = {f: k + 1 for k, f in enumerate(f for f in range(foam.n_films) if f != F)}
    nid = {e: len(edges) + 1 + j for j, e in enumerate(new)}
    edges += [(u, v, (0, 0)) for u, v in new]
    loops = []
    for bub in range(foam.n_bubbles):
        s0, s1 = foam.bubble_start[bub], foam.bubble_start[bub + 1]
        loop = []
        for f, sg in zip(foam.bubble_film[s0:s1], foam.bubble_sign[s0:s1], strict=True):
            if f != F:
                loop.append(int(sg) * eid[f])
                continue
            # A -> P2 -> (over the lozenge, on this bubble's side) -> P4 -> B, or back
            side = [(i2, i1), (i1, i4)] if sg > 0 else [(i2, i3), (i3, i4)]
            path = [nid[(A, i2)], *(nid[e] for e in side), nid[(i4, B)]]
            loop += path if sg > 0 else [-x for x in reversed(path)]
        loops.append(loop)
    loops.append([nid[(i2, i3)], -nid[(i1, i3)], -nid[(i2, i1)]])  # P2 -> P3 -> P1
    loops.append([nid[(i1, i3)], nid[(i3, i4)], -nid[(i1, i4)]])  # P1 -> P3 -> P4
    print("// two three-sided bubbles (5, 6) sharing a film, on the film between hexagons 2 and 4")
    print("// of `honeycomb 2 2 area 0.09`: the smallest foam with a T2 beside a three-sided")
    print("// bubble (docs/coarsening.md); written by scripts/coarsening/lozenge.py")
    print("torus\nperiods")
    for r in foam.periods:
        print(repr(float(r[0])), repr(float(r[1])))
    print("\nvertices")
    for i, v in enumerate(verts):
        print(i + 1, repr(float(v[0])), repr(float(v[1])))
    print("\nedges")
    for j, (u, v, w) in enumerate(edges):
        print(j + 1, u + 1, v + 1, *([int(w[0]), int(w[1])] if any(w) else []))
    print("\nfaces")
    for j, loop in enumerate(loops):
        print(j + 1, *loop)
    print("\nread")


if __name__ == "__main__":
    main()
