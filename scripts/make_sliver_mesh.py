#!/usr/bin/env python3
"""Writes examples/scenes/stability/slivers.mesh (medit): a 1 x 0.1 x 0.1 bar
of 10 x 1 x 1 Kuhn-split cells (60 tets) whose vertex plane at x = 0.5 is
moved to x = 0.4002 (a cell 0.2 mm thick: 6 near-degenerate flat tets,
radius ratio about 0.004, dihedral angles down to about 0.1 degree).

  python3 scripts/make_sliver_mesh.py examples/scenes/stability/slivers.mesh
"""
import itertools
import sys

nx, ny, nz = 10, 1, 1
size = (1.0, 0.1, 0.1)


def vid(i, j, k):
    return i + (nx + 1) * (j + (ny + 1) * k)


verts = []
for k in range(nz + 1):
    for j in range(ny + 1):
        for i in range(nx + 1):
            x = [i * size[0] / nx, j * size[1] / ny, k * size[2] / nz]
            if i == 5:
                x[0] = 0.4002  # a 0.2 mm cell between x = 0.4 and 0.4002
            verts.append(x)
tets = []
for k, j, i in itertools.product(range(nz), range(ny), range(nx)):
    corner = lambda a, b, c: vid(i + a, j + b, k + c)
    for perm in itertools.permutations(range(3)):
        p = [0, 0, 0]
        t = [corner(0, 0, 0)]
        for axis in perm:
            p[axis] = 1
            t.append(corner(*p))
        tets.append(t)


def vol(t):
    a, b, c, d = (verts[n] for n in t)
    u = [b[q] - a[q] for q in range(3)]
    w = [c[q] - a[q] for q in range(3)]
    z = [d[q] - a[q] for q in range(3)]
    return (u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) + u[2] * (w[0] * z[1] - w[1] * z[0])) / 6


out = []
for t in tets:
    if vol(t) < 0:
        t[2], t[3] = t[3], t[2]
    assert vol(t) > 0, t
    out.append(t)
with open(sys.argv[1], "w") as f:
    f.write("MeshVersionFormatted 1\nDimension 3\nVertices\n%d\n" % len(verts))
    for x in verts:
        f.write("%.17g %.17g %.17g 0\n" % tuple(x))
    f.write("Tetrahedra\n%d\n" % len(out))
    for t in out:
        f.write("%d %d %d %d 0\n" % tuple(n + 1 for n in t))
    f.write("End\n")
