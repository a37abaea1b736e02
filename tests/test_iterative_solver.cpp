// The pcg solver (lib/linalg/pcg_solver.cpp): each preconditioner (AMG when
// built with hypre, incomplete Cholesky, Jacobi) solves P2 elasticity
// effective matrices, mass- and stiffness-dominated, to the requested
// relative residual and agrees with KLU; MINRES takes over on an indefinite
// symmetric matrix, GMRES on an unsymmetric one; the preconditioner is
// reused over slowly changing matrices and rebuilt when the iterations grow;
// AMG with and without the rigid modes, and on a partially clamped model;
// and implicit Euler, generalized-alpha, IDA, ARKODE and the static solve
// with pcg against the same runs with KLU.
#include "test_support.hpp"
#include "sundials_fixtures.hpp"
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/generalized_alpha.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/integrators/implicit_euler.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <vector>

namespace bbfem {
namespace {

using namespace bbfem::testing;

double relative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

double relative_residual(const CscMatrix& A, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  Eigen::VectorXd Ax;
  A.multiply(x, Ax);
  return (b - Ax).norm() / b.norm();
}

/// A P2 box 1 x 0.2 x 0.2 of cells x 2 x 2 cells clamped at x = 0, with its
/// stiffness K and mass M (E = 1e6, rho = 1000: P-wave speed 36 m/s).
struct Box {
  explicit Box(int cells, std::vector<FixedSpec> fixed = {wall()})
      : model(make_model(box_mesh(Vec3(1, 0.2, 0.2), {cells, 2, 2}), 2, MaterialSpec{}, fixed)) {
    assemble_stiffness(model, K);
    assemble_mass(model, M);
  }
  /// M + gamma^2 K, the effective matrix of an ARKODE step gamma.
  CscMatrix effective(double gamma) const {
    CscMatrix A = K;
    for (int k = 0; k < A.nonzeros(); ++k) A.values[k] = M.values[k] + gamma * gamma * K.values[k];
    return A;
  }
  Eigen::VectorXd load() const { return Eigen::VectorXd::LinSpaced(K.n, -1.0, 2.0); }
  Model model;
  CscMatrix K, M;
};

std::vector<Preconditioner> preconditioners() {
  std::vector<Preconditioner> p = {Preconditioner::incomplete_cholesky, Preconditioner::jacobi};
  if (amg_available()) p.insert(p.begin(), Preconditioner::amg);
  return p;
}

Eigen::VectorXd klu_solution(const CscMatrix& A, const Eigen::VectorXd& b) {
  auto klu = make_klu_solver();
  klu->analyze(A);
  klu->factor(A);
  Eigen::VectorXd x = b;
  klu->solve(x);
  return x;
}

TEST(IterativeSolver, EveryPreconditionerReachesTheToleranceAndMatchesKlu) {
  const Box box(8);
  const Eigen::VectorXd b = box.load();
  struct Case {
    const char* name;
    CscMatrix A;
  };
  const std::vector<Case> cases = {{"M + (1e-4)^2 K (mass-dominated)", box.effective(1e-4)},
                                   {"M + (1e-2)^2 K (stiffness-dominated)", box.effective(1e-2)},
                                   {"K", box.K}};
  for (const Case& c : cases) {
    const Eigen::VectorXd x_klu = klu_solution(c.A, b);
    // The forward error of a solve to relative residual rtol is at most
    // kappa_2(A) rtol; the comparison allows that (kappa from the dense
    // eigenvalues).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c.A.to_dense(), Eigen::EigenvaluesOnly);
    const double kappa = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
    for (Preconditioner p : preconditioners()) {
      for (double rtol : {1e-6, 1e-10}) {
        IterativeSolveOptions o;
        o.preconditioner = p;
        o.rtol = rtol;
        auto pcg = make_pcg_solver(o);
        pcg->analyze(c.A, matrix_properties(box.model, true));
        pcg->factor(c.A);
        Eigen::VectorXd x = b;
        pcg->solve(x);
        const double residual = relative_residual(c.A, x, b), error = relative(x, x_klu);
        std::printf("%-38s %-6s rtol %g: %4d iterations, residual %.1e, vs KLU %.1e (kappa %.1e)\n", c.name,
                    preconditioner_key(p), rtol, pcg->stats().last_iterations, residual, error, kappa);
        EXPECT_LE(residual, rtol);
        EXPECT_LE(error, kappa * rtol);
        EXPECT_GT(pcg->stats().last_iterations, 0);
        EXPECT_EQ(pcg->stats().fallbacks, 0);
        EXPECT_EQ(pcg->stats().preconditioner, preconditioner_key(p));
      }
    }
  }
}

TEST(IterativeSolver, SolveFromAGuessMeetsItsOwnTolerance) {
  const Box box(4);
  const CscMatrix A = box.effective(1e-3);
  const Eigen::VectorXd b = box.load();
  auto pcg = make_pcg_solver();
  pcg->analyze(A, matrix_properties(box.model, true));
  pcg->factor(A);
  Eigen::VectorXd x = klu_solution(A, b);
  pcg->solve(b, x, 1e-8);  // the exact solution as the guess: nothing to do
  EXPECT_EQ(pcg->stats().last_iterations, 0);
  x.setZero();
  pcg->solve(b, x, 1e-4);
  EXPECT_LE(relative_residual(A, x, b), 1e-4);
  EXPECT_GT(relative_residual(A, x, b), 1e-12);  // a loose tolerance is not solved to round-off
}

TEST(IterativeSolver, MinresTakesOverOnAnIndefiniteSymmetricMatrix) {
  const Box box(4);
  CscMatrix A = box.K;
  // K - s M with s between the 3rd and 4th generalized eigenvalues: three
  // negative eigenvalues, no zero one.
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(box.K.to_dense(), box.M.to_dense(),
                                                                      Eigen::EigenvaluesOnly);
  const double s = 0.5 * (eig.eigenvalues()[2] + eig.eigenvalues()[3]);
  for (int k = 0; k < A.nonzeros(); ++k) A.values[k] = box.K.values[k] - s * box.M.values[k];
  const Eigen::VectorXd b = box.load();
  const Eigen::VectorXd x_dense = A.to_dense().lu().solve(b);
  for (Preconditioner p : {Preconditioner::jacobi, Preconditioner::incomplete_cholesky}) {
    IterativeSolveOptions o;
    o.preconditioner = p;
    o.rtol = 1e-10;
    o.max_iterations = 5000;
    auto pcg = make_pcg_solver(o);
    pcg->analyze(A, matrix_properties(box.model, true));
    pcg->factor(A);
    Eigen::VectorXd x = b;
    pcg->solve(x);
    Eigen::VectorXd y = 2 * b;
    pcg->solve(y);  // straight to MINRES: no second fallback
    std::printf("indefinite K - s M, %s: %d + %d iterations, residual %.1e, vs dense LU %.1e, %s\n",
                preconditioner_key(p), static_cast<int>(pcg->stats().iterations - pcg->stats().last_iterations),
                pcg->stats().last_iterations, relative_residual(A, x, b), relative(x, x_dense), pcg->name().c_str());
    EXPECT_EQ(pcg->stats().fallbacks, 1);
    EXPECT_LE(relative_residual(A, x, b), 1e-10);
    EXPECT_LE(relative_residual(A, y, 2 * b), 1e-10);
    EXPECT_LT(relative(x, x_dense), 1e-6);
  }
}

TEST(IterativeSolver, GmresSolvesAnUnsymmetricMatrix) {
  const Box box(4);
  CscMatrix A = box.effective(1e-3);
  // A skew part on the symmetric pattern: a_rc += e, a_cr -= e for r < c.
  for (int c = 0; c < A.n; ++c)
    for (int k = A.col_start[c]; k < A.col_start[c + 1]; ++k) {
      const int r = A.row_index[k];
      if (r != c) A.values[k] += (r < c ? 0.2 : -0.2) * std::abs(box.effective(1e-3).values[k]);
    }
  ASSERT_GT((A.to_dense() - A.to_dense().transpose()).norm(), 1e-3 * A.to_dense().norm());
  const Eigen::VectorXd b = box.load();
  const Eigen::VectorXd x_klu = klu_solution(A, b);
  for (Preconditioner p : preconditioners()) {
    IterativeSolveOptions o;
    o.preconditioner = p;
    o.rtol = 1e-10;
    o.gmres_restart = 20;  // restarts happen
    auto pcg = make_pcg_solver(o);
    pcg->analyze(A, matrix_properties(box.model, false));
    pcg->factor(A);
    Eigen::VectorXd x = b;
    pcg->solve(x);
    std::printf("unsymmetric, GMRES(20) %s: %d iterations, residual %.1e, vs KLU %.1e\n", preconditioner_key(p),
                pcg->stats().last_iterations, relative_residual(A, x, b), relative(x, x_klu));
    EXPECT_LE(relative_residual(A, x, b), 1e-10);
    EXPECT_LT(relative(x, x_klu), 1e-7);
    EXPECT_NE(pcg->name().find("gmres"), std::string::npos);
  }
}

TEST(IterativeSolver, ThePreconditionerIsReusedAndRebuiltWhenIterationsGrow) {
  const Box box(8);
  const Eigen::VectorXd b = box.load();
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::incomplete_cholesky;
  o.rtol = 1e-8;
  auto pcg = make_pcg_solver(o);
  pcg->analyze(box.K, matrix_properties(box.model, true));
  // Slowly changing matrices (gamma up 2 % per factor): one setup serves all.
  int factors = 0;
  for (int k = 0; k < 10; ++k) {
    const CscMatrix A = box.effective(1e-3 * (1 + 0.02 * k));
    pcg->factor(A);
    ++factors;
    Eigen::VectorXd x = b;
    pcg->solve(x);
    EXPECT_LE(relative_residual(A, x, b), 1e-8);
  }
  const int baseline_setups = pcg->stats().factorizations;
  std::printf("10 slowly changing matrices: %d setup(s), %ld iterations\n", baseline_setups, pcg->stats().iterations);
  EXPECT_EQ(baseline_setups, 1);
  EXPECT_EQ(pcg->stats().solves, factors);
  // A much stiffer matrix: the old preconditioner (of a mass-dominated one)
  // needs many more iterations; the solve still converges, and the next
  // factor() builds a new one.
  const CscMatrix stiff = box.effective(3e-2);
  pcg->factor(stiff);
  Eigen::VectorXd x = b;
  pcg->solve(x);
  const int stale_iterations = pcg->stats().last_iterations;
  EXPECT_LE(relative_residual(stiff, x, b), 1e-8);
  EXPECT_EQ(pcg->stats().factorizations, 1);
  pcg->factor(stiff);
  x = b;
  pcg->solve(x);
  std::printf("stiff matrix: %d iterations on the old preconditioner, %d on a new one\n", stale_iterations,
              pcg->stats().last_iterations);
  EXPECT_EQ(pcg->stats().factorizations, 2);
  EXPECT_LT(pcg->stats().last_iterations, stale_iterations);
}

TEST(IterativeSolver, AFailedSolveOnAnOldPreconditionerRebuildsIt) {
  const Box box(8);
  const Eigen::VectorXd b = box.load();
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::incomplete_cholesky;
  o.rtol = 1e-10;
  o.max_iterations = 100;  // a fresh IC does K in 77 (the first test)
  auto pcg = make_pcg_solver(o);
  pcg->analyze(box.K, matrix_properties(box.model, true));
  pcg->factor(box.effective(1e-4));
  Eigen::VectorXd x = b;
  pcg->solve(x);
  pcg->factor(box.K);  // the mass-dominated preconditioner cannot do K in 100 iterations
  x = b;
  pcg->solve(x);
  EXPECT_EQ(pcg->stats().factorizations, 2);
  EXPECT_LE(relative_residual(box.K, x, b), 1e-10);
  // Without a preconditioner to blame, a miss is a SolverError.
  o.preconditioner = Preconditioner::jacobi;
  o.max_iterations = 5;
  auto weak = make_pcg_solver(o);
  weak->analyze(box.K, matrix_properties(box.model, true));
  weak->factor(box.K);
  x = b;
  EXPECT_THROW(weak->solve(x), SolverError);
}

TEST(IterativeSolver, AmgWithTheRigidModes) {
  if (!amg_available()) GTEST_SKIP() << "built without hypre";
  const Box box(16);
  const Eigen::VectorXd b = box.load();
  const Eigen::VectorXd x_klu = klu_solution(box.K, b);
  int with_modes = 0, without = 0;
  for (bool modes : {true, false}) {
    MatrixProperties properties = matrix_properties(box.model, true);
    if (!modes) properties.near_null_space.resize(0, 0);
    IterativeSolveOptions o;
    o.preconditioner = Preconditioner::amg;
    o.rtol = 1e-10;
    auto pcg = make_pcg_solver(o);
    pcg->analyze(box.K, properties);
    pcg->factor(box.K);
    Eigen::VectorXd x = b;
    pcg->solve(x);
    (modes ? with_modes : without) = pcg->stats().last_iterations;
    EXPECT_LE(relative_residual(box.K, x, b), 1e-10);
    EXPECT_LT(relative(x, x_klu), 1e-5);
  }
  std::printf("AMG on K (%d DOFs): %d iterations with the rigid rotations in the interpolation, %d without\n",
              box.K.n, with_modes, without);
  EXPECT_LT(with_modes, without);
}

TEST(IterativeSolver, AnAmgSolverAliveAtExitLetsTheProcessEndCleanly) {
  // MPI and hypre are finalised at exit; a preconditioner held by a static
  // object is destroyed after that and must not call them (OpenMPI aborts
  // the process, which fails this test's exit status).
  if (!amg_available()) GTEST_SKIP() << "built without hypre";
  static std::unique_ptr<LinearSolver> held;
  const Box box(16);
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::amg;
  held = make_pcg_solver(o);
  held->analyze(box.K, matrix_properties(box.model, true));
  held->factor(box.K);
  Eigen::VectorXd x = box.load();
  held->solve(x);
  EXPECT_GT(held->stats().factorizations, 0);
}

TEST(SwitchingSolver, StaysIterativeWhileSolvesAreCheapAndHandsOverToCholmodWhenNot) {
  const Box box(16);
  const Eigen::VectorXd b = box.load();
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::jacobi;
  o.rtol = 1e-10;
  // A mass-dominated matrix takes tens of Jacobi-CG iterations: no switch.
  const CscMatrix A = box.effective(1e-4);
  auto cheap = make_switching_solver(o, 200);
  cheap->analyze(A, matrix_properties(box.model, true));
  cheap->factor(A);
  Eigen::VectorXd x = b;
  cheap->solve(x);
  EXPECT_TRUE(cheap->is_iterative());
  EXPECT_LE(cheap->stats().last_iterations, 200);
  EXPECT_EQ(cheap->name().rfind("pcg", 0), 0u) << cheap->name();
  EXPECT_LT(relative(x, klu_solution(A, b)), 1e-7);

  // K alone takes hundreds: the first solve (still pcg's, to its
  // tolerance) switches, and CHOLMOD serves every solve after it.
  auto dear = make_switching_solver(o, 20);
  dear->analyze(box.K, matrix_properties(box.model, true));
  dear->factor(box.K);
  Eigen::VectorXd y = b;
  dear->solve(y);
  const Eigen::VectorXd y_klu = klu_solution(box.K, b);
  EXPECT_LT(relative(y, y_klu), 1e-5);
  EXPECT_FALSE(dear->is_iterative());
  EXPECT_EQ(dear->name().rfind("cholmod", 0), 0u) << dear->name();
  EXPECT_NE(dear->name().find("after pcg"), std::string::npos) << dear->name();
  const long iterations = dear->stats().iterations;
  EXPECT_GT(iterations, 20);
  Eigen::VectorXd z = b;
  dear->solve(z);
  EXPECT_LT(relative(z, y_klu), 1e-10);
  dear->factor(box.K);
  z = b;
  dear->solve(z);
  EXPECT_LT(relative(z, y_klu), 1e-10);
  const LinearSolverStats& st = dear->stats();
  EXPECT_EQ(st.iterations, iterations);  // no CG after the switch
  EXPECT_EQ(st.solves, 3);
  EXPECT_EQ(st.factorizations, 3);  // one preconditioner setup, two Cholesky factorizations
  EXPECT_EQ(st.preconditioner, "jacobi");
  EXPECT_GT(st.factor_nonzeros, 0);
  EXPECT_EQ(dear->another()->name().rfind("pcg", 0), 0u);
  EXPECT_THROW(make_switching_solver(o, 0), InputError);
}

TEST(IterativeSolver, RigidModesAndComponentsOfAPartiallyClampedModel) {
  FixedSpec roller;  // the x = 1 face slides in y and z only
  roller.box = {Vec3(1 - 1e-9, -1, -1), Vec3(1 + 1e-9, 1, 1)};
  roller.components = {true, false, false};
  const Box box(6, {wall(), roller});
  const MatrixProperties p = matrix_properties(box.model, true);
  ASSERT_EQ(static_cast<int>(p.dof_component.size()), box.K.n);
  ASSERT_EQ(p.near_null_space.rows(), box.K.n);
  ASSERT_EQ(p.near_null_space.cols(), 6);
  // Translation a moves exactly the DOFs of component a.
  for (int k = 0; k < box.K.n; ++k) {
    for (int a = 0; a < 3; ++a) EXPECT_EQ(p.near_null_space(k, a) != 0, p.dof_component[k] == a);
  }
  const Eigen::VectorXd b = box.load();
  const Eigen::VectorXd x_klu = klu_solution(box.K, b);
  for (Preconditioner pc : preconditioners()) {
    IterativeSolveOptions o;
    o.preconditioner = pc;
    auto pcg = make_pcg_solver(o);
    pcg->analyze(box.K, p);
    pcg->factor(box.K);
    Eigen::VectorXd x = b;
    pcg->solve(x);
    std::printf("partially clamped, %s: %d iterations\n", preconditioner_key(pc), pcg->stats().last_iterations);
    EXPECT_LE(relative_residual(box.K, x, b), 1e-10);
    EXPECT_LT(relative(x, x_klu), 1e-5);
  }
}

TEST(IterativeSolver, RigidModesAreTheNullSpaceOfAFreeBodysStiffness) {
  const Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {3, 1, 1}), 2, MaterialSpec{}, {});
  CscMatrix K;
  assemble_stiffness(model, K);
  const MatrixProperties p = matrix_properties(model, true);
  EXPECT_TRUE(p.dof_component.empty());  // whole nodes: interleaved x, y, z
  Eigen::VectorXd Kr;
  for (int c = 0; c < 6; ++c) {
    K.multiply(p.near_null_space.col(c), Kr);
    EXPECT_NEAR(p.near_null_space.col(c).norm(), 1.0, 1e-12);
    EXPECT_LT(Kr.norm(), 1e-9 * K.to_dense().norm());
  }
}

TEST(IterativeSolver, AmgIsAnInputErrorWithoutHypre) {
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::amg;
  if (amg_available()) {
    EXPECT_NO_THROW(make_pcg_solver(o));
  } else {
    EXPECT_THROW(make_pcg_solver(o), InputError);
  }
  o.preconditioner = Preconditioner::jacobi;
  o.rtol = 0;
  EXPECT_THROW(make_pcg_solver(o), InputError);
}

// ---- Integrators with pcg against the same runs with KLU ----

/// Options with the solve tolerance the bbfem program derives from the
/// nonlinear one (examples/bbfem/integrator_setup.cpp).
std::unique_ptr<LinearSolver> pcg_for(double rtol) {
  IterativeSolveOptions o;
  o.rtol = rtol;
  return make_pcg_solver(o);
}

template <typename Integrator, typename Options>
std::vector<Eigen::VectorXd> run(MechanicalSystem& system, const Options& options,
                                 std::unique_ptr<LinearSolver> solver, const LinearSolver** used,
                                 std::unique_ptr<Integrator>& keep) {
  keep = std::make_unique<Integrator>(system, options, std::move(solver));
  State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
  std::vector<Eigen::VectorXd> u;
  for (int k = 1; k <= 3; ++k) {
    keep->step_to(s, 0.02 * k);
    u.push_back(s.u);
  }
  *used = keep->linear_solver();
  return u;
}

double worst_difference(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k] - b[k]).lpNorm<Eigen::Infinity>());
  return worst;
}

template <typename Integrator, typename Options>
void expect_pcg_matches_klu(MechanicalSystem& system, const Options& options, double linear_rtol, double bound,
                            const char* what) {
  std::unique_ptr<Integrator> a, b;
  const LinearSolver *sa = nullptr, *sb = nullptr;
  const auto u_klu = run<Integrator>(system, options, make_klu_solver(), &sa, a);
  const auto u_pcg = run<Integrator>(system, options, pcg_for(linear_rtol), &sb, b);
  const double apart = worst_difference(u_pcg, u_klu);
  const double size = u_klu.back().cwiseAbs().maxCoeff();
  std::printf("%s: max |u| %.4f, pcg vs klu %.2e (bound %.2e); pcg %d setups, %d solves, %ld iterations\n", what,
              size, apart, bound, sb->stats().factorizations, sb->stats().solves, sb->stats().iterations);
  EXPECT_GT(size, 0.01);
  EXPECT_LT(apart, bound);
  EXPECT_GT(sb->stats().iterations, 0);
  EXPECT_LT(sb->stats().factorizations, sb->stats().solves);  // the preconditioner is reused
}

TEST(IterativeSolver, FixedStepRunsMatchKlu) {
  FallingBar bar;
  ImplicitEulerOptions ie;
  ie.dt = 2e-3;
  ie.full_newton = true;
  ie.tol = 1e-8;
  // Newton stops at ||g|| <= tol ||g0||; both runs' steps carry an error of
  // that order relative to the step's motion, far below it with tol 1e-8.
  expect_pcg_matches_klu<ImplicitEuler>(bar.system, ie, 1e-2 * ie.tol, 1e-6, "implicit Euler (full Newton)");
  ImplicitEulerOptions linearized = ie;
  linearized.full_newton = false;
  expect_pcg_matches_klu<ImplicitEuler>(bar.system, linearized, 1e-2 * ie.tol, 1e-6, "implicit Euler (linearized)");
  GeneralizedAlphaOptions ga;
  ga.dt = 2e-3;
  ga.tol = 1e-8;
  expect_pcg_matches_klu<GeneralizedAlpha>(bar.system, ga, 1e-2 * ga.tol, 1e-6, "generalized-alpha");
}

TEST(IterativeSolver, AdaptiveRunsMatchKluWithinTheIntegrationTolerance) {
  FallingBar bar;
  IdaOptions ida;
  ida.rtol = 1e-6;
  ida.atol = 1e-9;
  // The bound: the local error test's scale rtol |u| + atol at the largest
  // |u| (the runs differ by how Newton and the error test react to the
  // linear solves' residuals of 1e-3 rtol).
  const double bound = 0.4 * ida.rtol + ida.atol;
  expect_pcg_matches_klu<IdaIntegrator>(bar.system, ida, 1e-3 * ida.rtol, bound, "IDA");
  ArkodeOptions ark;
  ark.rtol = 1e-6;
  ark.atol = 1e-9;
  expect_pcg_matches_klu<ArkodeIntegrator>(bar.system, ark, 1e-3 * ark.rtol, bound, "ARKODE");
}

TEST(IterativeSolver, StaticSolveMatchesKlu) {
  FallingBar bar;
  StaticOptions o;
  o.load_steps = 2;
  o.newton.tol = 1e-8;
  auto klu = make_klu_solver();
  IterativeSolveOptions io;
  io.rtol = 1e-2 * o.newton.tol;
  auto pcg = make_pcg_solver(io);
  const StaticResult a = solve_static(bar.system, *klu, o);
  const StaticResult b = solve_static(bar.system, *pcg, o);
  const double apart = (a.u - b.u).lpNorm<Eigen::Infinity>(), size = a.u.lpNorm<Eigen::Infinity>();
  std::printf("static: max |u| %.4f, pcg vs klu %.2e; pcg %d setups, %d solves, %ld iterations\n", size, apart,
              pcg->stats().factorizations, pcg->stats().solves, pcg->stats().iterations);
  EXPECT_GT(size, 0.01);
  EXPECT_LT(apart, 1e-6 * size);
}

}  // namespace
}  // namespace bbfem
