#include <bbfem/fem/matrix_properties.hpp>

#include <Eigen/Geometry>

#include <algorithm>

namespace bbfem {

MatrixProperties matrix_properties(const Model& model, bool symmetric) {
  MatrixProperties p;
  p.symmetric = symmetric;
  const DofMap& dofs = model.dofs;
  const auto& X = model.space.rest_positions;
  const int nodes = dofs.num_nodes();
  Vec3 centroid = Vec3::Zero();
  for (int i = 0; i < nodes; ++i) centroid += X[i];
  centroid /= std::max(nodes, 1);
  p.near_null_space = Eigen::MatrixXd::Zero(dofs.num_free, 6);
  bool partial = false;
  for (int i = 0; i < nodes; ++i) {
    const Vec3 r = X[i] - centroid;
    int free = 0;
    for (int a = 0; a < 3; ++a) {
      const int k = dofs(i, a);
      if (k < 0) continue;
      ++free;
      p.near_null_space(k, a) = 1;
      // Rotation about axis b: (e_b x r)_a.
      for (int b = 0; b < 3; ++b) p.near_null_space(k, 3 + b) = Vec3::Unit(b).cross(r)[a];
    }
    partial = partial || (free != 0 && free != 3);
  }
  for (int c = 0; c < 6; ++c) {
    const double norm = p.near_null_space.col(c).norm();
    if (norm > 0) p.near_null_space.col(c) /= norm;
  }
  if (partial) {
    p.dof_component.assign(dofs.num_free, 0);
    for (int i = 0; i < nodes; ++i)
      for (int a = 0; a < 3; ++a)
        if (dofs(i, a) >= 0) p.dof_component[dofs(i, a)] = a;
  }
  return p;
}

}  // namespace bbfem
