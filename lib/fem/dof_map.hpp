// Numbering of the free degrees of freedom: 3 per control point (x, y, z),
// with clamped components eliminated.
#pragma once

#include <array>
#include <vector>

namespace bbfem {

struct DofMap {
  /// free_index[3 * node + component] is the free DOF number, or -1 when that
  /// component is clamped. Free numbers increase with (node, component), so
  /// the rows of one node are contiguous in every column of a CSC matrix.
  std::vector<int> free_index;
  int num_free = 0;

  int num_nodes() const { return static_cast<int>(free_index.size()) / 3; }
  int operator()(int node, int component) const { return free_index[3 * node + component]; }
};

/// Numbers the DOFs of num_nodes control points; clamped[3 * node + c] marks
/// a clamped component.
DofMap make_dof_map(int num_nodes, const std::vector<bool>& clamped);

}  // namespace bbfem
