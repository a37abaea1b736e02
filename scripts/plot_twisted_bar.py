#!/usr/bin/env python3
"""Figure of the twisted bar (examples/scenes/twisted_bar.json) from a run's
output folder: the twist angle along the bar at the end against the uniform
twist 2 pi x / L, and the elastic energy in time against Saint-Venant's
G J (a(t) / L)^2 L / 2 at the current end angle a(t) with J = 0.1406 a^4 (Timoshenko & Goodier).

    bbfem run examples/scenes/twisted_bar.json --out out/twist
    python3 scripts/plot_twisted_bar.py out/twist docs/figures/twisted_bar.svg
"""
import csv
import math
import sys

A, L, E, NU = 0.02, 1.0, 1e6, 0.3  # the scene's section, length and material
T_RAMP = 1.0  # the end turns linearly from 0 to 2 pi over [0, T_RAMP]


def panel(x0, y0, w, h, xs, ys, xr, yr, title, xlabel, ylabel, ref=None, ref_label="", dots=True):
    """SVG of one plot: points (xs, ys) in the ranges xr, yr; ref(x) a line."""
    sx = lambda x: x0 + (x - xr[0]) / (xr[1] - xr[0]) * w
    sy = lambda y: y0 + h - (y - yr[0]) / (yr[1] - yr[0]) * h
    out = [f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#444"/>',
           f'<text x="{x0 + w / 2}" y="{y0 - 10}" text-anchor="middle" font-size="14">{title}</text>',
           f'<text x="{x0 + w / 2}" y="{y0 + h + 36}" text-anchor="middle" font-size="12">{xlabel}</text>',
           f'<text x="{x0 - 48}" y="{y0 + h / 2}" text-anchor="middle" font-size="12" '
           f'transform="rotate(-90 {x0 - 48} {y0 + h / 2})">{ylabel}</text>']
    for k in range(5):
        xv = xr[0] + k * (xr[1] - xr[0]) / 4
        yv = yr[0] + k * (yr[1] - yr[0]) / 4
        out.append(f'<text x="{sx(xv)}" y="{y0 + h + 16}" text-anchor="middle" font-size="11">{xv:.3g}</text>')
        out.append(f'<text x="{x0 - 6}" y="{sy(yv) + 4}" text-anchor="end" font-size="11">{yv:.3g}</text>')
        out.append(f'<line x1="{x0}" y1="{sy(yv)}" x2="{x0 + w}" y2="{sy(yv)}" stroke="#ddd"/>')
    if ref:
        pts = " ".join(f"{sx(x):.1f},{sy(ref(x)):.1f}" for x in [xr[0] + i * (xr[1] - xr[0]) / 50 for i in range(51)])
        out.append(f'<polyline points="{pts}" fill="none" stroke="#c33" stroke-dasharray="6,4"/>')
        out.append(f'<text x="{x0 + 8}" y="{y0 + 18}" font-size="12" fill="#c33">{ref_label}</text>')
    pts = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in zip(xs, ys))
    out.append(f'<polyline points="{pts}" fill="none" stroke="#236" stroke-width="1.5"/>')
    if dots:
        out += [f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="3.5" fill="#236"/>' for x, y in zip(xs, ys)]
    return out


def main(folder, svg):
    energy = list(csv.DictReader(open(f"{folder}/energy.csv")))
    probes = list(csv.DictReader(open(f"{folder}/probes.csv")))
    t_end = float(energy[-1]["t"])
    xs, angles = [0.0], [0.0]
    for r in probes:
        if float(r["t"]) != t_end:
            continue
        a = math.atan2(float(r["uz"]), A / 2 + float(r["uy"]))
        xs.append(float(r["probe"][1:]))
        angles.append(a + 2 * math.pi if a < -1e-6 else a)
    xs.append(L)
    angles.append(2 * math.pi)
    G = E / (2 * (1 + NU))
    sv = G * 0.1406 * A ** 4 * (2 * math.pi / L) ** 2 * L / 2
    ts = [float(r["t"]) for r in energy]
    es = [float(r["elastic"]) for r in energy]
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="900" height="380" font-family="sans-serif">',
           '<rect width="900" height="380" fill="white"/>']
    out += panel(80, 40, 320, 270, xs, angles, (0, L), (0, 2 * math.pi), "twist angle at t = %g s" % t_end,
                 "x [m]", "angle [rad]", lambda x: 2 * math.pi * x / L, "uniform twist 2 pi x / L")
    out += panel(540, 40, 320, 270, ts, es, (0, t_end), (0, 1.2 * max(max(es), sv)), "elastic energy",
                 "t [s]", "energy [J]", lambda t: sv * min(t / T_RAMP, 1.0) ** 2,
                 "Saint-Venant G J (a(t)/L)^2 L/2, %.4g J at 2 pi" % sv)
    out.append("</svg>")
    open(svg, "w").write("\n".join(out) + "\n")
    print(f"{svg}: end energy {es[-1]:.6g} J = {es[-1] / sv:.4f} x Saint-Venant; "
          f"mid angle {angles[len(angles) // 2]:.4f}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
