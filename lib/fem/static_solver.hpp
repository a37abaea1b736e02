// Static equilibrium f(u) = f_ext over the free DOFs, by the shared Newton
// solver (newton.hpp) with the tangent K(u) as its matrix: one iteration for
// a linear material (K u = f), full Newton with a line search for a
// corotational one.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/newton.hpp>

#include <Eigen/Core>

namespace bbfem {

struct StaticResult {
  Eigen::VectorXd u;             // free DOFs
  int newton_iterations = 0;
  double residual_norm = 0;      // ||f(u) - f_ext||_2
  double relative_residual = 0;  // ||f(u) - f_ext|| / ||f_ext||
  double seconds_assembly = 0, seconds_factorization = 0, seconds_solve = 0;
};

/// Equilibrium of the system under its external force, from u (the rest
/// shape when empty). The solver analyses the pattern here. Throws
/// SolverError when Newton does not converge.
StaticResult solve_static(MechanicalSystem& system, LinearSolver& solver, const NewtonOptions& newton = {},
                          Eigen::VectorXd u = {});

/// Linear elasticity K u = f with the rest stiffness, for the free-DOF load
/// f (e.g. restrict_to_free of gravity + traction loads), without a
/// mechanical system (no mass matrix is assembled).
StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver);

}  // namespace bbfem
