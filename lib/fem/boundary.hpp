// Boundary faces of a tet mesh and the consistent BB face loads on them.
#pragma once

#include <bbfem/fem/model.hpp>

#include <array>
#include <vector>

namespace bbfem {

struct BoundaryFace {
  int tet = 0;
  int opposite = 0;  // local corner not on the face; the face is the other three
};

/// Faces that belong to exactly one tet, in (tet, local face) order.
std::vector<BoundaryFace> boundary_faces(const TetMesh& mesh);

/// Local nodes (of the element's multi_indices order) lying on a face: the 3
/// corners, then for p = 2 the 3 edge nodes.
std::vector<int> face_local_nodes(int degree, int opposite);

/// A total force spread as a uniform traction t = F / A over the boundary
/// faces whose control points all lie in the box, with the consistent BB
/// weights int_face t B_I dA = t A p! 2! / (p+2)!  (A/3 for p = 1, A/6 for
/// p = 2). Returns a vector over all DOFs; throws naming `loads[index]` when
/// no face lies in the box.
Eigen::VectorXd traction_load(const Model& model, const std::vector<BoundaryFace>& faces,
                              const LoadSpec& load, int index, const std::string& source = "traction_load");

}  // namespace bbfem
