#include "run_dynamic.hpp"

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/io/checkpoint.hpp>
#include "divergence_check.hpp"
#include "integrator_setup.hpp"
#include "load_work.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/fixed_step.hpp>
#include "outputs.hpp"
#include "reaction_output.hpp"
#include "stats.hpp"
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <filesystem>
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

/// The energies at (u, v), the system at time t: constant gravity and face
/// loads have a potential and work that are exact dot products with u; a
/// load s(t) F adds its s' part from `work` (load_work.hpp); the dissipated
/// energy is the stepper's own integral over its steps. Kinetic and elastic
/// energy include the moving clamps (whose supports' work is not booked).
EnergyRow energies(double t, const Problem& p, const MechanicalSystem& system, const TimeIntegrator& integrator,
                   double dissipated_before, const Eigen::VectorXd& u_free, const Eigen::VectorXd& v_free,
                   const Eigen::VectorXd& u_full, const LoadWork& work) {
  EnergyRow e;
  e.t = t;
  e.kinetic = system.kinetic_energy(v_free);
  e.elastic = system.elastic_energy(u_free);
  if (p.gravity_force.size()) e.gravity = 0.0 - p.scene.gravity_scale.value(t) * p.gravity_force.dot(u_full);  // 0, not -0, at rest
  const bool unit_scales = std::all_of(p.scene.loads.begin(), p.scene.loads.end(), [](const LoadSpec& l) {
    return l.scale.is_constant() && l.scale.points().front()[1] == 1;
  });
  if (p.traction_force.size() && unit_scales) e.external_work = p.traction_force.dot(u_full);
  else
    for (std::size_t k = 0; k < p.load_forces.size(); ++k)
      e.external_work += p.scene.loads[k].scale.value(t) * p.load_forces[k].dot(u_full);
  e.external_work -= work.correction();
  e.dissipated = dissipated_before + integrator.dissipated();
  return e;
}

/// a + b, entry by entry over b's numeric entries (a's others kept).
nlohmann::json add_numbers(nlohmann::json a, const nlohmann::json& b) {
  for (auto it = b.begin(); it != b.end(); ++it)
    if (it->is_number() && a.contains(it.key()) && a[it.key()].is_number()) {
      if (it->is_number_integer() && a[it.key()].is_number_integer())
        a[it.key()] = a[it.key()].get<long long>() + it->get<long long>();
      else
        a[it.key()] = a[it.key()].get<double>() + it->get<double>();
    }
  return a;
}

}  // namespace

int run_dynamic(const Problem& problem, const std::string& out_dir, const RunControl& control) {
  install_interrupt_handlers();  // (again: a library caller's run stops cleanly too)
  Timer total;
  double seconds_checkpoints = 0;
  const Scene& scene = problem.scene;
  const Model& model = *problem.model;
  MechanicalSystem system(problem.model, mechanical_options(scene), timed_loads(problem));
  const IntegratorOptions options = integrator_options(scene.integrator);
  std::unique_ptr<TimeIntegrator> stepper;
  try {
    stepper = make_integrator(options, system,
                              linear_solver(scene.integrator, system.size(), system.symmetric_tangent()));
  } catch (const InputError& e) {
    // Settings only the integrator can check (a table name): name the file.
    throw InputError(scene.source + ": " + e.what(), scene.source);
  }

  // A checkpoint belongs to the scene (its JSON without `output`) and the mesh.
  const std::uint64_t scene_fp = fnv1a64(scene.canonical.data(), scene.canonical.size());
  const std::uint64_t mesh_fp = mesh_fingerprint(model.mesh);
  Checkpoint resumed;
  std::string resumed_path;
  if (control.resume) {
    // Chosen before anything in the folder changes: none valid, nothing cut.
    const auto accept = [&](const Checkpoint& c) -> std::string {
      if (c.u.size() != model.num_free()) return "its state has another size";
      const auto m = c.texts.find("method");
      if (m == c.texts.end() || m->second != stepper->method())
        return "it was written by another integrator (" + (m == c.texts.end() ? std::string("none") : m->second) +
               ")";
      return OutputFolder::check_resumable(out_dir, c, true);
    };
    resumed = newest_valid_checkpoint(out_dir, scene_fp, mesh_fp, accept, std::cerr, resumed_path);
  }
  const bool resuming = control.resume;

  State state{0.0, problem.u0, problem.v0};
  if (resuming) {
    state = State{resumed.t, resumed.u, resumed.v};
    stepper->restore_private_state(resumed.private_state);  // continue, not start afresh
    // A fixed-step scheme's step times as the uninterrupted run's, bit for bit.
    if (auto* clocked = dynamic_cast<FixedStepIntegrator*>(stepper.get());
        clocked && resumed.reals.count("clock.start") && resumed.integers.count("clock.steps"))
      clocked->restore_clock(resumed.reals.at("clock.start"), static_cast<long>(resumed.integers.at("clock.steps")));
  }
  const Eigen::VectorXd& u = state.u;
  const Eigen::VectorXd& v = state.v;
  OutputFolder out(out_dir, problem, true, resuming ? &resumed : nullptr);
  if (!resuming) remove_checkpoints(out_dir);  // a former run's: they do not match these files
  // What the sessions before this one counted (zero for a fresh run).
  nlohmann::json counters_before = nlohmann::json::object(), seconds_before = nlohmann::json::object();
  for (const auto& [k, x] : resumed.integers)
    if (k.rfind("counters.", 0) == 0) counters_before[k.substr(9)] = x;
  for (const auto& [k, x] : resumed.reals)
    if (k.rfind("seconds.", 0) == 0) seconds_before[k.substr(8)] = x;
  const auto real_or = [&](const char* key, double fallback) {
    const auto it = resumed.reals.find(key);
    return it == resumed.reals.end() ? fallback : it->second;
  };
  const auto integer_or = [&](const char* key, long long fallback) {
    const auto it = resumed.integers.find(key);
    return it == resumed.integers.end() ? fallback : it->second;
  };
  const double dissipated_before = real_or("dissipated", 0.0);
  const long long sessions = integer_or("sessions", 0) + 1;
  const auto before = [&](const char* counter) -> long {
    return counters_before.contains(counter) ? counters_before[counter].get<long>() : 0;
  };
  // The energy bound holds where the energy is conserved: no damping, and
  // no moving clamp (its support does work that energy.csv does not book).
  DivergenceCheck divergence(model, !system.has_damping() && !system.has_motion());
  LoadWork load_work(problem);
  if (resuming) load_work.restore(resumed.reals);
  ReactionOutput reaction_output(problem, system);
  if (resuming) divergence.restore(real_or("divergence.total0", 0.0), real_or("divergence.reference", 0.0));
  // Records the output time t, then checks the state for divergence (after
  // t = 0): the row of a diverged state is kept, whole, to show it.
  auto record = [&](double t) {
    // Full vectors: the moving clamps at their prescribed place and velocity.
    system.set_time(t, Side::before);
    const Eigen::VectorXd u_full = system.full_displacement(t, u),
                          v_full = system.full_velocity(t, v, Side::before);
    load_work.sample(t, u_full, v_full);
    const EnergyRow energy = energies(t, problem, system, *stepper, dissipated_before, u, v, u_full, load_work);
    out.record(t, u_full, v_full, energy, system.momentum(u, v),
               [&] { return reaction_output.dynamic(t, u_full, v_full); }, system);
    const IntegratorSummary st = stepper->summary();
    const MechanicalCounters& mc = system.counters();
    const std::vector<double> det = system.det_F(u);
    const long inverted = std::count_if(det.begin(), det.end(), [](double d) { return d <= 0; });
    char row[200];
    std::snprintf(row, sizeof row, "%.17g,%ld,%ld,%.17g,%d,%ld,%ld,%d\n", t, before("steps") + st.steps,
                  before("newton_iterations") + st.newton_iterations, st.last_step, mc.last_svd_fallbacks, inverted,
                  before("step_cuts") + st.step_cuts, st.last_order);
    out.record_solver_row(row);
    if (t == 0) divergence.start(energy);
    else divergence.check(u_full, v_full, energy);
  };
  if (!resuming) record(0.0);

  // This session's counters (the whole run's: add counters_before).
  const auto counters_now = [&]() {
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
    return counters;
  };
  const auto seconds_now = [&]() {
    const MechanicalCounters& mc = system.counters();
    const IntegratorSummary st = stepper->summary();
    return nlohmann::json{{"setup", problem.seconds_setup},
                          {"assembly", mc.seconds_assembly},
                          {"rotations", mc.seconds_forces},
                          {"factorization", st.seconds_factorization},
                          {"solve", st.seconds_solve},
                          {"output", out.seconds()},
                          {"total", problem.seconds_setup + total.seconds()}};
  };
  nlohmann::json settings = integrator_settings(options, *stepper);
  settings["linear_solver_choice"] = linear_solver_choice(scene.integrator);
  settings["degree"] = model.degree();
  settings["material"] = material_model_name(scene.material.model);
  const char* tangents[] = {"warped", "exact", "projected"};
  settings["tangent"] = tangents[static_cast<int>(scene.integrator.tangent)];
  if (scene.material.model == MaterialSpec::Model::corotational)
    settings["corotation"] = scene.material.corotation == MaterialSpec::Corotation::paper ? "paper" : "consistent";
  settings["inversion_threshold"] = scene.material.inversion_threshold;

  // Checkpoints: at the first output time at or after each multiple of T.
  const double every = control.checkpoint_every > 0 ? control.checkpoint_every : real_or("checkpoint_every", 0.0);
  const auto next_multiple = [every](double t) { return (std::floor(t / every + 1e-9) + 1) * every; };
  double next_checkpoint = every > 0 ? next_multiple(state.t) : 0;
  long long checkpoint_number = integer_or("checkpoint_number", 0);
  std::string last_checkpoint;
  const auto write_checkpoint_now = [&](std::size_t next_output) {
    Timer timer;
    out.sync();  // the sizes the checkpoint records are on disk first
    Checkpoint c;
    c.scene_fingerprint = scene_fp;
    c.mesh_fingerprint = mesh_fp;
    c.t = state.t;
    c.u = state.u;
    c.v = state.v;
    c.private_state = stepper->private_state();
    c.integers["next_output"] = static_cast<long long>(next_output);
    c.integers["checkpoint_number"] = ++checkpoint_number;
    c.integers["sessions"] = sessions;
    const nlohmann::json counters = add_numbers(counters_now(), counters_before);
    for (auto it = counters.begin(); it != counters.end(); ++it) c.integers["counters." + it.key()] = it->get<long long>();
    const nlohmann::json seconds = add_numbers(seconds_now(), seconds_before);
    for (auto it = seconds.begin(); it != seconds.end(); ++it) c.reals["seconds." + it.key()] = it->get<double>();
    c.reals["dissipated"] = dissipated_before + stepper->dissipated();
    c.reals["checkpoint_every"] = every;
    c.reals["divergence.total0"] = divergence.total0();
    c.reals["divergence.reference"] = divergence.reference();
    load_work.save(c.reals);
    if (const auto* clocked = dynamic_cast<const FixedStepIntegrator*>(stepper.get())) {
      c.reals["clock.start"] = clocked->clock_start();
      c.integers["clock.steps"] = clocked->clock_steps();
    }
    c.texts["method"] = stepper->method();
    c.texts["settings"] = settings.dump();
    out.save(c);
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(out_dir) / "checkpoints", ec);
    last_checkpoint = checkpoint_path(out_dir, checkpoint_number);
    write_checkpoint(last_checkpoint, c);
    prune_checkpoints(out_dir);
    seconds_checkpoints += timer.seconds();
  };

  Progress progress;
  const double end = scene.time.end;
  const std::vector<double> times = output_times(0.0, scene.time.end, scene.time.output_every);
  const FixedStepIntegrator* fixed = dynamic_cast<const FixedStepIntegrator*>(stepper.get());
  std::size_t next = resuming ? static_cast<std::size_t>(integer_or("next_output", 0)) : 0;
  std::string failure;
  int interrupted = 0;
  try {
    for (; next < times.size(); ) {
      const double t_out = times[next];
      if (fixed) {
        // Step by step, so that a signal stops the run after its current
        // step: a fixed-step scheme's steps do not depend on the times it is
        // asked for (fixed_step.hpp), so this is bitwise the one call.
        while (interrupt_signal() == 0 && state.t < t_out - 0.5 * fixed->dt())
          stepper->step_to(state, state.t + 0.5 * fixed->dt());
        if (interrupt_signal() != 0 && state.t < t_out - 1e-3 * fixed->dt()) {
          interrupted = interrupt_signal();
          write_checkpoint_now(next);  // between output times: a resume steps on to times[next]
          break;
        }
      }
      stepper->step_to(state, t_out);
      record(t_out);
      out.flush();
      ++next;
      progress.update(t_out, end, before("steps") + stepper->summary().steps);
      const bool due = every > 0 && t_out >= next_checkpoint - 1e-9 * every;
      if (due) next_checkpoint = next_multiple(t_out);
      if (next < times.size() && (interrupted = interrupt_signal()) != 0) {
        write_checkpoint_now(next);
        break;
      }
      if (due) write_checkpoint_now(next);
    }
  } catch (const std::exception& e) {
    failure = e.what();  // keep what was computed, then report
  }
  out.flush();

  const IntegratorSummary st = stepper->summary();
  const nlohmann::json counters = add_numbers(counters_now(), counters_before);
  // After the counters: its force evaluation is not the run's.
  double residual_norm = std::numeric_limits<double>::quiet_NaN();  // null in stats.json
  try {
    residual_norm = stepper->residual_norm();
  } catch (const std::exception&) {  // a state the forces cannot be evaluated at: no residual
  }
  nlohmann::json stats = {
      {"method", stepper->method()},
      {"threads", max_threads()},
      {"settings", settings},
      {"mesh", mesh_stats(model)},
      {"counters", counters},
      {"newton_iterations_per_step", counters["steps"].get<long>()
                                         ? counters["newton_iterations"].get<double>() / counters["steps"].get<long>()
                                         : 0.0},
      {"last_step", st.last_step},
      {"last_order", st.last_order},
      {"linear_solver", stepper->linear_solver() ? linear_solver_stats(*stepper->linear_solver())
                                                 : nlohmann::json{{"name", "SUNLinSol_KLU (2n x 2n)"}}},
      {"seconds", add_numbers(seconds_now(), seconds_before)},
      {"end_time", state.t},
      {"residual_norm", residual_norm},
      {"completed", failure.empty() && interrupted == 0},
      {"sessions", sessions}};
  stats["seconds"]["checkpoints"] = seconds_checkpoints;
  if (!failure.empty()) stats["error"] = failure;
  if (resuming) stats["resumed"] = {{"checkpoint", resumed_path}, {"t", resumed.t}};
  if (interrupted) {
    stats["interrupted"] = signal_name(interrupted);
    stats["checkpoint"] = last_checkpoint;
  }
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
  if (interrupted) {
    std::cerr << "bbfem: interrupted by " << signal_name(interrupted) << " at t = " << state.t << "; checkpoint "
              << last_checkpoint << "; continue with: bbfem run " << scene.source << " --out " << out_dir
              << " --resume\n";
    return kInterruptedStatus;
  }
  std::cout << stepper->method() << ": " << counters["steps"] << " steps, " << counters["newton_iterations"]
            << " Newton iterations, " << counters["residual_evaluations"] << " force evaluations, "
            << counters["svd_fallbacks"]
            << " SVD fallbacks, " << problem.seconds_setup + total.seconds() << " s -> " << out_dir << "\n";
  return 0;
}

}  // namespace bbfem::cli
