#!/usr/bin/env python3
"""Writes a box meshed like bbfem's {"box": ...} (each cell cut into 6 tets by
the Kuhn split) with every vertex moved by a seeded random offset of up to
`jitter` cell sizes along each axis, except along an axis whose boundary plane
it lies on, so the box keeps its shape. A medit .mesh file.

  scripts/jittered_box_mesh.py 0.8 0.04 0.04 20 2 2 --jitter 0.2 --seed 1 > beam.mesh
"""
import argparse
import itertools
import random


def signed_volume(a, b, c, d):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    w = [d[i] - a[i] for i in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("size", type=float, nargs=3)
    p.add_argument("cells", type=int, nargs=3)
    p.add_argument("--jitter", type=float, default=0.2, help="largest offset in cell sizes (< 0.5)")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = random.Random(a.seed)
    n = [c + 1 for c in a.cells]
    h = [a.size[i] / a.cells[i] for i in range(3)]
    vertices = []
    for k in range(n[2]):
        for j in range(n[1]):
            for i in range(n[0]):
                idx = (i, j, k)
                x = []
                for ax in range(3):
                    inner = 0 < idx[ax] < a.cells[ax]
                    offset = rng.uniform(-a.jitter, a.jitter) * h[ax] if inner else 0.0
                    x.append(idx[ax] * h[ax] + offset)
                vertices.append(x)

    def vid(c):
        return c[0] + n[0] * (c[1] + n[1] * c[2])

    tets = []
    for k in range(a.cells[2]):
        for j in range(a.cells[1]):
            for i in range(a.cells[0]):
                for perm in itertools.permutations(range(3)):
                    c = [i, j, k]
                    t = [vid(c)]
                    for ax in perm:
                        c[ax] += 1
                        t.append(vid(c))
                    if signed_volume(*(vertices[v] for v in t)) < 0:
                        t[2], t[3] = t[3], t[2]
                    tets.append(t)
    print("MeshVersionFormatted 2")
    print("# jittered_box_mesh.py %s --jitter %g --seed %d" %
          (" ".join("%g" % x for x in a.size + a.cells), a.jitter, a.seed))
    print("Dimension 3\nVertices\n%d" % len(vertices))
    for x in vertices:
        print("%.17g %.17g %.17g 0" % tuple(x))
    print("Tetrahedra\n%d" % len(tets))
    for t in tets:
        print("%d %d %d %d 0" % tuple(v + 1 for v in t))
    print("End")


if __name__ == "__main__":
    main()
