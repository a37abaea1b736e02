#include <bbfem/bb/bb_space.hpp>
#include <bbfem/util/error.hpp>

#include <algorithm>
#include <stdexcept>

namespace bbfem {

BBSpace make_bb_space(const TetMesh& mesh, int degree) {
  if (degree != 1 && degree != 2)
    throw InputError("make_bb_space: degree must be 1 or 2");
  BBSpace s;
  s.degree = degree;
  s.nodes_per_element = degree == 1 ? 4 : 10;
  const int ne = mesh.num_tets();
  const int nv = mesh.num_vertices();
  s.rest_positions = mesh.vertices;
  s.element_nodes.resize(static_cast<std::size_t>(ne) * s.nodes_per_element);
  for (int e = 0; e < ne; ++e)
    for (int c = 0; c < 4; ++c) s.element_nodes[e * s.nodes_per_element + c] = mesh.tets[e][c];
  if (degree == 1) return s;

  std::vector<std::array<int, 2>> all;
  all.reserve(6 * static_cast<std::size_t>(ne));
  for (const Tet& t : mesh.tets)
    for (const auto& le : kTetEdges)
      all.push_back({std::min(t[le[0]], t[le[1]]), std::max(t[le[0]], t[le[1]])});
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  s.edges = std::move(all);
  for (int e = 0; e < ne; ++e)
    for (int k = 0; k < 6; ++k) {
      const Tet& t = mesh.tets[e];
      const std::array<int, 2> key = {std::min(t[kTetEdges[k][0]], t[kTetEdges[k][1]]),
                                      std::max(t[kTetEdges[k][0]], t[kTetEdges[k][1]])};
      const auto it = std::lower_bound(s.edges.begin(), s.edges.end(), key);
      s.element_nodes[e * 10 + 4 + k] = nv + static_cast<int>(it - s.edges.begin());
    }
  s.rest_positions.reserve(nv + s.edges.size());
  for (const auto& ed : s.edges)
    s.rest_positions.push_back(0.5 * (mesh.vertices[ed[0]] + mesh.vertices[ed[1]]));
  return s;
}

}  // namespace bbfem
