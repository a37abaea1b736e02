// `bbfem compare`: error against run time (a work-precision study in the
// sense of Hairer & Wanner, Solving ODEs II, section IV.10: the error each
// run reaches plotted against what it cost).
//
// Every run starts from the same Problem (model, loads, initial state) and
// differs only in its integrator block. The reference is ARKODE with the
// L-stable fourth-order ESDIRK436L2SA table at a tolerance 100x below the
// smallest target error's need (rtol 1e-8 by default), cross-checked by IDA
// at BDF order 5 and the same tolerance; their agreement, in the same error
// measures as the study, is printed and written to work_precision.md, and the
// study stops when it exceeds kTrustedAgreement (a reference that is not
// clearly below the smallest target error cannot rank the methods there).
// The reference is cached (reference_cache.hpp), so a second compare of the
// same scene costs only the sweeps.
//
// Error measures (README, "Error against run time"):
//   err_probe = max_k max_p |u_p(t_k) - u_p,ref(t_k)| / max_k max_p |u_p,ref(t_k)|
//               over the output times t_k > 0 and the probes p;
//   err_final = ||u(T) - u_ref(T)|| / ||u_ref(T)|| over all free DOFs.
// wall_s is the wall time of the step_to calls alone (system, integrator and
// solver set-up, probe evaluation and output excluded), the median of
// `compare.repeats` runs when the first run takes less than a second.
#include "compare.hpp"

#include "integrator_setup.hpp"
#include "reference_cache.hpp"
#include "svg_plot.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

namespace bbfem::cli {

namespace {

using Method = IntegratorSpec::Method;

constexpr double kDefaultReferenceRtol = 1e-8;
constexpr double kTrustedAgreement = 1e-5;  // a tenth of the smallest target error
constexpr const char* kReferenceTable = "ARKODE_ESDIRK436L2SA_6_3_4";
constexpr const char* kLowOrderTable = "ARKODE_ARK324L2SA_DIRK_4_2_3";
const double kTargets[] = {1e-2, 1e-3, 1e-4};
const double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::pair<std::string, Method>> kMethodNames = {{"implicit-euler", Method::implicit_euler},
                                                                  {"generalized-alpha", Method::generalized_alpha},
                                                                  {"ida", Method::ida},
                                                                  {"arkode", Method::arkode}};

std::string method_name(Method m) {
  for (const auto& [name, value] : kMethodNames)
    if (value == m) return name;
  return "?";
}

std::string format(const char* fmt, double x) {
  char s[64];
  std::snprintf(s, sizeof s, fmt, x);
  return s;
}

/// One integration of the problem: the probes at every output time after
/// t = 0, the final state, the counters and the integration's wall time.
struct Run {
  std::string error;  // empty when the run completed
  IntegratorSummary summary;
  long rotation_updates = 0;
  double seconds = 0;
  std::vector<double> probe_u;  // [time][probe][xyz]
  Eigen::VectorXd u_final;
};

Run simulate(const Problem& problem, const IntegratorSpec& spec) {
  Run run;
  MechanicalSystem system(problem.model, mechanical_options(problem.scene), timed_loads(problem));
  std::unique_ptr<TimeIntegrator> integrator;
  try {
    integrator = make_integrator(integrator_options(spec), system,
                                 linear_solver(spec, system.size(), system.symmetric_tangent()));
  } catch (const std::exception& e) {
    run.error = e.what();
    return run;
  }
  State state{0.0, problem.u0, problem.v0};
  const TimeSpec& time = problem.scene.time;
  try {
    for (double t : output_times(0.0, time.end, time.output_every)) {
      Timer timer;
      integrator->step_to(state, t);
      run.seconds += timer.seconds();
      const Eigen::VectorXd u_full = expand_from_free(*problem.model, state.u);
      for (const ProbeLocation& p : problem.probes) {
        const Eigen::Vector3d u = evaluate_field(*problem.model, p, u_full);
        run.probe_u.insert(run.probe_u.end(), u.data(), u.data() + 3);
      }
    }
    run.u_final = state.u;
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  run.summary = integrator->summary();
  run.rotation_updates = system.counters().rotation_updates;
  return run;
}

struct Errors {
  double probe = kNaN, final_state = kNaN;
};

Errors errors_against(const Run& run, const Reference& ref) {
  Errors e;
  if (!run.error.empty() || run.probe_u.size() != ref.probe_u.size()) return e;
  double scale = 0, err = 0;
  for (std::size_t k = 0; k < ref.probe_u.size(); k += 3) {
    const Eigen::Map<const Eigen::Vector3d> r(&ref.probe_u[k]), u(&run.probe_u[k]);
    scale = std::max(scale, r.norm());
    err = std::max(err, (u - r).norm());
  }
  e.probe = scale > 0 ? err / scale : err;
  const double final_scale = ref.u_final.norm();
  e.final_state = (run.u_final - ref.u_final).norm() / (final_scale > 0 ? final_scale : 1.0);
  return e;
}

/// One run of the study: method, what stays fixed along its sweep, what the
/// sweep varies.
struct Case {
  Method method;
  std::string variant, setting;
  IntegratorSpec spec;
};

struct Row {
  const Case* c = nullptr;
  Run run;
  Errors err;
  bool ok() const { return run.error.empty() && std::isfinite(err.probe); }
  std::string label() const { return method_name(c->method) + " " + c->variant + " " + c->setting; }
};

/// The tolerance-driven spec at rtol, atol (and atol_velocity when the
/// scene gives one) in the scene's proportion to rtol.
IntegratorSpec adaptive(const IntegratorSpec& base, Method method, double rtol) {
  IntegratorSpec s = base;
  s.method = method;
  s.rtol = rtol;
  s.atol = rtol * (base.atol / base.rtol);
  s.atol_velocity = rtol * (base.atol_velocity / base.rtol);  // 0 stays 0: the default rule
  return s;
}

std::vector<double> or_default(const std::vector<double>& given, const std::vector<double>& fallback) {
  return given.empty() ? fallback : given;
}

std::vector<Method> chosen_methods(const Scene& scene, const CompareOptions& options) {
  std::vector<Method> methods = scene.compare.methods;
  if (methods.empty())
    for (const auto& [name, m] : kMethodNames) methods.push_back(m);
  if (options.methods.empty()) return methods;
  std::vector<Method> out;
  for (const std::string& name : options.methods) {
    const auto it = std::find_if(kMethodNames.begin(), kMethodNames.end(), [&](const auto& p) { return p.first == name; });
    if (it == kMethodNames.end())
      throw InputError("bbfem compare: --methods: unknown method '" + name +
                       "' (expected a comma-separated list of implicit-euler, generalized-alpha, ida, arkode)");
    if (std::find(methods.begin(), methods.end(), it->second) == methods.end())
      throw InputError("bbfem compare: --methods: '" + name + "' is not in " + scene.source + "'s compare.methods");
    if (std::find(out.begin(), out.end(), it->second) == out.end()) out.push_back(it->second);
  }
  return out;
}

/// The sweeps: the scene's compare block where it gives them, else the
/// defaults derived from time.output_every (README).
std::vector<Case> make_cases(const Scene& scene, const CompareOptions& options) {
  const CompareSpec& c = scene.compare;
  const IntegratorSpec& base = scene.integrator;
  const double every = scene.time.output_every;
  std::vector<double> dts, rtols;
  for (int k = 1; k <= 5; ++k) dts.push_back(every / std::pow(2.0, k));
  for (int k = 3; k <= 7; ++k) rtols.push_back(std::pow(10.0, -k));
  for (const std::string& table : c.table) {
    const auto& known = arkode_implicit_tables();
    if (std::find(known.begin(), known.end(), table) == known.end())
      throw InputError(scene.source + ": compare.arkode.table: unknown implicit Butcher table '" + table +
                       "' (expected a SUNDIALS DIRK table name such as " + kReferenceTable + ")");
  }
  // SUNDIALS' own 2n x 2n KLU (full2n) exists for IDA and ARKODE only; the
  // fixed-step methods then take the automatic choice.
  IntegratorSpec fixed_base = base;
  if (fixed_base.linear_solver == IntegratorSpec::LinearSolver::full2n)
    fixed_base.linear_solver = IntegratorSpec::LinearSolver::automatic;
  std::vector<Case> cases;
  for (Method m : chosen_methods(scene, options)) {
    if (m == Method::implicit_euler) {
      const std::vector<IntegratorSpec::Newton> variants =
          c.newton.empty() ? std::vector{IntegratorSpec::Newton::linearized, IntegratorSpec::Newton::full} : c.newton;
      for (IntegratorSpec::Newton newton : variants)
        for (double dt : or_default(c.implicit_euler_dt, dts)) {
          IntegratorSpec s = fixed_base;
          s.method = m;
          s.newton = newton;
          s.dt = dt;
          cases.push_back({m, newton == IntegratorSpec::Newton::full ? "full" : "linearized", format("dt=%g", dt), s});
        }
    } else if (m == Method::generalized_alpha) {
      for (double rho : or_default(c.rho_inf, {1.0, 0.5}))
        for (double dt : or_default(c.generalized_alpha_dt, dts)) {
          IntegratorSpec s = fixed_base;
          s.method = m;
          s.rho_inf = rho;
          s.dt = dt;
          cases.push_back({m, format("rho_inf=%g", rho), format("dt=%g", dt), s});
        }
    } else if (m == Method::ida) {
      for (int order : c.max_order.empty() ? std::vector<int>{2, 5} : c.max_order)
        for (double rtol : or_default(c.ida_rtol, rtols)) {
          IntegratorSpec s = adaptive(base, m, rtol);
          s.max_order = order;
          cases.push_back({m, "max_order=" + std::to_string(order), format("rtol=%g", rtol), s});
        }
    } else {
      for (const std::string& table :
           c.table.empty() ? std::vector<std::string>{kReferenceTable, kLowOrderTable} : c.table)
        for (double rtol : or_default(c.arkode_rtol, rtols)) {
          IntegratorSpec s = adaptive(base, m, rtol);
          s.table = table;
          cases.push_back({m, table, format("rtol=%g", rtol), s});
        }
    }
  }
  return cases;
}

/// The reference from the cache, or computed (and cached): ARKODE at
/// reference rtol, checked against IDA order 5 at the same tolerance.
Reference obtain_reference(const Problem& problem, const CompareOptions& options) {
  const Scene& scene = problem.scene;
  const double rtol = scene.compare.reference_rtol > 0 ? scene.compare.reference_rtol : kDefaultReferenceRtol;
  IntegratorSpec spec = adaptive(scene.integrator, Method::arkode, rtol);
  spec.table = kReferenceTable;
  IntegratorSpec check = adaptive(scene.integrator, Method::ida, rtol);
  check.max_order = 5;
  // The scene's step budget is for its own method; the reference's tight
  // tolerance may need more.
  spec.max_steps = check.max_steps = std::max(scene.integrator.max_steps, IntegratorSpec{}.max_steps);
  std::ostringstream settings;
  settings.precision(17);
  settings << "arkode " << spec.table << " rtol=" << spec.rtol << " atol=" << spec.atol
           << " atol_velocity=" << spec.atol_velocity << " max_step=" << spec.max_step << " min_step=" << spec.min_step
           << " tangent=" << static_cast<int>(spec.tangent);
  const std::string description = "arkode " + spec.table + " rtol=" + format("%g", rtol);

  const std::string dir = options.use_cache ? reference_cache_dir(options.cache_dir) : "";
  const std::uint64_t key = reference_key(scene, settings.str());
  const std::string path = dir.empty() ? "" : reference_cache_path(dir, key);
  if (!path.empty()) {
    if (std::optional<Reference> cached = load_reference(path, key, std::cerr)) {
      std::fprintf(stderr, "bbfem compare: reusing the cached reference %s (%s, computed in %.2f s)\n", path.c_str(),
                   cached->description.c_str(), cached->seconds);
      return *cached;
    }
  } else if (options.use_cache) {
    std::fprintf(stderr, "bbfem compare: note: no cache folder (set --cache, BBFEM_CACHE_DIR or HOME); "
                         "the reference is not kept\n");
  }

  std::fprintf(stderr, "bbfem compare: computing the reference (%s) ...\n", description.c_str());
  const Run ref = simulate(problem, spec);
  if (!ref.error.empty()) throw std::runtime_error("compare: the reference run (" + description + ") failed: " + ref.error);
  Reference r;
  r.times = static_cast<int>(output_times(0.0, scene.time.end, scene.time.output_every).size());
  r.probes = static_cast<int>(problem.probes.size());
  r.probe_u = ref.probe_u;
  r.u_final = ref.u_final;
  r.seconds = ref.seconds;
  r.description = description;
  r.check_description = "ida max_order=5 rtol=" + format("%g", rtol);
  std::fprintf(stderr, "bbfem compare: reference %.2f s, %ld steps; checking it with %s ...\n", ref.seconds,
               ref.summary.steps, r.check_description.c_str());
  const Run other = simulate(problem, check);
  if (!other.error.empty())
    throw std::runtime_error("compare: the reference's check run (" + r.check_description + ") failed: " + other.error);
  const Errors agreement = errors_against(other, r);
  r.check_err_probe = agreement.probe;
  r.check_err_final = agreement.final_state;
  std::fprintf(stderr, "bbfem compare: %s agrees with the reference to err_probe %.2e, err_final %.2e (%.2f s)\n",
               r.check_description.c_str(), r.check_err_probe, r.check_err_final, other.seconds);
  if (!(r.check_err_probe <= kTrustedAgreement && r.check_err_final <= kTrustedAgreement)) {
    std::ostringstream s;
    s << scene.source << ": compare.reference.rtol: the reference (" << description << ") and " << r.check_description
      << " disagree by err_probe " << r.check_err_probe << ", err_final " << r.check_err_final << " (more than "
      << kTrustedAgreement << "): set a smaller compare.reference.rtol";
    throw SolverError(s.str());
  }
  if (!path.empty()) {
    save_reference(path, key, r);
    std::fprintf(stderr, "bbfem compare: cached the reference in %s\n", path.c_str());
  }
  return r;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : (x[n / 2 - 1] + x[n / 2]) / 2;
}

std::string number_or_empty(const char* fmt, double x) { return std::isfinite(x) ? format(fmt, x) : ""; }

/// The fastest run whose err_probe is at most `target`, or nothing.
const Row* fastest_reaching(const std::vector<Row>& rows, double target, std::optional<Method> only = {}) {
  const Row* best = nullptr;
  for (const Row& r : rows)
    if (r.ok() && r.err.probe <= target && (!only || r.c->method == *only) &&
        (!best || r.run.seconds < best->run.seconds))
      best = &r;
  return best;
}

/// The targets' lines: the fastest run per target error and its speed-up
/// over the fastest implicit-Euler run that reaches it (when none does, a
/// lower bound against implicit Euler's most accurate run).
std::vector<std::string> target_lines(const std::vector<Row>& rows) {
  std::vector<std::string> lines;
  const Row* euler_best = nullptr;
  for (const Row& r : rows)
    if (r.ok() && r.c->method == Method::implicit_euler && (!euler_best || r.err.probe < euler_best->err.probe))
      euler_best = &r;
  const bool euler_ran = std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.c->method == Method::implicit_euler; });
  for (double target : kTargets) {
    std::ostringstream s;
    s << "err_probe <= " << format("%.0e", target) << ": ";
    const Row* best = fastest_reaching(rows, target);
    if (!best) {
      s << "no run reaches it";
      lines.push_back(s.str());
      continue;
    }
    s << "fastest " << best->label() << " (" << format("%.3g", best->run.seconds) << " s, err "
      << format("%.2e", best->err.probe) << ")";
    const Row* euler = fastest_reaching(rows, target, Method::implicit_euler);
    if (!euler_ran) s << "; implicit Euler not run";
    else if (euler)
      s << ", " << format("%.3g", euler->run.seconds / best->run.seconds) << "x faster than implicit Euler's fastest ("
        << euler->label() << ", " << format("%.3g", euler->run.seconds) << " s)";
    else if (euler_best) {
      // Implicit Euler would need more time than its most accurate run to
      // reach the target: a lower bound, when that run is the slower one.
      const double bound = euler_best->run.seconds / best->run.seconds;
      s << "; implicit Euler reaches none (its most accurate run, " << euler_best->label() << ", err "
        << format("%.2e", euler_best->err.probe) << " in " << format("%.3g", euler_best->run.seconds) << " s): ";
      if (bound >= 1) s << "more than " << format("%.3g", bound) << "x faster";
      else s << "no lower bound on the speed-up (that run is faster, but not accurate enough)";
    }
    else s << "; every implicit Euler run failed";
    lines.push_back(s.str());
  }
  return lines;
}

}  // namespace

void run_compare(const Problem& problem, const std::string& out_dir, const CompareOptions& options) {
  const Scene& scene = problem.scene;
  if (problem.probes.empty())
    throw InputError(scene.source + ": probes: compare measures the probe displacements; give at least one probe");
  const std::vector<Case> cases = make_cases(scene, options);
  const Reference ref = obtain_reference(problem, options);

  std::vector<Row> rows;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    Row row;
    row.c = &c;
    row.run = simulate(problem, c.spec);
    row.err = errors_against(row.run, ref);
    if (row.run.error.empty() && row.run.seconds < 1.0 && scene.compare.repeats > 1) {
      std::vector<double> seconds = {row.run.seconds};
      for (int i = 1; i < scene.compare.repeats; ++i) seconds.push_back(simulate(problem, c.spec).seconds);
      row.run.seconds = median(seconds);
    }
    if (row.ok())
      std::fprintf(stderr, "[%zu/%zu] %s: %.3g s, err %.2e\n", k + 1, cases.size(), row.label().c_str(),
                   row.run.seconds, row.err.probe);
    else
      std::fprintf(stderr, "[%zu/%zu] %s: FAILED after %.3g s: %s\n", k + 1, cases.size(), row.label().c_str(),
                   row.run.seconds, row.run.error.empty() ? "non-finite error" : row.run.error.c_str());
    rows.push_back(std::move(row));
  }

  // The CSV: one row per run; a failed run has empty wall_s, err_probe and err_final.
  std::string csv = "method,variant,setting,steps,newton_iters,jac_evals,lin_setups,rotation_updates,wall_s,err_probe,err_final\n";
  std::ostringstream table, md;
  char line[512];
  std::snprintf(line, sizeof line, "%-18s %-28s %-12s %8s %8s %10s %10s %10s\n", "method", "variant", "setting",
                "steps", "newton", "wall_s", "err_probe", "err_final");
  table << line;
  md << "# Work-precision: " << scene.source << "\n\n"
     << "Reference: " << ref.description << " (" << format("%.3g", ref.seconds) << " s), checked against "
     << ref.check_description << ": err_probe " << format("%.2e", ref.check_err_probe) << ", err_final "
     << format("%.2e", ref.check_err_final) << ".\n\n"
     << "err_probe = max over output times and probes of |u_probe - u_probe_ref| / max of |u_probe_ref|; "
        "err_final = ||u(T) - u_ref(T)|| / ||u_ref(T)|| over all DOFs; wall_s = wall time of the integration "
        "alone (median of repeated runs below 1 s).\n\n"
     << "| method | variant | setting | steps | newton | wall_s | err_probe | err_final |\n"
     << "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |\n";
  std::vector<PlotSeries> series;
  for (const Row& r : rows) {
    const IntegratorSummary& st = r.run.summary;
    const bool ok = r.ok();
    const std::string wall = ok ? format("%.6g", r.run.seconds) : "";
    const std::string ep = ok ? number_or_empty("%.6e", r.err.probe) : "";
    const std::string ef = ok ? number_or_empty("%.6e", r.err.final_state) : "";
    std::ostringstream csv_row;
    csv_row << method_name(r.c->method) << "," << r.c->variant << "," << r.c->setting << "," << st.steps << ","
            << st.newton_iterations << "," << st.jacobian_evaluations << "," << st.linear_setups << ","
            << r.run.rotation_updates << "," << wall << "," << ep << "," << ef << "\n";
    csv += csv_row.str();
    std::snprintf(line, sizeof line, "%-18s %-28s %-12s %8ld %8ld %10s %10s %10s\n", method_name(r.c->method).c_str(),
                  r.c->variant.c_str(), r.c->setting.c_str(), st.steps, st.newton_iterations,
                  ok ? format("%.3g", r.run.seconds).c_str() : "-", ok ? format("%.2e", r.err.probe).c_str() : "FAILED",
                  ok ? format("%.2e", r.err.final_state).c_str() : "-");
    table << line;
    md << "| " << method_name(r.c->method) << " | " << r.c->variant << " | " << r.c->setting << " | " << st.steps
       << " | " << st.newton_iterations << " | " << (ok ? format("%.3g", r.run.seconds) : "-") << " | "
       << (ok ? format("%.2e", r.err.probe) : "failed") << " | " << (ok ? format("%.2e", r.err.final_state) : "-")
       << " |\n";
    const std::string label = method_name(r.c->method) + " " + r.c->variant;
    if (series.empty() || series.back().label != label) series.push_back({label, {}, {}});
    if (ok) {
      series.back().x.push_back(r.run.seconds);
      series.back().y.push_back(r.err.probe);
    }
  }
  const std::vector<std::string> targets = target_lines(rows);
  md << "\n";
  for (const Row& r : rows)
    if (!r.ok())
      md << "- failed: " << r.label() << ": " << (r.run.error.empty() ? "non-finite error" : r.run.error) << "\n";
  if (std::any_of(rows.begin(), rows.end(), [](const Row& r) { return !r.ok(); })) md << "\n";
  for (const std::string& t : targets) md << "- " << t << "\n";

  std::filesystem::create_directories(out_dir);
  write_file_atomically(out_dir + "/work_precision.csv", csv);
  const std::string scene_name = std::filesystem::path(scene.source).filename().string();
  write_file_atomically(out_dir + "/work_precision.svg",
                        loglog_svg(series, "work-precision: " + scene_name + " (reference " + ref.description + ")",
                                   "wall time of the integration [s]",
                                   "err_probe: max probe error / max |u_probe,ref|",
                                   std::vector<double>(std::begin(kTargets), std::end(kTargets))));
  write_file_atomically(out_dir + "/work_precision.md", md.str());

  std::printf("reference: %s (%.3g s), checked against %s: err_probe %.2e, err_final %.2e\n", ref.description.c_str(),
              ref.seconds, ref.check_description.c_str(), ref.check_err_probe, ref.check_err_final);
  std::fputs(table.str().c_str(), stdout);
  for (const std::string& t : targets) std::printf("%s\n", t.c_str());
  std::printf("-> %s/work_precision.csv, work_precision.svg, work_precision.md\n", out_dir.c_str());
}

}  // namespace bbfem::cli
