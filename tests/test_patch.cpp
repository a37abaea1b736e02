// Patch tests on the MacNeal–Harder cube: a displacement field in the
// element space, prescribed on the boundary (with its body force), must be
// reproduced inside to round-off.
#include "mesh_fixtures.hpp"
#include <bbfem/fem/model.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <functional>

namespace bbfem {
namespace {

using Field = std::function<Eigen::Vector3d(const Vec3&)>;

/// Exact BB coefficients of a field of degree <= 2: the value at vertices,
/// 2 u(mid) - (u_a + u_b)/2 on edges (BB edge coefficients are not nodal
/// values).
Eigen::VectorXd bb_coefficients(const Model& m, const Field& u) {
  Eigen::VectorXd c(3 * m.space.num_control_points());
  const int nv = m.mesh.num_vertices();
  for (int v = 0; v < nv; ++v) c.segment<3>(3 * v) = u(m.mesh.vertices[v]);
  for (std::size_t k = 0; k < m.space.edges.size(); ++k) {
    const auto& e = m.space.edges[k];
    c.segment<3>(3 * (nv + k)) =
        2 * u(m.space.rest_positions[nv + k]) - 0.5 * (c.segment<3>(3 * e[0]) + c.segment<3>(3 * e[1]));
  }
  return c;
}

/// Solves K u = f for the interior DOFs with the boundary ones prescribed
/// from `exact`, returns the largest error against `exact` relative to its
/// largest entry.
double patch_error(int degree, const Field& u, const Eigen::Vector3d& body_force) {
  MaterialSpec mat;
  mat.young = 1e6;
  mat.poisson = 0.25;
  mat.density = 1.0;
  const Model m = make_model(testing::macneal_harder_cube(), degree, mat, {});
  CscMatrix K;
  assemble_stiffness(m, K);
  const Eigen::MatrixXd Kd = K.to_dense();
  const Eigen::VectorXd exact = bb_coefficients(m, u);
  const Eigen::VectorXd f = gravity_load(m, body_force);

  const int nn = m.space.num_control_points();
  std::vector<int> inner, outer;
  for (int n = 0; n < nn; ++n) {
    const Vec3& x = m.space.rest_positions[n];
    const bool on_boundary = (x.array().abs() < 1e-12).any() || ((x.array() - 1).abs() < 1e-12).any();
    for (int c = 0; c < 3; ++c) (on_boundary ? outer : inner).push_back(3 * n + c);
  }
  EXPECT_GT(inner.size(), 0u);
  const int ni = static_cast<int>(inner.size()), no = static_cast<int>(outer.size());
  Eigen::MatrixXd Kii(ni, ni), Kio(ni, no);
  Eigen::VectorXd rhs(ni), ub(no);
  for (int b = 0; b < no; ++b) ub[b] = exact[outer[b]];
  for (int a = 0; a < ni; ++a) {
    rhs[a] = f[inner[a]];
    for (int b = 0; b < ni; ++b) Kii(a, b) = Kd(inner[a], inner[b]);
    for (int b = 0; b < no; ++b) Kio(a, b) = Kd(inner[a], outer[b]);
  }
  const Eigen::VectorXd ui = Kii.ldlt().solve(rhs - Kio * ub);
  double err = 0;
  for (int a = 0; a < ni; ++a) err = std::max(err, std::abs(ui[a] - exact[inner[a]]));
  return err / exact.cwiseAbs().maxCoeff();
}

// The field of the MacNeal–Harder patch test.
Eigen::Vector3d linear_field(const Vec3& x) {
  return 1e-3 * Eigen::Vector3d((2 * x.x() + x.y() + x.z()) / 2, (x.x() + 2 * x.y() + x.z()) / 2,
                                (x.x() + x.y() + 2 * x.z()) / 2);
}

TEST(Patch, MeshIsAValidPartitionOfTheCube) {
  const TetMesh m = testing::macneal_harder_cube();
  EXPECT_NO_THROW(validate_mesh(m, "macneal-harder"));
  double v = 0;
  for (int t = 0; t < m.num_tets(); ++t) v += tet_volume(m, t);
  EXPECT_NEAR(v, 1.0, 1e-14);
  EXPECT_EQ(m.num_tets(), 7 * 12);
}

TEST(Patch, LinearFieldP1) { EXPECT_LT(patch_error(1, linear_field, Eigen::Vector3d::Zero()), 1e-12); }

TEST(Patch, LinearFieldP2) { EXPECT_LT(patch_error(2, linear_field, Eigen::Vector3d::Zero()), 1e-12); }

TEST(Patch, QuadraticFieldWithBodyForceP2) {
  // u = s (x^2 + yz, y^2 + xz, z^2 + xy): strain eps = s [[2x, z, y], [z, 2y, x],
  // [y, x, 2z]], so div sigma = s (2 lambda + 4 mu) (1, 1, 1) and the body
  // force (density 1) that balances it is b = -div sigma.
  const double s = 1e-3;
  const Lame l = lame_from_young_poisson(1e6, 0.25);
  const Field u = [s](const Vec3& x) {
    return Eigen::Vector3d(s * (x.x() * x.x() + x.y() * x.z()), s * (x.y() * x.y() + x.x() * x.z()),
                           s * (x.z() * x.z() + x.x() * x.y()));
  };
  const Eigen::Vector3d b = -s * (2 * l.lambda + 4 * l.mu) * Eigen::Vector3d::Ones();
  EXPECT_LT(patch_error(2, u, b), 1e-11);
  // The same field is not in the P1 space: the P1 error must be visible, so
  // this test can tell a reproducing space from a lucky one.
  EXPECT_GT(patch_error(1, u, b), 1e-4);
}

}  // namespace
}  // namespace bbfem
