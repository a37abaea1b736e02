// What every direct solver of the LinearSolver seam does around its own
// triangular solves (see linear_solver.hpp): the normwise backward error of
// each solve, iterative refinement when it is above the bound, and the
// bookkeeping of the 1-norm condition estimate.
//
// Why these choices:
// - The normwise backward error eta = ||r||_inf / (||A||_inf ||x||_inf +
//   ||b||_inf), r = b - A x (Higham, Accuracy and Stability of Numerical
//   Algorithms, 2nd ed., Thm 7.1), not ||r|| / ||b||: a stiff body's element
//   forces cancel to far smaller nodal forces, so ||r|| / ||b|| of an exact
//   solve rounded to double is eps ||A|| ||x|| / ||b|| (1.2e-10 on the needle
//   of the README, whose eta is 5e-17). eta says whether the solver did its
//   job; the condition number says what that job is worth.
// - Refinement in working precision, x += A^{-1} r with r in double (Skeel
//   1980; Higham ch. 12): it restores a backward error of order eps after
//   pivot growth, which is the failure a direct solver can have; it cannot
//   improve the forward error beyond kappa eps (that needs r in higher
//   precision, and the README's needle shows that the answer does not need
//   it). Stops when eta is below the bound, after max_refinements, or when
//   eta has not halved (LAPACK dgerfs' rule).
// - The product uses exactly the matrix the solver factored, kept as a copy
//   of its values (8 bytes per nonzero, a few percent of the factor): the
//   full matrix for an LU, the upper triangle mirrored for CHOLMOD (which
//   reads only that one).
// - Not every solve is checked: the first after each factorization and
//   every check_every-th (8) after it, all of them once one needed
//   refinement. The backward error of a solve is bounded through the
//   growth of the factor (|dA| <= gamma_3n |L||U|, Higham ch. 9), whatever the right-hand side, so
//   the first solve samples it; checking all of IDA's solves cost 7 % of
//   the wall time and 15 % of the CPU time of bench_newton's CHOLMOD run
//   (one product with the matrix against CHOLMOD's supernodal solve of
//   about the same work).
// - Condition estimates cost a few solves each (4-10): made at the first
//   factorization and at each one whose cheap pivot-ratio rcond falls below
//   half of the lowest seen at an estimate, so at most 1 + log2(rcond_first /
//   rcond_min) per run, while every stretch where the pivots degrade gets
//   one.
//
// Tested in tests/test_linear_solver.cpp: refinement engages after a
// refactorization on a stale pivot order and brings eta below the bound;
// the estimate is within a factor 3 of the exact kappa_1 of dense matrices.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/timer.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace bbfem::details {

class CheckedSolve {
 public:
  /// Which entries of the factored matrix the solver reads.
  enum class Storage { full, upper };

  explicit CheckedSolve(const DirectSolveOptions& options) : options_(options) {}

  /// The pattern of the matrices to come.
  void analyze(const CscMatrix& A, Storage storage);
  /// A was factored (its cheap rcond given): keeps its values for the
  /// residuals and its norm. Returns whether this factorization should get
  /// a condition estimate (see the file comment).
  bool factored(const CscMatrix& A, double cheap_rcond);
  /// ||A||_1 of the last factored matrix (= ||A||_inf for Storage::upper).
  double one_norm() const { return one_norm_; }
  /// Books a condition estimate kappa_1 of the last factorization.
  void record_condition(double kappa, LinearSolverStats& stats) const;

  /// Solves A x = b in place with raw(v) (v = A^{-1} v by the factor),
  /// then checks and refines x as the options say (which solves are
  /// checked: DirectSolveOptions::check_every).
  template <typename Raw>
  void solve(Eigen::VectorXd& b, Raw&& raw, LinearSolverStats& stats);

 private:
  /// r = b - A x; returns eta.
  double backward_error(const Eigen::VectorXd& b, const Eigen::VectorXd& x, Eigen::VectorXd& r) const;

  DirectSolveOptions options_;
  Storage storage_ = Storage::full;
  CscMatrix A_;  // the pattern (from analyze) and the values of the last factorization
  double inf_norm_ = 0, one_norm_ = 0;
  double estimated_rcond_ = 0;  // lowest cheap rcond at a condition estimate (0: none yet)
  long solves_since_factor_ = 0;
  bool refine_all_ = false;  // a solve of the current factor needed refinement
  Eigen::VectorXd b_, r_, d_, x_;
};

/// Hager's estimate of ||A^{-1}||_1 in Higham's form (Higham 1988, ACM TOMS
/// 14(4); the algorithm of LAPACK's dlacon): a few solves
/// with A (solve) and A^T (solve_transposed), both in place; a lower bound
/// of the true norm, in practice within a factor of 3.
template <typename Solve, typename SolveTransposed>
double estimate_inverse_one_norm(int n, Solve&& solve, SolveTransposed&& solve_transposed) {
  if (n == 0) return 0;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(n, 1.0 / n), sign(n), z;
  solve(x);
  double estimate = x.lpNorm<1>();
  if (n == 1) return estimate;
  auto signs_of = [&](const Eigen::VectorXd& y, Eigen::VectorXd& s) {
    for (int i = 0; i < n; ++i) s[i] = y[i] >= 0 ? 1.0 : -1.0;
  };
  signs_of(x, sign);
  z = sign;
  solve_transposed(z);
  int j = 0;
  z.cwiseAbs().maxCoeff(&j);
  for (int iteration = 2; iteration <= 5; ++iteration) {
    x.setZero();
    x[j] = 1;
    solve(x);
    const double previous = estimate;
    estimate = x.lpNorm<1>();
    Eigen::VectorXd new_sign(n);
    signs_of(x, new_sign);
    if (new_sign == sign || estimate <= previous) break;  // repeated sign vector, or no progress
    sign = new_sign;
    z = sign;
    solve_transposed(z);
    const int j_previous = j;
    z.cwiseAbs().maxCoeff(&j);
    if (z[j_previous] == std::abs(z[j])) break;  // no better column than the last one
  }
  // Higham's extra step against matrices that fool the iteration: x_i =
  // (-1)^i (1 + i / (n - 1)).
  for (int i = 0; i < n; ++i) x[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + double(i) / (n - 1));
  solve(x);
  return std::max(estimate, 2 * x.lpNorm<1>() / (3.0 * n));
}

template <typename Raw>
void CheckedSolve::solve(Eigen::VectorXd& b, Raw&& raw, LinearSolverStats& stats) {
  const bool check = options_.check_solves &&
                     (refine_all_ || solves_since_factor_ % std::max(1, options_.check_every) == 0);
  ++solves_since_factor_;
  if (!check) {
    raw(b);
    return;
  }
  b_ = b;
  raw(b);  // b holds x from here on
  const Timer timer;
  double eta = backward_error(b_, b, r_);
  ++stats.checked_solves;
  if (eta > options_.backward_error_bound) {
    ++stats.refined_solves;
    refine_all_ = true;  // this factor needs it: check every solve until the next one
  }
  for (int step = 0; step < options_.max_refinements && eta > options_.backward_error_bound; ++step) {
    d_ = r_;
    raw(d_);
    x_ = b + d_;
    ++stats.refinements;
    const double refined = backward_error(b_, x_, d_);
    if (!(refined < eta)) break;  // keep the better x (and its residual in r_)
    b.swap(x_);
    r_.swap(d_);
    const bool halved = refined <= 0.5 * eta;
    eta = refined;
    if (!halved) break;
  }
  if (!(eta <= stats.max_backward_error)) stats.max_backward_error = eta;  // NaN stays
  stats.seconds_checks += timer.seconds();
}

}  // namespace bbfem::details
