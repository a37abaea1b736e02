#include "run_dynamic.hpp"

#include <bbfem/io/atomic_file.hpp>
#include "divergence_check.hpp"
#include "integrator_setup.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include "outputs.hpp"
#include "stats.hpp"
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

namespace bbfem::cli {

namespace {

/// Prints a progress line at most every 2 s (and only for runs that last
/// longer than that), overwriting itself on a terminal.
class Progress {
 public:
  void update(double t, double end, long steps) {
    const double now = clock_.seconds();
    if (now - last_ < 2.0) return;
    last_ = now;
    const double done = t / end;
    std::fprintf(stderr, "bbfem: t = %.4g of %.4g (%3.0f%%), %ld steps, %.1f s, about %.0f s left\n", t, end,
                 100 * done, steps, now, done > 0 ? now * (1 - done) / done : 0.0);
    printed_ = true;
  }

 private:
  Timer clock_;
  double last_ = 0;
  bool printed_ = false;
};

/// The energies at (u, v): gravity and face loads are constant in time, so
/// their potential and work are exact dot products with u; the dissipated
/// energy is the stepper's own integral over its steps.
EnergyRow energies(double t, const Problem& p, const MechanicalSystem& system, const TimeIntegrator& integrator,
                   const Eigen::VectorXd& u_free, const Eigen::VectorXd& v_free, const Eigen::VectorXd& u_full) {
  EnergyRow e;
  e.t = t;
  e.kinetic = system.kinetic_energy(v_free);
  e.elastic = system.elastic_energy(u_free);
  if (p.gravity_force.size()) e.gravity = 0.0 - p.gravity_force.dot(u_full);  // 0, not -0, at rest
  if (p.traction_force.size()) e.external_work = p.traction_force.dot(u_full);
  e.dissipated = integrator.dissipated();
  return e;
}

}  // namespace

void run_dynamic(const Problem& problem, const std::string& out_dir) {
  Timer total;
  const Scene& scene = problem.scene;
  const Model& model = *problem.model;
  MechanicalSystem system(problem.model, mechanical_options(scene), external_load(problem));
  const IntegratorOptions options = integrator_options(scene.integrator);
  std::unique_ptr<TimeIntegrator> stepper;
  try {
    stepper = make_integrator(options, system,
                              linear_solver(scene.integrator, system.size(), system.symmetric_tangent()));
  } catch (const InputError& e) {
    // Settings only the integrator can check (a table name): name the file.
    throw InputError(scene.source + ": " + e.what(), scene.source);
  }

  State state{0.0, problem.u0, problem.v0};
  const Eigen::VectorXd& u = state.u;
  const Eigen::VectorXd& v = state.v;
  OutputFolder out(out_dir, problem);
  std::string solver_rows = "t,steps,newton_iterations,last_step,svd_fallbacks,inverted,step_cuts,order\n";
  DivergenceCheck divergence(model, !system.has_damping());
  // Records the output time t, then checks the state for divergence (after
  // t = 0): the row of a diverged state is kept, whole, to show it.
  auto record = [&](double t) {
    const Eigen::VectorXd u_full = expand_from_free(model, u), v_full = expand_from_free(model, v);
    const EnergyRow energy = energies(t, problem, system, *stepper, u, v, u_full);
    out.record(t, u_full, v_full, energy, system.momentum(u, v));
    const IntegratorSummary st = stepper->summary();
    const MechanicalCounters& mc = system.counters();
    const std::vector<double> det = system.det_F(u);
    const long inverted = std::count_if(det.begin(), det.end(), [](double d) { return d <= 0; });
    char row[200];
    std::snprintf(row, sizeof row, "%.17g,%ld,%ld,%.17g,%d,%ld,%ld,%d\n", t, st.steps, st.newton_iterations,
                  st.last_step, mc.last_svd_fallbacks, inverted, st.step_cuts, st.last_order);
    solver_rows += row;
    if (t == 0) divergence.start(energy);
    else divergence.check(u_full, v_full, energy);
  };
  record(0.0);

  Progress progress;
  const double end = scene.time.end;
  std::string failure;
  try {
    for (double t_out : output_times(0.0, scene.time.end, scene.time.output_every)) {
      stepper->step_to(state, t_out);
      record(t_out);
      out.flush();
      progress.update(t_out, end, stepper->summary().steps);
    }
  } catch (const std::exception& e) {
    failure = e.what();  // keep what was computed, then report
  }
  out.flush();
  write_file_atomically(out_dir + "/solver.csv", solver_rows);

  const MechanicalCounters& mc = system.counters();
  const IntegratorSummary st = stepper->summary();
  nlohmann::json counters = zero_counters();
  counters["steps"] = st.steps;
  counters["residual_evaluations"] = mc.force_evaluations;
  counters["newton_iterations"] = st.newton_iterations;
  counters["jacobian_evaluations"] = st.jacobian_evaluations;
  counters["linear_setups"] = st.linear_setups;
  counters["error_test_failures"] = st.error_test_failures;
  counters["convergence_failures"] = st.convergence_failures;
  counters["rotation_updates"] = mc.rotation_updates;
  counters["svd_fallbacks"] = mc.svd_fallbacks;
  counters["step_cuts"] = st.step_cuts;
  counters["singular_rotations"] = mc.singular_rotations;
  counters["fallback_steps"] = st.fallback_steps;
  // After the counters: its force evaluation is not the run's.
  double residual_norm = std::numeric_limits<double>::quiet_NaN();  // null in stats.json
  try {
    residual_norm = stepper->residual_norm();
  } catch (const std::exception&) {  // a state the forces cannot be evaluated at: no residual
  }
  nlohmann::json settings = integrator_settings(options, *stepper);
  settings["linear_solver_choice"] = linear_solver_choice(scene.integrator);
  settings["degree"] = model.degree();
  settings["material"] = scene.material.model == MaterialSpec::Model::linear ? "linear" : "corotational";
  const char* tangents[] = {"warped", "exact", "projected"};
  settings["tangent"] = tangents[static_cast<int>(scene.integrator.tangent)];
  if (scene.material.model == MaterialSpec::Model::corotational)
    settings["corotation"] = scene.material.corotation == MaterialSpec::Corotation::paper ? "paper" : "consistent";
  settings["inversion_threshold"] = scene.material.inversion_threshold;
  nlohmann::json stats = {
      {"method", stepper->method()},
      {"threads", max_threads()},
      {"settings", settings},
      {"mesh", mesh_stats(model)},
      {"counters", counters},
      {"newton_iterations_per_step", st.steps ? double(st.newton_iterations) / st.steps : 0.0},
      {"last_step", st.last_step},
      {"last_order", st.last_order},
      {"linear_solver", stepper->linear_solver() ? linear_solver_stats(*stepper->linear_solver())
                                                 : nlohmann::json{{"name", "SUNLinSol_KLU (2n x 2n)"}}},
      {"seconds",
       {{"setup", problem.seconds_setup},
        {"assembly", mc.seconds_assembly},
        {"rotations", mc.seconds_forces},
        {"factorization", st.seconds_factorization},
        {"solve", st.seconds_solve},
        {"output", out.seconds()},
        {"total", problem.seconds_setup + total.seconds()}}},
      {"end_time", state.t},
      {"residual_norm", residual_norm},
      {"completed", failure.empty()}};
  if (!failure.empty()) stats["error"] = failure;
  out.write_stats(stats);
  if (stepper->linear_solver()) warn_about_accuracy(*stepper->linear_solver(), std::cerr);
  if (!failure.empty()) {
    std::ostringstream s;
    s << stepper->method() << ": " << failure << " at t = " << state.t << " after " << st.steps
      << " steps (" << st.newton_iterations << " Newton iterations, " << st.convergence_failures
      << " convergence failures, " << st.error_test_failures << " error-test failures); output so far in "
      << out_dir;
    throw std::runtime_error(s.str());
  }
  std::cout << stepper->method() << ": " << st.steps << " steps, " << st.newton_iterations
            << " Newton iterations, " << mc.force_evaluations << " force evaluations, " << mc.svd_fallbacks
            << " SVD fallbacks, " << problem.seconds_setup + total.seconds() << " s -> " << out_dir << "\n";
}

}  // namespace bbfem::cli
