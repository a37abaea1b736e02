#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bbfem {

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

Eigen::Matrix<double, 3, 4> tet_corners(const TetMesh& mesh, int t) {
  Eigen::Matrix<double, 3, 4> x;
  for (int c = 0; c < 4; ++c) x.col(c) = mesh.vertices[mesh.tets[t][c]];
  return x;
}

double tet_volume(const TetMesh& mesh, int t) {
  const Tet& v = mesh.tets[t];
  return signed_volume(mesh.vertices[v[0]], mesh.vertices[v[1]], mesh.vertices[v[2]],
                       mesh.vertices[v[3]]);
}

namespace {
[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw InputError(source + ": " + what);
}
}  // namespace

void validate_mesh(const TetMesh& mesh, const std::string& source) {
  if (mesh.vertices.empty()) fail(source, "mesh has no vertices");
  if (mesh.tets.empty()) fail(source, "mesh has no tetrahedra");
  Vec3 lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& x = mesh.vertices[i];
    if (!x.allFinite()) {
      std::ostringstream s;
      s << "vertex " << i << " has a non-finite coordinate";
      fail(source, s.str());
    }
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  // A tet is degenerate when its volume is tiny against the cube of its own
  // longest edge (scale-free), so the test does not depend on units.
  const int nv = mesh.num_vertices();
  std::vector<Tet> sorted(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const Tet& v = mesh.tets[t];
    for (int c = 0; c < 4; ++c) {
      if (v[c] < 0 || v[c] >= nv) {
        std::ostringstream s;
        s << "tetrahedron " << t << " has vertex index " << v[c] << " outside [0, " << nv << ")";
        fail(source, s.str());
      }
    }
    Tet key = v;
    std::sort(key.begin(), key.end());
    if (std::adjacent_find(key.begin(), key.end()) != key.end()) {
      std::ostringstream s;
      s << "tetrahedron " << t << " repeats a vertex";
      fail(source, s.str());
    }
    sorted[t] = key;
    double h = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        h = std::max(h, (mesh.vertices[v[a]] - mesh.vertices[v[b]]).norm());
    const double vol = tet_volume(mesh, static_cast<int>(t));
    if (!(vol > 1e-12 * h * h * h)) {
      std::ostringstream s;
      s << "tetrahedron " << t << (vol < 0 ? " is inverted" : " has zero volume")
        << " (signed volume " << vol << ")";
      fail(source, s.str());
    }
  }
  std::vector<std::size_t> order(sorted.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return sorted[a] < sorted[b]; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (sorted[order[i]] == sorted[order[i - 1]]) {
      std::ostringstream s;
      s << "tetrahedra " << std::min(order[i], order[i - 1]) << " and "
        << std::max(order[i], order[i - 1]) << " are the same";
      fail(source, s.str());
    }
  }
}

int remove_unused_vertices(TetMesh& mesh) {
  std::vector<int> index(mesh.vertices.size(), -1);
  for (const Tet& t : mesh.tets)
    for (int v : t) index[v] = 0;
  int next = 0;
  for (std::size_t v = 0; v < index.size(); ++v)
    if (index[v] == 0) {
      index[v] = next;
      mesh.vertices[next++] = mesh.vertices[v];
    }
  const int dropped = mesh.num_vertices() - next;
  mesh.vertices.resize(next);
  for (Tet& t : mesh.tets)
    for (int& v : t) v = index[v];
  return dropped;
}

TetMesh box_mesh(const Vec3& size, const std::array<int, 3>& cells, const Vec3& origin, BoxSplit split) {
  if (cells[0] < 1 || cells[1] < 1 || cells[2] < 1)
    throw InputError("box_mesh: cells must be at least 1 in each direction");
  if (!(size.array() > 0).all() || !size.allFinite())
    throw InputError("box_mesh: size must be positive and finite");
  TetMesh mesh;
  const int nx = cells[0] + 1, ny = cells[1] + 1, nz = cells[2] + 1;
  mesh.vertices.reserve(static_cast<std::size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        mesh.vertices.push_back(origin + Vec3(size[0] * i / cells[0], size[1] * j / cells[1],
                                              size[2] * k / cells[2]));
  auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  // Kuhn split: one tet per ordering of the axes, walking from the cell's
  // local corner 000 to 111 one axis step at a time; a mirrored cell maps
  // local coordinate l to 1 - l along its mirrored axes.
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  mesh.tets.reserve(6u * cells[0] * cells[1] * cells[2]);
  for (int k = 0; k < cells[2]; ++k)
    for (int j = 0; j < cells[1]; ++j)
      for (int i = 0; i < cells[0]; ++i)
        for (const auto& p : perms) {
          const int cell[3] = {i, j, k};
          int local[3] = {0, 0, 0};
          auto vertex = [&] {
            int c[3];
            for (int a = 0; a < 3; ++a)
              c[a] = cell[a] + (split == BoxSplit::mirrored && cell[a] % 2 ? 1 - local[a] : local[a]);
            return id(c[0], c[1], c[2]);
          };
          Tet t;
          t[0] = vertex();
          for (int s = 0; s < 3; ++s) {
            ++local[p[s]];
            t[s + 1] = vertex();
          }
          if (signed_volume(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]],
                            mesh.vertices[t[3]]) < 0)
            std::swap(t[2], t[3]);
          mesh.tets.push_back(t);
        }
  return mesh;
}

}  // namespace bbfem
