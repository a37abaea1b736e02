#include "run_static.hpp"

#include "integrator_setup.hpp"
#include "outputs.hpp"
#include <bbfem/fem/static_solver.hpp>
#include "stats.hpp"
#include <bbfem/util/timer.hpp>

#include <iostream>

namespace bbfem::cli {

void run_static(const Problem& problem, const std::string& out_dir) {
  Timer total;
  const Model& model = *problem.model;
  const Eigen::VectorXd f = external_load(problem);
  const std::unique_ptr<LinearSolver> solver = linear_solver(problem.scene.integrator);
  const StaticResult r = solve_linear_static(model, f, *solver);

  OutputFolder out(out_dir, problem);
  const Eigen::VectorXd u = expand_from_free(model, r.u);
  EnergyRow energy;
  // Elastic energy 1/2 u.K u = 1/2 u.f at equilibrium; the potential of
  // gravity is -f_g.u (work of the body force, relative to the rest shape),
  // the work of the face loads f_l.u.
  energy.elastic = 0.5 * r.u.dot(f);
  if (problem.gravity_force.size()) energy.gravity = 0.0 - problem.gravity_force.dot(u);
  if (problem.traction_force.size()) energy.external_work = problem.traction_force.dot(u);
  out.record(0.0, u, Eigen::VectorXd::Zero(u.size()), energy, MechanicalSystem::Momentum{});
  out.flush();

  nlohmann::json counters = zero_counters();
  counters["linear_setups"] = 1;
  nlohmann::json stats = {
      {"method", "static"},
      {"settings", {{"degree", model.degree()}, {"material", "linear"}}},
      {"mesh", mesh_stats(model)},
      {"counters", counters},
      {"linear_solver", linear_solver_stats(*solver)},
      {"seconds",
       {{"setup", problem.seconds_setup},
        {"assembly", r.seconds_assembly},
        {"rotations", 0.0},
        {"factorization", r.seconds_factorization},
        {"solve", r.seconds_solve},
        {"output", out.seconds()},
        {"total", problem.seconds_setup + total.seconds()}}},
      {"residual_norm", r.residual_norm},
      {"relative_residual", r.relative_residual}};
  out.write_stats(stats);
  std::cout << "static: " << model.num_free() << " dofs, " << model.pattern.nonzeros()
            << " nonzeros, residual " << r.residual_norm << " (relative " << r.relative_residual
            << "), " << problem.seconds_setup + total.seconds() << " s -> " << out_dir << "\n";
}

}  // namespace bbfem::cli
