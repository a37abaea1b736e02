#include <bbfem/fem/element.hpp>

#include <Eigen/LU>

namespace bbfem {

ElementGeometry element_geometry(const Eigen::Matrix<double, 3, 4>& x) {
  Eigen::Matrix3d J;
  J << x.col(1) - x.col(0), x.col(2) - x.col(0), x.col(3) - x.col(0);
  ElementGeometry g;
  const double det = J.determinant();
  g.volume = det / 6.0;
  // lambda_{1..3}(x) = J^{-1} (x - x_0), lambda_0 = 1 - sum of the others.
  const Eigen::Matrix3d Jinv = J.inverse();
  g.grad_lambda.bottomRows<3>() = Jinv;
  g.grad_lambda.row(0) = -Jinv.colwise().sum();
  return g;
}

Lame lame_from_young_poisson(double E, double nu) {
  return {E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))};
}

template <int P>
ScalarElementMatrix<P> mass_matrix(const ElementGeometry& g, double density) {
  return (density * g.volume) * mass_table(P).template topLeftCorner<kNodes<P>, kNodes<P>>();
}

template <int P>
ElementMatrix<P> stiffness_matrix(const ElementGeometry& g, const Lame& lame) {
  constexpr int N = kNodes<P>;
  const auto& table = gradient_product_table(P);
  const Eigen::Matrix<double, 4, 3>& G = g.grad_lambda;
  ElementMatrix<P> K;
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) {
      const Eigen::Matrix3d H = G.transpose() * table[i * N + j] * G;
      Eigen::Matrix3d block = lame.lambda * H + lame.mu * H.transpose();
      block.diagonal().array() += lame.mu * H.trace();
      block *= g.volume;
      K.template block<3, 3>(3 * i, 3 * j) = block;
      K.template block<3, 3>(3 * j, 3 * i) = block.transpose();
    }
  return K;
}

template <int P>
ElementVector<P> body_force(const ElementGeometry& g, double density, const Eigen::Vector3d& accel) {
  const Eigen::Vector3d f = density * integral(P, g.volume) * accel;
  ElementVector<P> out;
  for (int i = 0; i < kNodes<P>; ++i) out.template segment<3>(3 * i) = f;
  return out;
}

#define BBFEM_INSTANTIATE(P)                                                               \
  template ScalarElementMatrix<P> mass_matrix<P>(const ElementGeometry&, double);        \
  template ElementMatrix<P> stiffness_matrix<P>(const ElementGeometry&, const Lame&);    \
  template ElementVector<P> body_force<P>(const ElementGeometry&, double, const Eigen::Vector3d&);
BBFEM_INSTANTIATE(1)
BBFEM_INSTANTIATE(2)
BBFEM_INSTANTIATE(3)
#undef BBFEM_INSTANTIATE

}  // namespace bbfem
