// Point probes: find a point in the rest mesh and evaluate the BB
// displacement field there.
#pragma once

#include <bbfem/fem/model.hpp>

#include <Eigen/Core>

#include <optional>

namespace bbfem {

struct ProbeLocation {
  int tet = -1;
  Eigen::Vector4d lambda = Eigen::Vector4d::Zero();  // barycentric coordinates in tet
};

/// The tet containing x in the rest mesh, choosing the one where x is
/// deepest (largest smallest barycentric coordinate), so points on faces,
/// edges and corners are found. Returns nothing when x lies outside every
/// tet by more than `tolerance` (in barycentric units).
std::optional<ProbeLocation> locate_point(const TetMesh& mesh, const Eigen::Vector3d& x,
                                          double tolerance = 1e-8);

/// sum_I u_I B_I(lambda) over the element's nodes; `u` holds 3 entries per
/// control point (all of them, clamped included).
Eigen::Vector3d evaluate_field(const Model& model, const ProbeLocation& at, const Eigen::VectorXd& u);

}  // namespace bbfem
