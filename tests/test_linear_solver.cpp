// The LinearSolver implementations (lib/linalg): CHOLMOD and KLU on P2
// effective matrices A = M + h D + h^2 K of a clamped box, against each
// other and against dense solves; CHOLMOD's refactorization with new
// values, its LU fallback for an indefinite matrix (counted, and Cholesky
// again at the next factorization) and its LU route for unsymmetric ones;
// and CSC products (the scatter A x, the gather A^T x) against dense ones.
#include "test_support.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

namespace bbfem {
namespace {

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

/// A P2 box 1 x 0.2 x 0.2 of cells x 1 x 1 cells clamped at x = 0, its
/// rest tangent K and the effective matrix of a step h.
struct ClampedBox {
  explicit ClampedBox(int cells)
      : model(std::make_shared<const Model>(
            make_model(box_mesh(Vec3(1, 0.2, 0.2), {cells, 1, 1}), 2, MaterialSpec{}, {clamp()}))),
        system(model, MechanicalOptions{}, Eigen::VectorXd::Zero(model->num_free())) {}

  static FixedSpec clamp() {
    FixedSpec wall;
    wall.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    return wall;
  }
  const CscMatrix& tangent() {
    if (K.n == 0) {
      Eigen::VectorXd f;
      system.internal_force_and_tangent(Eigen::VectorXd::Zero(system.size()), f, K);
    }
    return K;
  }
  CscMatrix effective(double h) {
    CscMatrix A;
    system.effective_matrix(1, h, h * h, tangent(), A);
    return A;
  }

  std::shared_ptr<const Model> model;
  MechanicalSystem system;
  CscMatrix K;
};

MatrixProperties symmetric() {
  MatrixProperties p;
  p.symmetric = true;
  return p;
}

Eigen::VectorXd solved(LinearSolver& solver, const Eigen::VectorXd& b) {
  Eigen::VectorXd x = b;
  solver.solve(x);
  return x;
}

TEST(LinearSolver, CholmodAndKluMatchADenseSolve) {
  ClampedBox box(2);
  const CscMatrix A = box.effective(1e-2);
  const Eigen::VectorXd b = bbfem_test::random_vector(A.n, 1);
  const Eigen::VectorXd dense = A.to_dense().ldlt().solve(b);
  auto cholmod = make_cholmod_solver();
  auto klu = make_klu_solver();
  cholmod->analyze(A, symmetric());
  klu->analyze(A, symmetric());
  cholmod->factor(A);
  klu->factor(A);
  const Eigen::VectorXd xc = solved(*cholmod, b), xk = solved(*klu, b);
  EXPECT_LT(relative(xc, dense), 1e-11);
  EXPECT_LT(relative(xk, dense), 1e-11);
  EXPECT_LT(relative(xc, xk), 1e-11);
  EXPECT_EQ(cholmod->name(), "cholmod (supernodal)");
  const LinearSolverStats& s = cholmod->stats();
  EXPECT_EQ(s.analyses, 1);
  EXPECT_EQ(s.factorizations, 1);
  EXPECT_EQ(s.solves, 1);
  EXPECT_EQ(s.fallbacks, 0);
  EXPECT_GT(s.factor_nonzeros, 0);
  EXPECT_GT(s.rcond, 0);
}

TEST(LinearSolver, CholmodRefactorsWithNewValuesAsKluDoes) {
  ClampedBox box(12);  // n = 648
  auto cholmod = make_cholmod_solver();
  auto klu = make_klu_solver();
  const CscMatrix A0 = box.effective(1e-3);
  cholmod->analyze(A0, symmetric());
  klu->analyze(A0, symmetric());
  const Eigen::VectorXd b = bbfem_test::random_vector(A0.n, 2);
  for (double h : {1e-3, 1e-2, 3e-4}) {
    SCOPED_TRACE(h);
    const CscMatrix A = box.effective(h);
    cholmod->factor(A);
    klu->factor(A);
    const Eigen::VectorXd xc = solved(*cholmod, b), xk = solved(*klu, b);
    EXPECT_LT(relative(xc, xk), 1e-10);
    Eigen::VectorXd r;
    A.multiply(xc, r);
    EXPECT_LT(relative(r, b), 1e-10);
  }
  const LinearSolverStats& s = cholmod->stats();
  EXPECT_EQ(s.analyses, 1);
  EXPECT_EQ(s.factorizations, 3);
  EXPECT_EQ(s.refactorizations, 0);
  EXPECT_EQ(s.solves, 3);
  EXPECT_EQ(s.fallbacks, 0);
}

TEST(LinearSolver, CholmodFallsBackToLuForAnIndefiniteMatrixAndReturns) {
  ClampedBox box(2);
  const CscMatrix& K = box.tangent();
  const CscMatrix& M = box.system.mass();
  // M - c K has the eigenvalues 1 - c w^2 for K x = w^2 M x: with 1 / c
  // halfway between two middle w^2, half of them are negative and none is
  // near zero.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(K.to_dense(), M.to_dense(),
                                                                  Eigen::EigenvaluesOnly);
  const Eigen::VectorXd& w2 = modes.eigenvalues();
  const int mid = static_cast<int>(w2.size()) / 2;
  const double c = 2 / (w2[mid] + w2[mid + 1]);
  CscMatrix indefinite;
  box.system.effective_matrix(1, 0, -c, K, indefinite);
  const CscMatrix spd = box.effective(1e-2);
  const Eigen::VectorXd b = bbfem_test::random_vector(K.n, 3);

  auto cholmod = make_cholmod_solver();
  cholmod->analyze(spd, symmetric());
  cholmod->factor(spd);
  const long cholesky_nonzeros = cholmod->stats().factor_nonzeros;
  EXPECT_LT(relative(solved(*cholmod, b), spd.to_dense().ldlt().solve(b)), 1e-11);

  cholmod->factor(indefinite);
  EXPECT_EQ(cholmod->stats().fallbacks, 1);
  EXPECT_NE(cholmod->stats().factor_nonzeros, cholesky_nonzeros);  // KLU's L + U
  const Eigen::VectorXd x = solved(*cholmod, b);
  EXPECT_LT(relative(x, indefinite.to_dense().partialPivLu().solve(b)), 1e-10);
  const Eigen::VectorXd x_again = solved(*cholmod, b);  // the LU's solves until the next factor
  EXPECT_TRUE(x_again == x);

  cholmod->factor(spd);
  EXPECT_EQ(cholmod->stats().fallbacks, 1);
  EXPECT_EQ(cholmod->stats().factor_nonzeros, cholesky_nonzeros);  // Cholesky again
  EXPECT_LT(relative(solved(*cholmod, b), spd.to_dense().ldlt().solve(b)), 1e-11);
  const LinearSolverStats& s = cholmod->stats();
  EXPECT_EQ(s.factorizations, 3);  // Cholesky, the LU, Cholesky
  EXPECT_EQ(s.solves, 4);
}

TEST(LinearSolver, CholmodSendsAnUnsymmetricMatrixToLu) {
  ClampedBox box(2);
  CscMatrix A = box.effective(1e-2);
  // A non-symmetric perturbation on the same pattern: CHOLMOD, reading the
  // upper triangle only, would solve another matrix.
  for (int col = 0; col < A.n; ++col)
    for (int k = A.col_start[col]; k < A.col_start[col + 1]; ++k)
      if (A.row_index[k] > col) A.values[k] *= 1.3;
  const Eigen::VectorXd b = bbfem_test::random_vector(A.n, 4);
  auto cholmod = make_cholmod_solver();
  cholmod->analyze(A, MatrixProperties{});
  cholmod->factor(A);
  EXPECT_LT(relative(solved(*cholmod, b), A.to_dense().partialPivLu().solve(b)), 1e-11);
  EXPECT_NE(cholmod->name().find("klu"), std::string::npos) << cholmod->name();
  EXPECT_EQ(cholmod->stats().fallbacks, 0);  // not a failure: the documented route
  EXPECT_EQ(cholmod->stats().factorizations, 1);
  EXPECT_EQ(cholmod->stats().solves, 1);
}

TEST(CscMatrix, ProductsMatchTheDenseOnes) {
  ClampedBox box(2);
  CscMatrix A = box.effective(1e-2);
  for (int col = 0; col < A.n; ++col)  // unsymmetric values: A^T x != A x
    for (int k = A.col_start[col]; k < A.col_start[col + 1]; ++k)
      if (A.row_index[k] > col) A.values[k] *= 1.3;
  const Eigen::MatrixXd dense = A.to_dense();
  const Eigen::VectorXd x = bbfem_test::random_vector(A.n, 5);
  Eigen::VectorXd y, yt;
  A.multiply(x, y);
  A.multiply_transposed(x, yt);
  EXPECT_LT(relative(y, dense * x), 1e-14);
  EXPECT_LT(relative(yt, dense.transpose() * x), 1e-14);
  EXPECT_GT(relative(yt, y), 1e-3);
}

TEST(LinearSolver, CholmodRefusesFactorBeforeAnalyze) {
  ClampedBox box(1);
  const CscMatrix A = box.effective(1e-2);
  auto cholmod = make_cholmod_solver();
  EXPECT_THROW(cholmod->factor(A), std::logic_error);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(A.n);
  EXPECT_THROW(cholmod->solve(b), std::logic_error);
}

}  // namespace
}  // namespace bbfem
