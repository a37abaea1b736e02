// Stresses and reactions of a clamped cantilever against beam theory: the
// picture of the README's "Stresses, strains and reactions".
//
//   build/bin/stress_study --out docs/figures     # writes cantilever_stress.svg, prints the checks
//
// A P2 cantilever, L = 1 m, 0.1 x 0.1 m section, E = 10 MPa, nu = 0.3,
// rho = 1000 kg/m^3, clamped at x = 0 and loaded at x = L by P = 10 N
// downward (a uniform traction on the end face), linear static solve on a
// mirrored-split box mesh of 40 x 4 x 4 cells. The figure shows
//   (top) the von Mises stress on the side face y = 0 (each P2 triangle
//         drawn as 4 flat sub-triangles coloured by the node-averaged
//         values at its corners and edge midpoints), and
//   (bottom) sigma_xx along the top fibre (y = b/2, z = h) against
//         Euler-Bernoulli sigma = M c / I, M = P (L - x), c = h / 2,
//         I = b h^3 / 12 (Gere & Timoshenko, Mechanics of Materials, the
//         flexure formula).
// It prints the reaction checks: the cantilever under its tip load and
// gravity (sum of reactions + total load), a hanging bar (reaction against
// its weight rho g V) and the flexure-formula error away from the ends.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/reactions.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/fem/stress.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace bbfem;

namespace {

constexpr double kL = 1.0, kB = 0.1, kH = 0.1, kP = 10.0, kE = 1e7, kNu = 0.3, kRho = 1000, kG = 9.81;

struct Solved {
  std::shared_ptr<const Model> model;
  Eigen::VectorXd u_full, f_full;
};

Solved solve(TetMesh mesh, const std::vector<FixedSpec>& fixed, const std::vector<LoadSpec>& loads,
             const Eigen::Vector3d& gravity) {
  MaterialSpec mat;
  mat.young = kE;
  mat.poisson = kNu;
  mat.density = kRho;
  Solved s;
  s.model = std::make_shared<const Model>(make_model(std::move(mesh), 2, mat, fixed));
  const Model& m = *s.model;
  s.f_full = gravity_load(m, gravity);
  const std::vector<BoundaryFace> faces = boundary_faces(m.mesh);
  for (std::size_t k = 0; k < loads.size(); ++k) s.f_full += traction_load(m, faces, loads[k], static_cast<int>(k));
  auto solver = make_linear_solver(LinearSolverKind::automatic, m.num_free(), true);
  s.u_full = expand_from_free(m, solve_linear_static(m, restrict_to_free(m, s.f_full), *solver).u);
  return s;
}

Eigen::Vector3d total(const Eigen::VectorXd& f) { return f.reshaped(3, f.size() / 3).rowwise().sum(); }

/// Blue - cyan - green - yellow - red for t in [0, 1].
std::string colour(double t) {
  static const double stops[5][3] = {{49, 54, 149}, {69, 173, 209}, {120, 198, 121}, {254, 224, 75}, {215, 48, 39}};
  t = std::clamp(t, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double w = t - i;
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(stops[i][0] * (1 - w) + stops[i + 1][0] * w),
                static_cast<int>(stops[i][1] * (1 - w) + stops[i + 1][1] * w),
                static_cast<int>(stops[i][2] * (1 - w) + stops[i + 1][2] * w));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = ".";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out = argv[++i];
    else {
      std::cerr << "usage: stress_study [--out DIR]\n";
      return 2;
    }
  }
  const FixedSpec clamp{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}};
  LoadSpec tip;
  tip.box = {Eigen::Vector3d(kL - 1e-9, -1, -1), Eigen::Vector3d(kL + 1e-9, 1, 1)};
  tip.total_force = Eigen::Vector3d(0, 0, -kP);

  // 1. The cantilever under its tip load: stresses.
  const Solved c = solve(box_mesh(Vec3(kL, kB, kH), {40, 4, 4}, Vec3::Zero(), BoxSplit::mirrored), {clamp}, {tip},
                         Eigen::Vector3d::Zero());
  const Model& m = *c.model;
  MechanicalSystem system(c.model, {}, restrict_to_free(m, c.f_full));
  const StressField field = stress_field(system, c.u_full);
  const double I = kB * kH * kH * kH / 12;
  const auto flexure = [&](double x) { return kP * (kL - x) * (kH / 2) / I; };
  std::map<double, double> top;  // x -> sigma_xx on the top fibre's line
  for (int n = 0; n < m.space.num_control_points(); ++n) {
    const Vec3& X = m.space.rest_positions[n];
    if (std::abs(X.z() - kH) < 1e-9 && std::abs(X.y() - kB / 2) < 1e-9) top[X.x()] = field.node_stress[n](0, 0);
  }
  double worst = 0;
  for (const auto& [x, s] : top)
    if (x >= 0.2 && x <= 0.8) worst = std::max(worst, std::abs(s - flexure(x)) / flexure(x));
  std::printf("flexure formula: sigma_xx on the top fibre for 0.2 <= x <= 0.8 within %.2f %% of P (L - x) c / I\n",
              100 * worst);

  // 2. Reaction checks.
  const auto report = [](const char* what, const Eigen::Vector3d& R, const Eigen::Vector3d& expected) {
    std::printf("| %s | %.6f, %.6f, %.6f | %.6f, %.6f, %.6f | %.1e |\n", what, R.x(), R.y(), R.z(), expected.x(),
                expected.y(), expected.z(), (R - expected).norm() / expected.norm());
  };
  std::printf("| case | reaction R [N] | expected [N] | relative difference |\n|---|---|---|---|\n");
  report("cantilever, tip load P = 10 N", ReactionForces(system, {clamp}).forces(c.u_full, {}, {}, c.f_full)[0],
         -total(c.f_full));
  {
    const Solved g = solve(box_mesh(Vec3(kL, kB, kH), {20, 2, 2}), {clamp}, {tip}, Eigen::Vector3d(0, 0, -kG));
    MechanicalSystem s(g.model, {}, restrict_to_free(*g.model, g.f_full));
    report("cantilever, tip load + gravity", ReactionForces(s, {clamp}).forces(g.u_full, {}, {}, g.f_full)[0],
           -total(g.f_full));
  }
  {
    const FixedSpec top_face{{Eigen::Vector3d(-1, -1, kL - 1e-9), Eigen::Vector3d(1, 1, kL + 1e-9)}};
    const Solved h = solve(box_mesh(Vec3(kB, kH, kL), {2, 2, 20}), {top_face}, {}, Eigen::Vector3d(0, 0, -kG));
    MechanicalSystem s(h.model, {}, restrict_to_free(*h.model, h.f_full));
    report("hanging bar, rho g V", ReactionForces(s, {top_face}).forces(h.u_full, {}, {}, h.f_full)[0],
           Eigen::Vector3d(0, 0, kRho * kG * kB * kH * kL));
  }

  // 3. The figure.
  const double sx = 800, pad = 50, map_top = 30, map_h = sx * kH, plot_top = map_top + map_h + 60, plot_h = 260;
  double vm_max = 0;
  for (const auto& s : field.node_stress) vm_max = std::max(vm_max, von_mises(s));
  std::ostringstream svg;
  const double width = sx + 2 * pad + 90, height = plot_top + plot_h + 60;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << pad << "\" y=\"18\">von Mises stress on the side face y = 0 of a cantilever, tip load 10 N"
      << " (P2, 40 x 4 x 4 cells, node-averaged)</text>\n";
  const auto px = [&](const Vec3& X) { return std::make_pair(pad + sx * X.x(), map_top + map_h - sx * X.z()); };
  for (const BoundaryFace& f : boundary_faces(m.mesh)) {
    const std::vector<int> local = face_local_nodes(2, f.opposite);
    const int* nodes = m.space.nodes(f.tet);
    bool side = true;
    for (int i : local) side = side && std::abs(m.space.rest_positions[nodes[i]].y()) < 1e-9;
    if (!side) continue;
    // Corners a, b, c and the midpoints of ab, ac, bc among the edge nodes.
    int corner[3] = {local[0], local[1], local[2]}, mid[3][3];
    for (int k = 3; k < 6; ++k) {
      const auto& ed = kTetEdges[local[k] - 4];
      int i = -1, j = -1;
      for (int q = 0; q < 3; ++q) {
        if (corner[q] == ed[0]) i = q;
        if (corner[q] == ed[1]) j = q;
      }
      mid[i][j] = mid[j][i] = local[k];
    }
    const int subs[4][3] = {{corner[0], mid[0][1], mid[0][2]},
                            {corner[1], mid[1][2], mid[0][1]},
                            {corner[2], mid[0][2], mid[1][2]},
                            {mid[0][1], mid[1][2], mid[0][2]}};
    for (const auto& t : subs) {
      double vm = 0;
      svg << "<polygon points=\"";
      for (int q = 0; q < 3; ++q) {
        const int n = nodes[t[q]];
        const auto [x, y] = px(m.space.rest_positions[n]);
        svg << x << ',' << y << ' ';
        vm += von_mises(field.node_stress[n]) / 3;
      }
      const std::string fill = colour(vm / vm_max);
      svg << "\" fill=\"" << fill << "\" stroke=\"" << fill << "\" stroke-width=\"0.3\"/>\n";
    }
  }
  // Colour bar.
  for (int k = 0; k < 50; ++k)
    svg << "<rect x=\"" << pad + sx + 20 << "\" y=\"" << map_top + map_h * (1 - (k + 1) / 50.0) << "\" width=\"14\" height=\""
        << map_h / 50 + 0.5 << "\" fill=\"" << colour((k + 0.5) / 50) << "\"/>\n";
  char label[64];
  std::snprintf(label, sizeof label, "%.0f kPa", vm_max / 1e3);
  svg << "<text x=\"" << pad + sx + 38 << "\" y=\"" << map_top + 10 << "\">" << label << "</text>\n"
      << "<text x=\"" << pad + sx + 38 << "\" y=\"" << map_top + map_h << "\">0</text>\n";

  // sigma_xx along the top fibre against the flexure formula.
  const double s_max = flexure(0) * 1.15;
  const auto plot = [&](double x, double s) {
    return std::make_pair(pad + sx * x / kL, plot_top + plot_h - plot_h * s / s_max);
  };
  svg << "<rect x=\"" << pad << "\" y=\"" << plot_top << "\" width=\"" << sx << "\" height=\"" << plot_h
      << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int k = 0; k <= 5; ++k) {
    const double s = k * 15e3;
    const auto [x, y] = plot(0, s);
    svg << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + sx << "\" y2=\"" << y
        << "\" stroke=\"#ddd\"/>\n<text x=\"" << x - 8 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << s / 1e3
        << "</text>\n";
  }
  for (int k = 0; k <= 10; ++k) {
    const auto [x, y] = plot(0.1 * k, 0);
    svg << "<text x=\"" << x << "\" y=\"" << y + 16 << "\" text-anchor=\"middle\">" << 0.1 * k << "</text>\n";
  }
  svg << "<text x=\"" << pad + sx / 2 << "\" y=\"" << plot_top + plot_h + 34 << "\" text-anchor=\"middle\">x [m]</text>\n"
      << "<text x=\"" << 14 << "\" y=\"" << plot_top + plot_h / 2 << "\" transform=\"rotate(-90 14 "
      << plot_top + plot_h / 2 << ")\" text-anchor=\"middle\">sigma_xx on the top fibre [kPa]</text>\n";
  {
    const auto [x0, y0] = plot(0, flexure(0));
    const auto [x1, y1] = plot(kL, flexure(kL));
    svg << "<line x1=\"" << x0 << "\" y1=\"" << y0 << "\" x2=\"" << x1 << "\" y2=\"" << y1
        << "\" stroke=\"black\" stroke-dasharray=\"6,4\"/>\n";
  }
  svg << "<polyline fill=\"none\" stroke=\"#d7301f\" stroke-width=\"1.5\" points=\"";
  for (const auto& [x, s] : top) {
    const auto [a, b] = plot(x, s);
    svg << a << ',' << b << ' ';
  }
  svg << "\"/>\n";
  for (const auto& [x, s] : top) {
    const auto [a, b] = plot(x, s);
    svg << "<circle cx=\"" << a << "\" cy=\"" << b << "\" r=\"2\" fill=\"#d7301f\"/>\n";
  }
  const double lx = pad + sx - 330, ly = plot_top + 20;
  std::snprintf(label, sizeof label, "%.2f", 100 * worst);
  svg << "<line x1=\"" << lx << "\" y1=\"" << ly << "\" x2=\"" << lx + 30 << "\" y2=\"" << ly
      << "\" stroke=\"black\" stroke-dasharray=\"6,4\"/><text x=\"" << lx + 36 << "\" y=\"" << ly + 4
      << "\">beam theory M c / I = P (L - x) (h/2) / I</text>\n"
      << "<line x1=\"" << lx << "\" y1=\"" << ly + 18 << "\" x2=\"" << lx + 30 << "\" y2=\"" << ly + 18
      << "\" stroke=\"#d7301f\" stroke-width=\"1.5\"/><text x=\"" << lx + 36 << "\" y=\"" << ly + 22
      << "\">bbfem, node-averaged (within " << label << " % for 0.2 &lt;= x &lt;= 0.8)</text>\n</svg>\n";
  std::filesystem::create_directories(out);
  const std::string path = (std::filesystem::path(out) / "cantilever_stress.svg").string();
  write_file_atomically(path, svg.str());
  std::printf("wrote %s\n", path.c_str());
  return 0;
}
