// The LinearSolver implementations (lib/linalg): CHOLMOD and KLU on P2
// effective matrices A = M + h D + h^2 K of a clamped box, against each
// other and against dense solves; CHOLMOD's refactorization with new
// values, its LU fallback for an indefinite matrix (counted, and Cholesky
// again at the next factorization) and its LU route for unsymmetric ones;
// and CSC products (the scatter A x, the gather A^T x) against dense ones.
// The self-check of direct solves: refinement engages after a refactorization
// on a stale pivot order and restores the backward error; the condition
// estimates against the exact kappa_1 of dense matrices; when estimates are
// made.
#include "test_support.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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


/// The normwise backward error ||b - A x||_inf / (||A||_inf ||x||_inf +
/// ||b||_inf), computed densely.
double backward_error(const Eigen::MatrixXd& A, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  const double norm_A = A.cwiseAbs().rowwise().sum().maxCoeff();
  return (b - A * x).lpNorm<Eigen::Infinity>() /
         (norm_A * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

/// The tridiagonal n x n matrix with `diagonal` (the first entry replaced
/// by `first`), `coupling` between unknowns 0 and 1 and 1 between the
/// others, in CSC.
CscMatrix tridiagonal(int n, double diagonal, double first, double coupling) {
  CscMatrix A;
  A.n = n;
  A.col_start.push_back(0);
  for (int c = 0; c < n; ++c) {
    for (int r = std::max(0, c - 1); r <= std::min(n - 1, c + 1); ++r) {
      A.row_index.push_back(r);
      A.values.push_back(r == c ? (c == 0 ? first : diagonal) : std::min(r, c) == 0 ? coupling : 1.0);
    }
    A.col_start.push_back(A.nonzeros());
  }
  return A;
}

TEST(DirectSolveCheck, RefinementRestoresTheBackwardErrorAfterAStalePivotOrder) {
  // KLU factors the diagonally dominant A1 with diagonal pivots; A2 has the
  // same pattern but a first diagonal entry of 1e-4 next to a coupling of
  // 10, which its own factorization would not pivot on. Refactoring A2 on
  // A1's pivot order keeps that pivot (the pivot ratio, 1e-10, is above the
  // refresh limit) and grows the next one to -1e6: eta of order 1e4 eps. A2
  // itself is well conditioned, so the refined solution is accurate.
  const int n = 20;
  const CscMatrix A1 = tridiagonal(n, 100, 100, 10), A2 = tridiagonal(n, 10, 1e-4, 10);
  const Eigen::VectorXd b = bbfem_test::random_vector(n, 6);
  const Eigen::MatrixXd dense = A2.to_dense();
  const Eigen::VectorXd exact = dense.partialPivLu().solve(b);
  DirectSolveOptions unrefined;
  unrefined.max_refinements = 0;
  auto plain = make_klu_solver(KluOrdering::amd, unrefined);
  auto refined = make_klu_solver();
  for (LinearSolver* s : {plain.get(), refined.get()}) {
    s->analyze(A1);
    s->factor(A1);
    s->factor(A2);
    ASSERT_EQ(s->stats().refactorizations, 1) << "the test needs the stale pivot order";
  }
  const Eigen::VectorXd x_plain = solved(*plain, b), x_refined = solved(*refined, b);
  const double eta_plain = backward_error(dense, x_plain, b), eta_refined = backward_error(dense, x_refined, b);
  std::printf("stale pivots: eta %.2e unrefined, %.2e after %ld refinement(s); error %.2e -> %.2e\n", eta_plain,
              eta_refined, refined->stats().refinements, relative(x_plain, exact), relative(x_refined, exact));
  const double bound = DirectSolveOptions{}.backward_error_bound;
  EXPECT_GT(eta_plain, 10 * bound);
  EXPECT_LT(eta_refined, bound);
  EXPECT_LT(relative(x_refined, exact), 1e-14);
  EXPECT_LT(relative(x_refined, exact), 1e-2 * relative(x_plain, exact));
  // The solvers' own account: what they measured matches the dense one.
  EXPECT_EQ(plain->stats().checked_solves, 1);
  EXPECT_EQ(plain->stats().refined_solves, 1);
  EXPECT_EQ(plain->stats().refinements, 0);
  EXPECT_NEAR(plain->stats().max_backward_error, eta_plain, 0.1 * eta_plain);
  EXPECT_EQ(refined->stats().refined_solves, 1);
  EXPECT_GE(refined->stats().refinements, 1);
  EXPECT_LE(refined->stats().refinements, DirectSolveOptions{}.max_refinements);
  EXPECT_LT(refined->stats().max_backward_error, bound);
  // A factor that needed refinement gets every later solve checked (and
  // refined), until the next factorization.
  for (int k = 0; k < 3; ++k) EXPECT_LT(backward_error(dense, solved(*refined, b), b), bound);
  EXPECT_EQ(refined->stats().checked_solves, 4);
  EXPECT_EQ(refined->stats().refined_solves, 4);
  refined->factor(A1);
  for (int k = 0; k < 3; ++k) solved(*refined, b);
  EXPECT_EQ(refined->stats().checked_solves, 5);
}

TEST(DirectSolveCheck, WellPivotedSolvesAreCheckedAndNotRefined) {
  ClampedBox box(4);
  const CscMatrix A = box.effective(1e-2);
  const Eigen::VectorXd b = bbfem_test::random_vector(A.n, 7);
  auto cholmod = make_cholmod_solver();
  auto klu = make_klu_solver();
  DirectSolveOptions off;
  off.check_solves = false;
  auto unchecked = make_klu_solver(KluOrdering::amd, off);
  DirectSolveOptions every;
  every.check_every = 1;
  auto klu_every = make_klu_solver(KluOrdering::amd, every);
  for (LinearSolver* s : {cholmod.get(), klu.get(), unchecked.get(), klu_every.get()}) {
    s->analyze(A, symmetric());
    s->factor(A);
    for (int k = 0; k < 10; ++k) solved(*s, b);
  }
  EXPECT_EQ(klu_every->stats().checked_solves, 10);
  const Eigen::MatrixXd dense = A.to_dense();
  for (LinearSolver* s : {cholmod.get(), klu.get()}) {
    SCOPED_TRACE(s->name());
    const LinearSolverStats& st = s->stats();
    EXPECT_EQ(st.checked_solves, 2);  // the 1st and the 9th after the factorization
    EXPECT_EQ(st.refined_solves, 0);
    EXPECT_EQ(st.refinements, 0);
    EXPECT_GT(st.max_backward_error, 0);
    EXPECT_LT(st.max_backward_error, 1e-15);
    s->factor(A);  // a new factor: its first solve is checked
    EXPECT_NEAR(st.max_backward_error, backward_error(dense, solved(*s, b), b), 0.5 * st.max_backward_error);
    EXPECT_EQ(st.checked_solves, 3);
  }
  EXPECT_EQ(unchecked->stats().checked_solves, 0);
  EXPECT_EQ(unchecked->stats().max_backward_error, 0);
  EXPECT_EQ(unchecked->stats().condition_estimates, 1);  // the estimate does not need the check
}

TEST(DirectSolveCheck, ConditionEstimatesAreWithinAFactorOfTheExactOne) {
  // kappa_1 = ||A||_1 ||A^{-1}||_1 from a dense inverse, for a well and an
  // ill conditioned effective matrix (h = 1e-3 and the stiffness itself,
  // h -> infinity) and an unsymmetric one. Hager's estimate is a lower
  // bound (up to round-off) and, in practice, within a factor of 3.
  ClampedBox box(4);
  CscMatrix unsymmetric = box.effective(1e-2);
  for (int col = 0; col < unsymmetric.n; ++col)
    for (int k = unsymmetric.col_start[col]; k < unsymmetric.col_start[col + 1]; ++k)
      if (unsymmetric.row_index[k] > col) unsymmetric.values[k] *= 1.3;
  struct Case {
    const char* name;
    CscMatrix A;
    bool symmetric;
  };
  const Case cases[] = {{"M + h^2 K, h = 1e-3", box.effective(1e-3), true},
                        {"K", box.tangent(), true},
                        {"unsymmetric", unsymmetric, false}};
  for (const Case& c : cases) {
    const Eigen::MatrixXd dense = c.A.to_dense();
    const double exact =
        dense.cwiseAbs().colwise().sum().maxCoeff() * dense.inverse().cwiseAbs().colwise().sum().maxCoeff();
    MatrixProperties properties;
    properties.symmetric = c.symmetric;
    auto klu = make_klu_solver();
    auto cholmod = make_cholmod_solver();
    for (LinearSolver* s : {klu.get(), cholmod.get()}) {
      s->analyze(c.A, properties);
      s->factor(c.A);
      const double estimate = s->stats().condition_estimate;
      std::printf("%-22s %-28s kappa_1 %.4e, estimate %.4e (ratio %.3f), cheap 1/rcond %.3e\n", c.name,
                  s->name().c_str(), exact, estimate, estimate / exact, 1 / s->stats().rcond);
      EXPECT_EQ(s->stats().condition_estimates, 1);
      EXPECT_LE(estimate, exact * (1 + 1e-6)) << c.name << ", " << s->name();
      EXPECT_GE(estimate, exact / 3) << c.name << ", " << s->name();
    }
  }
}

TEST(DirectSolveCheck, ConditionIsEstimatedAtNewLowsOfThePivotRatio) {
  ClampedBox box(2);
  const CscMatrix A = box.effective(1e-3), worse = box.effective(1.0);
  auto cholmod = make_cholmod_solver();
  cholmod->analyze(A, symmetric());
  for (int k = 0; k < 3; ++k) cholmod->factor(A);  // the same pivots: one estimate
  EXPECT_EQ(cholmod->stats().condition_estimates, 1);
  const double first = cholmod->stats().condition_estimate;
  cholmod->factor(worse);  // pivot ratio far lower: a new estimate, the larger one kept
  EXPECT_EQ(cholmod->stats().condition_estimates, 2);
  EXPECT_GT(cholmod->stats().condition_estimate, 100 * first);
  cholmod->factor(A);
  EXPECT_EQ(cholmod->stats().condition_estimates, 2);
  EXPECT_GT(cholmod->stats().condition_estimate, 100 * first);  // the worst one stays
}

TEST(DirectSolveCheck, ForwardErrorBoundIsConditionTimesBackwardError) {
  LinearSolverStats s;
  EXPECT_EQ(forward_error_bound(s), 0);  // no estimate yet
  s.condition_estimate = 1e10;
  s.max_backward_error = 1e-18;  // below eps: eps counts
  EXPECT_DOUBLE_EQ(forward_error_bound(s), 1e10 * std::numeric_limits<double>::epsilon());
  s.max_backward_error = 1e-12;
  EXPECT_DOUBLE_EQ(forward_error_bound(s), 1e-2);
}

}  // namespace
}  // namespace bbfem
