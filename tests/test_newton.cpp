// The shared Newton solver (linalg/newton.hpp) on small problems with known
// solutions: quadratic convergence, the line search that rescues a
// divergent full step and never accepts an increase, the relative,
// absolute, update and stall tests, single-iteration mode, and its failures.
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
  EXPECT_EQ(r.converged_by, NewtonTest::stall);
  EXPECT_LT(std::abs(x[0]), 3e-10);
  // A floor above stall_factor * tol is not convergence.
  o.stall_factor = 1;
  NoisyAtan q;
  Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 0.5);
  EXPECT_THROW(solve_newton(q, y, o), SolverError);
}

/// atan(x) = 0 with its potential Pi(x) = x atan(x) - ln(1 + x^2) / 2
/// (Pi' = atan), which records the potential at every accepted iterate.
class AtanWithPotential final : public NewtonProblem {
 public:
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    if (x.cwiseAbs().maxCoeff() > limit) throw StateError("out of range");
    g = x.array().atan();
  }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    accepted.push_back(potential(x));
    d_ = 1 / (1 + x.array() * x.array());
    if (g) residual(x, *g);
  }
  void solve(Eigen::VectorXd& rhs) override { rhs.array() /= d_.array(); }
  bool merit(const Eigen::VectorXd& x, double& value) override {
    value = potential(x);
    return true;
  }
  static double potential(const Eigen::VectorXd& x) {
    return (x.array() * x.array().atan() - 0.5 * (1 + x.array() * x.array()).log()).sum();
  }
  double limit = 1e300;
  std::vector<double> accepted;

 private:
  Eigen::ArrayXd d_;
};

TEST(Newton, TheLineSearchNeverRaisesThePotential) {
  // From x = 3 the full step lands at -9.5, where the potential is higher:
  // every accepted iterate must lower it.
  AtanWithPotential p;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2, 3.0);
  NewtonOptions o;
  o.tol = 1e-12;
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_LT(x.norm(), 1e-12);
  EXPECT_GT(r.line_search_halvings, 0);
  ASSERT_GE(p.accepted.size(), 3u);
  for (std::size_t k = 1; k < p.accepted.size(); ++k) EXPECT_LE(p.accepted[k], p.accepted[k - 1]) << k;
  // A trial that cannot be evaluated (StateError) is a rejected trial.
  AtanWithPotential q;
  q.limit = 5;  // the full step to -9.5 throws
  Eigen::VectorXd y = Eigen::VectorXd::Constant(2, 3.0);
  EXPECT_NO_THROW(solve_newton(q, y, o));
  EXPECT_LT(y.norm(), 1e-12);
}

/// g(x) = x - 1 with an update that points the wrong way (+g): no trial of
/// the line search decreases anything.
class WrongWay final : public NewtonProblem {
 public:
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override { g = x.array() - 1; }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    if (g) residual(x, *g);
  }
  void solve(Eigen::VectorXd& rhs) override { rhs = -rhs; }
};

TEST(Newton, ALineSearchWithoutDecreaseFailsTheIterationAndKeepsX) {
  WrongWay p;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 2.0);
  try {
    solve_newton(p, x, NewtonOptions{});
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("line search found no decrease of the residual norm in 6 halvings"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(x, Eigen::VectorXd::Constant(3, 2.0));  // no trial was taken
}

// ---- Lagged Newton matrix (NewtonOptions::lag_ratio) ----

/// AtanProblem that offers the matrix of its last setup at x0
/// (reuse_setup), or, when `stale` is set, a matrix of the wrong sign whose
/// update climbs ||g||: a lagged matrix the line search must reject.
class LaggedAtan final : public NewtonProblem {
 public:
  explicit LaggedAtan(double coupling) : p_(coupling) {}
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override { p_.residual(x, g); }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    p_.setup(x, g);
    negate_ = false;
    held_ = true;
  }
  bool reuse_setup(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    if (!held_) return false;
    ++reuses;
    negate_ = stale;
    p_.residual(x, g);
    return true;
  }
  void solve(Eigen::VectorXd& rhs) override {
    p_.solve(rhs);
    if (negate_) rhs = -rhs;
  }
  int setups() const { return p_.setups; }
  bool stale = false;
  int reuses = 0;

 private:
  AtanProblem p_;
  bool held_ = false, negate_ = false;
};

TEST(Newton, ALaggedMatrixSetsUpLessAndFindsTheSameRoot) {
  const Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(5, -0.8, 0.9);
  NewtonOptions o;
  o.tol = 1e-12;
  LaggedAtan every(0.3), lagged(0.3);
  Eigen::VectorXd x = x0, y = x0;
  const NewtonResult full = solve_newton(every, x, o);
  o.lag_ratio = 0.3;
  const NewtonResult chord = solve_newton(lagged, y, o);
  EXPECT_LT(x.norm(), 1e-11);
  EXPECT_LT(y.norm(), 1e-11);
  EXPECT_EQ(full.setups, full.iterations);  // x0 and every update but the last
  EXPECT_EQ(full.setups, every.setups());
  EXPECT_EQ(chord.setups, lagged.setups());
  EXPECT_LT(chord.setups, full.setups);
  EXPECT_GE(chord.iterations, full.iterations);  // linear convergence between setups
  // No iteration was accepted at a rate above lag_ratio without the next
  // one getting a new matrix: the residual falls every iteration.
  for (std::size_t k = 1; k < chord.residuals.size(); ++k) EXPECT_LT(chord.residuals[k], chord.residuals[k - 1]);
  EXPECT_EQ(lagged.reuses, 0);  // nothing held at the first solve
}

TEST(Newton, ALaggedMatrixOfAnEarlierSolveIsReusedAtTheStart) {
  LaggedAtan p(0.3);
  NewtonOptions o;
  o.tol = 1e-12;
  o.lag_ratio = 0.3;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 0.2);
  solve_newton(p, x, o);
  const int before = p.setups();
  x = Eigen::VectorXd::Constant(4, 0.01);  // near the root: the old matrix does
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_LT(x.norm(), 1e-12);
  EXPECT_EQ(p.reuses, 1);
  EXPECT_EQ(r.setups, 0);
  EXPECT_EQ(p.setups(), before);
  // Without a lag the problem is never asked.
  o.lag_ratio = 0;
  x = Eigen::VectorXd::Constant(4, 0.01);
  const NewtonResult f = solve_newton(p, x, o);
  EXPECT_EQ(p.reuses, 1);
  EXPECT_GE(f.setups, 1);
}

TEST(Newton, ALaggedMatrixWithoutDecreaseIsSetUpAgainBeforeAnythingFails) {
  LaggedAtan p(0.3);
  NewtonOptions o;
  o.tol = 1e-12;
  o.lag_ratio = 0.3;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 0.5);
  solve_newton(p, x, o);  // holds a matrix now
  p.stale = true;         // ... and offers one whose update climbs
  const int before = p.setups();
  x = Eigen::VectorXd::Constant(4, 0.5);
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_LT(x.norm(), 1e-12);
  EXPECT_EQ(p.reuses, 1);
  EXPECT_GE(r.setups, 1);  // the rejected iteration's repeat
  EXPECT_EQ(p.setups(), before + r.setups);
  // The stale matrix's search tries every halving; from x = 0.5 Newton then
  // takes full steps.
  EXPECT_EQ(r.line_search_halvings, o.max_halvings);
}

TEST(Newton, LagRatioOutsideItsRangeIsAnInputError) {
  AtanProblem p(0.3);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2, 0.1);
  NewtonOptions o;
  o.lag_ratio = 1;
  EXPECT_THROW(solve_newton(p, x, o), InputError);
  o.lag_ratio = -0.1;
  EXPECT_THROW(solve_newton(p, x, o), InputError);
}

/// g(x) = c (x - a) computed as c x - c a: at the root, g is the round-off of
/// two terms of size c |a|, which residual_scale reports (or not).
class RoundOff final : public NewtonProblem {
 public:
  RoundOff(double c, double a, bool scale) : c_(c), a_(a), scale_(scale) {}
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    // c x - c a cancels to its round-off, here made explicit: up to 1e-15 c a.
    g = (c_ * x.array() - c_ * a_) + 1e-15 * c_ * a_ * std::sin(++count_);
  }
  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    if (g) residual(x, *g);
  }
  void solve(Eigen::VectorXd& rhs) override { rhs /= c_; }
  double residual_scale(const Eigen::VectorXd& x) override {
    return scale_ ? (c_ * x.array().abs() + c_ * std::abs(a_)).matrix().norm() : 0.0;
  }

 private:
  double c_, a_;
  bool scale_;
  long count_ = 0;
};

TEST(Newton, RoundOffCountsAsConvergedByTheAbsoluteTest) {
  // The start is near the root, so tol ||g0|| lies below the round-off of
  // g: only the absolute test can end the solve (the case of a stiff body
  // near equilibrium).
  NewtonOptions o;
  o.step_tol = 0;  // the update test would end it too (next test)
  o.max_iterations = 10;
  RoundOff p(1e10, 0.3, true);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 0.3 + 1e-12);
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_EQ(r.converged_by, NewtonTest::absolute);
  EXPECT_LE(r.iterations, 2);
  EXPECT_LT((x.array() - 0.3).abs().maxCoeff(), 1e-15);
  // Without a scale the same solve ends only on the stall rule, or fails.
  RoundOff q(1e10, 0.3, false);
  Eigen::VectorXd y = Eigen::VectorXd::Constant(4, 0.3 + 1e-12);
  o.stall_factor = 1;
  EXPECT_THROW(solve_newton(q, y, o), SolverError);
}

TEST(Newton, ANegligibleUpdateIsConvergence) {
  // No scale and a tolerance below round-off: the update test ends it once
  // the full Newton update no longer moves x (dx <= step_tol |x|).
  NewtonOptions o;
  o.tol = 1e-300;
  o.stall_factor = 1;
  RoundOff p(1e10, 0.3, false);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 1.0);
  const NewtonResult r = solve_newton(p, x, o);
  EXPECT_EQ(r.converged_by, NewtonTest::update);
  EXPECT_EQ(r.iterations, 2);  // the root in one, a negligible update in the second
  EXPECT_LT((x.array() - 0.3).abs().maxCoeff(), 1e-15);
  // With the update test off it cannot converge.
  RoundOff q(1e10, 0.3, false);
  Eigen::VectorXd y = Eigen::VectorXd::Constant(4, 1.0);
  o.step_tol = 0;
  EXPECT_THROW(solve_newton(q, y, o), SolverError);
}

TEST(Newton, AtTheRoundOffFloorAtTheStartItTakesNoIteration) {
  RoundOff p(1e10, 0.3, true);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4, 0.3);
  const NewtonResult r = solve_newton(p, x, NewtonOptions{});
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.converged_by, NewtonTest::absolute);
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
