// The condensed linear-solver seam of IDA and ARKODE
// (integrators/details/condensed_newton): on a deformed, damped
// corotational bar its solves of the 2n x 2n Newton systems against dense
// solves of the Newton matrices, its Jacobian-vector products against those
// matrices and against central differences of the residual / right-hand
// side; and condensed and full2n trajectories agreeing within the
// integration error (IDA and ARKODE, linear and corotational material).
#include "test_support.hpp"
#include "sundials_fixtures.hpp"
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/ida_integrator.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace bbfem {
namespace {

using namespace bbfem::testing;

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

/// |r| / (|J|_F |x|): a residual or product difference r of J x relative to
/// what round-off in J x can reach (a normwise backward error).
double backward(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, const Eigen::VectorXd& x) {
  return r.norm() / (J.norm() * x.norm());
}

/// The damped deformed bar with a state y = [u; v] and a random right-hand side.
struct DampedBar {
  DeformedBar bar;
  MechanicalSystem system{bar.model, corotational_exact(0.7, 2e-3), gravity(bar.model)};
  int n = system.size();
  Eigen::VectorXd y = (Eigen::VectorXd(2 * n) << bar.u, bar.v).finished();
  Eigen::VectorXd b = bbfem_test::random_vector(2 * n, 1);
};

TEST(CondensedSolver, IdaSolveAndProductMatchTheDenseNewtonMatrix) {
  DampedBar d;
  IdaOptions full;
  full.full2n = true;
  IdaIntegrator condensed(d.system, IdaOptions{}), reference(d.system, full);
  for (double cj : {2.0, 37.5, 4.2e3}) {
    const Eigen::MatrixXd J = condensed.newton_matrix(0, d.y, cj);
    const Eigen::VectorXd dense = J.partialPivLu().solve(d.b);
    const Eigen::VectorXd x = condensed.newton_solve(d.y, cj, d.b);
    const Eigen::VectorXd x2n = reference.newton_solve(d.y, cj, d.b);
    const double solve_error = relative(x, dense), full_error = relative(x2n, dense);
    const double product_error = backward(condensed.newton_multiply(d.y, cj, x) - J * x, J, x);
    const double residual = backward(J * x - d.b, J, x);
    std::printf("IDA cj = %g: condensed solve vs dense %.1e (full2n KLU %.1e), backward error of J x = b %.1e, "
                "J x vs dense %.1e\n", cj, solve_error, full_error, residual, product_error);
    EXPECT_LT(solve_error, 1e-9);
    EXPECT_LT(residual, 1e-14);
    EXPECT_LT(product_error, 1e-14);
  }
}

TEST(CondensedSolver, ArkodeSolveAndProductMatchTheDenseNewtonMatrix) {
  DampedBar d;
  ArkodeOptions full;
  full.full2n = true;
  ArkodeIntegrator condensed(d.system, ArkodeOptions{}), reference(d.system, full);
  for (double gamma : {1e-4, 0.013, 0.5}) {
    const Eigen::MatrixXd A = condensed.newton_matrix(0, d.y, gamma);
    const Eigen::VectorXd dense = A.partialPivLu().solve(d.b);
    const Eigen::VectorXd x = condensed.newton_solve(d.y, gamma, d.b);
    const Eigen::VectorXd x2n = reference.newton_solve(d.y, gamma, d.b);
    const double solve_error = relative(x, dense), full_error = relative(x2n, dense);
    const double product_error = backward(condensed.newton_multiply(d.y, gamma, x) - A * x, A, x);
    const double residual = backward(A * x - d.b, A, x);
    std::printf("ARKODE gamma = %g: condensed solve vs dense %.1e (full2n KLU %.1e), backward error of A x = b %.1e, "
                "A x vs dense %.1e\n", gamma, solve_error, full_error, residual, product_error);
    EXPECT_LT(solve_error, 1e-9);
    EXPECT_LT(residual, 1e-14);
    EXPECT_LT(product_error, 1e-14);
  }
}

TEST(CondensedSolver, JacobianVectorProductsMatchCentralDifferences) {
  // J x from the condensed blocks against the directional derivative of the
  // residual (IDA: dF/dy x + cj dF/dy' x) and of the right-hand side
  // (ARKODE: M_big x - gamma dfi/dy x), exact but for d(D(u) v)/du, which
  // the Newton matrices leave out by design and the test adds back.
  DampedBar d;
  const int n = d.n;
  const Eigen::VectorXd x = bbfem_test::random_vector(2 * n, 2);
  const Eigen::MatrixXd G = damping_derivative(d.system, d.bar.u, d.bar.v);
  Eigen::VectorXd G_x = Eigen::VectorXd::Zero(2 * n);
  G_x.tail(n) = G * x.head(n);
  const double h = 1e-6;

  IdaIntegrator ida(d.system, IdaOptions{});
  const double cj = 37.5;
  const Eigen::VectorXd yp = bbfem_test::random_vector(2 * n, 3) * 3;
  const Eigen::VectorXd fd_ida =
      (ida.residual(0, d.y + h * x, yp + cj * h * x) - ida.residual(0, d.y - h * x, yp - cj * h * x)) / (2 * h);
  const double ida_error = relative(ida.newton_multiply(d.y, cj, x) + G_x, fd_ida);

  ArkodeIntegrator ark(d.system, ArkodeOptions{});
  const double gamma = 0.013;
  const Eigen::VectorXd dfi = (ark.rhs(0, d.y + h * x) - ark.rhs(0, d.y - h * x)) / (2 * h);
  const Eigen::VectorXd fd_ark = ark.mass_matrix() * x - gamma * dfi;
  const double ark_error = relative(ark.newton_multiply(d.y, gamma, x) + gamma * G_x, fd_ark);
  std::printf("J x against central differences (2n = %d): IDA (cj = %g) %.1e, ARKODE (gamma = %g) %.1e\n", 2 * n,
              cj, ida_error, gamma, ark_error);
  EXPECT_LT(ida_error, 1e-7);
  EXPECT_LT(ark_error, 1e-7);
}

/// u at the output times 0.02, 0.04, 0.06 of the falling bar.
template <typename Integrator, typename Options>
std::vector<Eigen::VectorXd> trajectory(MechanicalSystem& system, const Options& options, IntegratorSummary* summary) {
  Integrator integrator(system, options);
  State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
  std::vector<Eigen::VectorXd> u;
  for (int k = 1; k <= 3; ++k) {
    integrator.step_to(s, 0.02 * k);
    u.push_back(s.u);
  }
  *summary = integrator.summary();
  return u;
}

/// max over output times of the probe (largest-displacement DOF at the
/// end) difference between a and b.
double probe_difference(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b, Eigen::Index tip) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k][tip] - b[k][tip]));
  return worst;
}

template <typename Integrator, typename Options>
void expect_condensed_matches_full2n(MechanicalSystem& system, const char* what) {
  // The condensed and full2n runs differ by the round-off of their linear
  // solves, which Newton's stopping test and the error control turn into
  // differences of the order of the Newton tolerance, far below the
  // integration error; the integration error is measured against a run at
  // 1e-2 times the tolerances.
  Options o, full, tight;
  o.rtol = full.rtol = 1e-6;
  o.atol = full.atol = 1e-9;
  full.full2n = true;
  tight.rtol = 1e-8;
  tight.atol = 1e-11;
  IntegratorSummary sc, sf, st;
  const auto uc = trajectory<Integrator>(system, o, &sc);
  const auto uf = trajectory<Integrator>(system, full, &sf);
  const auto ur = trajectory<Integrator>(system, tight, &st);
  Eigen::Index tip;
  ur.back().cwiseAbs().maxCoeff(&tip);
  const double apart = probe_difference(uc, uf, tip);
  const double error = std::max(probe_difference(uc, ur, tip), probe_difference(uf, ur, tip));
  const double scale = o.rtol * ur.back().cwiseAbs().maxCoeff() + o.atol;
  std::printf("%s: tip |u| %.4f; condensed vs full2n %.2e, integration error %.2e (rtol |u| + atol = %.2e); "
              "steps %ld / %ld, Newton iterations %ld / %ld, setups %ld / %ld\n",
              what, std::abs(ur.back()[tip]), apart, error, scale, sc.steps, sf.steps, sc.newton_iterations,
              sf.newton_iterations, sc.linear_setups, sf.linear_setups);
  EXPECT_GT(std::abs(ur.back()[tip]), 0.01);
  EXPECT_LT(apart, std::max(error, scale));
}

TEST(CondensedSolver, CondensedAndFull2nTrajectoriesAgreeWithinTheIntegrationError) {
  FallingBar corotational;
  expect_condensed_matches_full2n<IdaIntegrator, IdaOptions>(corotational.system, "IDA corotational");
  expect_condensed_matches_full2n<ArkodeIntegrator, ArkodeOptions>(corotational.system, "ARKODE corotational");
  MechanicalSystem linear(with_material(corotational.model, MaterialSpec::Model::linear), corotational_exact(),
                          gravity(corotational.model));
  expect_condensed_matches_full2n<IdaIntegrator, IdaOptions>(linear, "IDA linear");
  expect_condensed_matches_full2n<ArkodeIntegrator, ArkodeOptions>(linear, "ARKODE linear");
}

TEST(CondensedSolver, ALinearMaterialIsAssembledAndFactoredOncePerCoefficient) {
  // A linear material's A = M + gamma D + gamma^2 K depends on gamma alone:
  // ARKODE with fixed steps sets up at one gamma (ESDIRK: one diagonal
  // coefficient) however often it asks, so the seam factors once, and
  // K is evaluated once. Asking at every step (jacobian_every_step) then
  // factors once too; its trajectory differs only by SUNDIALS' Newton
  // iterations (a setup resets its convergence-rate estimate), within the
  // nonlinear tolerance (0.1 of the local error test). That a skipped setup
  // changes nothing is checked above: condensed and full2n (whose
  // SUNLinSol_KLU factors at every setup) agree to 1e-16 on the linear bar
  // with fewer setups.
  FallingBar bar;
  MechanicalSystem lazy_system(with_material(bar.model, MaterialSpec::Model::linear), corotational_exact(0.5),
                               gravity(bar.model));
  MechanicalSystem eager_system(with_material(bar.model, MaterialSpec::Model::linear), corotational_exact(0.5),
                                gravity(bar.model));
  ArkodeOptions o;
  o.fixed_step = 1e-3;
  ArkodeIntegrator lazy(lazy_system, o);
  o.jacobian_every_step = true;
  ArkodeIntegrator eager(eager_system, o);
  State a{0.0, bar.zero, bar.zero}, b = a;
  lazy.step_to(a, 0.05);
  eager.step_to(b, 0.05);
  const IntegratorSummary l = lazy.summary(), e = eager.summary();
  const LinearSolverStats &ls = lazy.linear_solver()->stats(), &es = eager.linear_solver()->stats();
  std::printf("linear ARKODE, %ld fixed steps: setups asked %ld (lazy) / %ld (every step), factorizations %d / %d\n",
              e.steps, l.jacobian_evaluations, e.jacobian_evaluations, ls.factorizations + ls.refactorizations,
              es.factorizations + es.refactorizations);
  EXPECT_EQ(e.steps, 50);
  EXPECT_GE(e.jacobian_evaluations, e.steps);  // ARKODE asked at every step
  EXPECT_EQ(es.factorizations + es.refactorizations, 1);
  EXPECT_EQ(ls.factorizations + ls.refactorizations, 1);
  EXPECT_EQ(e.linear_setups, 1);
  EXPECT_EQ(eager_system.counters().tangent_evaluations, 1);  // K assembled once
  EXPECT_GT(a.u.cwiseAbs().maxCoeff(), 1e-4);
  const double apart = (a.u - b.u).norm() / a.u.norm();
  std::printf("lazy vs every-step setups: relative difference of u %.1e\n", apart);
  EXPECT_LT(apart, 10 * o.rtol);

  // IDA: a factorization only where cj changed.
  MechanicalSystem ida_system(with_material(bar.model, MaterialSpec::Model::linear), corotational_exact(0.5),
                              gravity(bar.model));
  IdaOptions io;
  io.jacobian_every_step = true;
  IdaIntegrator ida(ida_system, io);
  State c{0.0, bar.zero, bar.zero};
  ida.step_to(c, 0.05);
  const IntegratorSummary is = ida.summary();
  const LinearSolverStats& ids = ida.linear_solver()->stats();
  std::printf("linear IDA, every step: %ld steps, setups asked %ld, factorizations %d\n", is.steps,
              is.jacobian_evaluations, ids.factorizations + ids.refactorizations);
  EXPECT_LT(ids.factorizations + ids.refactorizations, is.jacobian_evaluations);
  EXPECT_EQ(ida_system.counters().tangent_evaluations, 1);
}

TEST(CondensedSolver, TheSolverGivenIsTheOneThatFactors) {
  // The integrator owns the solver it is given and counts its work.
  FallingBar bar;
  IdaIntegrator ida(bar.system, IdaOptions{}, make_klu_solver(KluOrdering::colamd));
  State s{0.0, bar.zero, bar.zero};
  ida.step_to(s, 0.01);
  const IntegratorSummary st = ida.summary();
  EXPECT_GT(st.linear_setups, 0);
  EXPECT_EQ(st.linear_setups, st.jacobian_evaluations);
  EXPECT_EQ(st.linear_iterations, 0);  // a direct solver
  EXPECT_GT(st.seconds_factorization, 0);
  EXPECT_GT(st.seconds_solve, 0);
}

}  // namespace
}  // namespace bbfem
