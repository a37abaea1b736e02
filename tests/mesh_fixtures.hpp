// Meshes shared by several tests.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <algorithm>
#include <array>
#include <vector>

namespace bbfem::testing {

/// The MacNeal–Harder patch (MacNeal & Harder, "A proposed standard set of
/// problems to test finite element accuracy", Finite Elem. Anal. Des. 1985):
/// the unit cube cut into 7 distorted hexahedra around 8 interior nodes.
/// Each hexahedron is cut into 12 tets through its centroid, each face split
/// along the diagonal from its lowest-numbered vertex, so neighbours agree.
inline TetMesh macneal_harder_cube() {
  TetMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.emplace_back((k & 1) ^ ((k >> 1) & 1), (k >> 1) & 1, (k >> 2) & 1);
  // Corners in hex order: (0,0,0) (1,0,0) (1,1,0) (0,1,0), then z = 1.
  const double inner[8][3] = {{0.249, 0.342, 0.192}, {0.826, 0.288, 0.288}, {0.850, 0.649, 0.263},
                              {0.273, 0.750, 0.230}, {0.320, 0.186, 0.643}, {0.677, 0.305, 0.683},
                              {0.788, 0.693, 0.644}, {0.165, 0.745, 0.702}};
  for (const auto& p : inner) m.vertices.emplace_back(p[0], p[1], p[2]);
  using Hex = std::array<int, 8>;  // bottom face 0-3 counterclockwise, top face 4-7
  const int o = 8;
  const std::vector<Hex> hexes = {
      {o + 0, o + 1, o + 2, o + 3, o + 4, o + 5, o + 6, o + 7},  // centre
      {0, 1, 2, 3, o + 0, o + 1, o + 2, o + 3},                  // bottom
      {o + 4, o + 5, o + 6, o + 7, 4, 5, 6, 7},                  // top
      {0, 1, o + 1, o + 0, 4, 5, o + 5, o + 4},                  // y = 0
      {o + 3, o + 2, 2, 3, o + 7, o + 6, 6, 7},                  // y = 1
      {0, o + 0, o + 3, 3, 4, o + 4, o + 7, 7},                  // x = 0
      {o + 1, 1, 2, o + 2, o + 5, 5, 6, o + 6}};                 // x = 1
  static const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                  {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const Hex& h : hexes) {
    Vec3 c = Vec3::Zero();
    for (int v : h) c += m.vertices[v] / 8.0;
    const int centre = m.num_vertices();
    m.vertices.push_back(c);
    for (const auto& f : faces) {
      int q[4] = {h[f[0]], h[f[1]], h[f[2]], h[f[3]]};
      const int lowest = static_cast<int>(std::min_element(q, q + 4) - q);
      const int a = q[lowest], b = q[(lowest + 1) % 4], d = q[(lowest + 2) % 4], e = q[(lowest + 3) % 4];
      for (Tet t : {Tet{a, b, d, centre}, Tet{a, d, e, centre}}) {
        if (tet_volume(TetMesh{m.vertices, {t}}, 0) < 0) std::swap(t[0], t[1]);
        m.tets.push_back(t);
      }
    }
  }
  return m;
}

}  // namespace bbfem::testing
