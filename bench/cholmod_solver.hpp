// A CHOLMOD (SuiteSparse) LinearSolver for the symmetric effective
// matrices, for bench_newton only: it shows a solver other than KLU reaching
// IDA and ARKODE through the condensed seam (DESIGN.md "Linear solvers are
// pluggable": supernodal Cholesky is several times faster than KLU on P2
// elasticity patterns). A library version belongs in lib/linalg beside KLU.
//
// Supernodal LL^T of the upper triangle (stype = 1: the full CSC matrix is
// passed, its lower part ignored); an indefinite matrix (CHOLMOD_NOT_POSDEF)
// is a SolverError, which the integrators answer with a smaller step.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#include <cholmod.h>

#include <cstring>
#include <string>

namespace bbfem::bench {

class CholmodSolver final : public LinearSolver {
 public:
  CholmodSolver() {
    cholmod_start(&common_);
    common_.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~CholmodSolver() override {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  using LinearSolver::analyze;
  void analyze(const CscMatrix& A, const MatrixProperties& properties) override {
    if (!properties.symmetric) throw InputError("CholmodSolver: the matrices must be symmetric");
    Timer t;
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_sparse view = wrap(A);
    factor_ = cholmod_analyze(&view, &common_);
    if (!factor_) throw SolverError("CHOLMOD: cholmod_analyze failed (status " + std::to_string(common_.status) + ")");
    ++stats_.analyses;
    stats_.seconds_analysis += t.seconds();
  }

  void factor(const CscMatrix& A) override {
    Timer t;
    cholmod_sparse view = wrap(A);
    cholmod_factorize(&view, factor_, &common_);
    ++stats_.factorizations;
    stats_.seconds_factorization += t.seconds();
    if (common_.status != CHOLMOD_OK)
      throw SolverError("CHOLMOD: the effective matrix is not positive definite (status " +
                        std::to_string(common_.status) + ")");
  }

  using LinearSolver::solve;
  void solve(Eigen::VectorXd& b) override {
    Timer t;
    cholmod_dense B{};
    B.nrow = B.ncol = 0;
    B.nrow = static_cast<size_t>(b.size());
    B.ncol = 1;
    B.nzmax = B.nrow;
    B.d = B.nrow;
    B.x = b.data();
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, factor_, &B, &common_);
    if (!X) throw SolverError("CHOLMOD: cholmod_solve failed");
    std::memcpy(b.data(), X->x, sizeof(double) * b.size());
    cholmod_free_dense(&X, &common_);
    ++stats_.solves;
    stats_.seconds_solve += t.seconds();
  }

  const LinearSolverStats& stats() const override { return stats_; }
  std::string name() const override { return "cholmod (supernodal)"; }

 private:
  static cholmod_sparse wrap(const CscMatrix& A) {
    cholmod_sparse s{};
    s.nrow = s.ncol = static_cast<size_t>(A.n);
    s.nzmax = static_cast<size_t>(A.nonzeros());
    s.p = const_cast<int*>(A.col_start.data());
    s.i = const_cast<int*>(A.row_index.data());
    s.x = const_cast<double*>(A.values.data());
    s.stype = 1;
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }

  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
  LinearSolverStats stats_;
};

}  // namespace bbfem::bench
