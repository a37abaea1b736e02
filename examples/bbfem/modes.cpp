#include "modes.hpp"

#include <bbfem/fem/modal_analysis.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/io/vtu_writer.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>
#include <bbfem/scene/scene.hpp>
#include <bbfem/util/timer.hpp>
#include "scene_setup.hpp"
#include "stats.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <regex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bbfem::cli {

namespace {

constexpr const char* kModesUsage = "usage: bbfem modes SCENE.json [--count k] [--out DIR] [--set key.path=value ...]";

struct ModesArgs {
  std::string scene_path, out_dir = "out";
  std::vector<std::string> overrides;
  int count = 6;
};

int parse_count(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long k = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end == text.c_str() || *end != '\0' || errno == ERANGE || k < 1 || k > 1000000)
    throw std::runtime_error("bbfem modes: --count: expected a whole number >= 1, got '" + text + "'");
  return static_cast<int>(k);
}

ModesArgs parse(const std::vector<std::string>& args) {
  ModesArgs m;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error("bbfem modes: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--out") m.out_dir = value();
    else if (a == "--set") m.overrides.push_back(value());
    else if (a == "--count") m.count = parse_count(value());
    else if (a.rfind("--", 0) == 0) throw std::runtime_error("bbfem modes: unknown option " + a);
    else if (m.scene_path.empty()) m.scene_path = a;
    else throw std::runtime_error("bbfem modes: more than one scene file given ('" + a + "')");
  }
  if (m.scene_path.empty()) throw std::runtime_error(std::string("bbfem modes: no scene file given\n") + kModesUsage);
  if (m.out_dir.empty()) throw std::runtime_error("bbfem modes: --out: expected a folder, got ''");
  return m;
}

char* mode_file(char (&name)[32], int mode) {
  std::snprintf(name, sizeof name, "mode_%03d.vtu", mode);
  return name;
}

/// Removes mode_NNN.vtu files of an earlier run with more modes, so that
/// the folder holds the modes of this run alone.
void remove_stale_modes(const std::filesystem::path& dir, int count) {
  namespace fs = std::filesystem;
  static const std::regex pattern("mode_([0-9]{3,7})\\.vtu");
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, pattern) && std::stol(m[1].str()) > count) fs::remove(e.path(), ec);
  }
}

}  // namespace

int modes_command(const std::vector<std::string>& args) {
  Timer total;
  const ModesArgs a = parse(args);
  if (!lanczos_available())
    throw std::runtime_error(
        "bbfem modes: needs Spectra (Debian package libspectra-dev), which this build of bbfem was configured "
        "without; install it and configure again");
  std::vector<std::string> notes;
  const Scene scene = load_scene(a.scene_path, a.overrides, &notes);
  for (const std::string& note : notes) std::cerr << "note: " << note << "\n";
  std::cerr << "note: bbfem modes: the undamped modes of the model linearised at rest; the scene's integrator, time, "
               "loads, gravity, damping, initial state and probes are not used\n";
  const Problem problem = set_up(scene, a.out_dir);
  const Model& model = *problem.model;
  const int n = model.num_free();
  if (n < 2) throw std::runtime_error(scene.source + ": fixed: the scene leaves " + std::to_string(n) + " free DOFs");
  if (a.count > n - 1)
    throw std::runtime_error("bbfem modes: --count: expected at most " + std::to_string(n - 1) +
                             " (the scene's free DOFs - 1), got " + std::to_string(a.count));

  std::cerr << "modes: " << n << " dofs, the lowest " << a.count << " modes by shift-invert Lanczos ...\n";
  ModalOptions options;
  options.count = a.count;
  const ModalResult r = modal_analysis(problem.model, options);
  std::cerr << "modes: " << r.restarts << " Lanczos restarts, " << r.solves << " solves with " << r.linear_solver
            << ", " << r.seconds_assembly + r.seconds_eigen << " s";
  if (r.zero_modes) std::cerr << "; " << r.zero_modes << " zero modes (free rigid motions)";
  std::cerr << "\n";

  // The VTU fields, all before the first file is written.
  Eigen::Vector3d lo = model.mesh.vertices.front(), hi = lo;
  for (const Vec3& x : model.mesh.vertices) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double target = kModeShapeScale * (hi - lo).norm();
  std::vector<VtuFields> frames(a.count);
  std::vector<double> scales(a.count);
  for (int i = 0; i < a.count; ++i) {
    const Eigen::VectorXd full = expand_from_free(model, r.shapes.col(i));
    const Eigen::VectorXd nodal = bb_to_lagrange_nodes(model.space, full);
    double largest = 0;
    for (Eigen::Index j = 0; j < nodal.size() / 3; ++j) largest = std::max(largest, nodal.segment<3>(3 * j).norm());
    scales[i] = largest > 0 ? target / largest : 0;
    frames[i].displacement = scales[i] * full;
  }

  Timer output;
  namespace fs = std::filesystem;
  const fs::path dir(a.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::runtime_error("bbfem modes: --out: cannot create the folder " + a.out_dir);
  remove_stale_modes(dir, a.count);
  std::vector<std::pair<double, std::string>> collection;
  std::string csv = "mode,frequency_hz\n";
  nlohmann::json modes = nlohmann::json::array();
  char name[32], row[64];
  for (int i = 0; i < a.count; ++i) {
    write_vtu((dir / mode_file(name, i + 1)).string(), model.space, model.mesh, frames[i]);
    collection.emplace_back(i + 1, name);
    std::snprintf(row, sizeof row, "%d,%.17g\n", i + 1, r.frequency_hz[i]);
    csv += row;
    modes.push_back({{"mode", i + 1},
                     {"frequency_hz", r.frequency_hz[i]},
                     {"omega", r.omega[i]},
                     {"eigenvalue", r.eigenvalues[i]},
                     {"zero", static_cast<bool>(r.zero[i])},
                     {"backward_error", r.backward_errors[i]},
                     {"vtu", name},
                     {"vtu_scale", scales[i]}});
  }
  write_pvd((dir / "modes.pvd").string(), collection);
  write_file_atomically((dir / "modes.csv").string(), csv);
  const LinearSolverStats& s = r.solver_stats;
  const nlohmann::json stats = {
      {"method", "modes"},
      {"threads", max_threads()},
      {"settings",
       {{"count", a.count},
        {"degree", model.degree()},
        {"eigenvalue_scale", r.eigenvalue_scale},
        {"shift", r.shift},
        {"shift_fraction", options.shift_fraction},
        {"zero_threshold", options.zero_threshold},
        {"tolerance", options.tolerance},
        {"mode_shape_scale", kModeShapeScale}}},
      {"mesh", mesh_stats(model)},
      {"counters", {{"restarts", r.restarts}, {"solves", r.solves}, {"zero_modes", r.zero_modes}}},
      {"linear_solver",
       {{"name", r.linear_solver},
        {"factorizations", s.factorizations},
        {"solves", s.solves},
        {"fallbacks", s.fallbacks},
        {"seconds_factorization", s.seconds_factorization},
        {"seconds_solve", s.seconds_solve},
        {"max_backward_error", s.max_backward_error},
        {"condition_estimate", s.condition_estimate}}},
      {"modes", modes},
      {"seconds",
       {{"setup", problem.seconds_setup},
        {"assembly", r.seconds_assembly},
        {"eigen", r.seconds_eigen},
        {"output", output.seconds()},
        {"total", problem.seconds_setup + total.seconds()}}},
      {"completed", true}};
  write_file_atomically((dir / "stats.json").string(), stats.dump(2) + "\n");

  std::cout << "modes: " << a.count << " modes of " << n << " dofs";
  if (r.zero_modes) std::cout << " (" << r.zero_modes << " zero)";
  std::cout << ", lowest nonzero ";
  bool any = false;
  for (int i = 0; i < a.count; ++i)
    if (!r.zero[i]) {
      std::cout << r.frequency_hz[i] << " Hz";
      any = true;
      break;
    }
  if (!any) std::cout << "none";
  std::cout << ", " << problem.seconds_setup + total.seconds() << " s -> " << a.out_dir << "\n";
  return 0;
}

}  // namespace bbfem::cli
