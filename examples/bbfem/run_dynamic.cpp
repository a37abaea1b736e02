#include "run_dynamic.hpp"

#include "atomic_file.hpp"
#include "implicit_euler.hpp"
#include "mechanical_system.hpp"
#include "outputs.hpp"
#include "stats.hpp"
#include "timer.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace bbfem::cli {

namespace {

MechanicalOptions mechanical_options(const Scene& s) {
  MechanicalOptions o;
  o.model = s.material.model;
  o.corotation.inversion_threshold = s.material.inversion_threshold;
  o.corotation.exact_tangent = s.integrator.tangent == IntegratorSpec::Tangent::exact;
  o.damping_mass = s.damping_mass;
  o.damping_stiffness = s.damping_stiffness;
  return o;
}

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

EnergyRow energies(double t, const Problem& p, const MechanicalSystem& system, const Eigen::VectorXd& u_free,
                   const Eigen::VectorXd& v_free, const Eigen::VectorXd& u_full) {
  EnergyRow e;
  e.t = t;
  e.kinetic = system.kinetic_energy(v_free);
  e.elastic = system.elastic_energy(u_free);
  if (p.gravity_force.size()) e.gravity = -p.gravity_force.dot(u_full);
  return e;
}

}  // namespace

void run_dynamic(const Problem& problem, const std::string& out_dir) {
  Timer total;
  const Scene& scene = problem.scene;
  const Model& model = problem.model;
  MechanicalSystem system(model, mechanical_options(scene), external_load(problem));
  auto solver = make_klu_solver();

  ImplicitEulerOptions options;
  options.dt = scene.integrator.dt;
  options.full_newton = scene.integrator.newton == IntegratorSpec::Newton::full;
  options.tol = scene.integrator.tol;
  options.max_iterations = scene.integrator.max_newton_iterations;
  ImplicitEuler stepper(system, *solver, options);

  Eigen::VectorXd u = problem.u0, v = problem.v0;
  OutputFolder out(out_dir, problem);
  std::string step_rows = "step,t,newton_iterations,svd_fallbacks,inverted\n";
  auto record = [&](double t) {
    const Eigen::VectorXd u_full = expand_from_free(model, u), v_full = expand_from_free(model, v);
    out.record(t, u_full, v_full, energies(t, problem, system, u, v, u_full));
  };
  record(0.0);

  Progress progress;
  const double end = scene.time.end, every = scene.time.output_every, h = options.dt;
  // Outputs at k * every; a step lands on an output time when it is within
  // a thousandth of a step of it (so dt need not divide output_every).
  double t = 0, next_output = every;
  long step = 0;
  std::string failure;
  try {
    while (t < end - 1e-3 * h) {
      stepper.step(u, v);
      ++step;
      t = step * h;
      const auto& c = system.counters();
      char row[128];
      std::snprintf(row, sizeof row, "%ld,%.17g,%d,%d,%d\n", step, t, stepper.stats().iterations_per_step.back(),
                    c.last_svd_fallbacks, c.last_inverted);
      step_rows += row;
      if (t >= next_output - 1e-3 * h) {
        record(t);
        while (next_output <= t + 1e-3 * h) next_output += every;
        out.flush();
      }
      progress.update(t, end, step);
    }
  } catch (const std::exception& e) {
    failure = e.what();  // keep what was computed, then report
  }
  out.flush();

  const MechanicalCounters& mc = system.counters();
  const ImplicitEulerStats& is = stepper.stats();
  nlohmann::json counters = zero_counters();
  counters["steps"] = is.steps;
  counters["residual_evaluations"] = mc.force_evaluations;
  counters["newton_iterations"] = is.newton_iterations;
  counters["jacobian_evaluations"] = mc.tangent_evaluations;
  counters["linear_setups"] = is.linear_setups;
  counters["convergence_failures"] = is.convergence_failures;
  counters["rotation_updates"] = mc.rotation_updates;
  counters["svd_fallbacks"] = mc.svd_fallbacks;
  counters["tangent_fallbacks"] = mc.tangent_fallbacks;
  int max_iterations = 0;
  for (int k : is.iterations_per_step) max_iterations = std::max(max_iterations, k);
  nlohmann::json stats = {
      {"method", "implicit-euler"},
      {"settings",
       {{"degree", model.degree()},
        {"material", scene.material.model == MaterialSpec::Model::linear ? "linear" : "corotational"},
        {"dt", options.dt},
        {"newton", options.full_newton ? "full" : "linearized"},
        {"tol", options.tol},
        {"tangent", scene.integrator.tangent == IntegratorSpec::Tangent::exact ? "exact" : "warped"}}},
      {"mesh", mesh_stats(model)},
      {"counters", counters},
      {"newton_iterations_per_step",
       {{"mean", is.steps ? double(is.newton_iterations) / is.steps : 0.0}, {"max", max_iterations}}},
      {"linear_solver", linear_solver_stats(*solver)},
      {"seconds",
       {{"setup", problem.seconds_setup},
        {"assembly", mc.seconds_assembly},
        {"rotations", mc.seconds_forces},
        {"factorization", is.seconds_factorization},
        {"solve", is.seconds_solve},
        {"output", out.seconds()},
        {"total", problem.seconds_setup + total.seconds()}}},
      {"end_time", t},
      {"completed", failure.empty()}};
  if (!failure.empty()) stats["error"] = failure;
  out.write_stats(stats);
  write_file_atomically(out_dir + "/steps.csv", step_rows);
  if (!failure.empty()) {
    std::ostringstream s;
    s << failure << " at t = " << t << " after " << is.steps << " steps (" << is.newton_iterations
      << " Newton iterations, " << is.convergence_failures << " convergence failures); output so far in "
      << out_dir;
    throw std::runtime_error(s.str());
  }
  std::cout << "implicit-euler: " << is.steps << " steps, " << is.newton_iterations << " Newton iterations, "
            << mc.svd_fallbacks << " SVD fallbacks, " << problem.seconds_setup + total.seconds() << " s -> "
            << out_dir << "\n";
}

}  // namespace bbfem::cli
