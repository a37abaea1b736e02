// VTK output of the deformed body: one .vtu file per frame (XML unstructured
// grid, ASCII data at full precision) and a ParaView .pvd collection.
#pragma once

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Core>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace bbfem {

/// Fields of one frame; every member is optional (empty = not written).
struct VtuFields {
  Eigen::VectorXd displacement;  // 3 per control point (BB coefficients)
  Eigen::VectorXd velocity;      // 3 per control point (BB coefficients)
  std::vector<double> det_F;     // per element
  std::vector<int> inverted;     // per element, 0/1
  /// Further Float64 arrays, `components` values per point (numbered like
  /// the control points, values at the points themselves: no BB to
  /// Lagrange conversion) or per cell, written after the ones above. A
  /// 9-component array is a 3x3 tensor in row-major order (ParaView shows
  /// it as a tensor).
  struct Array {
    std::string name;
    int components = 1;
    std::vector<double> values;
  };
  std::vector<Array> point_arrays, cell_arrays;
};

/// VTK's local order of a quadratic tet's nodes as local BB nodes: corners
/// 0..3, then edges 01, 12, 02, 03, 13, 23 (BB order is 01, 02, 03, 12, 13,
/// 23, see kTetEdges).
constexpr std::array<int, 10> kVtkQuadraticTetFromBB = {0, 1, 2, 3, 4, 7, 5, 6, 8, 9};

constexpr int kVtkTetra = 10;
constexpr int kVtkQuadraticTetra = 24;

/// Lagrange nodal values of a BB field: 3 entries per control point in, 3
/// per Lagrange node out, nodes numbered like the control points (vertices,
/// then for p = 2 one midpoint per space.edges entry). At a vertex the value
/// is the BB coefficient; at the midpoint of edge ij
/// f(mid) = (b_i + b_j)/4 + b_ij/2. For p = 1 the coefficients are returned
/// as they are. Throws std::invalid_argument on a size mismatch.
Eigen::VectorXd bb_to_lagrange_nodes(const BBSpace& space, const Eigen::VectorXd& coeffs);

/// Writes the deformed shape as a VTK XML unstructured grid (ASCII
/// DataArrays, %.17g): points are the Lagrange nodes (vertices and, for
/// p = 2, edge midpoints; numbered like the control points) at rest
/// position + displacement; cells are VTK_TETRA (10) for p = 1 and
/// VTK_QUADRATIC_TETRA (24) for p = 2 in VTK's node order. Point data
/// "displacement" and "velocity" (Float64, 3 components) are the Lagrange
/// values of the BB fields; cell data "det_F" (Float64) and "inverted"
/// (Int32). Written through AtomicFile. Throws std::invalid_argument on
/// inconsistent sizes and std::runtime_error naming `path` on non-finite
/// values or I/O failure. The further arrays follow in the same sections.
void write_vtu(const std::string& path, const BBSpace& space, const TetMesh& mesh,
               const VtuFields& fields);

/// Writes a ParaView collection (.pvd) listing (time, file) pairs. Files are
/// written as given and should be relative to the .pvd's folder; an absolute
/// file path is made relative to that folder. Written through AtomicFile;
/// throws std::runtime_error naming `path` on a non-finite time or I/O
/// failure.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& frames);

}  // namespace bbfem
