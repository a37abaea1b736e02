#include <bbfem/fem/probe.hpp>

#include <bbfem/bb/bernstein.hpp>

#include <Eigen/LU>

#include <limits>

namespace bbfem {

std::optional<ProbeLocation> locate_point(const TetMesh& mesh, const Eigen::Vector3d& x,
                                          double tolerance) {
  ProbeLocation best;
  double best_min = -std::numeric_limits<double>::infinity();
  for (int t = 0; t < mesh.num_tets(); ++t) {
    const Tet& v = mesh.tets[t];
    const Vec3& x0 = mesh.vertices[v[0]];
    Eigen::Matrix3d J;
    J << mesh.vertices[v[1]] - x0, mesh.vertices[v[2]] - x0, mesh.vertices[v[3]] - x0;
    const Eigen::Vector3d l = J.partialPivLu().solve(x - x0);
    const Eigen::Vector4d lambda(1 - l.sum(), l[0], l[1], l[2]);
    const double m = lambda.minCoeff();
    if (m > best_min) {
      best_min = m;
      best.tet = t;
      best.lambda = lambda;
    }
  }
  if (best.tet < 0 || best_min < -tolerance) return std::nullopt;
  return best;
}

Eigen::Vector3d evaluate_field(const Model& model, const ProbeLocation& at, const Eigen::VectorXd& u) {
  const auto& idx = multi_indices(model.degree());
  const int* nodes = model.space.nodes(at.tet);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < idx.size(); ++i)
    out += evaluate(idx[i], at.lambda) * u.segment<3>(3 * nodes[i]);
  return out;
}

}  // namespace bbfem
