// bbfem: quadratic Bernstein–Bézier tetrahedral FEM from the command line.
//
//   bbfem run SCENE.json [--out DIR] [--set key.path=value ...]
//   bbfem mesh SURFACE --out MESH [--cell-size h ...]   (CGAL Mesh_3)
//   bbfem info MESH|SURFACE
//
// Every error a user can cause ends the program with status 1 and one line
// on stderr naming the file, line or key; nothing is written before the
// scene, the mesh and the probes have all been checked.
#include "mesh_commands.hpp"
#include "run_dynamic.hpp"
#include "run_static.hpp"
#include "scene.hpp"
#include "scene_setup.hpp"

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: bbfem run SCENE.json [--out DIR] [--set key.path=value ...]\n"
    "       bbfem help\n";

std::string usage() { return std::string(kUsage) + bbfem::cli::kMeshUsage; }

int run(const std::vector<std::string>& args) {
  std::string scene_path, out_dir = "out";
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error("bbfem run: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--out") out_dir = value();
    else if (a == "--set") overrides.push_back(value());
    else if (a.rfind("--", 0) == 0) throw std::runtime_error("bbfem run: unknown option " + a);
    else if (scene_path.empty()) scene_path = a;
    else throw std::runtime_error("bbfem run: more than one scene file given ('" + a + "')");
  }
  if (scene_path.empty()) throw std::runtime_error("bbfem run: no scene file given\n" + std::string(kUsage));
  const bbfem::Scene scene = bbfem::load_scene(scene_path, overrides);
  bbfem::check_supported(scene);
  const bbfem::cli::Problem problem = bbfem::cli::set_up(scene, out_dir);
  switch (scene.integrator.method) {
    case bbfem::IntegratorSpec::Method::static_solve: bbfem::cli::run_static(problem, out_dir); break;
    case bbfem::IntegratorSpec::Method::implicit_euler: bbfem::cli::run_dynamic(problem, out_dir); break;
    default: throw std::runtime_error(scene.source + ": integrator.method: not supported yet");
  }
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
    if (command == "run") return run(args);
    if (command == "mesh") return bbfem::cli::mesh_command(args);
    if (command == "info") return bbfem::cli::info_command(args);
    std::cerr << "bbfem: unknown command '" << command << "'\n" << usage();
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
