// Static equilibrium f(u) = lambda f_ext over the free DOFs, by the shared
// Newton solver (newton.hpp) with the tangent K(u) as its matrix: one solve
// for a linear material (K u = f), load stepping with full Newton in every
// increment for a corotational one.
//
// Load stepping: the load factor lambda goes 1/N, 2/N, ..., 1 (N =
// load_steps); each increment starts Newton from the equilibrium of the
// previous one. An increment whose Newton fails (any SolverError: no
// convergence, a singular tangent, ...; or a StateError: a state the
// forces cannot be evaluated at) is retried from that equilibrium as two
// increments of half the size, each of them cut again when it fails, down
// to 1 / (N 2^max_cuts) of the load. After the
// halves of a cut increment have converged the increment size grows back
// level by level: the second half of a cut increment is tried at its own
// size, and the next nominal increment at 1/N, so the accepted load factors
// always include every k/N. Every halving counts one load-step cut.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/newton.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace bbfem {

/// One accepted load increment.
struct LoadStep {
  double load_factor = 0;     // lambda at its end
  int newton_iterations = 0;  // of the attempt that converged
  double residual_norm = 0;   // ||f(u) - lambda f_ext||_2 at its equilibrium
};

struct StaticOptions {
  /// Nominal increments N of the load factor (>= 1). A linear material
  /// ignores it: its equilibrium is one solve.
  int load_steps = 1;
  /// Halvings of a failed increment (0..30): the smallest increment is
  /// 1 / (load_steps 2^max_cuts) of the load.
  int max_cuts = 10;
  /// Newton in every increment. Its tol is relative to the full load
  /// here: an increment has converged when ||f(u) - lambda f_ext|| <= tol
  /// ||f_ext|| (or by Newton's stall rule), so small increments do not ask
  /// for a residual below the force's round-off floor. max_iterations is
  /// 50: with the energy line search, Newton reaches a cantilever's
  /// large-deflection equilibrium from rest in one increment in 15-35
  /// iterations (the elastica at k = P L^2 / EI = 1 ... 20, a gravity-
  /// loaded cantilever bent past its clamp's level), so one increment with
  /// cuts as the fallback is the cheapest default.
  NewtonOptions newton = [] {
    NewtonOptions o;
    o.max_iterations = 50;
    return o;
  }();
  /// Called after every accepted increment with its record and its
  /// equilibrium u (free DOFs), e.g. to write the load path. An exception it
  /// throws ends the solve as it is.
  std::function<void(const LoadStep&, const Eigen::VectorXd&)> observer;
};

struct StaticResult {
  Eigen::VectorXd u;              // free DOFs, at the last equilibrium reached
  double load_factor = 0;         // lambda of u: 1 when the solve completed
  int load_steps = 0;             // accepted increments (each half of a cut one counts)
  int load_step_cuts = 0;         // halvings of failed increments
  int newton_iterations = 0;      // over every attempt, failed ones included
  int linear_setups = 0;          // tangent factorizations
  std::vector<LoadStep> steps;    // the accepted increments, in order
  double residual_norm = 0;       // ||f(u) - lambda f_ext||_2
  double relative_residual = 0;   // ||f(u) - lambda f_ext|| / ||lambda f_ext||
  double seconds_assembly = 0, seconds_factorization = 0, seconds_solve = 0;
};

/// A static solve that ended before lambda = 1: the message names the load
/// factor reached and the failed increment, result() holds the equilibrium
/// reached and the counters.
class StaticSolveError : public SolverError {
 public:
  StaticSolveError(const std::string& message, StaticResult result)
      : SolverError(message), result_(std::move(result)) {}
  const StaticResult& result() const { return result_; }

 private:
  StaticResult result_;
};

/// Equilibrium of the system under its external force at its time(), from
/// u (the rest shape when empty), by load stepping (see the top of this
/// file). A prescribed motion is applied as its displacement at time(),
/// scaled with the load factor (no inertial or damping coupling); the system
/// is left in that static state (set_time restores the dynamic one). The
/// solver analyses the pattern here. Throws InputError for options out of
/// range and StaticSolveError when an increment fails at the smallest
/// increment size.
StaticResult solve_static(MechanicalSystem& system, LinearSolver& solver, const StaticOptions& options = {},
                          Eigen::VectorXd u = {});

/// Linear elasticity K u = f with the rest stiffness, for the free-DOF load
/// f (e.g. restrict_to_free of gravity + traction loads), without a
/// mechanical system (no mass matrix is assembled).
StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver);

}  // namespace bbfem
