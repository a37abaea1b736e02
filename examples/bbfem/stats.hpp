// Pieces of stats.json shared by every method.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/parallel.hpp>
#include "scene_setup.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

namespace bbfem::cli {

/// {"vertices", "tets", "control_points", "dofs"} of the model.
inline nlohmann::json mesh_stats(const Model& model) {
  return {{"vertices", model.mesh.num_vertices()},
          {"tets", model.mesh.num_tets()},
          {"control_points", model.space.num_control_points()},
          {"dofs", model.num_free()}};
}

/// The counters every method reports, all zero.
inline nlohmann::json zero_counters() {
  nlohmann::json c;
  for (const char* k : {"steps", "residual_evaluations", "newton_iterations", "jacobian_evaluations",
                        "linear_setups", "error_test_failures", "convergence_failures",
                        "rotation_updates", "svd_fallbacks", "step_cuts"})
    c[k] = 0;
  return c;
}

inline nlohmann::json linear_solver_stats(const LinearSolver& solver) {
  const LinearSolverStats& s = solver.stats();
  nlohmann::json j = {{"name", solver.name()},
          {"analyses", s.analyses},
          {"factorizations", s.factorizations},
          {"refactorizations", s.refactorizations},
          {"solves", s.solves},
          {"iterations", s.iterations},
          {"seconds_analysis", s.seconds_analysis},
          {"seconds_factorization", s.seconds_factorization},
          {"seconds_solve", s.seconds_solve},
          {"factor_nonzeros", s.factor_nonzeros},
          {"fallbacks", s.fallbacks},
          {"rcond", s.rcond},
          {"checked_solves", s.checked_solves},
          {"refined_solves", s.refined_solves},
          {"refinements", s.refinements},
          {"max_backward_error", s.max_backward_error},
          {"condition_estimate", s.condition_estimate},
          {"condition_estimates", s.condition_estimates},
          {"forward_error_bound", forward_error_bound(s)},
          {"seconds_checks", s.seconds_checks}};
  if (!s.preconditioner.empty()) j["preconditioner"] = s.preconditioner;  // pcg's, also after auto's hand-over
  return j;
}

/// The warning (one line on stderr, once per run: call it once at the end)
/// when the solves' forward error bound kappa_1 * max(eta, eps) is above
/// 1e-3, i.e. fewer than 3 significant digits of the solutions are
/// guaranteed (13 or more of double's 16 lost); the README's "Accuracy of
/// the linear solves" explains it. Returns whether it warned.
inline bool warn_about_accuracy(const LinearSolver& solver, std::ostream& out) {
  const LinearSolverStats& s = solver.stats();
  const double bound = forward_error_bound(s);
  if (!(bound > 1e-3)) return false;
  const int digits = static_cast<int>(std::floor(-std::log10(bound)));
  const std::string verdict = bound >= 1    ? "may have no correct digit"
                              : digits < 1 ? "guarantee less than one significant digit"
                              : digits == 1 ? "guarantee only 1 significant digit"
                                            : "guarantee only " + std::to_string(digits) + " significant digits";
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, "1-norm condition estimate %.2g x backward error %.2g or eps = %.2g",
                s.condition_estimate, s.max_backward_error, bound);
  out << "bbfem: warning: the linear solves " << verdict << " (relative error bound " << numbers
      << "); the displacement modes the body resists least, such as the bending of slender parts, carry the "
         "largest errors\n";
  return true;
}

}  // namespace bbfem::cli
