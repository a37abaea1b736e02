// The linear-solver seam of IDA and ARKODE: a custom SUNLinearSolver and
// SUNMatrix that condense the integrators' 2n x 2n Newton systems in
// y = [u; v] to the n x n effective matrix A = alpha M + beta D + gamma K(u)
// of DESIGN.md and solve it with a bbfem LinearSolver (KLU by default, any
// LinearSolver in general).
//
// Each 2n x 2n matrix the integrators see has the blocks
//   form    Newton matrix                   condensed A (factored)      solve of [x1; x2] = J^{-1} [b1; b2]
//   ida     [[c I, -I], [K, c M + D]]       c^2 M + c D + K             x1 = A^{-1} (b2 + (c M + D) b1), x2 = c x1 - b1
//   arkode  [[I, -c I], [c K, M + c D]]     M + c D + c^2 K             x2 = A^{-1} (b2 - c K b1),       x1 = b1 + c x2
//   mass    [[I, 0], [0, M]]                M (factored once)           x1 = b1, x2 = M^{-1} b2
// with c = cj (IDA: dF/dy + cj dF/dy' of F = [u' - v; M v' + D v + f(u) -
// f_ext]) or c = gamma (ARKODE: M_big - gamma J with J = [[0, I], [-K, -D]]
// and M_big = diag(I, M), the mass row for ARKODE's mass solver). Both
// eliminations are exact block Gaussian eliminations; the one for IDA keeps
// du (no division by c), the one for ARKODE keeps dv (no cancellation in
// (x1 - b1) / gamma for small gamma).
//
// Why matrix-based (SUNLINEARSOLVER_DIRECT) and not matrix-embedded: in
// SUNDIALS 6.4.1 a matrix-embedded solver switches the integrator's lsetup
// and its solution scaling off (ida_ls.c: ida_lsetup = NULL, scalesol =
// SUNFALSE; arkode_ls.c likewise, and it would force a matrix-embedded mass
// solver), so every Newton iteration would refactor. Matrix-based, SUNDIALS
// keeps its own lagging: the Jacobian callback (IDASetJacFn, receiving cj;
// ARKStepSetLinSysFn, receiving gamma) evaluates K and hands c to this seam
// through the custom matrix (set_coefficient); SUNLinSolSetup factors A at
// that c; SUNLinSolSolve solves with the c of the last setup, so the solve is
// the exact inverse of the matrix SUNDIALS believes it factored, and SUNDIALS'
// scaling by 2 / (1 + c / c_setup) corrects for the lag as it does for its
// own KLU.
//
// ARKODE requires the system and mass matrices to report the same matrix ID
// (arkLsInitialize: "System and mass matrices have incompatible types"), so
// with this seam the mass matrix is one of its matrices too (form mass). The
// custom matrices support what IDA and ARKODE call on them: zero and copy
// (no-ops: the values live in the system and this seam), clone (a second
// handle on the same seam, for ARKODE's M_lu), matvec (the 2n x 2n product,
// for ARKODE's mass products and for the tests' Jacobian-vector products).
//
// Tested in tests/test_condensed_solver.cpp against dense solves of the 2n x
// 2n matrices and against finite differences of the residual.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/integrators/details/sundials_support.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>

#include <Eigen/Core>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <memory>

namespace bbfem::sundials {

enum class NewtonForm { ida, arkode, mass };

class CondensedNewton {
 public:
  /// The seam for `form` on `system`, with the tangent K read from `K`
  /// (filled by the integrator's Jacobian callback; unused by the mass
  /// form) and solved by `solver`, which it owns and analyses at the first
  /// setup. Exceptions in setup and solve are caught by `guard`. system, K
  /// and guard must outlive the seam.
  CondensedNewton(MechanicalSystem& system, NewtonForm form, const CscMatrix& K, std::unique_ptr<LinearSolver> solver,
                  CallbackGuard& guard, SUNContext context);
  ~CondensedNewton();
  CondensedNewton(const CondensedNewton&) = delete;
  CondensedNewton& operator=(const CondensedNewton&) = delete;

  /// The 2n x 2n matrix and the linear solver to hand to IDA / ARKODE
  /// (owned by the seam; both stay valid as long as it lives).
  SUNMatrix matrix() const { return matrix_.get(); }
  SUNLinearSolver linear_solver() const { return linear_solver_.get(); }

  /// c of the latest Jacobian callback (cj or gamma), for the next setup.
  void set_coefficient(double c) { pending_ = c; }
  /// Forms and factors A at the pending c (the mass form: M, once; a
  /// linear material: once per distinct c, see setups()).
  void setup();
  /// x = J^{-1} b with J at the c of the last setup; x and b have length 2n
  /// and may be the same.
  void solve(const double* b, double* x);
  /// y = J x with J at the pending c (the 2n x 2n product the blocks stand for).
  void multiply(const double* x, double* y);

  NewtonForm form() const { return form_; }
  double factored_coefficient() const { return factored_; }
  /// setup() calls, including those that found A factored already.
  long setups() const { return setups_; }
  const LinearSolverStats& stats() const { return solver_->stats(); }
  const LinearSolver& solver() const { return *solver_; }

 private:
  MechanicalSystem& system_;
  const NewtonForm form_;
  const CscMatrix& K_;
  std::unique_ptr<LinearSolver> solver_;
  CallbackGuard& guard_;
  const int n_;
  double pending_ = 0, factored_ = 0;
  long setups_ = 0;
  bool analysed_ = false, factored_once_ = false;
  CscMatrix A_, B_;  // the condensed matrix; B = c M + D (ida) at the last setup
  Eigen::VectorXd b1_, b2_, x1_, x2_, work_;
  Matrix matrix_;
  LinearSolverPtr linear_solver_;
};

}  // namespace bbfem::sundials
