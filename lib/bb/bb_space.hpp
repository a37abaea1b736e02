// The continuous degree-p Bernstein–Bézier space on a tet mesh: control
// points on the vertices (p = 1) and on vertices and edges (p = 2), shared
// between the elements that touch them.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <array>
#include <vector>

namespace bbfem {

struct BBSpace {
  int degree = 2;
  int nodes_per_element = 10;  // (p+1)(p+2)(p+3)/6
  /// Control points 0..V-1 are the mesh vertices; for p = 2 control point
  /// V + k sits on edges[k]. Edges are sorted (a < b, lexicographic), so the
  /// numbering depends only on the mesh.
  std::vector<std::array<int, 2>> edges;
  /// Control point of local node i of element e at element_nodes[e *
  /// nodes_per_element + i], local nodes in multi_indices(p) order (corners,
  /// then edges 01, 02, 03, 12, 13, 23).
  std::vector<int> element_nodes;
  /// Rest positions: the domain points of the identity map (vertices and
  /// edge midpoints).
  std::vector<Vec3> rest_positions;

  int num_control_points() const { return static_cast<int>(rest_positions.size()); }
  int num_elements() const {
    return static_cast<int>(element_nodes.size()) / nodes_per_element;
  }
  const int* nodes(int e) const { return element_nodes.data() + e * nodes_per_element; }
};

/// Builds the space of degree 1 or 2 on the mesh.
BBSpace make_bb_space(const TetMesh& mesh, int degree);

/// The local edge (pair of corners) of each of the 6 edge nodes, in order.
constexpr std::array<std::array<int, 2>, 6> kTetEdges = {
    {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

}  // namespace bbfem
