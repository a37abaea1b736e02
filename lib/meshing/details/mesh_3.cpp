// The only translation unit of bbfem that includes CGAL: reading and checking
// a triangulated surface, meshing its enclosed volume with Mesh_3, and
// converting the complex to a TetMesh. Compiled only when the build is
// configured with BBFEM_WITH_CGAL (it takes a minute and a few GB to
// compile, so keep every instantiation here and only one of each: the
// optimisation steps are separate calls chosen at run time rather than
// make_mesh_3 parameter packs, which would instantiate per combination).
#include <bbfem/meshing/surface_mesher.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/exude_mesh_3.h>
#include <CGAL/lloyd_optimize_mesh_3.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/odt_optimize_mesh_3.h>
#include <CGAL/perturb_mesh_3.h>
#include <CGAL/version.h>
#include <CGAL/version_macros.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bbfem::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Surface = CGAL::Surface_mesh<Point>;
using Domain = CGAL::Polyhedral_mesh_domain_with_features_3<K, Surface>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr, Domain::Corner_index, Domain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;
namespace PMP = CGAL::Polygon_mesh_processing;

using Polygon = std::vector<std::size_t>;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

std::string plural(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

struct Soup {
  std::vector<Point> points;
  std::vector<Polygon> polygons;
};

Soup read_soup(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != "off" && ext != "obj" && ext != "stl")
    fail(path, "unsupported surface format '" + (ext.empty() ? std::string("") : "." + ext) +
                   "' (expected .off, .obj or .stl)");
  if (!std::ifstream(path)) fail(path, "cannot open the surface file");
  Soup soup;
  bool ok = false;
  // The readers named explicitly: read_polygon_soup goes by the extension's
  // letter case. read_STL tries binary, then ASCII.
  if (ext == "off") ok = CGAL::IO::read_OFF(path, soup.points, soup.polygons);
  else if (ext == "obj") ok = CGAL::IO::read_OBJ(path, soup.points, soup.polygons);
  else ok = CGAL::IO::read_STL(path, soup.points, soup.polygons);
  if (!ok) fail(path, "cannot read the surface (malformed ." + ext + " file)");
  return soup;
}

// Counts a polygon soup's edges by use: undirected edge -> faces using it,
// and for each use the direction (true: from the smaller index).
struct EdgeUse {
  std::size_t face;
  bool forward;
};
using EdgeMap = std::map<std::pair<std::size_t, std::size_t>, std::vector<EdgeUse>>;

EdgeMap edge_uses(const std::vector<Polygon>& polygons) {
  EdgeMap edges;
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const Polygon& p = polygons[f];
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::size_t a = p[k], b = p[(k + 1) % p.size()];
      edges[{std::min(a, b), std::max(a, b)}].push_back({f, a < b});
    }
  }
  return edges;
}

// Orientation by breadth-first search over faces sharing a manifold edge:
// flip[f] says whether face f must be reversed to agree with the first face
// of its component. Returns the fewest faces to reverse per component
// (summed), or -1 when some component cannot be oriented at all.
long long orientation_flips(const std::vector<Polygon>& polygons, const EdgeMap& edges, int& components) {
  const std::size_t n = polygons.size();
  std::vector<std::vector<std::pair<std::size_t, bool>>> adjacent(n);  // (neighbour, same direction)
  for (const auto& [edge, uses] : edges) {
    if (uses.size() != 2) continue;
    const bool same = uses[0].forward == uses[1].forward;
    adjacent[uses[0].face].push_back({uses[1].face, same});
    adjacent[uses[1].face].push_back({uses[0].face, same});
  }
  std::vector<int> flip(n, -1);
  long long total = 0;
  bool orientable = true;
  components = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (flip[seed] != -1) continue;
    ++components;
    std::size_t size = 0, flipped = 0;
    std::deque<std::size_t> queue = {seed};
    flip[seed] = 0;
    while (!queue.empty()) {
      const std::size_t f = queue.front();
      queue.pop_front();
      ++size;
      flipped += static_cast<std::size_t>(flip[f]);
      for (const auto& [g, same] : adjacent[f]) {
        const int want = flip[f] ^ static_cast<int>(same);
        if (flip[g] == -1) {
          flip[g] = want;
          queue.push_back(g);
        } else if (flip[g] != want) {
          orientable = false;
        }
      }
    }
    total += static_cast<long long>(std::min(flipped, size - flipped));
  }
  return orientable ? total : -1;
}

// The checks of check_surface, leaving the oriented (outward) surface.
Surface read_checked_surface(const std::string& path, SurfaceInfo& info) {
  Soup soup = read_soup(path);
  if (soup.polygons.empty()) fail(path, "the surface has no faces");
  for (std::size_t f = 0; f < soup.polygons.size(); ++f)
    for (std::size_t v : soup.polygons[f])
      if (v >= soup.points.size())
        fail(path, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                       ", which does not exist (" + plural(soup.points.size(), "vertex", "vertices") + ")");
  for (const Point& p : soup.points)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      fail(path, "the surface has a vertex with a non-finite coordinate");

  std::size_t not_triangles = 0;
  for (const Polygon& p : soup.polygons) not_triangles += p.size() != 3;
  if (not_triangles)
    fail(path, "the surface is not triangulated (" +
                   plural(not_triangles, "face has", "faces have") + " other than 3 vertices)");

  // Files often repeat a point per face (OBJ/OFF exporters); STL always
  // does, and CGAL's STL reader merges those already.
  info.merged_points = static_cast<int>(PMP::merge_duplicate_points_in_polygon_soup(soup.points, soup.polygons));
  std::size_t degenerate = 0;
  for (const Polygon& p : soup.polygons) degenerate += p[0] == p[1] || p[1] == p[2] || p[2] == p[0];
  if (degenerate)
    fail(path, "the surface has " + plural(degenerate, "degenerate face", "degenerate faces") +
                   " (a vertex repeated)");

  const EdgeMap edges = edge_uses(soup.polygons);
  std::size_t nonmanifold_edges = 0, border_edges = 0;
  for (const auto& [edge, uses] : edges) {
    nonmanifold_edges += uses.size() > 2;
    border_edges += uses.size() == 1;
  }
  if (nonmanifold_edges)
    fail(path, "the surface is not manifold (" +
                   plural(nonmanifold_edges, "edge is", "edges are") + " shared by more than two faces)");
  const long long flips = orientation_flips(soup.polygons, edges, info.components);
  if (flips < 0) fail(path, "the surface is not orientable (like a Moebius strip)");
  if (flips > 0)
    fail(path, "the surface is not consistently oriented (" +
                   plural(static_cast<std::size_t>(flips), "face points", "faces point") +
                   " against " + (flips == 1 ? "its" : "their") + " neighbours)");
  if (!PMP::is_polygon_soup_a_polygon_mesh(soup.polygons)) {
    // Edges are fine, so some vertex joins several fans of faces (two cones
    // tip to tip); orient_polygon_soup splits such vertices.
    Soup copy = soup;
    PMP::orient_polygon_soup(copy.points, copy.polygons);
    const std::size_t split = copy.points.size() - soup.points.size();
    fail(path, "the surface is not manifold (" +
                   plural(std::max<std::size_t>(split, 1), "vertex joins", "vertices join") +
                   " separate fans of faces)");
  }
  if (border_edges) fail(path, "the surface is not closed (" + plural(border_edges, "border edge", "border edges") + ")");

  Surface sm;
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polygons, sm);
  if (!CGAL::is_triangle_mesh(sm) || !CGAL::is_closed(sm))
    fail(path, "the surface could not be made into a closed triangle mesh");

  std::vector<std::pair<Surface::Face_index, Surface::Face_index>> pairs;
  PMP::self_intersections(faces(sm), sm, std::back_inserter(pairs));
  if (!pairs.empty())
    fail(path, "the surface self-intersects (" + plural(pairs.size(), "pair", "pairs") + " of faces)");

  double volume = CGAL::to_double(PMP::volume(sm));
  if (volume < 0) {
    PMP::reverse_face_orientations(sm);
    info.reoriented = true;
    volume = -volume;
  }
  info.vertices = static_cast<int>(sm.number_of_vertices());
  info.faces = static_cast<int>(sm.number_of_faces());
  info.volume = volume;
  info.area = CGAL::to_double(PMP::area(sm));
  const CGAL::Bbox_3 box = PMP::bbox(sm);
  info.min = Vec3(box.xmin(), box.ymin(), box.zmin());
  info.max = Vec3(box.xmax(), box.ymax(), box.zmax());
  if (!(volume > 1e-12 * std::pow((info.max - info.min).norm(), 3)))
    fail(path, "the surface encloses no volume");
  return sm;
}

}  // namespace

std::string cgal_version() { return std::string("CGAL ") + CGAL_STR(CGAL_VERSION) + " Mesh_3"; }

SurfaceInfo cgal_check_surface(const std::string& path) {
  SurfaceInfo info;
  read_checked_surface(path, info);
  return info;
}

TetMesh cgal_mesh_surface(const std::string& path, const SurfaceMeshOptions& options,
                          SurfaceMeshReport& report) {
  Timer timer;
  const Surface sm = read_checked_surface(path, report.surface);
  report.seconds_check = timer.seconds();
  const SurfaceMeshOptions o =
      resolve_surface_mesh_options(options, (report.surface.max - report.surface.min).norm());
  report.options = o;

  C3t3 c3t3;
  try {
    // Everything random in Mesh_3 draws from the domain's generator or
    // from CGAL's default one: reset both, so a seed gives one mesh.
    CGAL::get_default_random() = CGAL::Random(o.seed);
    CGAL::Random rng(o.seed);
    Domain domain(sm, &rng);
    if (o.feature_angle > 0) domain.detect_features(o.feature_angle);
    namespace P = CGAL::parameters;
    const Criteria criteria(P::edge_size = o.edge_size, P::facet_angle = o.facet_angle,
                            P::facet_size = o.facet_size, P::facet_distance = o.facet_distance,
                            P::cell_radius_edge_ratio = o.cell_radius_edge_ratio,
                            P::cell_size = o.cell_size);
    timer.reset();
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, P::no_odt(), P::no_lloyd(), P::no_perturb(),
                                   P::no_exude());
    report.seconds_refine = timer.seconds();
    timer.reset();
    // No time limits: they would make the result depend on the machine.
    if (o.odt) CGAL::odt_optimize_mesh_3(c3t3, domain, P::time_limit = 0);
    if (o.lloyd) CGAL::lloyd_optimize_mesh_3(c3t3, domain, P::time_limit = 0);
    if (o.perturb) CGAL::perturb_mesh_3(c3t3, domain, P::time_limit = 0, P::sliver_bound = o.sliver_bound);
    if (o.exude) CGAL::exude_mesh_3(c3t3, P::time_limit = 0, P::sliver_bound = o.sliver_bound);
    report.seconds_optimize = timer.seconds();
  } catch (const std::exception& e) {
    fail(path, std::string("Mesh_3 failed: ") + e.what());
  }
  report.feature_edges = static_cast<int>(c3t3.number_of_edges_in_complex());

  TetMesh mesh;
  const Tr& tr = c3t3.triangulation();
  auto point_of = tr.geom_traits().construct_point_3_object();
  std::map<Tr::Vertex_handle, int> index;  // lookups only: numbering follows the cell order
  mesh.tets.reserve(c3t3.number_of_cells_in_complex());
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    Tet t;
    for (int i = 0; i < 4; ++i) {
      const auto [it, added] = index.emplace(c->vertex(i), mesh.num_vertices());
      if (added) {
        const Point p = point_of(tr.point(c, i));
        mesh.vertices.emplace_back(p.x(), p.y(), p.z());
      }
      t[i] = it->second;
    }
    if (signed_volume(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], mesh.vertices[t[3]]) < 0)
      std::swap(t[2], t[3]);
    mesh.tets.push_back(t);
  }
  if (mesh.tets.empty())
    fail(path, "Mesh_3 made no tetrahedra (is cell_size " + std::to_string(o.cell_size) +
                   " too large for the shape?)");
  return mesh;
}

}  // namespace bbfem::detail
