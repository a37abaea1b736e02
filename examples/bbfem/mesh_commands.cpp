#include "mesh_commands.hpp"

#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/mesh_quality.hpp>
#include <bbfem/meshing/surface_mesher.hpp>
#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace bbfem::cli {

const char* const kMeshUsage =
    "       bbfem mesh SURFACE.off|.obj|.stl --out MESH [--cell-size h] [--facet-size s]\n"
    "                  [--facet-distance d] [--facet-angle deg] [--radius-edge-ratio r]\n"
    "                  [--feature-angle deg | --no-features] [--edge-size e] [--seed N]\n"
    "                  [--odt | --lloyd] [--no-perturb] [--no-exude] [--no-optimize]\n"
    "                  [--sliver-bound deg]\n"
    "       bbfem info MESH|SURFACE [--bins N]\n";

namespace {

double parse_number(const std::string& command, const std::string& option, const std::string& text) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double x = 0;
  char rest = 0;
  if (!(in >> x) || (in >> rest) || !std::isfinite(x))
    throw std::runtime_error(command + ": " + option + ": expected a number, got '" + text + "'");
  return x;
}

long long parse_integer(const std::string& command, const std::string& option, const std::string& text,
                        long long lo, long long hi) {
  std::size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || n < lo || n > hi) {
    std::ostringstream s;
    s << command << ": " << option << ": expected an integer in [" << lo << ", " << hi << "], got '" << text
      << "'";
    throw std::runtime_error(s.str());
  }
  return n;
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_surface_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".off" || ext == ".obj" || ext == ".stl";
}

void print_surface_info(const std::string& path, const SurfaceInfo& s, std::ostream& out) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << std::setprecision(6);
  o << "surface: " << path << " (closed, consistently oriented, no self-intersections)\n"
    << "vertices: " << s.vertices << "\n"
    << "faces: " << s.faces << "\n"
    << "connected components: " << s.components << "\n"
    << "enclosed volume: " << s.volume << "\n"
    << "area: " << s.area << "\n"
    << "bounding box: [" << s.min.x() << ", " << s.min.y() << ", " << s.min.z() << "] .. [" << s.max.x()
    << ", " << s.max.y() << ", " << s.max.z() << "]\n";
  if (s.reoriented) o << "note: the faces point inwards\n";
  if (s.merged_points) o << "note: " << s.merged_points << " duplicate points merged\n";
  out << o.str();
}

}  // namespace

int mesh_command(const std::vector<std::string>& args) {
  const std::string cmd = "bbfem mesh";
  std::string surface, out;
  SurfaceMeshOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw std::runtime_error(cmd + ": " + a + " needs a value");
      return args[++i];
    };
    auto length = [&]() {
      const double x = parse_number(cmd, a, value());
      if (!(x > 0)) throw std::runtime_error(cmd + ": " + a + ": expected a length > 0, got '" + args[i] + "'");
      return x;
    };
    if (a == "--out") out = value();
    else if (a == "--cell-size") o.cell_size = length();
    else if (a == "--facet-size") o.facet_size = length();
    else if (a == "--facet-distance") o.facet_distance = length();
    else if (a == "--edge-size") o.edge_size = length();
    else if (a == "--facet-angle") o.facet_angle = parse_number(cmd, a, value());
    else if (a == "--radius-edge-ratio") o.cell_radius_edge_ratio = parse_number(cmd, a, value());
    else if (a == "--feature-angle") o.feature_angle = parse_number(cmd, a, value());
    else if (a == "--sliver-bound") o.sliver_bound = parse_number(cmd, a, value());
    else if (a == "--no-features") o.feature_angle = 0;
    else if (a == "--seed")
      o.seed = static_cast<unsigned>(parse_integer(cmd, a, value(), 0, std::numeric_limits<unsigned>::max()));
    else if (a == "--odt") o.odt = true;
    else if (a == "--lloyd") o.lloyd = true;
    else if (a == "--perturb") o.perturb = true;
    else if (a == "--exude") o.exude = true;
    else if (a == "--no-perturb") o.perturb = false;
    else if (a == "--no-exude") o.exude = false;
    else if (a == "--no-optimize") o.odt = o.lloyd = o.perturb = o.exude = false;
    else if (a.rfind("--", 0) == 0) throw std::runtime_error(cmd + ": unknown option " + a);
    else if (surface.empty()) surface = a;
    else throw std::runtime_error(cmd + ": more than one surface given ('" + a + "')");
  }
  if (surface.empty()) throw std::runtime_error(cmd + ": no surface file given");
  if (out.empty()) throw std::runtime_error(cmd + ": no output mesh given (--out MESH)");
  check_surface_mesh_options(o, cmd);

  Timer timer;
  if (surface_meshing_available())
    std::cerr << "meshing " << surface << " with " << surface_mesher_version() << "\n" << std::flush;
  SurfaceMeshReport report;
  const TetMesh mesh = mesh_surface(surface, o, &report);
  const double seconds = timer.seconds();
  write_mesh(mesh, out);

  const MeshQuality q = mesh_quality(mesh);
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::setprecision(6);
  s << "wrote " << out << ": " << q.vertices << " vertices, " << q.tets << " tets\n"
    << "options: cell_size " << report.options.cell_size << ", facet_size " << report.options.facet_size
    << ", facet_distance " << report.options.facet_distance << ", facet_angle " << report.options.facet_angle
    << ", radius_edge_ratio " << report.options.cell_radius_edge_ratio << ", feature_angle "
    << report.options.feature_angle << ", seed " << report.options.seed << ", optimize"
    << (o.odt ? " odt" : "") << (o.lloyd ? " lloyd" : "") << (o.perturb ? " perturb" : "")
    << (o.exude ? " exude" : "") << (!(o.odt || o.lloyd || o.perturb || o.exude) ? " none" : "")
    << ", sliver_bound " << report.options.sliver_bound << "\n"
    << "feature edges in the mesh: " << report.feature_edges << "\n"
    << "volume: " << q.volume << " (surface encloses " << report.surface.volume << ", error "
    << std::setprecision(3) << 100 * (q.volume - report.surface.volume) / report.surface.volume << " %)\n"
    << std::fixed << std::setprecision(2) << "dihedral angle (degrees): min " << q.min_dihedral << ", max "
    << q.max_dihedral << "\n"
    << std::setprecision(4) << "radius ratio: min " << q.min_radius_ratio << ", mean " << q.mean_radius_ratio
    << "\n"
    << std::setprecision(2) << "seconds: check " << report.seconds_check << ", refine "
    << report.seconds_refine << ", optimize " << report.seconds_optimize << ", total " << seconds << "\n";
  std::cout << s.str();
  return 0;
}

int info_command(const std::vector<std::string>& args) {
  const std::string cmd = "bbfem info";
  std::string path;
  MeshQualityOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--bins") {
      if (i + 1 >= args.size()) throw std::runtime_error(cmd + ": --bins needs a value");
      options.histogram_bins = static_cast<int>(parse_integer(cmd, a, args[++i], 1, 1000));
    } else if (a.rfind("--", 0) == 0) {
      throw std::runtime_error(cmd + ": unknown option " + a);
    } else if (path.empty()) {
      path = a;
    } else {
      throw std::runtime_error(cmd + ": more than one file given ('" + a + "')");
    }
  }
  if (path.empty()) throw std::runtime_error(cmd + ": no mesh file given");
  if (is_surface_file(path)) {
    print_surface_info(path, check_surface(path), std::cout);
    return 0;
  }
  // Inverted, flat and duplicate tets are read so that they are counted.
  const TetMesh mesh = read_mesh_for_inspection(path);
  std::cout << "mesh: " << path << "\n";
  print_mesh_quality(mesh_quality(mesh, options), std::cout);
  return 0;
}

}  // namespace bbfem::cli
