// Modal analysis: the lowest natural frequencies and mode shapes of the
// clamped model linearised at rest,
//   K phi = omega^2 M phi   over the free DOFs,
// K the tangent at u = 0 of the model's material (through the
// MechanicalSystem: at rest every material of this library reduces to its
// small-strain stiffness, R = I and no stress), M the consistent mass.
// Loads, gravity, damping and any initial state play no part: these are
// the undamped modes about the unstressed rest shape.
//
// The eigenpairs come from shift-invert Lanczos (lowest_eigenpairs,
// EigenMethod::lanczos, lib/linalg/generalized_eigen.hpp) with the shift
//   sigma = -shift_fraction * s,   s = max_i K_ii / M_ii,
// s an eigenvalue scale near the top of the spectrum, which makes the
// shift independent of units and mesh. K - sigma M is then positive
// definite also when K is only semidefinite (a free or partly free body
// has zero modes). The fraction trades two things (measured, README
// "Modal analysis"): a zero mode becomes the eigenvalue 1 / |sigma| of the
// shifted operator, and the larger that is against the elastic modes'
// 1 / lambda, the more digits the elastic modes lose (free block, backward
// error of the first elastic pair: 2e-7 at 1e-10, 3e-14 at 1e-6, 2e-16
// at 1e-4); a shift far below the lowest eigenvalue makes the wanted
// eigenvalues of the operator crowd together and Lanczos restart more
// (clamped P2 beam with lambda_1 = 4e-8 s: 27 solves at 1e-6, 45 at 1e-4,
// 91 at 1e-3). 1e-6 is the default.
//
// Zero modes: a rigid mode's computed eigenvalue is round-off, of order
// eps s (measured: |lambda| <= 3e-17 s). An eigenvalue below
// zero_threshold * s (1e-12 s by default, so omega below 1e-6 sqrt(s)) is
// reported as omega = 0. The lowest elastic eigenvalue is far above it:
// for a slender body of thickness t, length L and N elements through t
// it scales like (t / L)^4 / N^2 times s (omega_1^2 ~ c^2 t^2 / L^4 for
// bending, s ~ c^2 N^2 / t^2), measured 4e-8 s for t / L = 0.05, N = 2.
#pragma once

#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace bbfem {

struct ModalOptions {
  int count = 6;  // modes wanted, in [1, free DOFs - 1]
  /// The solver of K - sigma M: automatic (KLU or CHOLMOD by size), klu or
  /// cholmod (pcg's approximate solves would break the Lanczos recurrence).
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
  double shift_fraction = 1e-6;   // sigma = -shift_fraction * s, > 0 (see the file comment)
  double zero_threshold = 1e-12;  // eigenvalues below zero_threshold * s are zero, in (0, shift_fraction]
  double tolerance = 1e-12;       // of the Lanczos process (EigenOptions::tolerance)
  int max_restarts = 100;         // of the Lanczos process, >= 1
};

struct ModalResult {
  Eigen::VectorXd eigenvalues;   // omega^2 as computed (rad^2 / s^2), ascending
  Eigen::VectorXd omega;         // rad/s; 0 for a zero mode
  Eigen::VectorXd frequency_hz;  // omega / (2 pi)
  std::vector<bool> zero;        // whether each mode is a zero mode
  int zero_modes = 0;
  /// Mode shapes over the free DOFs, one per column, M-orthonormal
  /// (phi_i^T M phi_j = delta_ij), each with its largest entry positive.
  Eigen::MatrixXd shapes;
  Eigen::VectorXd backward_errors;  // of each pair (EigenResult::backward_errors)
  double eigenvalue_scale = 0;      // s = max_i K_ii / M_ii
  double shift = 0;                 // sigma
  int restarts = 0;                 // of the Lanczos process
  long solves = 0;                  // with K - sigma M
  std::string linear_solver;        // the solver's name
  LinearSolverStats solver_stats;
  double seconds_assembly = 0, seconds_eigen = 0;
};

/// The lowest `options.count` modes of the model. Throws InputError for
/// options out of range (naming the option) or a build without Spectra
/// (naming the package), SolverError when the Lanczos process does not
/// converge or an eigenvalue lies below -zero_threshold * s (a tangent at
/// rest that is not positive semidefinite).
ModalResult modal_analysis(std::shared_ptr<const Model> model, const ModalOptions& options = {});

}  // namespace bbfem
