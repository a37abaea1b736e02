// Pieces of stats.json shared by every method.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include "scene_setup.hpp"

#include <nlohmann/json.hpp>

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
  return {{"name", solver.name()},
          {"analyses", s.analyses},
          {"factorizations", s.factorizations},
          {"refactorizations", s.refactorizations},
          {"solves", s.solves},
          {"factor_nonzeros", s.factor_nonzeros},
          {"fallbacks", s.fallbacks},
          {"rcond", s.rcond}};
}

}  // namespace bbfem::cli
