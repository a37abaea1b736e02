// The shared Newton solver (linalg/newton.hpp) on small problems with known
// solutions: quadratic convergence, the line search that rescues a
// divergent full step, single-iteration mode, and its failures.
#include <bbfem/linalg/newton.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>

namespace bbfem {
namespace {

/// g(x) = atan(x_i) + c (x_i - x_{i+1}) coupling, root x = 0. A full Newton
/// step on atan diverges from |x| > 1.39 (the classic example); the line
/// search on ||g|| must bring it back.
class AtanProblem final : public NewtonProblem {
 public:
  explicit AtanProblem(double coupling) : c_(coupling) {}
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    ++residuals;
    g = x.array().atan();
    for (int i = 0; i + 1 < x.size(); ++i) {
      g[i] += c_ * (x[i] - x[i + 1]);
      g[i + 1] -= c_ * (x[i] - x[i + 1]);
    }
  }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    ++setups;
    const int n = static_cast<int>(x.size());
    J_ = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) J_(i, i) = 1 / (1 + x[i] * x[i]);
    for (int i = 0; i + 1 < n; ++i) {
      J_(i, i) += c_;
      J_(i + 1, i + 1) += c_;
      J_(i, i + 1) -= c_;
      J_(i + 1, i) -= c_;
    }
    lu_.compute(J_);
    if (g) residual(x, *g);
  }
  void solve(Eigen::VectorXd& rhs) override { rhs = lu_.solve(rhs); }
  int residuals = 0, setups = 0;

 private:
  double c_;
  Eigen::MatrixXd J_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
};

TEST(Newton, ConvergesQuadraticallyNearTheRoot) {
  AtanProblem p(0.3);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(5, -0.5, 0.6);
  NewtonOptions o;
  o.tol = 1e-14;
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_LT(x.norm(), 1e-14);
  ASSERT_GE(r.residuals.size(), 4u);
  // atan'' = 0 at the root, so convergence is even cubic: the ratio
  // g_{k+1} / g_k^2 stays bounded while g falls by orders of magnitude.
  for (std::size_t k = 1; k + 1 < r.residuals.size() && r.residuals[k] > 1e-10; ++k)
    EXPECT_LT(r.residuals[k + 1], 2 * r.residuals[k] * r.residuals[k]) << "iteration " << k;
  EXPECT_EQ(r.line_search_halvings, 0);
  EXPECT_EQ(p.setups, r.iterations);  // at x0 and after every update but the last
}

TEST(Newton, LineSearchRescuesTheDivergentFullStep) {
  AtanProblem p(0.0);  // uncoupled: each component is atan(x) = 0
  Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 3.0);
  NewtonOptions o;
  o.tol = 1e-12;
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_LT(x.norm(), 1e-12);
  EXPECT_GT(r.line_search_halvings, 0);
  for (std::size_t k = 1; k < r.residuals.size(); ++k) EXPECT_LT(r.residuals[k], r.residuals[k - 1]);
  // Without the line search the same start diverges.
  AtanProblem q(0.0);
  Eigen::VectorXd y = Eigen::VectorXd::Constant(3, 3.0);
  o.max_halvings = 0;
  o.max_iterations = 6;
  EXPECT_THROW(solve_newton(q, y, o), SolverError);
}

TEST(Newton, SingleIterationTakesOneFullUpdate) {
  AtanProblem p(0.3);
  const Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(4, -0.5, 0.6);
  Eigen::VectorXd x = x0;
  NewtonOptions o;
  o.single_iteration = true;
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(p.setups, 1);
  EXPECT_EQ(p.residuals, 1);  // at x0 only
  AtanProblem q(0.3);
  Eigen::VectorXd g, dx;
  q.setup(x0, &g);
  dx = -g;
  q.solve(dx);
  EXPECT_LT((x - (x0 + dx)).norm(), 1e-15);
}

/// atan(x) = 0 with a residual that carries noise of 0.5e-10 to 1e-10 of
/// alternating sign (deterministic in the evaluation count k): near the root
/// a Newton update cancels one noise value and meets the next, of the other
/// sign, so ||g|| stays near 1e-10 for ever.
class NoisyAtan final : public NewtonProblem {
 public:
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    g = x.array().atan();
    ++count_;
    const double magnitude = 0.75e-10 + 0.25e-10 * std::sin(1.7 * static_cast<double>(count_));
    g.array() += count_ % 2 ? magnitude : -magnitude;
  }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    d_ = 1 / (1 + x.array() * x.array());
    if (g) residual(x, *g);
  }
  void solve(Eigen::VectorXd& rhs) override { rhs.array() /= d_.array(); }

 private:
  long count_ = 0;
  Eigen::ArrayXd d_;
};

TEST(Newton, AStallOnTheRoundOffFloorIsConvergence) {
  NewtonOptions o;
  o.tol = 1e-11;  // below the floor (1e-10 / |g0| = 2e-10), above it times 100
  NoisyAtan p;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.5);
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_TRUE(r.stalled);
  EXPECT_LT(std::abs(x[0]), 3e-10);
  // A floor above stall_factor * tol is not convergence.
  o.stall_factor = 1;
  NoisyAtan q;
  Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 0.5);
  EXPECT_THROW(solve_newton(q, y, o), SolverError);
}

TEST(Newton, FailuresAreTyped) {
  AtanProblem p(0.0);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2, 0.5);
  NewtonOptions o;
  o.tol = 1e-300;  // unreachable in two iterations
  o.max_iterations = 2;
  try {
    solve_newton(p, x, o);
    FAIL();
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("Newton did not converge in 2 iterations"), std::string::npos) << e.what();
  }
  Eigen::VectorXd nan = Eigen::VectorXd::Constant(2, std::nan(""));
  EXPECT_THROW(solve_newton(p, nan, NewtonOptions{}), SolverError);
  o.max_iterations = 0;
  EXPECT_THROW(solve_newton(p, x, o), InputError);
}

}  // namespace
}  // namespace bbfem
