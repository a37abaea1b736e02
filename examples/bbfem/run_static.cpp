#include "run_static.hpp"

#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/timer.hpp>
#include "integrator_setup.hpp"
#include "outputs.hpp"
#include "reaction_output.hpp"
#include "stats.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace bbfem::cli {

namespace {

/// load_steps.csv of a nonlinear solve, one row per accepted load
/// increment: load_factor,newton_iterations,residual_norm and the
/// displacement of every probe (<name>_ux,<name>_uy,<name>_uz).
class LoadPath {
 public:
  explicit LoadPath(const Problem& p) : problem_(p) {
    rows_ = "load_factor,newton_iterations,residual_norm";
    for (const ProbeSpec& probe : p.scene.probes) rows_ += "," + probe.name + "_ux," + probe.name + "_uy," + probe.name + "_uz";
    rows_ += "\n";
  }
  void add(const LoadStep& step, const Eigen::VectorXd& u_free) {
    const Model& model = *problem_.model;
    char cell[96];
    std::snprintf(cell, sizeof cell, "%.17g,%d,%.17g", step.load_factor, step.newton_iterations,
                  step.residual_norm);
    rows_ += cell;
    const Eigen::VectorXd u = expand_from_free(model, u_free);
    for (const ProbeLocation& at : problem_.probes) {
      const Eigen::Vector3d d = evaluate_field(model, at, u);
      std::snprintf(cell, sizeof cell, ",%.17g,%.17g,%.17g", d.x(), d.y(), d.z());
      rows_ += cell;
    }
    rows_ += "\n";
  }
  void write(const std::string& out_dir) const { write_file_atomically(out_dir + "/load_steps.csv", rows_); }

 private:
  const Problem& problem_;
  std::string rows_;
};

const char* tangent_name(IntegratorSpec::Tangent t) {
  switch (t) {
    case IntegratorSpec::Tangent::warped: return "warped";
    case IntegratorSpec::Tangent::exact: return "exact";
    case IntegratorSpec::Tangent::projected: return "projected";
  }
  return "?";
}

}  // namespace

void run_static(const Problem& problem, const std::string& out_dir) {
  Timer total;
  const Scene& scene = problem.scene;
  const Model& model = *problem.model;
  // The static solve is the equilibrium at time.end: the loads' time
  // functions and the clamps' motion evaluated there.
  const double t_static = scene.time.end;
  const bool moving = !model.motion.empty();
  const Eigen::VectorXd f = restrict_to_free(model, external_load_full(problem, t_static));
  const bool linear = scene.material.model == MaterialSpec::Model::linear;
  // As MechanicalSystem::symmetric_tangent(): all but the paper force's.
  const bool symmetric = scene.material.model != MaterialSpec::Model::corotational ||
                         scene.material.corotation == MaterialSpec::Corotation::consistent;
  const std::unique_ptr<LinearSolver> solver = linear_solver(scene.integrator, model.num_free(), symmetric);
  const StaticOptions options = static_options(scene.integrator);

  StaticResult r;
  std::string failure;
  std::unique_ptr<MechanicalSystem> system;
  LoadPath path(problem);
  if (linear && !moving) {
    r = solve_linear_static(model, f, *solver);
  } else {
    system = std::make_unique<MechanicalSystem>(problem.model, mechanical_options(scene), f);
    system->set_time(t_static);
    StaticOptions stepped = options;
    stepped.observer = [&path](const LoadStep& step, const Eigen::VectorXd& u) { path.add(step, u); };
    try {
      r = solve_static(*system, *solver, stepped);
    } catch (const StaticSolveError& e) {
      r = e.result();  // the equilibrium reached: written like a finished one
      failure = e.what();
    }
  }

  OutputFolder out(out_dir, problem);
  const double lambda = r.load_factor;
  Eigen::VectorXd u = expand_from_free(model, r.u);
  if (moving) u += lambda * (system->full_displacement(t_static, r.u) - u);  // the clamps where the solve left them
  // The stresses and reactions evaluate the material element by element.
  const bool solved_with_system = system != nullptr;
  if (!system) {
    system = std::make_unique<MechanicalSystem>(problem.model, mechanical_options(scene), f);
    system->set_time(t_static);
  }
  EnergyRow energy;
  // Elastic energy (1/2 u.K u = 1/2 u.f at a linear equilibrium); the
  // potential of gravity is -lambda f_g.u (relative to the rest shape), the
  // work of the face loads lambda f_l.u.
  energy.elastic = solved_with_system ? system->elastic_energy(r.u) : 0.5 * r.u.dot(f);
  if (problem.gravity_force.size())
    energy.gravity = 0.0 - lambda * scene.gravity_scale.value(t_static) * problem.gravity_force.dot(u);
  for (std::size_t k = 0; k < problem.load_forces.size(); ++k)
    energy.external_work += lambda * scene.loads[k].scale.value(t_static) * problem.load_forces[k].dot(u);
  out.record(0.0, u, Eigen::VectorXd::Zero(u.size()), energy, MechanicalSystem::Momentum{},
             [&] { return ReactionOutput(problem, *system).at_rest(t_static, u, lambda); }, *system);
  out.flush();
  if (!linear) path.write(out_dir);

  nlohmann::json counters = zero_counters();
  counters["steps"] = r.load_steps;
  counters["newton_iterations"] = r.newton_iterations;
  counters["linear_setups"] = r.linear_setups;
  counters["step_cuts"] = r.load_step_cuts;
  nlohmann::json settings = {{"degree", model.degree()},
                             {"material", material_model_name(scene.material.model)},
                             {"linear_solver", linear_solver_key(*solver)},
                             {"linear_solver_choice", linear_solver_choice(scene.integrator)}};
  double seconds_assembly = r.seconds_assembly, seconds_rotations = 0;
  if (solved_with_system) {
    const MechanicalCounters& mc = system->counters();
    counters["residual_evaluations"] = mc.force_evaluations;
    counters["jacobian_evaluations"] = mc.tangent_evaluations;
    counters["rotation_updates"] = mc.rotation_updates;
    counters["svd_fallbacks"] = mc.svd_fallbacks;
    counters["singular_rotations"] = mc.singular_rotations;
    seconds_assembly = mc.seconds_assembly;
    seconds_rotations = mc.seconds_forces;
    if (scene.material.model == MaterialSpec::Model::corotational)
      settings["corotation"] = scene.material.corotation == MaterialSpec::Corotation::paper ? "paper" : "consistent";
    settings["tangent"] = tangent_name(scene.integrator.tangent);
    settings["inversion_threshold"] = scene.material.inversion_threshold;
    settings["load_steps"] = options.load_steps;
    settings["max_load_step_cuts"] = options.max_cuts;
    settings["tol"] = options.newton.tol;
    settings["max_newton_iterations"] = options.newton.max_iterations;
  }
  nlohmann::json stats = {
      {"method", "static"},
      {"threads", max_threads()},
      {"settings", settings},
      {"mesh", mesh_stats(model)},
      {"counters", counters},
      {"linear_solver", linear_solver_stats(*solver)},
      {"seconds",
       {{"setup", problem.seconds_setup},
        {"assembly", seconds_assembly},
        {"rotations", seconds_rotations},
        {"factorization", r.seconds_factorization},
        {"solve", r.seconds_solve},
        {"output", out.seconds()},
        {"total", problem.seconds_setup + total.seconds()}}},
      {"load_factor", lambda},
      {"residual_norm", r.residual_norm},
      {"relative_residual", r.relative_residual},
      {"completed", failure.empty()}};
  if (!failure.empty()) stats["error"] = failure;
  out.write_stats(stats);
  warn_about_accuracy(*solver, std::cerr);
  if (!failure.empty()) throw std::runtime_error(failure + "; output so far in " + out_dir);
  std::cout << "static: " << model.num_free() << " dofs, " << model.pattern.nonzeros() << " nonzeros, ";
  if (!linear)
    std::cout << r.load_steps << " load steps (" << r.load_step_cuts << " cuts), " << r.newton_iterations
              << " Newton iterations, ";
  std::cout << "residual " << r.residual_norm << " (relative " << r.relative_residual << "), "
            << problem.seconds_setup + total.seconds() << " s -> " << out_dir << "\n";
}

}  // namespace bbfem::cli
