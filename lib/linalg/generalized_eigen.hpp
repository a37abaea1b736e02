// The lowest eigenpairs of the generalized symmetric problem
//   K phi = lambda M phi,   K symmetric positive definite, M s.p.d.,
// by subspace iteration on the shift-invert operator K^{-1} M (K factored
// once through the LinearSolver seam), with a Rayleigh-Ritz step on the
// projected matrices every iteration.
//
// Method: K. J. Bathe and E. L. Wilson, "Large eigenvalue problems in
// dynamic analysis", J. Eng. Mech. Div. ASCE 98 (1972) 1471-1485; K. J.
// Bathe, Finite Element Procedures (2nd ed., 2014), section 11.6. With q >
// p iteration vectors X, one iteration is
//   Xbar = K^{-1} M X,  Kr = Xbar^T K Xbar,  Mr = Xbar^T M Xbar,
//   Kr Q = Mr Q Lambda (dense, ascending),  X = Xbar Q,
// and eigenvalue i converges linearly with the ratio lambda_i / lambda_{q+1}
// (Bathe, eq. 11.113), so a few more vectors than wanted (q = max(2p,
// p + 8), Bathe's choice) make it converge in a few iterations even when
// the lowest eigenvalues come in pairs (the two bending modes of a square
// beam). Each result also carries its Rayleigh quotient phi^T K phi /
// phi^T M phi, computed from the full matrices, and its relative residual
// ||K phi - lambda M phi|| / ||K phi||: the check that the pair is one.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

struct EigenOptions {
  int count = 1;              // eigenpairs wanted, >= 1
  int subspace = 0;           // iteration vectors q (0: max(2 count, count + 8), capped at n)
  double tolerance = 1e-12;   // on the relative change of each wanted eigenvalue per iteration
  int max_iterations = 100;
  unsigned seed = 1;          // of the random start vectors
};

struct EigenResult {
  Eigen::VectorXd values;       // the `count` lowest eigenvalues, ascending
  Eigen::MatrixXd vectors;      // M-orthonormal eigenvectors, one per column
  Eigen::VectorXd rayleigh;     // phi^T K phi / phi^T M phi of each vector
  Eigen::VectorXd residuals;    // ||K phi - lambda M phi||_2 / ||K phi||_2
  int iterations = 0;
  bool converged = false;
};

/// The lowest eigenpairs of K phi = lambda M phi. `solver` factors K (it is
/// analysed as symmetric here). Throws InputError for options out of range
/// or matrices of different sizes, SolverError when K is singular.
EigenResult lowest_eigenpairs(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver,
                              const EigenOptions& options = {});

}  // namespace bbfem
