// `bbfem stability --out DIR`: stiff and extreme cases with every integrator.
//
// The suite is a folder of scene files (one case per *.json, the case named
// by the file's stem) and an optional manifest `suite.json` that gives the
// adaptive tolerances and the per-case checks of a wrong answer. Each case
// runs with implicit Euler (linearized and full Newton), generalized-alpha,
// IDA and ARKODE: the fixed-step methods at the scene's `integrator.dt`, the
// adaptive ones at the suite's rtol/atol. Every run is a child process, this
// very program (`/proc/self/exe run SCENE --out DIR/runs/<case>/<method>
// --set integrator={...}`), with a wall-clock timeout, so that a crash or a
// hang is reported as BAD instead of ending the suite. The parent reads the
// child's exit status, stats.json, energy.csv, momentum.csv, probes.csv and
// solver.csv.
//
// Outcomes:
//   PASS        exit 0, "completed": true, every number finite, every check
//               below within its bound.
//   CLEAN-FAIL  exit 1 with an error line on stderr and "completed": false
//               (or no stats.json at all: refused before any work), i.e. the
//               run said it failed and wrote nothing that passes for a result.
//   BAD         a signal (crash), the timeout (a hang, killed), exit 0 with
//               a non-finite number or a failed check, or a failure without
//               an error line, or a contradiction (exit 1 with "completed":
//               true).
// Checks (bounds documented in the README's "Stiff and extreme cases"):
//   - max |u| over the probes <= 3 diag max(1, |scale|) + |v0|max T + |g| T^2 / 2
//     (diag the rest bounding-box diagonal: no point of a body that starts
//     inside that box and moves with the given initial velocity and gravity
//     can be further away), or the manifest's max_u;
//   - undamped scenes: energy growth max_t (total(t) - total(0)) / E_scale
//     <= energy_growth (0.05 by default; E_scale the largest kinetic +
//     elastic + |gravity| + |external_work| over the rows);
//   - free bodies without gravity or loads: |p(t) - p(0)| <= 1e-3 p_scale
//     (p_scale = sqrt(2 m K_max)) and |L(t)| - |L(0)| <= 0.05 L_scale
//     (L_scale = max(|L(0)|, p_scale r_max)): every method conserves linear
//     momentum, none may create angular momentum (implicit Euler and
//     generalized-alpha may lose some);
//   - manifest checks: no_inverted_end (no element with det F <= 0 in the
//     last solver.csv row), probe_distance (|x_a - x_b| within a relative
//     tolerance of its initial value: a spinning bar keeps its length),
//     untwist (the end's rotation angle, tracked from initial_deg, ends
//     below max_final_deg), reference (a probe's final displacement over a
//     closed-form value, reported in the message, e.g. tip deflection over
//     beam theory to show locking; with optional bounds [min, max]).
#include "stability.hpp"

#include "integrator_setup.hpp"
#include "scene_setup.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/util/timer.hpp>

#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace bbfem::cli {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kUsage =
    "usage: bbfem stability [--out DIR] [--cases a,b] [--methods x,y] [--timeout S] [--suite DIR]";

const std::vector<std::string> kMethods = {"implicit-euler", "generalized-alpha", "ida", "arkode"};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// ---------------------------------------------------------------------------
// The suite: scene files and the manifest

struct ProbePair {
  std::string a, b;
  double tolerance = 0.05;  // probe_distance: relative change of |x_a - x_b|
  double initial_deg = 0;   // untwist
  double max_final_deg = 30;
};

struct Reference {
  std::string probe, label;
  int component = 2;
  double value = 1;
  std::optional<double> min, max;
};

struct CaseChecks {
  double rtol = 1e-3, atol = 1e-6;
  // ida / arkode: the step budget of one run (integrator.max_steps) is this
  // many times the fixed-step methods' step count (time.end / dt). An
  // adaptive run that needs more ends with the program's clean "step budget
  // spent" failure, a CLEAN-FAIL that says the method costs too much there,
  // instead of running into the timeout.
  double step_factor = 50;
  std::optional<double> max_u;
  double energy_growth = 0.05;
  bool no_inverted_end = false;
  std::optional<ProbePair> probe_distance, untwist;
  std::optional<Reference> reference;
};

struct Case {
  std::string name, scene_path;
  CaseChecks checks;
};

[[noreturn]] void manifest_error(const std::string& path, const std::string& key, const std::string& what) {
  throw std::runtime_error(path + ": " + key + ": " + what);
}

double number(const json& j, const std::string& path, const std::string& key) {
  if (!j.is_number()) manifest_error(path, key, "expected a number, got " + j.dump());
  return j.get<double>();
}
std::string text(const json& j, const std::string& path, const std::string& key) {
  if (!j.is_string()) manifest_error(path, key, "expected a string, got " + j.dump());
  return j.get<std::string>();
}
void allow_only(const json& j, const std::string& path, const std::string& key,
                const std::vector<std::string>& keys) {
  if (!j.is_object()) manifest_error(path, key, "expected an object, got " + j.dump());
  for (const auto& item : j.items())
    if (std::find(keys.begin(), keys.end(), item.key()) == keys.end())
      manifest_error(path, key + "." + item.key(), "unknown key");
}

ProbePair read_pair(const json& j, const std::string& path, const std::string& key) {
  allow_only(j, path, key, {"a", "b", "tolerance", "initial_deg", "max_final_deg"});
  ProbePair p;
  if (!j.contains("a") || !j.contains("b")) manifest_error(path, key, "needs probes 'a' and 'b'");
  p.a = text(j["a"], path, key + ".a");
  p.b = text(j["b"], path, key + ".b");
  if (j.contains("tolerance")) p.tolerance = number(j["tolerance"], path, key + ".tolerance");
  if (j.contains("initial_deg")) p.initial_deg = number(j["initial_deg"], path, key + ".initial_deg");
  if (j.contains("max_final_deg")) p.max_final_deg = number(j["max_final_deg"], path, key + ".max_final_deg");
  return p;
}

void read_checks(const json& j, const std::string& path, const std::string& key, CaseChecks& c) {
  allow_only(j, path, key,
             {"rtol", "atol", "step_factor", "max_u", "energy_growth", "no_inverted_end", "probe_distance", "untwist",
              "reference", "about"});
  if (j.contains("rtol")) c.rtol = number(j["rtol"], path, key + ".rtol");
  if (j.contains("atol")) c.atol = number(j["atol"], path, key + ".atol");
  if (j.contains("step_factor")) {
    c.step_factor = number(j["step_factor"], path, key + ".step_factor");
    if (!(c.step_factor >= 1 && c.step_factor <= 1e6)) manifest_error(path, key + ".step_factor", "expected a number in [1, 1e6]");
  }
  if (j.contains("max_u")) c.max_u = number(j["max_u"], path, key + ".max_u");
  if (j.contains("energy_growth")) c.energy_growth = number(j["energy_growth"], path, key + ".energy_growth");
  if (j.contains("no_inverted_end")) {
    if (!j["no_inverted_end"].is_boolean()) manifest_error(path, key + ".no_inverted_end", "expected true or false");
    c.no_inverted_end = j["no_inverted_end"].get<bool>();
  }
  if (j.contains("probe_distance")) c.probe_distance = read_pair(j["probe_distance"], path, key + ".probe_distance");
  if (j.contains("untwist")) c.untwist = read_pair(j["untwist"], path, key + ".untwist");
  if (j.contains("reference")) {
    const json& r = j["reference"];
    const std::string k = key + ".reference";
    allow_only(r, path, k, {"probe", "component", "value", "label", "min", "max"});
    Reference ref;
    if (!r.contains("probe") || !r.contains("value")) manifest_error(path, k, "needs 'probe' and 'value'");
    ref.probe = text(r["probe"], path, k + ".probe");
    ref.value = number(r["value"], path, k + ".value");
    if (r.contains("component")) ref.component = static_cast<int>(number(r["component"], path, k + ".component"));
    if (ref.component < 0 || ref.component > 2) manifest_error(path, k + ".component", "must be 0, 1 or 2");
    ref.label = r.contains("label") ? text(r["label"], path, k + ".label") : ref.probe + " / reference";
    if (r.contains("min")) ref.min = number(r["min"], path, k + ".min");
    if (r.contains("max")) ref.max = number(r["max"], path, k + ".max");
    c.reference = ref;
  }
}

std::vector<Case> read_suite(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error("bbfem stability: --suite " + dir + ": not a folder");
  std::vector<Case> cases;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".json" || p.filename() == "suite.json") continue;
    cases.push_back({p.stem().string(), p.string(), {}});
  }
  std::sort(cases.begin(), cases.end(), [](const Case& a, const Case& b) { return a.name < b.name; });
  if (cases.empty()) throw std::runtime_error("bbfem stability: --suite " + dir + ": no scene files (*.json)");

  const std::string manifest = (fs::path(dir) / "suite.json").string();
  if (!fs::exists(manifest)) return cases;
  std::ifstream in(manifest);
  json root = json::parse(in, nullptr, false);
  if (root.is_discarded()) throw std::runtime_error(manifest + ": invalid JSON");
  allow_only(root, manifest, "(top level)", {"defaults", "cases"});
  CaseChecks defaults;
  if (root.contains("defaults")) read_checks(root["defaults"], manifest, "defaults", defaults);
  for (Case& c : cases) c.checks = defaults;
  if (root.contains("cases") && !root["cases"].is_object())
    manifest_error(manifest, "cases", "expected an object of case names, got " + root["cases"].dump());
  return cases;
}

/// The manifest's `cases` member, read after the cases are known so that a
/// name without a scene file is an error naming it.
void read_case_checks(const std::string& dir, std::vector<Case>& cases) {
  const std::string manifest = (fs::path(dir) / "suite.json").string();
  if (!fs::exists(manifest)) return;
  std::ifstream in(manifest);
  const json root = json::parse(in, nullptr, false);
  if (!root.contains("cases")) return;
  for (const auto& item : root["cases"].items()) {
    auto it = std::find_if(cases.begin(), cases.end(), [&](const Case& c) { return c.name == item.key(); });
    if (it == cases.end()) manifest_error(manifest, "cases." + item.key(), "no scene file " + item.key() + ".json");
    read_checks(item.value(), manifest, "cases." + item.key(), it->checks);
  }
}

std::vector<Case> load_suite(const std::string& dir) {
  // read_suite checks the top level; the cases member is validated per key.
  std::vector<Case> cases = read_suite(dir);
  read_case_checks(dir, cases);
  return cases;
}

/// The shipped suite: next to the executable in the build tree
/// (build/bin/bbfem -> examples/scenes/stability), else in the source tree
/// this program was built from.
std::string default_suite() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const std::vector<fs::path> candidates = {
      ec ? fs::path() : exe.parent_path().parent_path().parent_path() / "examples/scenes/stability",
      fs::path(BBFEM_SOURCE_DIR) / "examples/scenes/stability"};
  for (const fs::path& c : candidates)
    if (!c.empty() && fs::is_directory(c)) return c.lexically_normal().string();
  throw std::runtime_error("bbfem stability: the shipped suite (examples/scenes/stability) is not found; give --suite DIR");
}

// ---------------------------------------------------------------------------
// One run

struct Run {
  std::string method, variant;
  json integrator;  // replaces the scene's integrator block
};

std::vector<Run> runs_for(const Scene& scene, const CaseChecks& c, const std::vector<std::string>& methods) {
  auto wanted = [&](const std::string& m) { return std::find(methods.begin(), methods.end(), m) != methods.end(); };
  const double dt = scene.integrator.dt;
  const double budget = std::ceil(c.step_factor * std::ceil(scene.time.end / dt - 1e-9));
  const int max_steps = static_cast<int>(std::min(budget, 1e9));
  std::vector<Run> runs;
  if (wanted("implicit-euler")) {
    runs.push_back({"implicit-euler", "linearized", {{"method", "implicit-euler"}, {"dt", dt}, {"newton", "linearized"}}});
    runs.push_back({"implicit-euler", "full", {{"method", "implicit-euler"}, {"dt", dt}, {"newton", "full"}}});
  }
  if (wanted("generalized-alpha"))
    runs.push_back({"generalized-alpha", "rho_inf=0.9", {{"method", "generalized-alpha"}, {"dt", dt}, {"rho_inf", 0.9}}});
  if (wanted("ida"))
    runs.push_back({"ida", "max_order=2", {{"method", "ida"}, {"rtol", c.rtol}, {"atol", c.atol}, {"max_order", 2}, {"max_steps", max_steps}}});
  if (wanted("arkode"))
    runs.push_back({"arkode", "ESDIRK436L2SA_6_3_4",
                    {{"method", "arkode"},
                     {"rtol", c.rtol},
                     {"atol", c.atol},
                     {"table", "ARKODE_ESDIRK436L2SA_6_3_4"},
                     {"max_steps", max_steps}}});
  return runs;
}

struct ChildResult {
  bool timed_out = false;
  int signal = 0;     // the signal that ended it, 0 if it exited
  int status = -1;    // exit status
  double wall = 0;
};

/// Runs this program with `args` in a child process, stdout and stderr to
/// files; kills it (SIGKILL, by its pid) after `timeout` seconds.
ChildResult run_child(const std::vector<std::string>& args, const std::string& out_file, const std::string& err_file,
                      double timeout) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Timer clock;
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("bbfem stability: fork failed");
  if (pid == 0) {
    const int o = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) _exit(126);
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // no run outlives an interrupted suite
    dup2(o, 1);
    dup2(e, 2);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  ChildResult r;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (clock.seconds() > timeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout < 1 ? 1 : 10));
  }
  r.wall = clock.seconds();
  if (!r.timed_out) {
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    else if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  }
  return r;
}

/// A CSV file as a header and rows of cells.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  auto cells = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream s(l);
    std::string c;
    while (std::getline(s, c, ',')) out.push_back(c);
    return out;
  };
  if (!std::getline(in, line)) return csv;
  csv.header = cells(line);
  while (std::getline(in, line))
    if (!line.empty()) csv.rows.push_back(cells(line));
  return csv;
}

double cell(const std::vector<std::string>& row, int column) {
  if (column < 0 || column >= static_cast<int>(row.size())) return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(row[column].c_str(), nullptr);
}

/// Whether any numeric cell of the file is NaN or infinite.
bool has_non_finite(const Csv& csv, int first_numeric = 0) {
  for (const auto& row : csv.rows)
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (static_cast<int>(k) == csv.column("probe")) continue;
      const double x = std::strtod(row[k].c_str(), nullptr);
      if (!std::isfinite(x) && static_cast<int>(k) >= first_numeric) return true;
    }
  return false;
}

/// The last line of the child's stderr that starts with "error: ", without
/// that prefix.
std::string error_line(const std::string& err_file) {
  std::ifstream in(err_file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("error: ", 0) == 0) last = line.substr(7);
  return last;
}

/// The child's last progress line ("bbfem: t = ... of ..."), to tell a slow
/// run from a stuck one when it is killed at the timeout.
std::string last_progress(const std::string& err_file) {
  std::ifstream in(err_file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("bbfem: t = ", 0) == 0) last = line.substr(7);
  return last;
}

/// What the parent knows about a case before any run: its scene, its model
/// (for the mass and the bounds) and whether its invariants apply.
struct CaseData {
  Scene scene;
  Problem problem;
  double max_u_bound = 0;
  bool undamped = false, free_body = false;
  double mass = 0, r_max = 0;
};

CaseData case_data(const Case& c) {
  CaseData d;
  d.scene = load_scene(c.scene_path);
  d.problem = set_up(d.scene, "");
  const Model& m = *d.problem.model;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& X : m.space.rest_positions) {
    lo = lo.cwiseMin(X);
    hi = hi.cwiseMax(X);
  }
  const double diag = (hi - lo).norm();
  double v_max = 0;
  for (Eigen::Index k = 0; k + 2 < d.problem.v0.size(); k += 3) v_max = std::max(v_max, d.problem.v0.segment<3>(k).norm());
  const double T = d.scene.time.end;
  const double scale = std::max(1.0, d.scene.initial.scale.cwiseAbs().maxCoeff());
  d.max_u_bound = c.checks.max_u ? *c.checks.max_u
                                 : 3 * diag * scale + v_max * T + 0.5 * d.scene.gravity.norm() * T * T;
  d.undamped = d.scene.damping_mass == 0 && d.scene.damping_stiffness == 0;
  d.free_body = d.scene.fixed.empty() && d.scene.gravity.isZero(0) && d.scene.loads.empty();
  if (d.free_body) {
    MechanicalSystem system(d.problem.model, mechanical_options(d.scene), timed_loads(d.problem));
    Eigen::VectorXd ex = Eigen::VectorXd::Zero(m.num_free());
    for (Eigen::Index k = 0; k < ex.size(); k += 3) ex[k] = 1;
    d.mass = 2 * system.kinetic_energy(ex);
    const Vec3 mid = (lo + hi) / 2;
    for (const Vec3& X : m.space.rest_positions) d.r_max = std::max(d.r_max, (X - mid).norm());
  }
  return d;
}

struct Row {
  std::string case_name, method, variant, outcome, message;
  bool completed = false, nan = false;
  long steps = 0, failures = 0, step_cuts = 0, inverted_end = -1;
  double newton_per_step = 0, max_u = 0, energy_drift = 0, momentum_drift = 0, wall = 0;
  std::optional<double> energy_growth;
};

std::string fmt(double x, int digits = 3) {
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

/// A probe's rest point by name.
std::optional<Vec3> probe_point(const Scene& s, const std::string& name) {
  for (const ProbeSpec& p : s.probes)
    if (p.name == name) return p.point;
  return std::nullopt;
}

/// Per output time, the displacement of each probe (by name).
std::vector<std::map<std::string, Vec3>> probe_rows(const Csv& probes) {
  std::vector<std::map<std::string, Vec3>> out;
  const int ct = probes.column("t"), cp = probes.column("probe"), cx = probes.column("ux");
  double t_last = std::numeric_limits<double>::quiet_NaN();
  for (const auto& row : probes.rows) {
    if (cp < 0 || cx < 0 || static_cast<int>(row.size()) < cx + 3) continue;
    const double t = cell(row, ct);
    if (out.empty() || t != t_last) out.emplace_back();
    t_last = t;
    out.back()[row[cp]] = Vec3(cell(row, cx), cell(row, cx + 1), cell(row, cx + 2));
  }
  return out;
}

/// Reads a finished child's outputs into `r` and decides the outcome.
void assess(const Case& c, const CaseData& d, const ChildResult& child, const std::string& dir,
            const std::string& err_file, Row& r) {
  r.wall = child.wall;
  std::vector<std::string> wrong;  // failed checks of a run that exited 0
  json stats;
  bool have_stats = false;
  {
    std::ifstream in(dir + "/stats.json");
    if (in) {
      stats = json::parse(in, nullptr, false);
      have_stats = !stats.is_discarded() && stats.is_object();
    }
  }
  if (have_stats) {
    r.completed = stats.value("completed", false);
    const json& k = stats["counters"];
    if (k.is_object()) {
      r.steps = k.value("steps", 0L);
      r.failures = k.value("error_test_failures", 0L) + k.value("convergence_failures", 0L);
      r.step_cuts = k.value("step_cuts", 0L);
    }
    r.newton_per_step = stats.value("newton_iterations_per_step", 0.0);
  }
  const Csv energy = read_csv(dir + "/energy.csv"), momentum = read_csv(dir + "/momentum.csv"),
            probes = read_csv(dir + "/probes.csv"), solver = read_csv(dir + "/solver.csv");
  r.nan = has_non_finite(energy) || has_non_finite(momentum) || has_non_finite(probes);

  // max |u| over the probes and the output times
  const auto prow = probe_rows(probes);
  for (const auto& at : prow)
    for (const auto& [name, u] : at) r.max_u = std::max(r.max_u, u.norm());
  if (r.max_u > d.max_u_bound) wrong.push_back("max |u| " + fmt(r.max_u) + " m beyond the bound " + fmt(d.max_u_bound) + " m");

  // energy: drift of total over the kinetic + elastic scale, growth over E_scale
  const int ck = energy.column("kinetic"), ce = energy.column("elastic"), cg = energy.column("gravity"),
            cw = energy.column("external_work"), ctot = energy.column("total");
  if (!energy.rows.empty() && ctot >= 0) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, ke = 0, scale = 0;
    const double total0 = cell(energy.rows[0], ctot);
    for (const auto& row : energy.rows) {
      const double tot = cell(row, ctot);
      lo = std::min(lo, tot);
      hi = std::max(hi, tot);
      ke = std::max(ke, cell(row, ck) + cell(row, ce));
      scale = std::max(scale, cell(row, ck) + cell(row, ce) + std::abs(cell(row, cg)) + std::abs(cell(row, cw)));
    }
    r.energy_drift = ke > 0 ? (hi - lo) / ke : 0;
    if (d.undamped && scale > 0) {
      r.energy_growth = (hi - total0) / scale;
      if (*r.energy_growth > c.checks.energy_growth)
        wrong.push_back("undamped energy grew by " + fmt(*r.energy_growth) + " of its scale (bound " +
                        fmt(c.checks.energy_growth) + ")");
    }
  }

  // momenta of a free body
  if (d.free_body && !momentum.rows.empty() && !energy.rows.empty()) {
    double k_max = 0;
    for (const auto& row : energy.rows) k_max = std::max(k_max, cell(row, ck));
    const double p_scale = std::sqrt(2 * d.mass * k_max);
    const int cpx = momentum.column("px"), clx = momentum.column("lx");
    auto vec = [&](const std::vector<std::string>& row, int c0) {
      return Vec3(cell(row, c0), cell(row, c0 + 1), cell(row, c0 + 2));
    };
    const Vec3 p0 = vec(momentum.rows[0], cpx), l0 = vec(momentum.rows[0], clx);
    const double l_scale = std::max(l0.norm(), p_scale * d.r_max);
    double dp = 0, dl = 0, l_growth = 0;
    for (const auto& row : momentum.rows) {
      dp = std::max(dp, (vec(row, cpx) - p0).norm());
      dl = std::max(dl, (vec(row, clx) - l0).norm());
      l_growth = std::max(l_growth, vec(row, clx).norm() - l0.norm());
    }
    if (p_scale > 0) {
      r.momentum_drift = std::max(dp / p_scale, l_scale > 0 ? dl / l_scale : 0.0);
      if (dp > 1e-3 * p_scale) wrong.push_back("linear momentum drifted by " + fmt(dp / p_scale) + " of its scale");
      if (l_scale > 0 && l_growth > 0.05 * l_scale)
        wrong.push_back("angular momentum grew by " + fmt(l_growth / l_scale) + " of its scale");
    }
  } else {
    r.momentum_drift = std::numeric_limits<double>::quiet_NaN();  // not conserved: not reported
  }

  const int cinv = solver.column("inverted");
  if (!solver.rows.empty() && cinv >= 0) r.inverted_end = static_cast<long>(cell(solver.rows.back(), cinv));
  if (c.checks.no_inverted_end && r.inverted_end != 0)
    wrong.push_back(std::to_string(r.inverted_end) + " inverted elements at the end");

  std::vector<std::string> notes;
  if (c.checks.probe_distance && !prow.empty()) {
    const ProbePair& pp = *c.checks.probe_distance;
    const auto a = probe_point(d.scene, pp.a), b = probe_point(d.scene, pp.b);
    double worst = 0;
    double d0 = 0;
    for (const auto& at : prow) {
      if (!at.count(pp.a) || !at.count(pp.b) || !a || !b) continue;
      const double dist = ((*a + at.at(pp.a)) - (*b + at.at(pp.b))).norm();
      if (d0 == 0) d0 = dist;
      worst = std::max(worst, std::abs(dist / d0 - 1));
    }
    notes.push_back("|" + pp.a + "-" + pp.b + "| changed by " + fmt(worst));
    if (!(worst <= pp.tolerance))
      wrong.push_back("the distance " + pp.a + "-" + pp.b + " changed by " + fmt(worst) + " (bound " + fmt(pp.tolerance) + ")");
  }
  if (c.checks.untwist && !prow.empty()) {
    // The angle of x_b - x_a about x, unwrapped from initial_deg: the end
    // turns by far less than 180 degrees between output times.
    const ProbePair& pp = *c.checks.untwist;
    const auto a = probe_point(d.scene, pp.a), b = probe_point(d.scene, pp.b);
    double angle = pp.initial_deg;
    for (const auto& at : prow) {
      if (!at.count(pp.a) || !at.count(pp.b) || !a || !b) continue;
      const Vec3 e = (*b + at.at(pp.b)) - (*a + at.at(pp.a));
      const double raw = std::atan2(e.z(), e.y()) * 180 / M_PI;
      angle += std::remainder(raw - angle, 360.0);
    }
    notes.push_back("end angle " + fmt(angle) + " deg");
    if (!(std::abs(angle) <= pp.max_final_deg))
      wrong.push_back("the end angle is " + fmt(angle) + " deg at the end (bound " + fmt(pp.max_final_deg) + ")");
  }
  if (c.checks.reference && !prow.empty() && prow.back().count(c.checks.reference->probe)) {
    const Reference& ref = *c.checks.reference;
    const double ratio = prow.back().at(ref.probe)[ref.component] / ref.value;
    notes.push_back(ref.label + " = " + fmt(ratio));
    if ((ref.min && !(ratio >= *ref.min)) || (ref.max && !(ratio <= *ref.max)))
      wrong.push_back(ref.label + " = " + fmt(ratio) + " outside [" + (ref.min ? fmt(*ref.min) : "-inf") + ", " +
                      (ref.max ? fmt(*ref.max) : "inf") + "]");
  }

  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
    return s;
  };
  if (child.timed_out) {
    r.outcome = "BAD";
    r.message = "hang: killed after the timeout of " + fmt(child.wall) + " s";
    const std::string progress = last_progress(err_file);
    if (!progress.empty()) r.message += " (last progress: " + progress + ")";
  } else if (child.signal) {
    r.outcome = "BAD";
    r.message = std::string("crash: ended by signal ") + std::to_string(child.signal) + " (" + strsignal(child.signal) + ")";
  } else if (child.status == 0) {
    if (!have_stats || !r.completed) {
      r.outcome = "BAD";
      r.message = "exit 0 without \"completed\": true in stats.json";
    } else if (r.nan) {
      r.outcome = "BAD";
      r.message = "exit 0 with a non-finite number in the output";
    } else if (!wrong.empty()) {
      r.outcome = "BAD";
      r.message = "exit 0 with a wrong answer: " + join(wrong);
    } else {
      r.outcome = "PASS";
      r.message = join(notes);
    }
  } else {
    const std::string line = error_line(err_file);
    r.completed = false;
    if (line.empty()) {
      r.outcome = "BAD";
      r.message = "exit " + std::to_string(child.status) + " without an error line on stderr";
    } else if (have_stats && stats.value("completed", false)) {
      r.outcome = "BAD";
      r.message = "exit " + std::to_string(child.status) + " but \"completed\": true: " + line;
    } else {
      r.outcome = "CLEAN-FAIL";
      r.message = line;
    }
  }
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch == '\n' ? ' ' : ch;
  }
  return q + "\"";
}

std::string csv_text(const std::vector<Row>& rows) {
  std::string s =
      "case,method,variant,outcome,completed,steps,failures,step_cuts,newton_per_step,max_u,energy_drift,"
      "momentum_drift,nan,inverted_end,wall_s,message\n";
  for (const Row& r : rows) {
    char b[512];
    std::snprintf(b, sizeof b, "%s,%s,%s,%s,%s,%ld,%ld,%ld,%.4g,%.6g,%.4g,%s,%s,%ld,%.3f,", r.case_name.c_str(),
                  r.method.c_str(), r.variant.c_str(), r.outcome.c_str(), r.completed ? "true" : "false", r.steps,
                  r.failures, r.step_cuts, r.newton_per_step, r.max_u, r.energy_drift,
                  std::isnan(r.momentum_drift) ? "" : fmt(r.momentum_drift, 4).c_str(), r.nan ? "true" : "false",
                  r.inverted_end, r.wall);
    s += b + csv_quote(r.message) + "\n";
  }
  return s;
}

std::string md_text(const std::vector<Row>& rows, const std::string& suite, double timeout, double total) {
  std::ostringstream s;
  s << "# bbfem stability\n\n"
    << "Suite `" << suite << "`, timeout " << timeout << " s per run, " << rows.size() << " runs in "
    << fmt(total) << " s.\n\n"
    << "- PASS: exit 0, completed, finite, every check within its bound.\n"
    << "- CLEAN-FAIL: exit 1 with an error line and `completed: false`: the run refused or failed and said so.\n"
    << "- BAD: a crash (signal), a hang (killed at the timeout), NaN in the output of a run that exited 0,\n"
    << "  or exit 0 with a wrong answer: max |u| over the probes beyond 3 diag max(1, |scale|) + |v0| T + |g| T^2/2,\n"
    << "  undamped energy growth max_t(total - total(0)) beyond 5 % of the energy scale,\n"
    << "  linear momentum drift of a free body beyond 1e-3 of sqrt(2 m K_max), angular momentum growth beyond 5 %,\n"
    << "  inverted elements left at the end of a damped inversion-recovery run, a spinning bar's length changed\n"
    << "  by more than its tolerance, a twisted bar not untwisted.\n"
    << "- energy_drift: (max total - min total) / max(kinetic + elastic) over the output times (damping included in\n"
    << "  total, so implicit Euler's numerical dissipation shows here); momentum_drift: max(|p - p0| / p_scale,\n"
    << "  |L - L0| / L_scale), free bodies only; max_u: over the probes; newton: Newton iterations per step.\n\n";
  std::map<std::string, std::map<std::string, int>> tally;
  for (const Row& r : rows) tally[r.method + " " + r.variant][r.outcome]++;
  s << "| method | PASS | CLEAN-FAIL | BAD |\n|---|---|---|---|\n";
  for (const auto& [m, t] : tally) {
    auto n = [&](const char* k) { return t.count(k) ? t.at(k) : 0; };
    s << "| " << m << " | " << n("PASS") << " | " << n("CLEAN-FAIL") << " | " << n("BAD") << " |\n";
  }
  s << "\n| case | method | variant | outcome | steps | fail | cuts | newton | max u | E drift | p drift | inv | s | message |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    std::string msg = r.message;
    if (msg.size() > 160) msg = msg.substr(0, 157) + "...";
    std::replace(msg.begin(), msg.end(), '|', '/');
    s << "| " << r.case_name << " | " << r.method << " | " << r.variant << " | " << r.outcome << " | " << r.steps
      << " | " << r.failures << " | " << r.step_cuts << " | " << fmt(r.newton_per_step, 2) << " | " << fmt(r.max_u)
      << " | " << fmt(r.energy_drift, 2) << " | " << (std::isnan(r.momentum_drift) ? "" : fmt(r.momentum_drift, 2))
      << " | " << r.inverted_end << " | " << fmt(r.wall, 2) << " | " << msg << " |\n";
  }
  return s.str();
}

}  // namespace

int stability_command(const std::vector<std::string>& args) {
  std::string out_dir = "out", suite;
  std::vector<std::string> only_cases, methods = kMethods;
  double timeout = 120;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error("bbfem stability: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--out") out_dir = value();
    else if (a == "--suite") suite = value();
    else if (a == "--cases") only_cases = split_list(value());
    else if (a == "--methods") {
      methods = split_list(value());
      for (const std::string& m : methods)
        if (std::find(kMethods.begin(), kMethods.end(), m) == kMethods.end())
          throw std::runtime_error("bbfem stability: --methods: unknown method '" + m +
                                   "' (expected implicit-euler, generalized-alpha, ida, arkode)");
      if (methods.empty()) throw std::runtime_error("bbfem stability: --methods: no method given");
    } else if (a == "--timeout") {
      const std::string& v = value();
      char* end = nullptr;
      timeout = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(timeout > 0) || !std::isfinite(timeout))
        throw std::runtime_error("bbfem stability: --timeout: expected a positive number of seconds, got '" + v + "'");
    } else throw std::runtime_error("bbfem stability: unknown option " + a + "\n" + kUsage);
  }
  if (suite.empty()) suite = default_suite();
  std::vector<Case> cases = load_suite(suite);
  if (!only_cases.empty()) {
    std::vector<Case> chosen;
    for (const std::string& name : only_cases) {
      auto it = std::find_if(cases.begin(), cases.end(), [&](const Case& c) { return c.name == name; });
      if (it == cases.end()) throw std::runtime_error("bbfem stability: --cases: no case '" + name + "' in " + suite);
      chosen.push_back(*it);
    }
    cases = chosen;
  }
  // Every scene is checked before any run, so a bad one is one error line.
  std::vector<CaseData> data;
  for (const Case& c : cases) data.push_back(case_data(c));

  fs::create_directories(fs::path(out_dir) / "runs");
  std::size_t total_runs = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) total_runs += runs_for(data[k].scene, cases[k].checks, methods).size();
  Timer clock;
  std::vector<Row> rows;
  int bad = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    for (const Run& run : runs_for(data[k].scene, cases[k].checks, methods)) {
      const fs::path dir = fs::path(out_dir) / "runs" / cases[k].name / (run.method + "-" + run.variant);
      fs::remove_all(dir);
      fs::create_directories(dir);
      const std::string out_file = (dir / "stdout.txt").string(), err_file = (dir / "stderr.txt").string();
      const std::vector<std::string> child_args = {
          "bbfem", "run", cases[k].scene_path, "--out", dir.string(), "--set", "integrator=" + run.integrator.dump()};
      const ChildResult child = run_child(child_args, out_file, err_file, timeout);
      Row r;
      r.case_name = cases[k].name;
      r.method = run.method;
      r.variant = run.variant;
      assess(cases[k], data[k], child, dir.string(), err_file, r);
      if (r.outcome == "BAD") ++bad;
      std::fprintf(stderr, "bbfem stability: [%zu/%zu] %s %s %s: %s (%.2f s)%s%s\n", rows.size() + 1, total_runs,
                   r.case_name.c_str(), r.method.c_str(), r.variant.c_str(), r.outcome.c_str(), r.wall,
                   r.message.empty() ? "" : " ", r.message.c_str());
      rows.push_back(r);
      write_file_atomically((fs::path(out_dir) / "stability.csv").string(), csv_text(rows));
    }
  }
  write_file_atomically((fs::path(out_dir) / "stability.md").string(), md_text(rows, suite, timeout, clock.seconds()));
  int pass = 0, clean = 0;
  for (const Row& r : rows) {
    if (r.outcome == "PASS") ++pass;
    else if (r.outcome == "CLEAN-FAIL") ++clean;
  }
  std::printf("stability: %zu runs in %.1f s: %d PASS, %d CLEAN-FAIL, %d BAD -> %s/stability.csv, stability.md\n",
              rows.size(), clock.seconds(), pass, clean, bad, out_dir.c_str());
  return bad ? 1 : 0;
}

}  // namespace bbfem::cli
