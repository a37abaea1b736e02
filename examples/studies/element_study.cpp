// Accuracy per cost: linear (P1) against quadratic (P2) tetrahedra, and the
// consistent against the paper corotational force.
//
//   build/bin/element_study --out /tmp/element_study      # the full study (about 5 minutes)
//   build/bin/element_study --quick --out /tmp/es         # a reduced set (its ctest, ~5 s)
//
// Part 1, P1 against P2 at equal error: a clamped cantilever (L = 1 m,
// 0.1 x 0.1 m section, E = 1 GPa, nu = 0 unless --poisson says otherwise,
// rho = 1000 kg/m^3) on mirrored-split box meshes of 10 r x r x r cubic
// cells (6 tets each), refined along and across the beam at once, r = 1,
// 2, 3, ...; for each degree and mesh
//   (a) the linear static tip deflection under a tip force (the compliance
//       f . u / P, examples/studies/cantilever_cases.hpp), and
//   (b) the first bending angular frequency, the lowest eigenvalue of
//       K phi = omega^2 M phi by shift-invert subspace iteration
//       (lib/linalg/generalized_eigen.hpp), with its Rayleigh-quotient
//       residual.
// The reference of each quantity is the Richardson extrapolation of the
// three finest P2 results (their observed order is printed), cross-checked
// against Euler-Bernoulli and Timoshenko beam theory
// (lib/fem/beam_theory.hpp). Errors are relative to the reference; run
// time is the median wall time of the solve (up to 5 repeats within 1 s).
// The full study repeats the deflection with nu = 0.3, where the clamped
// face's edge singularity sets the rates.
//
// Part 2, the two corotational forces (materials/corotation.hpp): the
// large-deflection tip displacement of a slender P2 cantilever (L = 1,
// 0.02 x 0.02 section, E = 1 GPa, nu = 0, dead tip load k = P L^2 / EI = 2)
// against the elastica (Bisshopp and Drucker 1945), under refinement
// along and across the beam, on the Kuhn and the mirrored box split, for
// the consistent and the paper force.
//
// Writes into --out: p1_p2.csv (and p1_p2_nu03.csv), corotation.csv, the
// SVG plots p1_p2_deflection.svg, p1_p2_frequency.svg, p1_p2_time.svg
// (p1_p2_nu03_deflection.svg) and corotation_error.svg, and summary.md
// (the tables of the README's "Linear against quadratic elements, and the
// two corotational forces"). Progress on stderr. Exits 1 with one line on
// stderr on bad options or a failed solve.
#include "cantilever_cases.hpp"

#include "../bbfem/svg_plot.hpp"

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/error.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>
#include <string>
#include <vector>

using namespace bbfem;
using namespace bbfem::study;

namespace {

struct Settings {
  std::string out = "element_study_out";
  bool quick = false;
  double poisson = 0;  // of part 1's beam
};

struct Series {
  int degree = 0;
  std::vector<Measurement> runs;
  std::vector<double> errors;  // relative to the reference
};

std::string cells_name(const std::array<int, 3>& c) {
  return std::to_string(c[0]) + "x" + std::to_string(c[1]) + "x" + std::to_string(c[2]);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// Where along a series the error first reaches `target`, by log-log
/// interpolation between the two runs around it: DOFs and seconds. Past
/// the finest run it extrapolates with the last two runs' slope and says so.
struct Reach {
  double dofs = 0, seconds = 0;
  bool extrapolated = false;
  bool coarsest = false;  // already reached on the coarsest mesh
};

Reach reach(const Series& s, double target) {
  const auto& r = s.runs;
  const auto& e = s.errors;
  std::size_t i = 0;
  while (i < e.size() && e[i] > target) ++i;
  Reach out;
  if (i == 0) return {double(r[0].dofs), r[0].seconds, false, true};
  std::size_t a = i - 1, b = i;
  if (i == e.size()) a = e.size() - 2, b = e.size() - 1, out.extrapolated = true;
  const double t = (std::log(target) - std::log(e[a])) / (std::log(e[b]) - std::log(e[a]));
  out.dofs = std::exp(std::log(r[a].dofs) + t * (std::log(r[b].dofs) - std::log(r[a].dofs)));
  out.seconds = std::exp(std::log(r[a].seconds) + t * (std::log(r[b].seconds) - std::log(r[a].seconds)));
  return out;
}

std::string reach_text(const Reach& r, bool seconds) {
  const std::string v = seconds ? fmt("%.3g s", r.seconds) : fmt("%.0f", r.dofs);
  if (r.coarsest) return "<= " + v;
  return r.extrapolated ? "~" + v + " (extrapolated)" : v;
}

/// Slopes of the error over the three finest runs: in h and in DOFs.
struct Rates {
  double in_h = 0, in_dofs = 0;
};

Rates rates(const Series& s, std::size_t skip_last = 0) {
  // The finest P2 runs define the reference, so their errors are not
  // independent of it: the caller leaves them out (skip_last).
  std::vector<double> h, n, e;
  const std::size_t end = s.runs.size() - skip_last, begin = end >= 3 ? end - 3 : 0;
  for (std::size_t i = begin; i < end; ++i) {
    h.push_back(s.runs[i].h);
    n.push_back(s.runs[i].dofs);
    e.push_back(s.errors[i]);
  }
  return {loglog_slope(h, e), loglog_slope(n, e)};
}

std::vector<Series> run_refinement(const char* what, const Cantilever& c, const std::map<int, std::vector<int>>& levels,
                                   bool frequency, const Repeats& repeats, std::vector<double>& rayleigh_gaps) {
  std::vector<Series> out;
  for (const auto& [degree, rs] : levels) {
    Series s;
    s.degree = degree;
    for (int r : rs) {
      const std::array<int, 3> cells = {static_cast<int>(std::lround(c.length / c.side)) * r, r, r};
      double gap = 0;
      const Measurement m = frequency ? first_omega(c, degree, cells, repeats, &gap) : tip_deflection(c, degree, cells, repeats);
      if (frequency) rayleigh_gaps.push_back(gap);
      std::fprintf(stderr, "%s P%d %s: %d DOFs, %.10g, %.3g s%s\n", what, degree, cells_name(cells).c_str(), m.dofs,
                   m.value, m.seconds, frequency ? fmt(", residual %.1e", m.check).c_str() : "");
      s.runs.push_back(m);
    }
    out.push_back(s);
  }
  return out;
}

/// The reference from the three finest P2 runs, and each run's error.
Extrapolation reference(std::vector<Series>& series) {
  const Series& p2 = series.back();
  const std::size_t n = p2.runs.size();
  const Extrapolation e = richardson({p2.runs[n - 3].h, p2.runs[n - 2].h, p2.runs[n - 1].h},
                                     {p2.runs[n - 3].value, p2.runs[n - 2].value, p2.runs[n - 1].value});
  for (Series& s : series)
    for (const Measurement& m : s.runs) s.errors.push_back(std::abs(m.value - e.limit) / std::abs(e.limit));
  return e;
}

void write_file(const std::filesystem::path& path, const std::string& text) { write_file_atomically(path.string(), text); }

/// P1 against P2 on the beam `c`: the refinement runs, the reference, the
/// CSV (<prefix>.csv), the plots (<prefix>_deflection.svg,
/// <prefix>_frequency.svg, <prefix>_time.svg) and the Markdown tables.
/// An empty frequency level set skips the frequency.
std::string p1_p2_study(const Cantilever& beam, const std::map<int, std::vector<int>>& deflection_levels,
                        const std::map<int, std::vector<int>>& frequency_levels, const Repeats& repeats,
                        const std::string& prefix, const std::filesystem::path& out) {
  std::vector<double> gaps;
  std::vector<Series> deflection = run_refinement("deflection", beam, deflection_levels, false, repeats, gaps);
  std::vector<Series> frequency = run_refinement("frequency", beam, frequency_levels, true, repeats, gaps);
  const bool with_frequency = !frequency.empty();
  const Extrapolation ref_d = reference(deflection);
  const Extrapolation ref_f = with_frequency ? reference(frequency) : Extrapolation{};
  const BeamSection section = beam.section();
  const double eb_d = euler_bernoulli_tip_deflection(section, 1), ti_d = timoshenko_tip_deflection(section, 1);
  double max_gap = 0, max_residual = 0;
  for (double g : gaps) max_gap = std::max(max_gap, g);
  for (const Series& s : frequency)
    for (const Measurement& m : s.runs) max_residual = std::max(max_residual, m.check);

  std::ostringstream csv;
  csv << "quantity,degree,cells,dofs,h,value,reference,rel_error,seconds\n";
  for (const auto& [name, series, ref] :
       {std::tuple{"tip_deflection_m", &deflection, ref_d.limit}, std::tuple{"omega_rad_s", &frequency, ref_f.limit}})
    for (const Series& s : *series)
      for (std::size_t i = 0; i < s.runs.size(); ++i) {
        const Measurement& m = s.runs[i];
        csv << name << ',' << m.degree << ',' << cells_name(m.cells) << ',' << m.dofs << ',' << fmt("%.6g", m.h)
            << ',' << fmt("%.12g", m.value) << ',' << fmt("%.12g", ref) << ',' << fmt("%.6e", s.errors[i]) << ','
            << fmt("%.6g", m.seconds) << '\n';
      }
  write_file(out / (prefix + ".csv"), csv.str());

  const std::string nu = fmt("nu = %g", beam.poisson);
  const auto plot = [&](const std::vector<Series>& a, const std::vector<Series>& b, bool time, const std::string& title,
                        const std::string& file) {
    std::vector<cli::PlotSeries> lines;
    for (const auto& [series, label] : {std::pair{&a, "deflection"}, std::pair{&b, "frequency"}})
      for (const Series& s : *series) {
        cli::PlotSeries p;
        p.label = "P" + std::to_string(s.degree) + " " + label;
        for (std::size_t i = 0; i < s.runs.size(); ++i) {
          p.x.push_back(time ? s.runs[i].seconds : s.runs[i].dofs);
          p.y.push_back(s.errors[i]);
        }
        lines.push_back(p);
      }
    write_file(out / file, cli::loglog_svg(lines, title, time ? "wall time of the solve (s)" : "degrees of freedom",
                                           "relative error"));
  };
  const std::vector<Series> none;
  plot(deflection, none, false, "Cantilever tip deflection (" + nu + "): error against DOFs", prefix + "_deflection.svg");
  if (with_frequency) {
    plot(none, frequency, false, "Cantilever first frequency (" + nu + "): error against DOFs", prefix + "_frequency.svg");
    plot(deflection, frequency, true, "Cantilever (" + nu + "): error against run time", prefix + "_time.svg");
  }

  std::ostringstream md;
  md << "#### P1 against P2, cantilever L = 1 m, 0.1 x 0.1 m, E = 1 GPa, " << nu << ", cells 10r x r x r\n\n";
  md << "| quantity | reference (Richardson of the 3 finest P2, observed order) | Euler-Bernoulli | Timoshenko |\n"
        "|---|---|---|---|\n";
  const auto versus = [](double v, double ref) { return fmt("%.7g", v) + " (" + fmt("%+.1e", v / ref - 1) + ")"; };
  md << "| tip deflection per N (m) | " << fmt("%.7g", ref_d.limit) << " (order " << fmt("%.2f", ref_d.order) << ") | "
     << versus(eb_d, ref_d.limit) << " | " << versus(ti_d, ref_d.limit) << " |\n";
  if (with_frequency) {
    const double eb_f = euler_bernoulli_first_omega(section), ti_f = timoshenko_first_omega(section);
    md << "| first omega (rad/s) | " << fmt("%.7g", ref_f.limit) << " (order " << fmt("%.2f", ref_f.order) << ") | "
       << versus(eb_f, ref_f.limit) << " | " << versus(ti_f, ref_f.limit) << " |\n";
    md << "\nEigenpairs: largest relative residual ||K phi - lambda M phi|| / ||K phi|| " << fmt("%.1e", max_residual)
       << ", largest |Rayleigh quotient - lambda| / lambda " << fmt("%.1e", max_gap) << ".\n";
  }
  md << "\n| quantity | degree | cells | DOFs | relative error | solve (s) |\n|---|---|---|---|---|---|\n";
  for (const auto& [name, series] : {std::pair{"deflection", &deflection}, std::pair{"frequency", &frequency}})
    for (const Series& s : *series)
      for (std::size_t i = 0; i < s.runs.size(); ++i)
        md << "| " << name << " | P" << s.degree << " | " << cells_name(s.runs[i].cells) << " | " << s.runs[i].dofs
           << " | " << fmt("%.2e", s.errors[i]) << " | " << fmt("%.3g", s.runs[i].seconds) << " |\n";
  md << "\n| quantity | degree | rate in h | rate in DOFs | DOFs to 1e-2 | DOFs to 1e-3 | DOFs to 1e-4 | time to 1e-2 | "
        "time to 1e-3 | time to 1e-4 |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, series] : {std::pair{"deflection", &deflection}, std::pair{"frequency", &frequency}})
    for (const Series& s : *series) {
      // P2's last run is the reference's finest: its error is left out of the rates.
      const Rates r = rates(s, s.degree == 2 ? 1 : 0);
      md << "| " << name << " | P" << s.degree << " | " << fmt("%.2f", r.in_h) << " | " << fmt("%.2f", r.in_dofs);
      for (bool seconds : {false, true})
        for (double target : {1e-2, 1e-3, 1e-4}) md << " | " << reach_text(reach(s, target), seconds);
      md << " |\n";
      std::fprintf(stderr, "%s P%d (%s): rate %.2f in h, %.2f in DOFs\n", name, s.degree, nu.c_str(), r.in_h, r.in_dofs);
    }
  md << "\n";
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Settings settings;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--quick") settings.quick = true;
      else if (a == "--out" && i + 1 < argc) settings.out = argv[++i];
      else if (a == "--poisson" && i + 1 < argc) settings.poisson = std::stod(argv[++i]);
      else throw InputError("element_study: unknown option '" + a + "' (options: --out DIR, --quick, --poisson NU)");
    }
    std::filesystem::create_directories(settings.out);
    const std::filesystem::path out(settings.out);

    // ---- Part 1: P1 against P2, nu = 0 (the beam of beam theory), then
    // nu = 0.3 (the clamp's edge singularity; deflection only).
    const Repeats repeats{settings.quick ? 1 : 5, 1.0};
    Cantilever beam;
    beam.poisson = settings.poisson;
    using Levels = std::map<int, std::vector<int>>;
    std::string md;
    if (settings.quick) {
      md += p1_p2_study(beam, Levels{{1, {1, 2, 3}}, {2, {1, 2, 3}}}, Levels{{1, {1, 2, 3}}, {2, {1, 2, 3}}}, repeats,
                        "p1_p2", out);
    } else {
      md += p1_p2_study(beam, Levels{{1, {1, 2, 3, 4, 6, 8, 12, 16}}, {2, {1, 2, 3, 4, 6}}},
                        Levels{{1, {1, 2, 3, 4, 6, 8, 12}}, {2, {1, 2, 3, 4, 6}}}, repeats, "p1_p2", out);
      Cantilever poisson = beam;
      poisson.poisson = 0.3;
      md += p1_p2_study(poisson, Levels{{1, {1, 2, 3, 4, 6, 8}}, {2, {1, 2, 3, 4, 6}}}, Levels{}, repeats,
                        "p1_p2_nu03", out);
    }

    // ---- Part 2: the two corotational forces against the elastica, on
    // the Kuhn split (the same diagonal in every cell) and the mirrored one.
    Cantilever slender;
    slender.side = 0.02;
    slender.poisson = 0;
    const double k = 2;
    const ElasticaTip exact = elastica_tip(k);
    struct Mesh {
      std::array<int, 3> cells;
      BoxSplit split;
    };
    const std::vector<Mesh> meshes =
        settings.quick
            ? std::vector<Mesh>{{{10, 1, 1}, BoxSplit::kuhn}, {{20, 1, 1}, BoxSplit::kuhn}}
            : std::vector<Mesh>{{{10, 1, 1}, BoxSplit::kuhn},     {{20, 1, 1}, BoxSplit::kuhn},
                                {{40, 1, 1}, BoxSplit::kuhn},     {{80, 1, 1}, BoxSplit::kuhn},
                                {{20, 2, 2}, BoxSplit::kuhn},     {{40, 2, 2}, BoxSplit::kuhn},
                                {{10, 1, 1}, BoxSplit::mirrored}, {{20, 1, 1}, BoxSplit::mirrored},
                                {{40, 1, 1}, BoxSplit::mirrored}, {{80, 1, 1}, BoxSplit::mirrored},
                                {{20, 2, 2}, BoxSplit::mirrored}, {{40, 2, 2}, BoxSplit::mirrored}};
    std::ostringstream ccsv, cmd;
    ccsv << "force,split,cells,h,dofs,k,vertical,vertical_ref,err_vertical,shortening,shortening_ref,err_shortening,"
            "seconds\n";
    cmd << "#### The two corotational forces against the elastica: P2, L = 1 m, 0.02 x 0.02 m, E = 1 GPa, nu = 0, k = "
           "P L^2 / EI = "
        << k << " (v/L = " << fmt("%.5f", exact.vertical) << ", u/L = " << fmt("%.5f", exact.shortening) << ")\n\n";
    cmd << "| split | cells | DOFs | consistent v/L error | consistent u/L error | paper v/L error | paper u/L error | "
           "paper / consistent (v/L) |\n|---|---|---|---|---|---|---|---|\n";
    std::map<std::string, cli::PlotSeries> lines;
    for (const Mesh& mesh : meshes) {
      const char* split = mesh.split == BoxSplit::kuhn ? "kuhn" : "mirrored";
      double err_v[2] = {0, 0}, err_u[2] = {0, 0};
      int dofs = 0;
      for (int which = 0; which < 2; ++which) {
        const CorotationForce force = which == 0 ? CorotationForce::consistent : CorotationForce::paper;
        const char* name = which == 0 ? "consistent" : "paper";
        double shortening = 0;
        const Measurement m = large_deflection(slender, force, mesh.cells, k, mesh.split, &shortening);
        dofs = m.dofs;
        err_v[which] = std::abs(m.value - exact.vertical) / exact.vertical;
        err_u[which] = std::abs(shortening - exact.shortening) / exact.shortening;
        std::fprintf(stderr, "elastica %s %s %s: v/L %.6f (error %.2e), u/L %.6f (error %.2e), %.2f s\n", name, split,
                     cells_name(mesh.cells).c_str(), m.value, err_v[which], shortening, err_u[which], m.seconds);
        ccsv << name << ',' << split << ',' << cells_name(mesh.cells) << ',' << fmt("%.6g", m.h) << ',' << m.dofs << ','
             << k << ',' << fmt("%.10g", m.value) << ',' << fmt("%.10g", exact.vertical) << ','
             << fmt("%.6e", err_v[which]) << ',' << fmt("%.10g", shortening) << ',' << fmt("%.10g", exact.shortening)
             << ',' << fmt("%.6e", err_u[which]) << ',' << fmt("%.4g", m.seconds) << '\n';
        const std::string label = std::string(name) + " " + split + " " + std::to_string(mesh.cells[1]) + "x" +
                                  std::to_string(mesh.cells[2]);
        // Six lines (the plot's six colours): the mirrored split's 2 x 2
        // meshes are in the table only.
        if (mesh.split == BoxSplit::kuhn || mesh.cells[1] == 1) {
          cli::PlotSeries& p = lines[label];
          p.label = label;
          p.x.push_back(m.h);
          p.y.push_back(err_v[which]);
        }
      }
      cmd << "| " << split << " | " << cells_name(mesh.cells) << " | " << dofs << " | " << fmt("%.2e", err_v[0])
          << " | " << fmt("%.2e", err_u[0]) << " | " << fmt("%.2e", err_v[1]) << " | " << fmt("%.2e", err_u[1])
          << " | " << fmt("%.3g", err_v[1] / err_v[0]) << " |\n";
    }
    write_file(out / "corotation.csv", ccsv.str());
    std::vector<cli::PlotSeries> plotted;
    for (const auto& [key, p] : lines) plotted.push_back(p);
    write_file(out / "corotation_error.svg",
               cli::loglog_svg(plotted, "Large deflection (k = 2): tip deflection error against the elastica",
                               "cell length along the beam h (m)", "relative error of v/L"));
    write_file(out / "summary.md", md + cmd.str());
    std::fprintf(stderr, "wrote %s/{p1_p2*.csv, corotation.csv, summary.md, *.svg}\n", settings.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "element_study: %s\n", e.what());
    return 1;
  }
}
