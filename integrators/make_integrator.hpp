// The time integrators by their settings: one registration per method.
// Adding a method means its own header/source pair, its options struct in
// IntegratorOptions and one line in make_integrator.
#pragma once

#include <bbfem/integrators/arkode_integrator.hpp>
#include <bbfem/integrators/generalized_alpha.hpp>
#include <bbfem/integrators/ida_integrator.hpp>
#include <bbfem/integrators/implicit_euler.hpp>
#include <bbfem/integrators/time_integrator.hpp>

#include <memory>
#include <variant>

namespace bbfem {

/// The settings of one method; the alternative chosen picks the method.
using IntegratorOptions = std::variant<ImplicitEulerOptions, IdaOptions, ArkodeOptions, GeneralizedAlphaOptions>;

/// The integrator of `options` on `system` (which must outlive it: a
/// temporary system is refused at compile time). Its Newton systems are
/// solved by `solver` (nullptr: the automatic choice of
/// solver_choice.hpp), which it owns. Throws InputError for
/// invalid options.
std::unique_ptr<TimeIntegrator> make_integrator(const IntegratorOptions& options, MechanicalSystem& system,
                                                std::unique_ptr<LinearSolver> solver = nullptr);
std::unique_ptr<TimeIntegrator> make_integrator(const IntegratorOptions& options, MechanicalSystem&& system,
                                                std::unique_ptr<LinearSolver> solver = nullptr) = delete;

}  // namespace bbfem
