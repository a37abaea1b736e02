// See modal_analysis.hpp for the method, the shift and the zero threshold.
// The tests (tests/test_modes.cpp) check a cantilever's bending frequencies
// against Euler-Bernoulli and Timoshenko beam theory, the six zero modes of
// a free body, the M-orthonormality of the shapes, and the agreement with
// the subspace iteration and a dense solve on a small model.
#include <bbfem/fem/modal_analysis.hpp>

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace bbfem {

namespace {

void validate(const ModalOptions& o, int dofs) {
  const auto fail = [](const std::string& what) { throw InputError("modal_analysis: " + what); };
  if (dofs < 2) fail("the model has " + std::to_string(dofs) + " free DOFs, at least 2 are needed");
  if (o.count < 1 || o.count > dofs - 1)
    fail("count: expected an integer in [1, " + std::to_string(dofs - 1) + "] (free DOFs - 1), got " +
         std::to_string(o.count));
  if (o.linear_solver == LinearSolverKind::pcg)
    fail("linear_solver: pcg's approximate solves do not suit the Lanczos process; use auto, klu or cholmod");
  if (!(o.shift_fraction > 0) || !std::isfinite(o.shift_fraction)) fail("shift_fraction: expected a number > 0");
  if (!(o.zero_threshold > 0) || !(o.zero_threshold <= o.shift_fraction))
    fail("zero_threshold: expected a number in (0, shift_fraction]");
  if (!(o.tolerance > 0) || o.max_restarts < 1) fail("tolerance must be > 0 and max_restarts >= 1");
  if (!lanczos_available())
    fail("needs Spectra (Debian package libspectra-dev), which this build of bbfem was configured without");
}

}  // namespace

ModalResult modal_analysis(std::shared_ptr<const Model> model, const ModalOptions& options) {
  const int n = model->num_free();
  validate(options, n);
  ModalResult r;
  Timer assembly;
  // Undamped and unloaded: the tangent at rest is all that is asked of the
  // system. A semidefinite tangent is the configured one's symmetric form
  // (the paper force's Jacobian is not symmetric away from rest); at rest
  // they all equal the small-strain stiffness.
  MechanicalSystem system(model, MechanicalOptions{}, Eigen::VectorXd::Zero(n));
  CscMatrix K;
  Eigen::VectorXd f;
  system.internal_force_and_tangent(Eigen::VectorXd::Zero(n), f, K, system.semidefinite_tangent());
  const CscMatrix& M = system.mass();
  double scale = 0;
  for (int j = 0; j < n; ++j) scale = std::max(scale, K.coeff(j, j) / M.coeff(j, j));
  r.eigenvalue_scale = scale;
  r.shift = -options.shift_fraction * scale;
  r.seconds_assembly = assembly.seconds();

  Timer eigen;
  std::unique_ptr<LinearSolver> solver = make_linear_solver(options.linear_solver, n, true);
  EigenOptions eo;
  eo.method = EigenMethod::lanczos;
  eo.count = options.count;
  eo.shift = r.shift;
  eo.tolerance = options.tolerance;
  eo.max_iterations = options.max_restarts;
  const EigenResult e = lowest_eigenpairs(K, M, *solver, eo);
  r.seconds_eigen = eigen.seconds();

  r.eigenvalues = e.values;
  r.shapes = e.vectors;
  r.backward_errors = e.backward_errors;
  r.restarts = e.iterations;
  r.solves = e.operator_applications;
  r.linear_solver = solver->name();
  r.solver_stats = solver->stats();
  const int k = options.count;
  r.omega.resize(k);
  r.zero.assign(k, false);
  const double threshold = options.zero_threshold * scale;
  for (int i = 0; i < k; ++i) {
    const double lambda = e.values[i];
    if (lambda < -threshold)
      throw SolverError("modal_analysis: eigenvalue " + std::to_string(i + 1) + " is negative (" +
                        std::to_string(lambda / scale) +
                        " times max K_ii / M_ii): the tangent at rest is not positive semidefinite");
    r.zero[i] = lambda < threshold;
    r.zero_modes += r.zero[i];
    r.omega[i] = r.zero[i] ? 0.0 : std::sqrt(lambda);
  }
  r.frequency_hz = r.omega / (2 * M_PI);
  return r;
}

}  // namespace bbfem
