// bbfem: quadratic Bernstein–Bézier tetrahedral FEM from the command line.
//
//   bbfem run SCENE.json [--out DIR] [--set key.path=value ...]
//             [--checkpoint-every T] [--resume [DIR]]
//   bbfem compare SCENE.json [--out DIR] [--set key.path=value ...]
//                 [--cache DIR | --no-cache] [--methods m1,m2]
//   bbfem modes SCENE.json [--count k] [--out DIR] [--set key.path=value ...]
//   bbfem mesh SURFACE --out MESH [--cell-size h ...]   (CGAL Mesh_3)
//   bbfem info MESH|SURFACE
//   bbfem stability [--out DIR] [--cases a,b] [--methods x,y] [--timeout S] [--suite DIR]
//
// Every error a user can cause ends the program with status 1 and one line
// on stderr naming the file, line or key; nothing is written before the
// scene, the mesh and the probes have all been checked.
#include "compare.hpp"
#include "mesh_commands.hpp"
#include "modes.hpp"
#include "run_dynamic.hpp"
#include "run_static.hpp"
#include <bbfem/scene/scene.hpp>
#include "scene_setup.hpp"
#include "stability.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: bbfem run SCENE.json [--out DIR] [--set key.path=value ...]\n"
    "                 [--checkpoint-every T] [--resume [DIR]]\n"
    "       bbfem compare SCENE.json [--out DIR] [--set key.path=value ...] [--cache DIR | --no-cache]\n"
    "                     [--methods implicit-euler,generalized-alpha,ida,arkode]\n"
    "       bbfem modes SCENE.json [--count k] [--out DIR] [--set key.path=value ...]\n"
    "       bbfem stability [--out DIR] [--cases a,b] [--methods x,y] [--timeout S] [--suite DIR]\n"
    "       bbfem help\n";

std::string usage() { return std::string(kUsage) + bbfem::cli::kMeshUsage; }

/// `run` and `compare`: SCENE.json [--out DIR] [--set key.path=value ...].
int scene_command(const std::string& command, const std::vector<std::string>& args) {
  std::string scene_path, out_dir = "out";
  std::vector<std::string> overrides;
  bbfem::cli::RunControl control;
  bbfem::cli::CompareOptions compare;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error("bbfem " + command + ": " + a + " needs a value");
      return args[++i];
    };
    if (a == "--out") out_dir = value();
    else if (a == "--set") overrides.push_back(value());
    else if (command == "run" && a == "--checkpoint-every") {
      const std::string& text = value();
      char* end = nullptr;
      control.checkpoint_every = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !std::isfinite(control.checkpoint_every) ||
          !(control.checkpoint_every > 0))
        throw std::runtime_error("bbfem run: --checkpoint-every: expected simulated seconds > 0, got '" + text + "'");
    } else if (command == "run" && a == "--resume") {
      control.resume = true;
      // `--resume DIR`: the output folder to continue (a folder, not the scene).
      std::error_code ec;
      if (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0 && std::filesystem::is_directory(args[i + 1], ec))
        out_dir = args[++i];
    } else if (command == "compare" && a == "--cache") {
      compare.cache_dir = value();
    } else if (command == "compare" && a == "--no-cache") {
      compare.use_cache = false;
    } else if (command == "compare" && a == "--methods") {
      std::string list = value();
      for (std::size_t start = 0, comma; start <= list.size(); start = comma + 1) {
        comma = std::min(list.find(',', start), list.size());
        compare.methods.push_back(list.substr(start, comma - start));
      }
    }
    else if (a.rfind("--", 0) == 0) throw std::runtime_error("bbfem " + command + ": unknown option " + a);
    else if (scene_path.empty()) scene_path = a;
    else throw std::runtime_error("bbfem " + command + ": more than one scene file given ('" + a + "')");
  }
  if (scene_path.empty()) throw std::runtime_error("bbfem " + command + ": no scene file given\n" + std::string(kUsage));
  std::vector<std::string> notes;
  const bbfem::Scene scene = bbfem::load_scene(scene_path, overrides, &notes);
  for (const std::string& note : notes) std::cerr << "note: " << note << "\n";
  bbfem::check_supported(scene);
  if (command == "compare" && scene.integrator.method == bbfem::IntegratorSpec::Method::static_solve)
    throw std::runtime_error(scene.source + ": integrator.method: compare needs a time-dependent scene, not 'static'");
  if ((control.resume || control.checkpoint_every > 0) &&
      scene.integrator.method == bbfem::IntegratorSpec::Method::static_solve)
    throw std::runtime_error(scene.source + ": integrator.method: --checkpoint-every and --resume need a " +
                             "time-dependent scene, not 'static'");
  // From here on SIGINT / SIGTERM stop a time-dependent run cleanly at its next output time.
  if (command == "run" && scene.integrator.method != bbfem::IntegratorSpec::Method::static_solve)
    bbfem::cli::install_interrupt_handlers();
  const bbfem::cli::Problem problem = bbfem::cli::set_up(scene, out_dir);
  if (command == "compare") bbfem::cli::run_compare(problem, out_dir, compare);
  else if (scene.integrator.method == bbfem::IntegratorSpec::Method::static_solve) bbfem::cli::run_static(problem, out_dir);
  else return bbfem::cli::run_dynamic(problem, out_dir, control);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    std::cout << usage();
    return args.empty() ? 1 : 0;
  }
  try {
    const std::string command = args[0];
    args.erase(args.begin());
    if (command == "run" || command == "compare") return scene_command(command, args);
    if (command == "modes") return bbfem::cli::modes_command(args);
    if (command == "stability") return bbfem::cli::stability_command(args);
    if (command == "mesh") return bbfem::cli::mesh_command(args);
    if (command == "info") return bbfem::cli::info_command(args);
    std::cerr << "bbfem: unknown command '" << command << "'\n" << usage();
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
