// Where the corotational model stops being accurate: the same bodies with
// the corotational and the neo-Hookean material (materials/neo_hookean.hpp).
//
//   build/bin/hyperelastic_study --out docs/figures     # the README's figure and tables (~1 minute)
//   build/bin/hyperelastic_study --quick --out /tmp/hs  # fewer points (its ctest)
//
// Part 1, uniaxial stress: a 1 x 0.2 x 0.2 m P2 bar (3 x 1 x 1 cells,
// E = 1 MPa, nu = 0.3) on rollers at x = 0, y = 0, z = 0, its end face
// x = 1 pulled or pushed by a dead load of nominal stress P (force over the
// rest area). For each target stretch l in [0.5, 2] the neo-Hookean bar gets
// the load P_nh(l) of the closed form (Bonet & Wood's W with P22 = P33 = 0)
// and the corotational one E (l - 1), the small-strain answer; the stretch
// 1 + u_x / L is measured on both static solutions. The corotational model
// in uniaxial stress has R = I, so it is linear elasticity: P = E (l - 1).
//
// Part 2, a cantilever under a growing dead tip load: L = 1 m, 0.1 x 0.1 m
// section (E = 1 MPa, nu = 0.3), P2, 20 x 2 x 2 cells, clamped at x = 0,
// tip force P = k E I / L^2 on the end face, k = 0 .. 10 in 20 load
// steps (one solve_static with an observer), the end face centre's
// deflection against the elastica (Bisshopp & Drucker 1945,
// lib/fem/beam_theory.hpp). The bending strain at the clamp is
// k t (1 - s) / (2 L), s the elastica's shortening / L: 22 % at k = 10.
// The neo-Hookean run is repeated with the 14-point degree-5 rule
// (quadrature_degree 5) to bound the error of the default 4-point rule.
//
// Writes into --out: hyperelastic_uniaxial.csv, hyperelastic_cantilever.csv,
// hyperelastic_comparison.svg (both parts, linear axes) and
// hyperelastic_summary.md (the README's tables). Exits 1 with one line on
// stderr on bad options or a failed solve.
#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/materials/neo_hookean.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace bbfem;

namespace {

constexpr double kYoung = 1e6, kPoisson = 0.3;

MaterialSpec material(MaterialSpec::Model model, int quadrature_degree = -1) {
  MaterialSpec m;
  m.model = model;
  m.young = kYoung;
  m.poisson = kPoisson;
  m.density = 1000;
  m.quadrature_degree = quadrature_degree;
  return m;
}

/// Bonet & Wood's uniaxial state F = diag(l, l2, l2): P22 = 0 gives
/// mu (l2^2 - 1) + lambda ln(l l2^2) = 0 (increasing in l2: bisection), and
/// P11 = mu (l - 1/l) + lambda ln J / l.
double neo_hookean_uniaxial_stress(double l) {
  const Lame m = lame_from_young_poisson(kYoung, kPoisson);
  double lo = 1e-3, hi = 10;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (m.mu * (mid * mid - 1) + m.lambda * std::log(l * mid * mid) > 0 ? hi : lo) = mid;
  }
  const double l2 = 0.5 * (lo + hi);
  return m.mu * (l - 1 / l) + m.lambda * std::log(l * l2 * l2) / l;
}

Eigen::VectorXd solve(MechanicalSystem& system, int load_steps,
                      const std::function<void(const LoadStep&, const Eigen::VectorXd&)>& observer = {}) {
  auto solver = make_linear_solver(LinearSolverKind::automatic, system.size(), system.symmetric_tangent());
  StaticOptions o;
  o.load_steps = load_steps;
  o.newton.tol = 1e-10;
  o.observer = observer;
  return solve_static(system, *solver, o).u;
}

/// Part 1: the stretch of the roller bar under the nominal stress P.
double bar_stretch(MaterialSpec::Model model, double P) {
  std::vector<FixedSpec> fixed(3);
  for (int a = 0; a < 3; ++a) {
    fixed[a].box = {Vec3::Constant(-1), Vec3::Constant(2)};
    fixed[a].box.min[a] = -1e-9;
    fixed[a].box.max[a] = 1e-9;
    fixed[a].components = {a == 0, a == 1, a == 2};
  }
  const Model m = make_model(box_mesh(Vec3(1, 0.2, 0.2), {3, 1, 1}), 2, material(model), fixed);
  LoadSpec load;
  load.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  load.total_force = Vec3(P * 0.04, 0, 0);
  MechanicalSystem system(m, MechanicalOptions{}, restrict_to_free(m, traction_load(m, boundary_faces(m.mesh), load, 0)));
  const Eigen::VectorXd u = expand_from_free(m, solve(system, 4));
  double ux = 0;
  for (int k = 0; k < m.space.num_control_points(); ++k)
    if (std::abs(m.space.rest_positions[k].x() - 1) < 1e-9) ux = std::max(ux, std::abs(u[3 * k])) * (u[3 * k] < 0 ? -1 : 1);
  return 1 + ux;
}

/// Part 2: (k, tip deflection / L) at every load step.
std::vector<std::pair<double, double>> cantilever(const MaterialSpec& mat, double k_max, int steps, int refine) {
  const double L = 1, t = 0.1;
  FixedSpec clamp;
  clamp.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  const Model m = make_model(box_mesh(Vec3(L, t, t), {10 * refine, refine, refine}, Vec3::Zero(), BoxSplit::mirrored), 2,
                             mat, {clamp});
  const double EI = kYoung * t * t * t * t / 12, P = k_max * EI / (L * L);
  LoadSpec load;
  load.box = {Vec3(L - 1e-9, -1, -1), Vec3(L + 1e-9, 1, 1)};
  load.total_force = Vec3(0, 0, -P);
  MechanicalSystem system(m, MechanicalOptions{}, restrict_to_free(m, traction_load(m, boundary_faces(m.mesh), load, 0)));
  int centre = -1;
  for (int k = 0; k < m.mesh.num_vertices(); ++k)
    if ((m.mesh.vertices[k] - Vec3(L, t / 2, t / 2)).norm() < 1e-9) centre = k;
  if (centre < 0) throw SolverError("hyperelastic_study: no vertex at the end face's centre");
  std::vector<std::pair<double, double>> out{{0.0, 0.0}};
  solve(system, steps, [&](const LoadStep& s, const Eigen::VectorXd& u_free) {
    const Eigen::VectorXd u = expand_from_free(m, u_free);
    out.emplace_back(s.load_factor * k_max, -u[3 * centre + 2] / L);
  });
  return out;
}

// A small SVG line plot with linear axes (two panels side by side).
struct Series {
  std::string label, colour;
  std::vector<double> x, y;
  bool markers = false;
};

std::string panel(const std::vector<Series>& series, double x0, double x1, double y0, double y1, double dx, double dy,
                  const std::string& title, const std::string& xl, const std::string& yl, double left) {
  const double W = 420, H = 320, top = 40, pw = W - 80, ph = H - 90;
  const auto X = [&](double x) { return left + 60 + (x - x0) / (x1 - x0) * pw; };
  const auto Y = [&](double y) { return top + (y1 - y) / (y1 - y0) * ph; };
  std::ostringstream s;
  s.precision(5);
  s << "<text x='" << left + 60 + pw / 2 << "' y='22' text-anchor='middle' font-size='14'>" << title << "</text>\n";
  for (double x = std::ceil(x0 / dx) * dx; x <= x1 + 1e-12; x += dx)
    s << "<line x1='" << X(x) << "' y1='" << top << "' x2='" << X(x) << "' y2='" << top + ph
      << "' stroke='#ddd'/><text x='" << X(x) << "' y='" << top + ph + 16 << "' text-anchor='middle' font-size='11'>"
      << x << "</text>\n";
  for (double y = std::ceil(y0 / dy) * dy; y <= y1 + 1e-12; y += dy)
    s << "<line x1='" << X(x0) << "' y1='" << Y(y) << "' x2='" << X(x1) << "' y2='" << Y(y)
      << "' stroke='" << (std::abs(y) < 1e-12 ? "#888" : "#ddd") << "'/><text x='" << X(x0) - 6 << "' y='" << Y(y) + 4
      << "' text-anchor='end' font-size='11'>" << y << "</text>\n";
  s << "<rect x='" << X(x0) << "' y='" << top << "' width='" << pw << "' height='" << ph
    << "' fill='none' stroke='#000'/>\n";
  s << "<text x='" << X(x0) + pw / 2 << "' y='" << top + ph + 36 << "' text-anchor='middle' font-size='12'>" << xl
    << "</text>\n";
  s << "<text transform='translate(" << left + 14 << "," << top + ph / 2 << ") rotate(-90)' text-anchor='middle' "
    << "font-size='12'>" << yl << "</text>\n";
  int row = 0;
  for (const Series& c : series) {
    std::ostringstream path;
    path.precision(6);
    for (std::size_t i = 0; i < c.x.size(); ++i) path << (i ? " L " : "M ") << X(c.x[i]) << " " << Y(c.y[i]);
    if (!c.markers) s << "<path d='" << path.str() << "' fill='none' stroke='" << c.colour << "' stroke-width='1.8'/>\n";
    else
      for (std::size_t i = 0; i < c.x.size(); ++i)
        s << "<circle cx='" << X(c.x[i]) << "' cy='" << Y(c.y[i]) << "' r='3' fill='none' stroke='" << c.colour
          << "' stroke-width='1.5'/>\n";
    const double ly = top + 14 + 16 * row++;
    s << "<line x1='" << X(x0) + 10 << "' y1='" << ly << "' x2='" << X(x0) + 30 << "' y2='" << ly << "' stroke='"
      << c.colour << "' stroke-width='2'" << (c.markers ? " stroke-dasharray='3,3'" : "") << "/><text x='"
      << X(x0) + 36 << "' y='" << ly + 4 << "' font-size='11'>" << c.label << "</text>\n";
  }
  return s.str();
}

int run(int argc, char** argv) {
  std::string out;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else throw InputError(std::string("hyperelastic_study: unknown option '") + argv[i] + "' (expected --out DIR [--quick])");
  }
  if (out.empty()) throw InputError("hyperelastic_study: --out DIR is required");
  std::filesystem::create_directories(out);

  // Part 1.
  std::vector<double> stretches;
  for (int i = 0, n = quick ? 4 : 31; i < n; ++i) stretches.push_back(0.5 + 1.5 * i / (n - 1));
  Series closed{"neo-Hookean, closed form", "#000", {}, {}, false};
  Series nh{"neo-Hookean FE", "#d62728", {}, {}, true}, co{"corotational FE", "#1f77b4", {}, {}, true};
  std::ostringstream csv1, table1;
  csv1.precision(10);
  csv1 << "target_stretch,nominal_stress_neo_hookean,stretch_neo_hookean,nominal_stress_corotational,stretch_corotational\n";
  table1 << "| stretch | P neo-Hookean (kPa) | P corotational (kPa) | corotational / neo-Hookean |\n|---|---|---|---|\n";
  for (double l : stretches) {
    const double P_nh = neo_hookean_uniaxial_stress(l), P_co = kYoung * (l - 1);
    const double s_nh = bar_stretch(MaterialSpec::Model::neo_hookean, P_nh);
    const double s_co = bar_stretch(MaterialSpec::Model::corotational, P_co);
    std::fprintf(stderr, "uniaxial %.3f: neo-Hookean %.6f, corotational %.6f\n", l, s_nh, s_co);
    csv1 << l << "," << P_nh << "," << s_nh << "," << P_co << "," << s_co << "\n";
    nh.x.push_back(s_nh);
    nh.y.push_back(P_nh / 1e6);
    co.x.push_back(s_co);
    co.y.push_back(P_co / 1e6);
    char row[160];
    std::snprintf(row, sizeof row, "| %.2f | %.1f | %.1f | %.3f |\n", l, P_nh / 1e3, P_co / 1e3, l == 1 ? 1.0 : P_co / P_nh);
    table1 << row;
  }
  for (int i = 0; i <= 150; ++i) {
    const double l = 0.5 + 1.5 * i / 150;
    closed.x.push_back(l);
    closed.y.push_back(neo_hookean_uniaxial_stress(l) / 1e6);
  }

  // Part 2.
  const int steps = quick ? 4 : 20, refine = 2;
  const double k_max = 10;
  const auto c_co = cantilever(material(MaterialSpec::Model::corotational), k_max, steps, refine);
  const auto c_nh = cantilever(material(MaterialSpec::Model::neo_hookean), k_max, steps, refine);
  const auto c_nh5 = cantilever(material(MaterialSpec::Model::neo_hookean, 5), k_max, steps, refine);
  Series el{"elastica", "#000", {}, {}, false}, cc{"corotational FE", "#1f77b4", {}, {}, true},
      cn{"neo-Hookean FE", "#d62728", {}, {}, true};
  std::ostringstream csv2, table2;
  csv2.precision(10);
  csv2 << "k,elastica,corotational,neo_hookean,neo_hookean_degree5_rule\n";
  table2 << "| k = P L^2 / EI | clamp strain (elastica) | elastica | corotational | neo-Hookean | neo-Hookean, 14-point rule |\n"
         << "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < c_co.size(); ++i) {
    const double k = c_co[i].first, e = k > 0 ? elastica_tip(k).vertical : 0.0;
    csv2 << k << "," << e << "," << c_co[i].second << "," << c_nh[i].second << "," << c_nh5[i].second << "\n";
    el.x.push_back(k);
    el.y.push_back(e);
    cc.x.push_back(k);
    cc.y.push_back(c_co[i].second);
    cn.x.push_back(k);
    cn.y.push_back(c_nh[i].second);
    if (i > 0 && (quick || i % 2 == 0 || i == 1)) {
      char row[200];
      // The bending strain at the clamp, M c / EI with the elastica's moment
      // arm L (1 - shortening): k (t / 2L) (1 - shortening).
      const double strain = k * 0.1 / 2 * (1 - elastica_tip(k).shortening);
      std::snprintf(row, sizeof row, "| %.1f | %.0f %% | %.4f | %.4f | %.4f | %.4f |\n", k, 100 * strain, e,
                    c_co[i].second, c_nh[i].second, c_nh5[i].second);
      table2 << row;
    }
  }

  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='860' height='330' font-family='sans-serif'>\n"
      << "<rect width='860' height='330' fill='white'/>\n"
      << panel({closed, nh, co}, 0.4, 2.1, -1.0, 1.2, 0.2, 0.2, "Uniaxial stress: bar on rollers",
               "stretch 1 + u_x / L", "nominal stress P (MPa)", 0)
      << panel({el, cc, cn}, 0, 10, 0, 0.9, 1, 0.1, "Cantilever, dead tip load", "k = P L^2 / (E I)",
               "tip deflection / L", 430)
      << "</svg>\n";
  write_file_atomically(out + "/hyperelastic_uniaxial.csv", csv1.str());
  write_file_atomically(out + "/hyperelastic_cantilever.csv", csv2.str());
  write_file_atomically(out + "/hyperelastic_comparison.svg", svg.str());
  write_file_atomically(out + "/hyperelastic_summary.md", table1.str() + "\n" + table2.str());
  std::printf("%s%s\n", table1.str().c_str(), table2.str().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
