#include "compare.hpp"

#include <bbfem/io/atomic_file.hpp>
#include "run_dynamic.hpp"
#include "integrator_setup.hpp"
#include "svg_plot.hpp"
#include <bbfem/util/timer.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

namespace bbfem::cli {

namespace {

struct Trajectory {
  std::vector<Eigen::VectorXd> u;  // at every output time after t = 0
  double seconds = 0;
  IntegratorSummary status;
  std::string error;  // empty when the run completed
};

Trajectory simulate(const Problem& problem, const IntegratorSpec& spec) {
  Trajectory out;
  Timer timer;
  try {
    MechanicalSystem system(problem.model, mechanical_options(problem.scene), external_load(problem));
    std::unique_ptr<TimeIntegrator> integrator = make_integrator(integrator_options(spec), system,
                                                                linear_solver(spec, system.size(), system.symmetric_tangent()));
    State state{0.0, problem.u0, problem.v0};
    const TimeSpec& time = problem.scene.time;
    for (double t : output_times(0.0, time.end, time.output_every)) {
      integrator->step_to(state, t);
      out.u.push_back(state.u);
    }
    out.status = integrator->summary();
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  out.seconds = timer.seconds();
  return out;
}

/// max over output times of ||u - u_ref|| / max over times of ||u_ref||.
double error_against(const Trajectory& run, const Trajectory& reference) {
  if (!run.error.empty()) return std::numeric_limits<double>::quiet_NaN();
  double scale = 0, err = 0;
  for (std::size_t k = 0; k < reference.u.size(); ++k) {
    scale = std::max(scale, reference.u[k].norm());
    err = std::max(err, (run.u[k] - reference.u[k]).norm());
  }
  return scale > 0 ? err / scale : err;
}

struct Case {
  std::string method, parameter;
  IntegratorSpec spec;
};

}  // namespace

void run_compare(const Problem& problem, const std::string& out_dir) {
  const Scene& scene = problem.scene;
  const IntegratorSpec& base = scene.integrator;
  const double every = scene.time.output_every;
  // atol (and atol_velocity when the scene gives one; otherwise its default
  // rule follows atol) follow rtol in the scene's proportion.
  const double atol_per_rtol = base.atol / base.rtol;
  const double atol_velocity_per_rtol = base.atol_velocity / base.rtol;

  IntegratorSpec reference_spec;
  reference_spec.method = IntegratorSpec::Method::arkode;
  reference_spec.tangent = base.tangent;
  reference_spec.rtol = 1e-10;
  reference_spec.atol = 1e-10 * atol_per_rtol;
  reference_spec.atol_velocity = 1e-10 * atol_velocity_per_rtol;
  reference_spec.max_step = base.max_step;

  std::vector<Case> cases;
  const double dt0 = base.method == IntegratorSpec::Method::implicit_euler ? base.dt : every / 2;
  for (int k = 0; k < 4; ++k) {
    IntegratorSpec s = base;
    s.method = IntegratorSpec::Method::implicit_euler;
    s.newton = IntegratorSpec::Newton::full;
    s.dt = dt0 / std::pow(2.0, k);
    char p[32];
    std::snprintf(p, sizeof p, "dt=%.3g", s.dt);
    cases.push_back({"implicit-euler", p, s});
  }
  for (auto method : {IntegratorSpec::Method::ida, IntegratorSpec::Method::arkode})
    for (int k = 3; k <= 7; ++k) {
      IntegratorSpec s = base;
      s.method = method;
      s.rtol = std::pow(10.0, -k);
      s.atol = s.rtol * atol_per_rtol;
      s.atol_velocity = s.rtol * atol_velocity_per_rtol;
      char p[32];
      std::snprintf(p, sizeof p, "rtol=1e-%d", k);
      cases.push_back({method == IntegratorSpec::Method::ida ? "ida" : "arkode", p, s});
    }

  std::fprintf(stderr, "bbfem compare: reference run (arkode, rtol 1e-10)\n");
  const Trajectory reference = simulate(problem, reference_spec);
  if (!reference.error.empty()) throw std::runtime_error("compare: the reference run failed: " + reference.error);

  std::string csv = "method,parameter,error,seconds,steps,newton_iterations,status\n";
  std::vector<PlotSeries> series;
  std::printf("%-15s %-12s %12s %10s %8s %8s\n", "method", "parameter", "error", "seconds", "steps", "newton");
  for (const Case& c : cases) {
    std::fprintf(stderr, "bbfem compare: %s %s\n", c.method.c_str(), c.parameter.c_str());
    const Trajectory run = simulate(problem, c.spec);
    const double err = error_against(run, reference);
    std::printf("%-15s %-12s %12.3e %10.3f %8ld %8ld%s\n", c.method.c_str(), c.parameter.c_str(), err, run.seconds,
                run.status.steps, run.status.newton_iterations, run.error.empty() ? "" : "  (failed)");
    char row[256];
    std::snprintf(row, sizeof row, "%s,%s,%.6e,%.6f,%ld,%ld,%s\n", c.method.c_str(), c.parameter.c_str(), err,
                  run.seconds, run.status.steps, run.status.newton_iterations, run.error.empty() ? "ok" : "failed");
    csv += row;
    if (series.empty() || series.back().label != c.method) series.push_back({c.method, {}, {}});
    if (run.error.empty()) {
      series.back().x.push_back(run.seconds);
      series.back().y.push_back(err);
    }
  }
  std::filesystem::create_directories(out_dir);
  write_file_atomically(out_dir + "/work_precision.csv", csv);
  write_file_atomically(out_dir + "/work_precision.svg",
                        loglog_svg(series, "work-precision: " + scene.source, "run time [s]",
                                   "max relative error against ARKODE rtol 1e-10"));
  std::printf("reference: %.3f s, %ld steps -> %s/work_precision.csv, work_precision.svg\n", reference.seconds,
              reference.status.steps, out_dir.c_str());
}

}  // namespace bbfem::cli
