// A tetrahedral mesh: vertex positions and 4-vertex cells.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace bbfem {

using Vec3 = Eigen::Vector3d;
using Tet = std::array<int, 4>;

struct TetMesh {
  std::vector<Vec3> vertices;
  std::vector<Tet> tets;

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_tets() const { return static_cast<int>(tets.size()); }
};

/// Signed volume of the tet (a, b, c, d): positive when (b-a, c-a, d-a) is a
/// right-handed frame.
double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// The corner positions of tet t as columns.
Eigen::Matrix<double, 3, 4> tet_corners(const TetMesh& mesh, int t);

/// Signed volume of tet t of the mesh.
double tet_volume(const TetMesh& mesh, int t);

/// Checks what every later stage relies on and throws std::runtime_error with
/// a message starting with `source` (a file name or "mesh") on the first
/// problem: no vertices or tets, non-finite coordinates, vertex indices out
/// of range, repeated vertices in a tet, duplicate tets, and tets whose
/// volume is not positive relative to the mesh size (inverted or flat).
void validate_mesh(const TetMesh& mesh, const std::string& source);

/// Drops the vertices no tet uses (a control point in no element would make
/// every matrix singular) and renumbers the rest in their order. Returns how
/// many were dropped.
int remove_unused_vertices(TetMesh& mesh);

/// How box_mesh cuts each cell into 6 tets along one of its diagonals.
enum class BoxSplit {
  /// The Kuhn/Freudenthal split, the same in every cell, along the diagonal
  /// from the cell's (min x, min y, min z) corner to its opposite one. The
  /// mesh has no mirror symmetry: on a slender clamped bar the clamp's
  /// Poisson restraint then couples axial load into bending (README,
  /// "Accuracy of the linear solves").
  kuhn,
  /// The Kuhn split mirrored in every other cell along each axis (cell
  /// (i, j, k) reflected in x when i is odd, in y when j is odd, in z when k
  /// is odd): neighbouring cells still share their face triangulations,
  /// and with an even number of cells along an axis the mesh is symmetric
  /// under the reflection about the box's mid-plane across that axis.
  mirrored
};

/// Axis-aligned box [origin, origin + size] cut into cells[0] x cells[1] x
/// cells[2] hexahedra, each split into 6 positively oriented tets along a
/// diagonal (see BoxSplit). Vertex (i, j, k) has index
/// i + (cells[0]+1) * (j + (cells[1]+1) * k).
TetMesh box_mesh(const Vec3& size, const std::array<int, 3>& cells, const Vec3& origin = Vec3::Zero(),
                 BoxSplit split = BoxSplit::kuhn);

}  // namespace bbfem
