// The scene's integrator and system choices as the library's plain values:
// the one place where scene keys become MechanicalOptions and the options
// of a time integrator, and where the settings in use are written back for
// stats.json.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/scene/scene.hpp>

#include <nlohmann/json.hpp>

#include <memory>

namespace bbfem::cli {

/// The damping and tangent choices of the scene (the material itself is the
/// model's).
MechanicalOptions mechanical_options(const Scene& scene);

/// The step cutting and budget of a fixed-step method from its keys
/// `max_step_cuts`, `fallback_step` and `max_steps` (every fixed-step
/// scheme's options take this).
StepControl step_control(const IntegratorSpec& spec);

/// The options of integrator.method (implicit-euler, generalized-alpha, ida
/// or arkode) for the integrator block `spec`.
IntegratorOptions integrator_options(const IntegratorSpec& spec);

/// The load stepping and Newton options of a static solve (load_steps,
/// tol, max_newton_iterations).
StaticOptions static_options(const IntegratorSpec& spec);

/// The solver of the n x n effective matrix (or the stiffness, for static)
/// that integrator.linear_solver names: KLU, CHOLMOD or pcg, or for "auto" the
/// choice of linalg/solver_choice.hpp for `dofs` free DOFs and a
/// `symmetric` tangent; nullptr for full2n (IDA and ARKODE then use
/// SUNDIALS' KLU on the 2n x 2n matrix).
std::unique_ptr<LinearSolver> linear_solver(const IntegratorSpec& spec, int dofs, bool symmetric);

/// The scene's name of a solver ("klu", "cholmod", "pcg"): the first word of its name().
std::string linear_solver_key(const LinearSolver& solver);

/// stats.json's settings.linear_solver_choice: "auto" when the solver was
/// chosen by the rule, "given" when the scene named it.
const char* linear_solver_choice(const IntegratorSpec& spec);

/// NewtonOptions::lag_ratio of integrator.newton_matrix (0: every iteration).
double lag_ratio(const IntegratorSpec& spec);
/// The pcg solver's settings from the scene: the preconditioner and the
/// relative residual tied to the nonlinear tolerance.
IterativeSolveOptions iterative_options(const IntegratorSpec& spec);

/// The method's settings as they are used, for stats.json (IDA and ARKODE:
/// atol_velocity after the default rule, and the rule).
nlohmann::json integrator_settings(const IntegratorOptions& options, const TimeIntegrator& integrator);

}  // namespace bbfem::cli
