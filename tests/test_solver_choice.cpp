// The automatic solver choice (linalg/solver_choice.hpp), and every linear
// solver through every integrator and the static solve, against KLU on the
// same run: a corotational P2 bar of 1,200 free DOFs (at the automatic
// choice's crossover, so `auto` resolves to CHOLMOD there), clamped at one
// end and falling under gravity from rest (static: its sag), for each pair
// of {implicit-euler, generalized-alpha, ida, arkode, static} x kSolvers.
#include "sundials_fixtures.hpp"
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

namespace bbfem {
namespace {

using namespace bbfem::testing;

TEST(SolverChoice, SymmetricMatricesGoToCholmodFromTheCrossoverOn) {
  EXPECT_EQ(choose_linear_solver(10, true), LinearSolverKind::klu);
  EXPECT_EQ(choose_linear_solver(kCholmodMinDofs - 1, true), LinearSolverKind::klu);
  EXPECT_EQ(choose_linear_solver(kCholmodMinDofs, true), LinearSolverKind::cholmod);
  EXPECT_EQ(choose_linear_solver(1000000, true), LinearSolverKind::cholmod);
}

TEST(SolverChoice, ANonSymmetricTangentAlwaysGetsAnLu) {
  for (int dofs : {10, kCholmodMinDofs, kPcgMinDofs, 1000000})
    for (bool adaptive : {false, true})
      EXPECT_EQ(choose_linear_solver(dofs, false, adaptive), LinearSolverKind::klu);
}

TEST(SolverChoice, ErrorControlledStepsGoToPcgFromItsCrossoverOn) {
  EXPECT_EQ(choose_linear_solver(kPcgMinDofs - 1, true, true), LinearSolverKind::cholmod);
  EXPECT_EQ(choose_linear_solver(kPcgMinDofs, true, true), LinearSolverKind::pcg);
  EXPECT_EQ(choose_linear_solver(1000000, true, true), LinearSolverKind::pcg);
  EXPECT_EQ(choose_linear_solver(500, true, true), LinearSolverKind::klu);
  // Fixed steps and the static solve stay direct at any size.
  EXPECT_EQ(choose_linear_solver(1000000, true, false), LinearSolverKind::cholmod);
  const auto pcg = make_linear_solver(LinearSolverKind::automatic, kPcgMinDofs, true, true, KluOrdering::amd,
                                      adaptive_iterative_options(1e-6));
  EXPECT_TRUE(pcg->is_iterative());
  EXPECT_EQ(pcg->name().rfind("pcg", 0), 0u);
  EXPECT_NE(pcg->name().find("jacobi"), std::string::npos) << pcg->name();
  EXPECT_DOUBLE_EQ(adaptive_iterative_options(1e-6).rtol, kAdaptiveLinearTolerance * 1e-6);
  EXPECT_EQ(linear_solver_name(LinearSolverKind::pcg), "pcg");
}

TEST(SolverChoice, MakeResolvesTheAutomaticChoice) {
  EXPECT_EQ(make_linear_solver(LinearSolverKind::automatic, 100, true)->name().rfind("klu", 0), 0u);
  EXPECT_EQ(make_linear_solver(LinearSolverKind::automatic, kCholmodMinDofs, true)->name().rfind("cholmod", 0), 0u);
  EXPECT_EQ(make_linear_solver(LinearSolverKind::automatic, kCholmodMinDofs, false)->name().rfind("klu", 0), 0u);
  EXPECT_EQ(make_linear_solver(LinearSolverKind::cholmod, 10, true)->name().rfind("cholmod", 0), 0u);
  EXPECT_EQ(make_linear_solver(LinearSolverKind::klu, 1000000, true)->name().rfind("klu", 0), 0u);
  EXPECT_EQ(linear_solver_name(LinearSolverKind::automatic), "auto");
  EXPECT_EQ(linear_solver_name(LinearSolverKind::cholmod), "cholmod");
}

TEST(SolverChoice, IntegratorsWithoutASolverTakeTheAutomaticChoice) {
  // 4 x 1 x 1 cells: 216 free DOFs (KLU); 8 x 2 x 2: 1,200 (CHOLMOD).
  for (const auto& [cells, expected] : {std::pair{std::array<int, 3>{4, 1, 1}, "klu"}, {{8, 2, 2}, "cholmod"}}) {
    const Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), cells), 2,
                                   material(MaterialSpec::Model::corotational, 1e6), {wall()});
    MechanicalSystem system(model, corotational_exact(), gravity(model));
    for (const IntegratorOptions& o : {IntegratorOptions{ImplicitEulerOptions{}}, IntegratorOptions{IdaOptions{}},
                                       IntegratorOptions{ArkodeOptions{}}, IntegratorOptions{GeneralizedAlphaOptions{}}}) {
      const auto integrator = make_integrator(o, system);
      SCOPED_TRACE(integrator->method());
      EXPECT_EQ(integrator->linear_solver()->name().rfind(expected, 0), 0u) << integrator->linear_solver()->name();
    }
  }
}

// ---- Every solver through every integrator ----

/// The solvers under test, each against KLU: one list, for every method.
constexpr std::array<LinearSolverKind, 4> kSolvers = {LinearSolverKind::klu, LinearSolverKind::cholmod,
                                                      LinearSolverKind::pcg, LinearSolverKind::automatic};

enum class Method { implicit_euler, generalized_alpha, ida, arkode, static_solve };
constexpr std::array<Method, 5> kMethods = {Method::implicit_euler, Method::generalized_alpha, Method::ida,
                                            Method::arkode, Method::static_solve};

std::string method_name(Method m) {
  switch (m) {
    case Method::implicit_euler: return "ImplicitEuler";
    case Method::generalized_alpha: return "GeneralizedAlpha";
    case Method::ida: return "Ida";
    case Method::arkode: return "Arkode";
    case Method::static_solve: return "Static";
  }
  return "?";
}

// Tolerances of the runs, which the bounds below are tied to.
constexpr double kNewtonTol = 1e-8;             // fixed-step and static Newton
constexpr double kRtol = 1e-6, kAtol = 1e-9;    // IDA and ARKODE
TEST(SolverChoice, LargeMeshesGiveIdaAndArkodePcgAndTheFixedStepSchemesCholmod) {
  // 15 x 10 x 5 cells of P2 tets clamped at x = 0: 20,790 free DOFs.
  const Model model = make_model(box_mesh(Vec3(1.5, 1.0, 0.5), {15, 10, 5}), 2,
                                 material(MaterialSpec::Model::corotational, 1e6), {wall()});
  MechanicalSystem system(model, corotational_exact(), gravity(model));
  ASSERT_GE(system.size(), kPcgMinDofs);
  for (const auto& [o, expected] :
       {std::pair{IntegratorOptions{IdaOptions{}}, "pcg"}, {IntegratorOptions{ArkodeOptions{}}, "pcg"},
        {IntegratorOptions{ImplicitEulerOptions{}}, "cholmod"}, {IntegratorOptions{GeneralizedAlphaOptions{}}, "cholmod"}}) {
    const auto integrator = make_integrator(o, system);
    SCOPED_TRACE(integrator->method());
    EXPECT_EQ(integrator->linear_solver()->name().rfind(expected, 0), 0u) << integrator->linear_solver()->name();
  }
}

constexpr double kEnd = 0.02;                   // s of falling (dt = 1e-3)

/// The bar: 1 x 0.2 x 0.2 m, 8 x 2 x 2 cells (1,200 free DOFs), E = 1e6
/// Pa, clamped at x = 0.
struct Bar {
  Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {8, 2, 2}), 2,
                           material(MaterialSpec::Model::corotational, 1e6), {wall()});
  MechanicalSystem system{model, corotational_exact(), gravity(model)};
};

struct Outcome {
  Eigen::VectorXd u;
  std::string solver;  // name() of the solver that ran
};

Outcome run(Method method, LinearSolverKind kind) {
  Bar bar;
  MechanicalSystem& system = bar.system;
  std::unique_ptr<LinearSolver> solver =
      make_linear_solver(kind, system.size(), system.symmetric_tangent());
  Outcome r;
  r.solver = solver->name();
  if (method == Method::static_solve) {
    StaticOptions o;
    o.newton.tol = kNewtonTol;
    r.u = solve_static(system, *solver, o).u;
    return r;
  }
  IntegratorOptions options;
  switch (method) {
    case Method::implicit_euler: {
      ImplicitEulerOptions o;
      o.dt = 1e-3;
      o.full_newton = true;
      o.tol = kNewtonTol;
      options = o;
      break;
    }
    case Method::generalized_alpha: {
      GeneralizedAlphaOptions o;
      o.dt = 1e-3;
      o.tol = kNewtonTol;
      options = o;
      break;
    }
    case Method::ida: {
      IdaOptions o;
      o.rtol = kRtol;
      o.atol = kAtol;
      options = o;
      break;
    }
    case Method::arkode: {
      ArkodeOptions o;
      o.rtol = kRtol;
      o.atol = kAtol;
      options = o;
      break;
    }
    case Method::static_solve: break;
  }
  const auto integrator = make_integrator(options, system, std::move(solver));
  State s{0.0, Eigen::VectorXd::Zero(system.size()), Eigen::VectorXd::Zero(system.size())};
  integrator->step_to(s, kEnd);
  r.u = s.u;
  return r;
}

/// KLU's run of each method, computed once.
const Outcome& reference(Method method) {
  static std::map<Method, Outcome> runs;
  auto it = runs.find(method);
  if (it == runs.end()) it = runs.emplace(method, run(method, LinearSolverKind::klu)).first;
  return it->second;
}

/// The bound on ||u - u_klu||_inf / ||u_klu||_inf. Both runs solve the
/// same equations with solves exact to round-off, so they differ only
/// where round-off changes a decision (a Newton test, a step size): by
/// the tolerance of that decision. Fixed-step and static Newton stop at a
/// residual of tol ||g0|| per step, which leaves u off by about tol
/// relative per step: 10 tol over the 20 steps (static: one solve, tol).
/// IDA and ARKODE keep the local error below rtol |u| + atol, so two
/// step sequences end within a few rtol of each other: 10 rtol.
double bound(Method method) {
  switch (method) {
    case Method::implicit_euler:
    case Method::generalized_alpha: return 10 * kNewtonTol;
    case Method::static_solve: return 10 * kNewtonTol;
    case Method::ida:
    case Method::arkode: return 10 * kRtol;
  }
  return 0;
}

class EverySolver : public ::testing::TestWithParam<std::tuple<Method, LinearSolverKind>> {};

TEST_P(EverySolver, AgreesWithKluOnTheSameRun) {
  const auto [method, kind] = GetParam();
  const Outcome& klu = reference(method);
  const Outcome r = run(method, kind);
  const double scale = klu.u.lpNorm<Eigen::Infinity>();
  const double apart = (r.u - klu.u).lpNorm<Eigen::Infinity>() / scale;
  std::printf("%s with %s: max |u| %.4g m, relative difference from klu %.2e (bound %.0e)\n",
              method_name(method).c_str(), r.solver.c_str(), scale, apart, bound(method));
  EXPECT_GT(scale, 1e-3);  // the bar moved
  EXPECT_LE(apart, bound(method));
  if (kind == LinearSolverKind::automatic) {
    EXPECT_EQ(r.solver.rfind("cholmod", 0), 0u) << r.solver;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllPairs, EverySolver, ::testing::Combine(::testing::ValuesIn(kMethods), ::testing::ValuesIn(kSolvers)),
    [](const ::testing::TestParamInfo<EverySolver::ParamType>& info) {
      return method_name(std::get<0>(info.param)) + "_" + linear_solver_name(std::get<1>(info.param));
    });

}  // namespace
}  // namespace bbfem
