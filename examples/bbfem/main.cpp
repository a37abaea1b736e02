// bbfem: quadratic Bernstein–Bézier tetrahedral FEM from the command line.
//
//   bbfem run SCENE.json [--out DIR] [--set key.path=value ...]
//   bbfem compare SCENE.json [--out DIR] [--set key.path=value ...]
//   bbfem mesh SURFACE --out MESH [--cell-size h ...]   (CGAL Mesh_3)
//   bbfem info MESH|SURFACE
//   bbfem stability [--out DIR] [--cases a,b] [--methods x,y] [--timeout S] [--suite DIR]
//
// Every error a user can cause ends the program with status 1 and one line
// on stderr naming the file, line or key; nothing is written before the
// scene, the mesh and the probes have all been checked.
#include "compare.hpp"
#include "mesh_commands.hpp"
#include "run_dynamic.hpp"
#include "run_static.hpp"
#include <bbfem/scene/scene.hpp>
#include "scene_setup.hpp"
#include "stability.hpp"

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: bbfem run SCENE.json [--out DIR] [--set key.path=value ...]\n"
    "       bbfem compare SCENE.json [--out DIR] [--set key.path=value ...]\n"
    "       bbfem stability [--out DIR] [--cases a,b] [--methods x,y] [--timeout S] [--suite DIR]\n"
    "       bbfem help\n";

std::string usage() { return std::string(kUsage) + bbfem::cli::kMeshUsage; }

/// `run` and `compare`: SCENE.json [--out DIR] [--set key.path=value ...].
int scene_command(const std::string& command, const std::vector<std::string>& args) {
  std::string scene_path, out_dir = "out";
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error("bbfem " + command + ": " + a + " needs a value");
      return args[++i];
    };
    if (a == "--out") out_dir = value();
    else if (a == "--set") overrides.push_back(value());
    else if (a.rfind("--", 0) == 0) throw std::runtime_error("bbfem " + command + ": unknown option " + a);
    else if (scene_path.empty()) scene_path = a;
    else throw std::runtime_error("bbfem " + command + ": more than one scene file given ('" + a + "')");
  }
  if (scene_path.empty()) throw std::runtime_error("bbfem " + command + ": no scene file given\n" + std::string(kUsage));
  const bbfem::Scene scene = bbfem::load_scene(scene_path, overrides);
  bbfem::check_supported(scene);
  if (command == "compare" && scene.integrator.method == bbfem::IntegratorSpec::Method::static_solve)
    throw std::runtime_error(scene.source + ": integrator.method: compare needs a time-dependent scene, not 'static'");
  const bbfem::cli::Problem problem = bbfem::cli::set_up(scene, out_dir);
  if (command == "compare") bbfem::cli::run_compare(problem, out_dir);
  else if (scene.integrator.method == bbfem::IntegratorSpec::Method::static_solve) bbfem::cli::run_static(problem, out_dir);
  else bbfem::cli::run_dynamic(problem, out_dir);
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
