#!/usr/bin/env python3
"""The README's performance table from bench_solvers and bench_newton.

Runs the benchmarks with JSON output (or reads JSON files they wrote) and
prints Markdown: per mesh size the per-phase time of one Newton iteration
per linear solver, the ratios the performance targets are stated in, the
fitted cost-growth exponent per solver (least-squares slope of log time
against log DOFs over the mesh sizes), and the per-run table of IDA and
ARKODE with each linear solver against full2n. Python 3 standard library
only.

    scripts/bench_table.py --solvers build/bin/bench_solvers --newton build/bin/bench_newton
    scripts/bench_table.py --json solvers.json newton.json --svg growth.svg
    scripts/bench_table.py --solvers build/bin/bench_solvers --repetitions 5 \\
        --save solvers.json                  # keep the raw JSON as well

Timings are medians: of the repetitions' aggregates when the JSON has them,
else of the individual runs with the same name.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def run_benchmark(binary, repetitions, extra):
    """Runs one Google Benchmark program and returns its parsed JSON."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.json")
        cmd = [binary, "--benchmark_out=" + out, "--benchmark_out_format=json",
               "--benchmark_repetitions=%d" % repetitions,
               "--benchmark_report_aggregates_only=true"] + extra
        print("running: " + " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=sys.stderr)
        with open(out) as f:
            return json.load(f)


def medians(data):
    """{run name without the /real_time etc. suffix: entry with seconds and counters}."""
    groups = {}
    for b in data.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        groups.setdefault(name, []).append(b)
    result = {}
    for name, entries in groups.items():
        median = [e for e in entries if e.get("aggregate_name") == "median"]
        runs = [e for e in entries if e.get("run_type", "iteration") == "iteration"]
        if median:
            chosen = dict(median[0])
            chosen["seconds"] = chosen["real_time"] * UNIT[chosen.get("time_unit", "ns")]
        elif runs:
            chosen = dict(runs[0])
            chosen["seconds"] = statistics.median(e["real_time"] * UNIT[e.get("time_unit", "ns")] for e in runs)
            for key, value in runs[0].items():
                if isinstance(value, (int, float)) and key not in ("real_time", "cpu_time", "iterations"):
                    chosen[key] = statistics.median(e.get(key, value) for e in runs)
        else:
            continue
        parts = [p for p in name.split("/") if p not in ("real_time", "manual_time") and not p.startswith("iterations:")]
        result["/".join(parts)] = chosen
    return result


def fit_exponent(points):
    """Least-squares slope of log(time) against log(DOFs); None for fewer than 2 points."""
    points = [(math.log(x), math.log(y)) for x, y in points if x > 0 and y > 0]
    if len(points) < 2:
        return None
    mx = sum(p[0] for p in points) / len(points)
    my = sum(p[1] for p in points) / len(points)
    sxx = sum((p[0] - mx) ** 2 for p in points)
    return sum((p[0] - mx) * (p[1] - my) for p in points) / sxx


def fmt_time(seconds):
    if seconds is None:
        return "-"
    if seconds >= 1:
        return "%.2f s" % seconds
    if seconds >= 1e-3:
        return "%.3g ms" % (seconds * 1e3)
    return "%.3g us" % (seconds * 1e6)


def fmt_count(x):
    x = float(x)
    if x >= 1e6:
        return "%.3g M" % (x / 1e6)
    return "{:,}".format(int(round(x)))


def solver_tables(m):
    """Markdown for bench_solvers' medians m; returns (lines, series for the plot)."""
    meshes = sorted({int(v["tets"]) for k, v in m.items() if k.startswith("forces/")})
    solvers = []
    for k in m:
        parts = k.split("/")
        if parts[0] == "factor" and parts[1] not in solvers:
            solvers.append(parts[1])
    lines = ["| tets | DOFs | solver | forces | tangent + refill | factorization | solve | rest "
             "| iteration | analysis (once) | factor nonzeros |",
             "| ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    growth = {}
    rates = []
    for tets in meshes:
        tag = "tets:%d" % tets
        forces, tangent, rest = (m.get("%s/%s" % (p, tag)) for p in ("forces", "tangent", "rest"))
        dofs = forces["dofs"]
        rates.append((tets, forces.get("elements_per_s"), tangent.get("elements_per_s") if tangent else None))
        growth.setdefault("forces", []).append((dofs, forces["seconds"]))
        if tangent:
            growth.setdefault("tangent + refill", []).append((dofs, tangent["seconds"]))
        for s in solvers:
            f, v, a = (m.get("%s/%s/%s" % (p, s, tag)) for p in ("factor", "solve", "analyze"))
            if not f:
                continue
            total = sum(x["seconds"] for x in (forces, tangent, f, v, rest) if x)
            growth.setdefault(s + " factorization", []).append((dofs, f["seconds"]))
            if v:
                growth.setdefault(s + " solve", []).append((dofs, v["seconds"]))
            iters = " (%.0f it.)" % v["iterations_per_solve"] if v and "iterations_per_solve" in v else ""
            lines.append("| %s | %s | %s | %s | %s | %s | %s%s | %s | %s | %s | %s |" % (
                fmt_count(tets), fmt_count(dofs), s, fmt_time(forces["seconds"]),
                fmt_time(tangent["seconds"] if tangent else None), fmt_time(f["seconds"]),
                fmt_time(v["seconds"] if v else None), iters, fmt_time(rest["seconds"] if rest else None),
                fmt_time(total), fmt_time(a["seconds"] if a else None),
                fmt_count(f["factor_nnz"]) if "factor_nnz" in f else "-"))

    lines += ["", "Ratios (same run):", ""]

    def phase(p, s, tets):
        e = m.get("%s/%s/tets:%d" % (p, s, tets) if s else "%s/tets:%d" % (p, tets))
        return e["seconds"] if e else None

    for tets in meshes:
        klu, chol = phase("factor", "klu", tets), phase("factor", "cholmod", tets)
        if klu and chol:
            target = " (target >= 20x)" if tets == 4200 else ""
            lines.append("- `klu` / `cholmod` per factorization at %s tets: %.1fx%s" % (fmt_count(tets), klu / chol, target))
    big = max(meshes) if meshes else None
    chol = phase("factor", "cholmod", big) if big else None
    for s in (s for s in solvers if s.startswith("pcg") and chol):
        setup, solve = phase("factor", s, big), phase("solve", s, big)
        if setup is None or solve is None:
            continue
        # A Newton iteration with the preconditioner reused: one solve, one
        # residual (forces) and the rest; the setup is paid once per run.
        forces, rest = phase("forces", "", big) or 0.0, phase("rest", "", big) or 0.0
        iteration = solve + forces + rest
        lines.append("- `cholmod` factorization / `%s` Newton iteration (solve + forces + rest, preconditioner "
                     "reused) at %s tets: %.1fx (%s per iteration, setup %s once; target >= 8x and < 1.5 s)"
                     % (s, fmt_count(big), chol / iteration, fmt_time(iteration), fmt_time(setup)))
    for tets, fr, tr in rates:
        if fr:
            lines.append("- element loops at %s tets: %s force evaluations/s, %s force + Hessian evaluations/s "
                         "(with the refill)" % (fmt_count(tets), fmt_count(fr), fmt_count(tr) if tr else "-"))

    lines += ["", "Cost growth, time ~ DOFs^k (least squares over the mesh sizes):", "",
              "| what | k | mesh sizes |", "| --- | ---: | ---: |"]
    for what, points in growth.items():
        k = fit_exponent(points)
        if k is not None:
            lines.append("| %s | %.2f | %d |" % (what, k, len(points)))
    return lines, growth


def newton_tables(m):
    """Markdown for bench_newton's medians m."""
    lines = []
    for method in ("arkode", "ida"):
        runs = [(k.split("/")[2], v) for k, v in m.items() if k.startswith("newton/%s/" % method)]
        if not runs:
            continue
        full = dict(runs).get("full2n")
        v0 = runs[0][1]
        lines += ["", "%s, %s tets, %s DOFs, per Newton iteration:" % (
            "ARKODE" if method == "arkode" else "IDA", fmt_count(v0["tets"]), fmt_count(v0["dofs"])), "",
            "| linear solver | steps | Newton it. | setups | wall | per iteration | setup | solve "
            "| residuals | tangents | rest | full2n / this |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for name, v in runs:
            ms = v["ms_per_newton"]
            # The element loops' time measured in the run, split in the
            # proportion of the standalone cost estimates.
            est = v["residual_ms"] + v["tangent_ms"]
            share = v["residual_ms"] / est if est > 0 else 1.0
            ratio = "%.1fx" % (full["ms_per_newton"] / ms) if full else "-"
            lines.append("| %s | %d | %d | %d | %s | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %.2f ms | %s |" % (
                name, v["steps"], v["newton"], v["setups"], fmt_time(ms * v["newton"] * 1e-3), ms, v["setup_ms"],
                v["solve_ms"], v["elements_ms"] * share, v["elements_ms"] * (1 - share), v["rest_ms"], ratio))
    if lines:
        lines += ["", "(residuals and tangents: the element loops' time in the run (%.2f evaluations of f and "
                  "%.3f of K per iteration on ARKODE), split in the proportion of their costs measured alone; "
                  "rest: everything else, SUNDIALS' vector work, the condensation's products, the 2n x 2n fill. "
                  "Target: full2n / condensed `auto` >= 30x on ARKODE.)" % (
                      m.get("newton/arkode/full2n", {}).get("residuals", float("nan")),
                      m.get("newton/arkode/full2n", {}).get("tangents", float("nan")))]
    return lines


def svg_plot(growth, path):
    """Log-log plot of time against DOFs per series, in the style of examples/bbfem/svg_plot.cpp."""
    series = [(k, v) for k, v in growth.items() if len(v) >= 1]
    xs = [math.log10(x) for _, v in series for x, _ in v]
    ys = [math.log10(y) for _, v in series for _, y in v]
    if not xs:
        return
    x0, x1 = math.floor(min(xs)), max(math.floor(min(xs)) + 1, math.ceil(max(xs)))
    y0, y1 = math.floor(min(ys)), max(math.floor(min(ys)) + 1, math.ceil(max(ys)))
    W, H, left, right, top, bottom = 760, 480, 80, 240, 40, 60
    pw, ph = W - left - right, H - top - bottom
    px = lambda v: left + (math.log10(v) - x0) / (x1 - x0) * pw
    py = lambda v: top + (y1 - math.log10(v)) / (y1 - y0) * ph
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%g" y="24" text-anchor="middle" font-size="15">time per call against DOFs (P2 boxes)</text>' % (left + pw / 2)]
    for d in range(x0, x1 + 1):
        x = left + (d - x0) / (x1 - x0) * pw
        o.append('<line x1="%g" y1="%g" x2="%g" y2="%g" stroke="#ddd"/><text x="%g" y="%g" text-anchor="middle">1e%d</text>'
                 % (x, top, x, top + ph, x, top + ph + 18, d))
    for d in range(y0, y1 + 1):
        y = top + (y1 - d) / (y1 - y0) * ph
        o.append('<line x1="%g" y1="%g" x2="%g" y2="%g" stroke="#ddd"/><text x="%g" y="%g" text-anchor="end">1e%d</text>'
                 % (left, y, left + pw, y, left - 8, y + 4, d))
    o.append('<rect x="%g" y="%g" width="%g" height="%g" fill="none" stroke="black"/>' % (left, top, pw, ph))
    o.append('<text x="%g" y="%g" text-anchor="middle">free DOFs</text>' % (left + pw / 2, H - 16))
    o.append('<text transform="translate(20,%g) rotate(-90)" text-anchor="middle">seconds</text>' % (top + ph / 2))
    for k, (label, points) in enumerate(series):
        c = colours[k % len(colours)]
        dash = ' stroke-dasharray="5,3"' if k >= len(colours) else ""
        pts = " ".join("%g,%g" % (px(x), py(y)) for x, y in points)
        for x, y in points:
            o.append('<circle cx="%g" cy="%g" r="3.5" fill="%s"/>' % (px(x), py(y), c))
        o.append('<polyline points="%s" fill="none" stroke="%s" stroke-width="1.5"%s/>' % (pts, c, dash))
        ly = top + 16 + 20 * k
        slope = fit_exponent(points)
        text = label + (" (k = %.2f)" % slope if slope is not None else "")
        o.append('<line x1="%g" y1="%g" x2="%g" y2="%g" stroke="%s" stroke-width="2"%s/><text x="%g" y="%g">%s</text>'
                 % (left + pw + 14, ly, left + pw + 38, ly, c, dash, left + pw + 44, ly + 4, text))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--solvers", help="bench_solvers binary to run")
    p.add_argument("--newton", help="bench_newton binary to run")
    p.add_argument("--json", nargs="*", default=[], help="JSON files written by the benchmarks instead")
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--filter", help="--benchmark_filter for bench_solvers (e.g. 'tets:(1080|4200)/')")
    p.add_argument("--save", help="write the benchmarks' combined JSON here")
    p.add_argument("--svg", help="write a log-log plot of time against DOFs here")
    args = p.parse_args()

    data = [json.load(open(path)) for path in args.json]
    if args.solvers:
        extra = ["--benchmark_filter=" + args.filter] if args.filter else []
        data.append(run_benchmark(args.solvers, args.repetitions, extra))
    if args.newton:
        data.append(run_benchmark(args.newton, args.repetitions, []))
    if not data:
        p.error("give --solvers, --newton or --json")
    if args.save:
        with open(args.save, "w") as f:
            json.dump({"context": data[0].get("context", {}),
                       "benchmarks": [b for d in data for b in d.get("benchmarks", [])]}, f, indent=1)

    m = {}
    for d in data:
        m.update(medians(d))
    context = data[0].get("context", {})
    print("Medians of %s repetitions, %s, %s CPUs at %s MHz, load average %s.\n" % (
        args.repetitions if (args.solvers or args.newton) else "the", context.get("date", "?"),
        context.get("num_cpus", "?"), context.get("mhz_per_cpu", "?"),
        " ".join("%.1f" % x for x in context.get("load_avg", []))))
    growth = {}
    if any(k.startswith("forces/") for k in m):
        lines, growth = solver_tables(m)
        print("\n".join(lines))
    newton = newton_tables(m)
    if newton:
        print("\n".join(newton))
    if args.svg and growth:
        svg_plot(growth, args.svg)
        print("\nplot: " + args.svg, file=sys.stderr)


if __name__ == "__main__":
    main()
