// The compressible neo-Hookean element; see neo_hookean.hpp.
//
// Sources:
// - J. Bonet, R. D. Wood, "Nonlinear Continuum Mechanics for Finite Element
//   Analysis", 2nd ed., Cambridge 2008, §6.4.3 (compressible neo-Hookean
//   material): the energy W = mu/2 (tr C - 3) - mu ln J + lambda/2 (ln J)^2,
//   its Cauchy stress sigma = mu/J (b - I) + lambda/J ln J I, and its
//   spatial elasticity tensor (lambda/J) I (x) I + 2 (mu - lambda ln J)/J
//   i; the first Piola-Kirchhoff form used here follows from P = J sigma F^-T.
// - The linearization in material form, written out for this code:
//   dP = mu dF + (mu - lambda ln J) F^-T dF^T F^-T + lambda tr(F^-1 dF) F^-T,
//   i.e. dP_ab/dF_cd = mu d_ac d_bd + (mu - lambda ln J) Fi_bc Fi_da
//                      + lambda Fi_ba Fi_dc          (Fi = F^-1),
//   symmetric under (ab) <-> (cd) as a hyperelastic tangent must be.
//
// Why quadrature: unlike the linear and corotational elements, whose force
// is one product with the exactly integrated K0 (BB algebra, element.hpp),
// the stress is not a polynomial of the control points. The rule is exact
// for the small-strain stiffness integrand grad B_I . grad B_J (degree 0
// for P1, where F is constant and one point is exact at any strain; degree
// 2 for P2): the 4-point rule reproduces K0 to round-off at rest, so the
// small-strain limit is the linear element exactly, and 4 points x 6
// strain components give the 30 - 6 = 24 deformation modes of a P2 tet,
// with no spurious zero-energy mode. The price: at large strain the
// integrand is not polynomial and a degree-2 rule has an error, which
// the tests bound against the 14-point degree-5 rule (README).
//
// Why the damping stiffness is the corotated J^T K0 J: Rayleigh damping
// needs a matrix that is positive semidefinite and blind to rigid motion at
// any rotation; the neo-Hookean tangent is neither (indefinite in
// compression, and it carries the initial-stress term, which rotates a
// prestressed body's rigid spin into a force). J^T K0 J is both, costs one
// polar decomposition, and equals K0 (the small-strain tangent of both
// materials) at rest, so the two materials damp small vibrations alike.
//
// J <= 0 at a quadrature point: W is +infinity at J -> 0+ and ln J is not
// defined beyond, so no force exists there. The element reports it
// (MaterialEvaluation::undefined, NaN force) and the mechanical system
// throws StateError, which every integrator answers with a smaller step
// and the static solve's line search with a shorter update.
//
// Tests (tests/test_neo_hookean.cpp): the rules against exact monomial
// integrals; force against central differences of the energy and the
// tangent against central differences of the force, P1 and P2, stretched,
// sheared and compressed; the small-strain limit against K0; objectivity;
// the patch test; uniaxial stretch against its closed form; energy
// conservation of a free vibration.
#include <bbfem/materials/neo_hookean.hpp>

#include <bbfem/materials/corotation.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace bbfem {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double neo_hookean_energy_density(const Eigen::Matrix3d& F, double lambda, double mu) {
  const double J = F.determinant();
  if (!(J > 0)) return kInf;
  const double lnJ = std::log(J);
  return 0.5 * mu * (F.squaredNorm() - 3) - mu * lnJ + 0.5 * lambda * lnJ * lnJ;
}

Eigen::Matrix3d neo_hookean_stress(const Eigen::Matrix3d& F, double lambda, double mu) {
  const double J = F.determinant();
  if (!(J > 0)) return Eigen::Matrix3d::Constant(kNaN);
  const Eigen::Matrix3d FiT = F.inverse().transpose();
  return mu * (F - FiT) + lambda * std::log(J) * FiT;
}

Eigen::Matrix<double, 9, 9> neo_hookean_elasticity(const Eigen::Matrix3d& F, double lambda, double mu) {
  Eigen::Matrix<double, 9, 9> A;
  const double J = F.determinant();
  if (!(J > 0)) return A.setConstant(kNaN);
  const Eigen::Matrix3d Fi = F.inverse();
  const double c = mu - lambda * std::log(J);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int cc = 0; cc < 3; ++cc)
        for (int d = 0; d < 3; ++d)
          A(3 * a + b, 3 * cc + d) =
              (a == cc && b == d ? mu : 0.0) + c * Fi(b, cc) * Fi(d, a) + lambda * Fi(b, a) * Fi(d, cc);
  return A;
}

template <int N>
MaterialEvaluation NeoHookeanMaterial<N>::force(const ElementRest<N>& rest, const NodeVector<N>& x, NodeVector<N>& f,
                                                NodeMatrix<N>* K) const {
  MaterialEvaluation ev;
  ev.det_F = kInf;
  const Eigen::Map<const Eigen::Matrix<double, 3, N>> xm(x.data());
  Eigen::Map<Eigen::Matrix<double, 3, N>> fm(f.data());
  f.setZero();
  if (K) K->setZero();
  const double lambda = rest.lambda, mu = rest.mu;
  for (const QuadraturePoint<N>& q : rest.quadrature) {
    const Eigen::Matrix3d F = xm * q.grad_B;
    const double J = F.determinant();
    ev.det_F = std::min(ev.det_F, J);
    if (!(J > 0)) {
      ev.undefined = true;
      f.setConstant(kNaN);
      if (K) K->setConstant(kNaN);
      return ev;
    }
    const Eigen::Matrix3d Fi = F.inverse();
    const double lnJ = std::log(J);
    const Eigen::Matrix3d P = mu * (F - Fi.transpose()) + lambda * lnJ * Fi.transpose();
    fm.noalias() += q.weight * P * q.grad_B.transpose();
    if (!K) continue;
    if (options_.projected_tangent) {
      // dP/dF clamped to positive semidefinite, then K += w B^T A B with
      // dF_ab = sum_J dx_Ja G_Jb: B(3a + b, 3J + a) = G_Jb.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(neo_hookean_elasticity(F, lambda, mu));
      const Eigen::Matrix<double, 9, 9> A =
          eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
      Eigen::Matrix<double, 9, 3 * N> B = Eigen::Matrix<double, 9, 3 * N>::Zero();
      for (int J_ = 0; J_ < N; ++J_)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) B(3 * a + b, 3 * J_ + a) = q.grad_B(J_, b);
      K->noalias() += q.weight * (B.transpose() * (A * B));
      continue;
    }
    // The exact blocks (see the file comment): with g = G F^-1 (row I:
    // the spatial gradient g_I^T) and c = mu - lambda ln J,
    //   K_IJ += w [mu (G_I . G_J) I + lambda g_I g_J^T + c g_J g_I^T].
    const Eigen::Matrix<double, N, 3> g = q.grad_B * Fi;
    const Eigen::Matrix<double, N, N> GG = q.grad_B * q.grad_B.transpose();
    const double c = mu - lambda * lnJ;
    for (int I = 0; I < N; ++I)
      for (int J_ = I; J_ < N; ++J_) {
        Eigen::Matrix3d block = lambda * g.row(I).transpose() * g.row(J_) + c * g.row(J_).transpose() * g.row(I);
        block.diagonal().array() += mu * GG(I, J_);
        block *= q.weight;
        K->template block<3, 3>(3 * I, 3 * J_) += block;
        if (J_ != I) K->template block<3, 3>(3 * J_, 3 * I) += block.transpose();
      }
  }
  return ev;
}

template <int N>
double NeoHookeanMaterial<N>::energy(const ElementRest<N>& rest, const NodeVector<N>& x) const {
  const Eigen::Map<const Eigen::Matrix<double, 3, N>> xm(x.data());
  double E = 0;
  for (const QuadraturePoint<N>& q : rest.quadrature)
    E += q.weight * neo_hookean_energy_density(xm * q.grad_B, rest.lambda, rest.mu);
  return E;
}

template <int N>
MaterialEvaluation NeoHookeanMaterial<N>::damping_stiffness(const ElementRest<N>& rest, const NodeVector<N>& x,
                                                            NodeMatrix<N>& Kd) const {
  CorotationOptions o;
  o.inversion_threshold = options_.inversion_threshold;
  const CorotationInfo info = corotated_stiffness<N>(rest.K0, rest.X, x, rest.grad_lambda, o, Kd);
  MaterialEvaluation ev;
  ev.det_F = info.det_F;
  ev.used_svd = info.used_svd;
  ev.rotation_singular = info.rotation_singular;
  return ev;
}

template <int N>
StressStrain NeoHookeanMaterial<N>::stress_strain(const ElementRest<N>& rest, const NodeVector<N>& x,
                                                  const Eigen::Vector4d& b) const {
  const Eigen::Map<const Eigen::Matrix<double, 3, N>> xm(x.data());
  const Eigen::Matrix3d F = xm * bernstein_gradients<N>(rest.grad_lambda, b);
  const double J = F.determinant();
  StressStrain s;
  if (!(J > 0)) {
    s.cauchy.setConstant(kNaN);
    s.strain.setConstant(kNaN);
    return s;
  }
  s.cauchy = neo_hookean_stress(F, rest.lambda, rest.mu) * F.transpose() / J;
  s.strain = 0.5 * (Eigen::Matrix3d::Identity() - (F * F.transpose()).inverse());
  return s;
}

template class NeoHookeanMaterial<4>;
template class NeoHookeanMaterial<10>;

}  // namespace bbfem
