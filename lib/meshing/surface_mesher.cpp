// The CGAL-free half of surface meshing: options, the cache, and the
// dispatch to lib/meshing/details/mesh_3.cpp (compiled only with BBFEM_HAVE_CGAL).
#include <bbfem/meshing/surface_mesher.hpp>
#include <bbfem/util/error.hpp>

#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/util/timer.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace bbfem {

namespace {

[[noreturn]] void no_cgal(const std::string& path) {
  throw InputError(path + ": surface meshing needs CGAL, and this build has no CGAL (configure with -DBBFEM_WITH_CGAL=ON)");
}

// Bump when a change of the meshing code changes its output, so that stale
// cached meshes are not reused.
constexpr const char* kAlgorithmTag = "bbfem-surface-mesher/1";

std::string hex_double(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

}  // namespace

bool surface_meshing_available() {
#ifdef BBFEM_HAVE_CGAL
  return true;
#else
  return false;
#endif
}

std::string surface_mesher_version() {
#ifdef BBFEM_HAVE_CGAL
  return detail::cgal_version();
#else
  return "none";
#endif
}

void check_surface_mesh_options(const SurfaceMeshOptions& o, const std::string& source) {
  auto fail = [&](const std::string& what) {
    throw InputError(source + ": " + what);
  };
  auto size = [&](double v, const char* name) {
    if (!std::isfinite(v) || v < 0) fail(std::string(name) + " must be a finite length >= 0 (0: automatic)");
  };
  size(o.cell_size, "cell_size");
  size(o.facet_size, "facet_size");
  size(o.facet_distance, "facet_distance");
  size(o.edge_size, "edge_size");
  if (!(o.facet_angle > 0 && o.facet_angle <= 30)) fail("facet_angle must lie in (0, 30] degrees");
  if (!(o.cell_radius_edge_ratio >= 2) || !std::isfinite(o.cell_radius_edge_ratio))
    fail("cell_radius_edge_ratio must be a finite number >= 2");
  if (!(o.feature_angle >= 0 && o.feature_angle <= 180))
    fail("feature_angle must lie in [0, 180] degrees (0: no sharp features)");
  if (!(o.sliver_bound >= 0 && o.sliver_bound < 90)) fail("sliver_bound must lie in [0, 90) degrees");
  if (o.odt && o.lloyd) fail("choose at most one of ODT and Lloyd optimisation");
}

SurfaceMeshOptions resolve_surface_mesh_options(const SurfaceMeshOptions& options, double diagonal) {
  SurfaceMeshOptions o = options;
  if (o.cell_size == 0) o.cell_size = diagonal / 15;
  if (o.facet_size == 0) o.facet_size = o.cell_size;
  if (o.facet_distance == 0) o.facet_distance = o.facet_size / 10;
  if (o.edge_size == 0) o.edge_size = o.facet_size;
  return o;
}

SurfaceInfo check_surface(const std::string& path) {
#ifdef BBFEM_HAVE_CGAL
  return detail::cgal_check_surface(path);
#else
  no_cgal(path);
#endif
}

TetMesh mesh_surface(const std::string& path, const SurfaceMeshOptions& options,
                     SurfaceMeshReport* report) {
  check_surface_mesh_options(options, path);
#ifdef BBFEM_HAVE_CGAL
  SurfaceMeshReport local;
  SurfaceMeshReport& r = report ? *report : local;
  TetMesh mesh = detail::cgal_mesh_surface(path, options, r);
  validate_mesh(mesh, path + ": the tet mesh made by Mesh_3");
  return mesh;
#else
  (void)report;
  no_cgal(path);
#endif
}

std::uint64_t surface_mesh_key(const std::string& path, const SurfaceMeshOptions& o) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the surface file");
  std::uint64_t h = fnv1a64(nullptr, 0);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv1a64(buf.data(), static_cast<std::size_t>(in.gcount()), h);
  }
  if (in.bad()) throw InputError(path + ": cannot read the surface file");
  // The options as given (0 = automatic is a choice of its own: the default
  // depends only on the file, which is hashed already).
  std::ostringstream s;
  s << '\n' << kAlgorithmTag << " cell_size=" << hex_double(o.cell_size)
    << " facet_size=" << hex_double(o.facet_size) << " facet_distance=" << hex_double(o.facet_distance)
    << " facet_angle=" << hex_double(o.facet_angle)
    << " cell_radius_edge_ratio=" << hex_double(o.cell_radius_edge_ratio)
    << " feature_angle=" << hex_double(o.feature_angle) << " edge_size=" << hex_double(o.edge_size)
    << " seed=" << o.seed << " odt=" << o.odt << " lloyd=" << o.lloyd << " perturb=" << o.perturb
    << " exude=" << o.exude << " sliver_bound=" << hex_double(o.sliver_bound);
  const std::string tail = s.str();
  return fnv1a64(tail.data(), tail.size(), h);
}

std::string surface_mesh_key_hex(std::uint64_t key) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(key));
  return buf;
}

CachedSurfaceMesh mesh_surface_cached(const std::string& path, const SurfaceMeshOptions& options,
                                      const std::string& cache_dir, std::ostream* log) {
  namespace fs = std::filesystem;
  check_surface_mesh_options(options, path);
  CachedSurfaceMesh result;
  if (!cache_dir.empty()) {
    result.cache_file =
        (fs::path(cache_dir) / (surface_mesh_key_hex(surface_mesh_key(path, options)) + ".mesh")).string();
    std::error_code ec;
    if (fs::is_regular_file(result.cache_file, ec)) {
      try {
        result.mesh = read_mesh(result.cache_file);
        result.from_cache = true;
        if (log)
          *log << "using cached mesh " << result.cache_file << " for " << path << " ("
               << result.mesh.num_vertices() << " vertices, " << result.mesh.num_tets() << " tets)\n";
        return result;
      } catch (const std::exception& e) {
        if (log) *log << "ignoring unreadable cached mesh: " << e.what() << "\n";
      }
    }
  }
  if (!surface_meshing_available()) no_cgal(path);
  if (log) {
    *log << "meshing " << path;
    if (!result.cache_file.empty()) *log << " (cached as " << result.cache_file << ")";
    *log << "\n" << std::flush;
  }
  Timer timer;
  SurfaceMeshReport report;
  result.mesh = mesh_surface(path, options, &report);
  if (log)
    *log << "meshed " << path << ": " << result.mesh.num_vertices() << " vertices, "
         << result.mesh.num_tets() << " tets in " << timer.seconds() << " s (cell_size "
         << report.options.cell_size << ", facet_distance " << report.options.facet_distance << ", "
         << report.feature_edges << " feature edges)\n";
  if (!result.cache_file.empty()) {
    std::error_code ec;
    fs::create_directories(fs::path(result.cache_file).parent_path(), ec);
    if (ec)
      throw InputError(fs::path(result.cache_file).parent_path().string() +
                               ": cannot create the mesh cache folder (" + ec.message() + ")");
    write_mesh(result.mesh, result.cache_file);
  }
  return result;
}

}  // namespace bbfem
