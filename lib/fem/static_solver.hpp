// Linear static equilibrium K u = f over the free DOFs.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/model.hpp>

#include <Eigen/Core>

namespace bbfem {

struct StaticResult {
  Eigen::VectorXd u;           // free DOFs
  double residual_norm = 0;    // ||K u - f||_2
  double relative_residual = 0;  // ||K u - f|| / ||f||
  double seconds_assembly = 0, seconds_factorization = 0, seconds_solve = 0;
};

/// Assembles the rest stiffness, factors it with `solver` and solves for the
/// free-DOF load f (e.g. restrict_to_free of gravity + traction loads).
StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver);

}  // namespace bbfem
