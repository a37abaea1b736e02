// The cantilever computations of the accuracy study (element_study.cpp),
// shared with its test (tests/test_accuracy_study.cpp) so both measure the
// same thing: a box beam clamped at x = 0 on a mirrored-split box mesh,
// - its linear static tip deflection under a tip force, as the
//   load-weighted mean deflection of the end face delta = f . u / P (the
//   compliance: its error is the energy-norm error squared, so it converges
//   at twice the energy rate, h^(2p) for a smooth solution; Strang and Fix,
//   An Analysis of the Finite Element Method, 1973, section 3.4),
// - its first bending angular frequency omega = sqrt(lambda_1) of
//   K phi = lambda M phi (eigenvalue error also O(h^(2p)); Strang and Fix,
//   section 6.3),
// - its large-deflection tip displacement under a dead tip force, for the
//   consistent and the paper corotational force,
// each with the wall time of its solve.
#pragma once

#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace bbfem::study {

/// A beam [0, length] x [0, side]^2, bent in -z.
struct Cantilever {
  double length = 1, side = 0.1;
  double young = 1e9, poisson = 0, density = 1000;
  BeamSection section() const { return rectangular_beam(length, side, side, young, poisson, density); }
};

/// One solve on one mesh: what it gave and what it cost.
struct Measurement {
  int degree = 0;
  std::array<int, 3> cells{};
  int dofs = 0;
  double h = 0;        // the cell edge along the beam
  double value = 0;    // tip deflection (m) or omega (rad/s)
  double seconds = 0;  // median wall time of the solve
  double check = 0;    // the frequency's Rayleigh-quotient residual; 0 for the deflection
};

/// The beam on 6-tet box cells (`split`: mirrored by default, so the clamp
/// does not couple axial load into bending), clamped at x = 0.
inline Model cantilever_model(const Cantilever& c, int degree, const std::array<int, 3>& cells,
                              MaterialSpec::Model kind = MaterialSpec::Model::linear,
                              CorotationForce force = CorotationForce::consistent,
                              BoxSplit split = BoxSplit::mirrored) {
  MaterialSpec m;
  m.model = kind;
  m.corotation = force;
  m.young = c.young;
  m.poisson = c.poisson;
  m.density = c.density;
  FixedSpec clamp;
  clamp.box = {Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)};
  return make_model(box_mesh(Eigen::Vector3d(c.length, c.side, c.side), cells, Eigen::Vector3d::Zero(), split),
                    degree, m, {clamp});
}

/// The free-DOF load of a total force `force` in -z spread uniformly over the end face.
inline Eigen::VectorXd tip_load(const Model& model, const Cantilever& c, double force) {
  LoadSpec load;
  load.box = {Eigen::Vector3d(c.length - 1e-9, -1, -1), Eigen::Vector3d(c.length + 1e-9, 1, 1)};
  load.total_force = Eigen::Vector3d(0, 0, -force);
  return restrict_to_free(model, traction_load(model, boundary_faces(model.mesh), load, 0));
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// How often a solve is repeated for its median time: until `budget`
/// seconds have passed, at least once, at most max_repeats times.
struct Repeats {
  int max_repeats = 5;
  double budget = 1.0;
};

/// Runs `solve` (which returns its own wall time) as Repeats says; the median time.
template <class Solve>
double median_time(const Repeats& repeats, Solve&& solve) {
  std::vector<double> times;
  double total = 0;
  do {
    times.push_back(solve());
    total += times.back();
  } while (static_cast<int>(times.size()) < repeats.max_repeats && total < repeats.budget);
  return median(times);
}

/// Linear static tip deflection under a tip force P (linear material; the
/// compliance f . u / P). Timed: stiffness assembly, analysis,
/// factorization and solve (solve_linear_static) with the automatic solver.
inline Measurement tip_deflection(const Cantilever& c, int degree, const std::array<int, 3>& cells,
                                  const Repeats& repeats = {}) {
  const Model model = cantilever_model(c, degree, cells);
  const double P = 1;
  const Eigen::VectorXd f = tip_load(model, c, P);
  Measurement m{degree, cells, model.num_free(), c.length / cells[0], 0, 0, 0};
  m.seconds = median_time(repeats, [&] {
    auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
    Timer t;
    const StaticResult r = solve_linear_static(model, f, *solver);
    const double s = t.seconds();
    m.value = f.dot(r.u) / P;
    return s;
  });
  return m;
}

/// First bending angular frequency (the lowest eigenvalue; the square
/// section has two equal ones). Timed: assembly of K and M, factorization
/// of K and the subspace iteration. `check` is the relative residual
/// ||K phi - lambda M phi|| / ||K phi|| of the pair; `rayleigh_gap` gets
/// |phi^T K phi / phi^T M phi - lambda| / lambda.
inline Measurement first_omega(const Cantilever& c, int degree, const std::array<int, 3>& cells,
                               const Repeats& repeats = {}, double* rayleigh_gap = nullptr) {
  const Model model = cantilever_model(c, degree, cells);
  Measurement m{degree, cells, model.num_free(), c.length / cells[0], 0, 0, 0};
  m.seconds = median_time(repeats, [&] {
    Timer t;
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
    EigenOptions o;
    // The method the README's timings of this study were measured with
    // (`bbfem modes` uses Lanczos).
    o.method = EigenMethod::subspace_iteration;
    o.count = 2;
    const EigenResult r = lowest_eigenpairs(K, M, *solver, o);
    const double s = t.seconds();
    if (!r.converged) throw SolverError("first_omega: the subspace iteration did not converge");
    m.value = std::sqrt(r.values[0]);
    m.check = r.residuals[0];
    if (rayleigh_gap) *rayleigh_gap = std::abs(r.rayleigh[0] - r.values[0]) / r.values[0];
    return s;
  });
  return m;
}

/// Large-deflection static tip displacement (over L, as the elastica's)
/// under the dead tip force P = k E I / L^2, P2 corotational material with
/// the given force and its exact tangent, on a mesh cut with `split`.
/// Plain full Newton (no line search, so both forces get the same
/// iteration: the paper force has no potential for the library's energy
/// line search, and its residual-norm search halves the steps that
/// stretch the axial fibres) in increments of at most dk = 0.25 in k, each
/// iterated until ||du|| <= 1e-11 ||u||: as tests/test_elastica.cpp, whose
/// comment explains why a residual test would stall in double precision.
/// value = the downward deflection of the end face's centre / L;
/// `shortening` gets its shortening / L. Throws SolverError when an
/// increment needs more than 30 iterations.
inline Measurement large_deflection(const Cantilever& c, CorotationForce force, const std::array<int, 3>& cells,
                                    double k, BoxSplit split, double* shortening = nullptr) {
  Model model = cantilever_model(c, 2, cells, MaterialSpec::Model::corotational, force, split);
  const BeamSection s = c.section();
  const double P = k * s.young * s.inertia / (c.length * c.length);
  const Eigen::VectorXd f_unit = tip_load(model, c, 1.0);
  const ProbeLocation tip = *locate_point(model.mesh, Eigen::Vector3d(c.length, c.side / 2, c.side / 2));
  Measurement m{2, cells, model.num_free(), c.length / cells[0], 0, 0, 0};
  MechanicalSystem system(std::move(model), MechanicalOptions{}, Eigen::VectorXd::Zero(f_unit.size()));
  auto solver = make_linear_solver(LinearSolverKind::automatic, system.size(), system.symmetric_tangent());
  Timer t;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(system.size()), g, du;
  CscMatrix K;
  bool analysed = false;
  const int increments = static_cast<int>(std::ceil(k / 0.25 - 1e-9));
  for (int inc = 1; inc <= increments; ++inc) {
    const Eigen::VectorXd f_ext = (P * inc / increments) * f_unit;
    for (int it = 0;; ++it) {
      if (it == 30) throw SolverError("large_deflection: Newton did not converge in 30 iterations");
      system.internal_force_and_tangent(u, g, K);
      if (!analysed) solver->analyze(K, matrix_properties(system.model(), system.symmetric_tangent())), analysed = true;
      solver->factor(K);
      du = f_ext - g;
      solver->solve(du);
      u += du;
      if (!du.allFinite()) throw SolverError("large_deflection: non-finite Newton update");
      if (du.norm() <= 1e-11 * u.norm()) break;
    }
  }
  m.seconds = t.seconds();
  const Eigen::Vector3d d = evaluate_field(system.model(), tip, expand_from_free(system.model(), u));
  m.value = -d.z() / c.length;
  if (shortening) *shortening = -d.x() / c.length;
  return m;
}

/// The observed order p and the extrapolated limit of three results f_i on
/// meshes h_1 > h_2 > h_3 that follow f = f_inf + C h^p (Richardson; L. F.
/// Richardson, Phil. Trans. R. Soc. A 210 (1911) 307-357; for unequal
/// ratios p solves (f_1 - f_2) / (f_2 - f_3) = (h_1^p - h_2^p) / (h_2^p -
/// h_3^p), by bisection on p in [0.1, 12]). Throws SolverError when the
/// differences change sign or no order in that range fits.
struct Extrapolation {
  double order = 0, limit = 0;
};

inline Extrapolation richardson(const std::array<double, 3>& h, const std::array<double, 3>& f) {
  const double d12 = f[0] - f[1], d23 = f[1] - f[2];
  if (!(d12 * d23 > 0)) throw SolverError("richardson: the results do not converge monotonically");
  const double target = d12 / d23;
  const auto ratio = [&](double p) {
    return (std::pow(h[0], p) - std::pow(h[1], p)) / (std::pow(h[1], p) - std::pow(h[2], p));
  };
  double lo = 0.1, hi = 12;  // ratio(p) grows with p
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ratio(mid) < target ? lo : hi) = mid;
  }
  Extrapolation e;
  e.order = 0.5 * (lo + hi);
  if (e.order < 0.11 || e.order > 11.9) throw SolverError("richardson: no order in [0.1, 12] fits the results");
  const double h2p = std::pow(h[1], e.order), h3p = std::pow(h[2], e.order);
  e.limit = f[2] - d23 * h3p / (h2p - h3p);
  return e;
}

/// Least-squares slope of log(y) against log(x).
inline double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = std::log(x[i]), b = std::log(y[i]);
    sx += a, sy += b, sxx += a * a, sxy += a * b;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace bbfem::study
