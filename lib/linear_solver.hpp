// Sparse direct solves of the effective matrix behind one small interface:
// analyse a pattern once, factor (or refactor) values, solve.
#pragma once

#include "sparse_matrix.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>

namespace bbfem {

struct LinearSolverStats {
  int analyses = 0;
  int factorizations = 0;    // fresh numeric factorizations
  int refactorizations = 0;  // numeric refactorizations reusing the pivot order
  int solves = 0;
  long factor_nonzeros = 0;  // L + U (+ off-diagonal blocks) of the last factorization
  double rcond = 0;          // reciprocal condition estimate of the last factorization
  double seconds_analysis = 0, seconds_factorization = 0, seconds_solve = 0;
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Symbolic analysis of the pattern of A (values ignored). Must precede factor.
  virtual void analyze(const CscMatrix& A) = 0;
  /// Numeric factorization of A, whose pattern is the analysed one. After the
  /// first call, implementations may refactor with the previous pivot order
  /// and fall back to a fresh factorization when that is unstable.
  virtual void factor(const CscMatrix& A) = 0;
  /// Solves A x = b in place.
  virtual void solve(Eigen::VectorXd& b) = 0;
  virtual const LinearSolverStats& stats() const = 0;
  virtual std::string name() const = 0;
};

enum class KluOrdering { amd, colamd };

/// KLU (SuiteSparse): BTF + fill-reducing ordering + left-looking LU.
std::unique_ptr<LinearSolver> make_klu_solver(KluOrdering ordering = KluOrdering::amd);

}  // namespace bbfem
