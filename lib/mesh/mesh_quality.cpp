#include <bbfem/mesh/mesh_quality.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace bbfem {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Local corners of the faces opposite corner 0..3.
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
// Edges ab, ac, ad, bc, bd, cd and the two corners not on each (whose
// opposite faces meet at the edge).
constexpr int kEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int kOff[6][2] = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};

struct FaceKey {
  std::array<int, 3> v;
  int tet;
  bool operator<(const FaceKey& o) const { return v < o.v || (v == o.v && tet < o.tet); }
};

std::vector<FaceKey> sorted_faces(const TetMesh& mesh) {
  std::vector<FaceKey> faces;
  faces.reserve(4 * mesh.tets.size());
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (const auto& f : kFace) {
      std::array<int, 3> v = {mesh.tets[t][f[0]], mesh.tets[t][f[1]], mesh.tets[t][f[2]]};
      std::sort(v.begin(), v.end());
      faces.push_back({v, t});
    }
  std::sort(faces.begin(), faces.end());
  return faces;
}

int find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

void check_indices(const TetMesh& mesh) {
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int v : mesh.tets[t])
      if (v < 0 || v >= mesh.num_vertices()) {
        std::ostringstream s;
        s << "mesh_quality: tetrahedron " << t << " has vertex index " << v << " outside [0, "
          << mesh.num_vertices() << ")";
        throw InputError(s.str());
      }
}

}  // namespace

std::array<double, 6> dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 p[4] = {a, b, c, d};
  // Area vectors of the faces with the orientation the tet induces on its
  // boundary: all outward for a positive tet, all inward for an inverted
  // one, consistent even for a flat one.
  static constexpr int induced[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  Vec3 n[4];
  for (int k = 0; k < 4; ++k) {
    const Vec3& x = p[induced[k][0]];
    n[k] = (p[induced[k][1]] - x).cross(p[induced[k][2]] - x);
  }
  std::array<double, 6> angles;
  for (int e = 0; e < 6; ++e) {
    const Vec3& u = n[kOff[e][0]];
    const Vec3& v = n[kOff[e][1]];
    const double nu = u.norm(), nv = v.norm();
    if (!(nu > 0) || !(nv > 0)) {
      angles[e] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // The interior angle between two faces is pi minus the angle of their
    // outward normals; atan2 keeps it accurate near 0 and pi.
    const double between = std::atan2(u.cross(v).norm(), u.dot(v));
    angles[e] = (kPi - between) * 180.0 / kPi;
  }
  return angles;
}

double radius_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  const double six_v = std::abs(u.dot(v.cross(w)));
  const double area = 0.5 * ((b - a).cross(c - a).norm() + (b - a).cross(d - a).norm() +
                             (c - a).cross(d - a).norm() + (c - b).cross(d - b).norm());
  if (!(six_v > 0) || !(area > 0)) return 0;
  const double r_in = 0.5 * six_v / area;  // 3 V / A
  // Circumcentre offset from a: (|u|^2 v x w + |v|^2 w x u + |w|^2 u x v) / (2 u.(v x w)).
  const Vec3 o = u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u) + w.squaredNorm() * u.cross(v);
  const double r_circ = o.norm() / (2 * six_v);
  if (!(r_circ > 0) || !std::isfinite(r_circ)) return 0;
  return std::clamp(3 * r_in / r_circ, 0.0, 1.0);
}

int connected_components(const TetMesh& mesh) {
  check_indices(mesh);
  std::vector<int> parent(mesh.tets.size());
  std::iota(parent.begin(), parent.end(), 0);
  int components = mesh.num_tets();
  const std::vector<FaceKey> faces = sorted_faces(mesh);
  for (std::size_t i = 1; i < faces.size(); ++i)
    if (faces[i].v == faces[i - 1].v) {
      const int x = find(parent, faces[i].tet), y = find(parent, faces[i - 1].tet);
      if (x != y) {
        parent[x] = y;
        --components;
      }
    }
  return components;
}

MeshQuality mesh_quality(const TetMesh& mesh, const MeshQualityOptions& options) {
  if (mesh.vertices.empty()) throw InputError("mesh_quality: the mesh has no vertices");
  if (options.histogram_bins < 1) throw InputError("mesh_quality: histogram_bins must be >= 1");
  check_indices(mesh);
  MeshQuality q;
  q.vertices = mesh.num_vertices();
  q.tets = mesh.num_tets();
  q.degenerate_radius_ratio = options.degenerate_radius_ratio;
  q.radius_ratio_histogram.assign(static_cast<std::size_t>(options.histogram_bins), 0);
  q.min = q.max = mesh.vertices[0];
  for (const Vec3& x : mesh.vertices) {
    q.min = q.min.cwiseMin(x);
    q.max = q.max.cwiseMax(x);
  }

  std::vector<char> used(mesh.vertices.size(), 0);
  const double inf = std::numeric_limits<double>::infinity();
  q.min_edge = inf;
  q.max_edge = 0;
  q.min_dihedral = inf;
  q.max_dihedral = -inf;
  q.min_radius_ratio = inf;
  double sum_ratio = 0;
  for (int t = 0; t < q.tets; ++t) {
    const Tet& v = mesh.tets[t];
    for (int c : v) used[static_cast<std::size_t>(c)] = 1;
    const Vec3 &a = mesh.vertices[v[0]], &b = mesh.vertices[v[1]], &c = mesh.vertices[v[2]],
               &d = mesh.vertices[v[3]];
    const double vol = signed_volume(a, b, c, d);
    q.volume += vol;
    for (const auto& e : kEdge) {
      const double len = (mesh.vertices[v[e[0]]] - mesh.vertices[v[e[1]]]).norm();
      q.min_edge = std::min(q.min_edge, len);
      q.max_edge = std::max(q.max_edge, len);
    }
    for (double angle : dihedral_angles(a, b, c, d))
      if (std::isfinite(angle)) {
        q.min_dihedral = std::min(q.min_dihedral, angle);
        q.max_dihedral = std::max(q.max_dihedral, angle);
      }
    const double rho = radius_ratio(a, b, c, d);
    q.min_radius_ratio = std::min(q.min_radius_ratio, rho);
    sum_ratio += rho;
    const int bin = std::min(options.histogram_bins - 1, static_cast<int>(rho * options.histogram_bins));
    ++q.radius_ratio_histogram[static_cast<std::size_t>(bin)];
    if (vol < 0) ++q.inverted;
    else if (rho < options.degenerate_radius_ratio) ++q.degenerate;
  }
  if (q.tets == 0) {
    q.min_edge = q.max_edge = q.min_radius_ratio = 0;
  } else {
    q.mean_radius_ratio = sum_ratio / q.tets;
  }
  if (!std::isfinite(q.min_dihedral)) q.min_dihedral = q.max_dihedral = std::numeric_limits<double>::quiet_NaN();
  q.unused_vertices = static_cast<int>(std::count(used.begin(), used.end(), 0));

  const std::vector<FaceKey> faces = sorted_faces(mesh);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].v == faces[i].v) ++j;
    if (j - i == 1) ++q.boundary_faces;
    else if (j - i > 2) ++q.nonmanifold_faces;
    i = j;
  }
  q.components = connected_components(mesh);
  return q;
}

void print_mesh_quality(const MeshQuality& q, std::ostream& out) {
  std::ostringstream s;  // own stream: the caller's formatting is left alone
  s.imbue(std::locale::classic());
  s << std::setprecision(6);
  s << "vertices: " << q.vertices << "\n";
  if (q.unused_vertices) s << "unused vertices: " << q.unused_vertices << "\n";
  s << "tets: " << q.tets << "\n";
  s << "boundary faces: " << q.boundary_faces << "\n";
  if (q.nonmanifold_faces) s << "faces of more than two tets: " << q.nonmanifold_faces << "\n";
  s << "connected components: " << q.components << "\n";
  s << "volume: " << q.volume << "\n";
  s << "bounding box: [" << q.min.x() << ", " << q.min.y() << ", " << q.min.z() << "] .. [" << q.max.x()
    << ", " << q.max.y() << ", " << q.max.z() << "]\n";
  s << "edge length: min " << q.min_edge << ", max " << q.max_edge << "\n";
  s << std::fixed << std::setprecision(2);
  s << "dihedral angle (degrees): min " << q.min_dihedral << ", max " << q.max_dihedral << "\n";
  s << std::setprecision(4);
  s << "radius ratio (3 r_in / r_circ): min " << q.min_radius_ratio << ", mean " << q.mean_radius_ratio
    << "\n";
  s << "inverted tets: " << q.inverted << "\n";
  s << std::defaultfloat << std::setprecision(6);
  s << "near-degenerate tets (radius ratio < " << q.degenerate_radius_ratio << "): " << q.degenerate << "\n";
  s << "radius ratio histogram:\n";
  const int n = static_cast<int>(q.radius_ratio_histogram.size());
  int widest = 1;
  for (int count : q.radius_ratio_histogram) widest = std::max(widest, count);
  s << std::fixed << std::setprecision(2);
  for (int k = 0; k < n; ++k) {
    const int count = q.radius_ratio_histogram[static_cast<std::size_t>(k)];
    s << "  [" << static_cast<double>(k) / n << ", " << static_cast<double>(k + 1) / n
      << (k + 1 == n ? "]" : ")") << " " << std::setw(8) << count << " "
      << std::string(static_cast<std::size_t>((40.0 * count) / widest + 0.5), '#') << "\n";
  }
  out << s.str();
}

}  // namespace bbfem
