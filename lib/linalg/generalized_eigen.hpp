// The lowest eigenpairs of the generalized symmetric problem
//   K phi = lambda M phi,   K symmetric positive semidefinite, M s.p.d.,
// by one of two shift-invert methods on the operator (K - sigma M)^{-1} M,
// K - sigma M factored once through the LinearSolver seam. A shift sigma
// below zero makes K - sigma M positive definite when K is only
// semidefinite (a body with rigid modes); the eigenvalues nu of the
// operator are 1 / (lambda - sigma), so the lowest lambda are its largest.
//
// - EigenMethod::lanczos (the default where this build has Spectra,
//   Debian's header-only libspectra-dev): implicitly restarted Lanczos in
//   the M inner product (Spectra's SymGEigsShiftSolver in shift-invert
//   mode; T. Ericsson and A. Ruhe, "The spectral transformation Lanczos
//   method for the numerical solution of large sparse generalized symmetric
//   eigenvalue problems", Math. Comp. 35 (1980) 1251-1268; D. C. Sorensen,
//   SIAM J. Matrix Anal. Appl. 13 (1992) 357-385, for the implicit
//   restarts). It needs far fewer solves than the subspace iteration for
//   more than a few pairs and is what the modal analysis uses.
// - EigenMethod::subspace_iteration: K. J. Bathe and E. L. Wilson, "Large
//   eigenvalue problems in dynamic analysis", J. Eng. Mech. Div. ASCE 98
//   (1972) 1471-1485; K. J. Bathe, Finite Element Procedures (2nd ed.,
//   2014), section 11.6. With q > p iteration vectors X, one iteration is
//     Xbar = (K - sigma M)^{-1} M X,  Kr = Xbar^T K Xbar,  Mr = Xbar^T M Xbar,
//     Kr Q = Mr Q Lambda (dense, ascending),  X = Xbar Q,
//   and eigenvalue i converges linearly with the ratio (lambda_i - sigma) /
//   (lambda_{q+1} - sigma) (Bathe, eq. 11.113), so a few more vectors than
//   wanted (q = max(2p, p + 8), Bathe's choice) make it converge in a few
//   iterations even when the lowest eigenvalues come in pairs (the two
//   bending modes of a square beam). It is kept because it needs no
//   third-party code: the default of a build without Spectra, and in the
//   tests an independent check of the Lanczos results.
//
// Both return M-orthonormal vectors (phi_i^T M phi_j = delta_ij, each with
// its largest entry positive), and each result carries its Rayleigh
// quotient phi^T K phi / phi^T M phi, computed from the full matrices, its
// relative residual ||K phi - lambda M phi|| / ||K phi|| and its normwise
// backward error (the check that the pair is one, also for lambda = 0).
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

enum class EigenMethod { lanczos, subspace_iteration };

/// True when this build has Spectra (EigenMethod::lanczos works).
bool lanczos_available();

struct EigenOptions {
  EigenMethod method = lanczos_available() ? EigenMethod::lanczos : EigenMethod::subspace_iteration;
  int count = 1;  // eigenpairs wanted, >= 1 (lanczos: <= n - 1)
  /// Iteration vectors q of the subspace iteration (0: max(2 count, count +
  /// 8)), Lanczos vectors of lanczos (0: max(2 count + 1, count + 20));
  /// capped at n.
  int subspace = 0;
  /// sigma: K - sigma M is factored. Below the lowest eigenvalue (for a
  /// Cholesky solver), and never one (the matrix would be singular).
  double shift = 0;
  /// subspace iteration: on the relative change of each wanted eigenvalue
  /// per iteration; lanczos: Spectra's test on the Ritz values nu of the
  /// operator, ||residual|| <= tolerance |nu|.
  double tolerance = 1e-12;
  /// Iterations of the subspace iteration, restarts of the Lanczos process.
  int max_iterations = 100;
  unsigned seed = 1;  // of the random start vectors
};

struct EigenResult {
  Eigen::VectorXd values;       // the `count` lowest eigenvalues, ascending
  Eigen::MatrixXd vectors;      // M-orthonormal eigenvectors, one per column
  Eigen::VectorXd rayleigh;     // phi^T K phi / phi^T M phi of each vector
  Eigen::VectorXd residuals;    // ||K phi - lambda M phi||_2 / ||K phi||_2
  /// ||K phi - lambda M phi||_2 / ((||K||_1 + |lambda| ||M||_1) ||phi||_2),
  /// the normwise backward error of the pair (D. J. Higham and N. J.
  /// Higham, SIAM J. Matrix Anal. Appl. 20 (1998) 493-512, with the 1-norm,
  /// >= the 2-norm of a symmetric matrix): meaningful for lambda = 0 too,
  /// where the relative residual is round-off over round-off.
  Eigen::VectorXd backward_errors;
  int iterations = 0;   // iterations, or Lanczos restarts
  long operator_applications = 0;  // solves with K - sigma M
  bool converged = false;  // lanczos: always true (it throws otherwise)
};

/// The lowest eigenpairs of K phi = lambda M phi. `solver` factors
/// K - sigma M (it is analysed as symmetric here). Throws InputError for
/// options out of range, matrices of different sizes, or lanczos in a
/// build without Spectra; SolverError when K - sigma M is singular, and
/// (lanczos) when fewer than `count` pairs converge in max_iterations
/// restarts even with twice the Lanczos vectors.
EigenResult lowest_eigenpairs(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver,
                              const EigenOptions& options = {});

}  // namespace bbfem
