// Tet meshes of the volume enclosed by a triangulated surface (.off, .obj,
// .stl ASCII or binary), made by CGAL Mesh_3, and a cache of such meshes.
//
// This header and surface_mesher.cpp are CGAL-free. CGAL lives in one
// translation unit only (lib/cgal/mesh_3.cpp), compiled when the build is
// configured with -DBBFEM_WITH_CGAL=ON (the default); without it every
// function that needs the mesher throws "this build has no CGAL (configure
// with -DBBFEM_WITH_CGAL=ON)", and surface_meshing_available() is false.
//
// Errors are std::runtime_error with one line starting with the surface's
// path, naming the check that failed and how many faces are involved, e.g.
//   "bunny.off: the surface is not closed (42 border edges)"
//   "x.off: the surface self-intersects (12 pairs of faces)"
#pragma once

#include <bbfem/util/fnv1a.hpp>

#include <bbfem/mesh/tet_mesh.hpp>

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace bbfem {

/// Mesh_3 criteria and optimisation steps. Sizes are lengths in the units of
/// the surface; 0 lets the mesher choose (see resolve_surface_mesh_options).
struct SurfaceMeshOptions {
  double cell_size = 0;       ///< upper bound on tet circumradii; 0: bounding-box diagonal / 15
  double facet_size = 0;      ///< upper bound on surface Delaunay ball radii; 0: cell_size
  double facet_distance = 0;  ///< upper bound on facet-to-surface distance; 0: facet_size / 10
  double facet_angle = 25;    ///< lower bound on surface facet angles, degrees, in (0, 30]
  double cell_radius_edge_ratio = 3;  ///< upper bound on circumradius / shortest edge, >= 2
  /// Surface edges whose two faces' normals differ by more than this angle
  /// (degrees) are protected as sharp features (kept exactly, e.g. a cube's
  /// edges: 60 is CGAL's usual choice for CAD shapes). 0, the default, turns
  /// feature detection off: on scanned or organic shapes (CGAL's elephant
  /// has ~380 such edges at 60) the protection balls multiply the tet count
  /// and leave slivers that perturbation cannot remove. Protected edges are
  /// sampled at edge_size (0: facet_size).
  double feature_angle = 0;
  double edge_size = 0;
  unsigned seed = 0;  ///< CGAL's random generator is reset to this before meshing
  bool odt = false;    ///< global optimisation by Optimal Delaunay Triangulation
  bool lloyd = false;  ///< global optimisation by Lloyd smoothing (not with odt)
  bool perturb = true; ///< sliver perturbation
  bool exude = true;   ///< sliver exudation
  /// Perturbation and exudation work on tets with a dihedral angle below
  /// this (degrees) and stop when none is left or none can be improved; 0
  /// asks for the best they can do, which can take minutes.
  double sliver_bound = 10;
};

/// What check_surface found about a surface that passed every check.
struct SurfaceInfo {
  int vertices = 0;
  int faces = 0;
  int components = 0;       ///< connected components (through shared edges)
  double volume = 0;        ///< enclosed volume (> 0)
  double area = 0;
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< bounding box
  bool reoriented = false;  ///< the faces pointed inwards and were reversed
  int merged_points = 0;    ///< duplicate points merged on reading
};

/// What mesh_surface did, for progress lines and reports.
struct SurfaceMeshReport {
  SurfaceInfo surface;
  SurfaceMeshOptions options;  ///< as used, with every 0 resolved
  int feature_edges = 0;       ///< surface edges protected as sharp features
  double seconds_check = 0;    ///< reading and checking the surface
  double seconds_refine = 0;   ///< Delaunay refinement
  double seconds_optimize = 0; ///< ODT/Lloyd, perturbation, exudation
};

/// True when this build can mesh surfaces (it was built with CGAL).
bool surface_meshing_available();

/// "CGAL <version> Mesh_3", or "none" without CGAL.
std::string surface_mesher_version();

/// Throws std::invalid_argument naming the option (with `source` first) if
/// an option is negative, non-finite or out of range, or if odt and lloyd
/// are both set.
void check_surface_mesh_options(const SurfaceMeshOptions& options, const std::string& source);

/// The options with every 0 size replaced by its default for a surface of
/// bounding-box diagonal `diagonal` (see SurfaceMeshOptions).
SurfaceMeshOptions resolve_surface_mesh_options(const SurfaceMeshOptions& options, double diagonal);

/// Reads the surface and checks, in this order, that it has faces, is
/// triangulated, is manifold (no edge shared by more than two faces),
/// is consistently oriented, is closed and does not self-intersect. Throws
/// "<path>: the surface ..." naming the failed check and the number of
/// faces, edges or pairs involved.
SurfaceInfo check_surface(const std::string& path);

/// Checks the surface, then meshes the enclosed volume: Mesh_3 with a
/// polyhedral domain (with sharp features unless feature_angle is 0), then
/// the optimisations asked for. Every tet of the complex becomes a
/// positively oriented tet; vertices are numbered in order of first use.
/// The same file, options and seed give the same mesh, bit for bit.
TetMesh mesh_surface(const std::string& path, const SurfaceMeshOptions& options,
                     SurfaceMeshReport* report = nullptr);

/// The cache key of a surface mesh: FNV-1a of the surface file's bytes and
/// of the options (in a fixed text form, with a version tag of the mesher's
/// algorithm). Throws "<path>: cannot open the surface file" if unreadable.
std::uint64_t surface_mesh_key(const std::string& path, const SurfaceMeshOptions& options);

/// The key as 16 lowercase hex digits.
std::string surface_mesh_key_hex(std::uint64_t key);

struct CachedSurfaceMesh {
  TetMesh mesh;
  std::string cache_file;   ///< `cache_dir/key.mesh`, or "" without a cache
  bool from_cache = false;  ///< read from the cache rather than meshed
};

/// mesh_surface through a cache: if `cache_dir/key.mesh` exists and reads
/// as a valid mesh it is returned (no CGAL needed); otherwise the surface is
/// meshed and the result written there (the folder is created). An empty
/// `cache_dir` means no cache. Progress goes to `log` when it is not null:
/// "meshing <path> (cached as <file>)" or "using cached mesh <file> for
/// <path>", then the mesh's size and the time taken.
CachedSurfaceMesh mesh_surface_cached(const std::string& path, const SurfaceMeshOptions& options,
                                      const std::string& cache_dir, std::ostream* log = nullptr);

namespace detail {
// Implemented in lib/cgal/mesh_3.cpp; called only when built with CGAL.
SurfaceInfo cgal_check_surface(const std::string& path);
TetMesh cgal_mesh_surface(const std::string& path, const SurfaceMeshOptions& options,
                          SurfaceMeshReport& report);
std::string cgal_version();
}  // namespace detail

}  // namespace bbfem
