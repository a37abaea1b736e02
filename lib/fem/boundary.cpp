#include <bbfem/fem/boundary.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace bbfem {

std::vector<BoundaryFace> boundary_faces(const TetMesh& mesh) {
  struct Key {
    std::array<int, 3> v;
    int tet, opposite;
  };
  std::vector<Key> keys;
  keys.reserve(4 * mesh.tets.size());
  for (int t = 0; t < mesh.num_tets(); ++t)
    for (int o = 0; o < 4; ++o) {
      std::array<int, 3> v;
      int k = 0;
      for (int c = 0; c < 4; ++c)
        if (c != o) v[k++] = mesh.tets[t][c];
      std::sort(v.begin(), v.end());
      keys.push_back({v, t, o});
    }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.v < b.v; });
  std::vector<BoundaryFace> out;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j].v == keys[i].v) ++j;
    if (j - i == 1) out.push_back({keys[i].tet, keys[i].opposite});
    i = j;
  }
  std::sort(out.begin(), out.end(), [](const BoundaryFace& a, const BoundaryFace& b) {
    return a.tet != b.tet ? a.tet < b.tet : a.opposite < b.opposite;
  });
  return out;
}

std::vector<int> face_local_nodes(int degree, int opposite) {
  std::vector<int> out;
  for (int c = 0; c < 4; ++c)
    if (c != opposite) out.push_back(c);
  if (degree == 2)
    for (int k = 0; k < 6; ++k)
      if (kTetEdges[k][0] != opposite && kTetEdges[k][1] != opposite) out.push_back(4 + k);
  return out;
}

Eigen::VectorXd traction_load(const Model& model, const std::vector<BoundaryFace>& faces,
                              const LoadSpec& load, int index, const std::string& source) {
  const int p = model.degree();
  std::vector<std::pair<const BoundaryFace*, double>> selected;
  double total_area = 0;
  for (const BoundaryFace& f : faces) {
    const std::vector<int> local = face_local_nodes(p, f.opposite);
    const int* nodes = model.space.nodes(f.tet);
    const bool inside = std::all_of(local.begin(), local.end(), [&](int i) {
      return load.box.contains(model.space.rest_positions[nodes[i]]);
    });
    if (!inside) continue;
    const Vec3& a = model.space.rest_positions[nodes[local[0]]];
    const Vec3& b = model.space.rest_positions[nodes[local[1]]];
    const Vec3& c = model.space.rest_positions[nodes[local[2]]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    selected.emplace_back(&f, area);
    total_area += area;
  }
  if (selected.empty()) {
    std::ostringstream s;
    s << source << ": loads[" << index << "]: no boundary face lies inside the region";
    throw InputError(s.str());
  }
  const Eigen::Vector3d traction = load.total_force / total_area;
  const double weight = factorial(p) * 2.0 / factorial(p + 2);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(model.space.num_control_points()));
  for (const auto& [face, area] : selected) {
    const int* nodes = model.space.nodes(face->tet);
    for (int i : face_local_nodes(p, face->opposite))
      f.segment<3>(3 * nodes[i]) += traction * (area * weight);
  }
  return f;
}

}  // namespace bbfem
