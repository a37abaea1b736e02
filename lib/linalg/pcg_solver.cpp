// Preconditioned Krylov solvers behind the LinearSolver seam, for meshes
// where a sparse factorization no longer fits the time budget: one
// factorization of the P2 effective matrix at 30,720 tets (134k DOFs)
// costs 12.5 s with CHOLMOD and OpenBLAS, one SpMV 9 ms (DESIGN.md).
//
// Methods, each written from its source:
// - conjugate gradients, preconditioned (Hestenes and Stiefel 1952; Saad,
//   Iterative Methods for Sparse Linear Systems, 2nd ed., 2003, Alg. 9.1)
//   for the symmetric positive definite effective matrix;
// - MINRES (Paige and Saunders, SIAM J. Numer. Anal. 12, 1975), in the
//   preconditioned form of Elman, Silvester and Wathen, Finite Elements and
//   Fast Iterative Solvers, 2nd ed., 2014, Alg. 4.1, for a symmetric
//   matrix that CG finds indefinite (p.Ap <= 0: large steps, compression,
//   buckling, static solves near a limit point); its preconditioner must
//   stay positive definite;
// - restarted GMRES(m) with right preconditioning (Saad and Schultz 1986;
//   Saad, Alg. 9.5), modified Gram-Schmidt and Givens rotations, for the
//   unsymmetric tangent of the paper corotation, and where MINRES finds the
//   preconditioner indefinite.
// Every method measures the residual in the 2-norm of b - A x (CG and GMRES
// by their recurrences, MINRES in the preconditioner's norm, and all three
// confirm with one product by A at the end), relative to ||b||.
//
// The price of an iterative solve is the preconditioner. Its setup (an AMG
// hierarchy, an incomplete factor) costs several solves, so it is built
// rarely and reused: factor(A) only copies A's values, and the
// preconditioner built on an older matrix stays while the solves converge
// in at most rebuild_growth (2) times the iterations measured right after
// its setup. The effective matrix of a Newton iteration, of the next step
// or the next gamma differs little from the one the preconditioner was
// built on, so the iteration counts grow slowly; the growth test rebuilds
// it when they have doubled, and a solve that fails to converge on an old
// preconditioner rebuilds it at once and tries again.
//
// Tested in tests/test_iterative_solver.cpp: each preconditioner against KLU
// on P2 elasticity effective matrices (mass- and stiffness-dominated),
// MINRES on an indefinite matrix, GMRES on an unsymmetric one, the reuse
// and rebuild rules, and integrator runs against KLU.
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/util/error.hpp>
#include <bbfem/util/timer.hpp>

#if BBFEM_HAVE_HYPRE
#include <bbfem/linalg/details/hypre_amg.hpp>
#endif

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bbfem {

const char* preconditioner_key(Preconditioner p) {
  switch (p) {
    case Preconditioner::amg: return "amg";
    case Preconditioner::incomplete_cholesky: return "ic";
    case Preconditioner::jacobi: return "jacobi";
  }
  return "?";
}

bool amg_available() {
#if BBFEM_HAVE_HYPRE
  return true;
#else
  return false;
#endif
}

namespace {

using Vector = Eigen::VectorXd;

/// z = P^{-1} r for the chosen preconditioner.
class Preconditioning {
 public:
  Preconditioning(Preconditioner kind, const MatrixProperties& properties) : kind_(kind) {
#if BBFEM_HAVE_HYPRE
    if (kind == Preconditioner::amg) amg_ = std::make_unique<details::AmgPreconditioner>(properties);
#else
    (void)properties;
#endif
  }

  void setup(const CscMatrix& A) {
    switch (kind_) {
      case Preconditioner::jacobi:
        inverse_diagonal_.resize(A.n);
        for (int c = 0; c < A.n; ++c) {
          const double d = A.coeff(c, c);
          // A zero or negative diagonal has no Jacobi scaling: leave it at 1.
          inverse_diagonal_[c] = d > 0 ? 1 / d : 1.0;
        }
        break;
      case Preconditioner::incomplete_cholesky: {
        const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>> view(
            A.n, A.n, A.nonzeros(), A.col_start.data(), A.row_index.data(), A.values.data());
        if (!ic_analysed_) {
          ic_.analyzePattern(view);
          ic_analysed_ = true;
        }
        ic_.factorize(view);  // retries with a growing diagonal shift on breakdown
        if (ic_.info() != Eigen::Success)
          throw SolverError("pcg: the incomplete Cholesky factorization failed even with a diagonal shift");
        break;
      }
      case Preconditioner::amg:
#if BBFEM_HAVE_HYPRE
        amg_->setup(A);
#endif
        break;
    }
  }

  void apply(const Vector& r, Vector& z) {
    switch (kind_) {
      case Preconditioner::jacobi: z = inverse_diagonal_.cwiseProduct(r); break;
      case Preconditioner::incomplete_cholesky: z = ic_.solve(r); break;
      case Preconditioner::amg:
#if BBFEM_HAVE_HYPRE
        amg_->apply(r, z);
#endif
        break;
    }
  }

 private:
  Preconditioner kind_;
  Vector inverse_diagonal_;
  Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>> ic_;
  bool ic_analysed_ = false;
#if BBFEM_HAVE_HYPRE
  std::unique_ptr<details::AmgPreconditioner> amg_;
#endif
};

enum class Outcome { converged, not_converged, indefinite };

class PcgSolver final : public LinearSolver {
 public:
  explicit PcgSolver(const IterativeSolveOptions& options) : options_(options) {
    if (!(options.rtol > 0) || options.max_iterations < 1 || !(options.rebuild_growth >= 1) ||
        options.rebuild_iterations < 0 || options.gmres_restart < 1)
      throw InputError(
          "pcg: rtol must be > 0, max_iterations >= 1, rebuild_growth >= 1, rebuild_iterations >= 0 and "
          "gmres_restart >= 1");
    if (options.preconditioner == Preconditioner::amg && !amg_available())
      throw InputError(
          "pcg: preconditioner 'amg' needs hypre, and this bbfem was built without it (CMake option "
          "BBFEM_WITH_HYPRE); use 'ic' or 'jacobi'");
    stats_.preconditioner = preconditioner_key(options.preconditioner);
  }

  using LinearSolver::analyze;
  void analyze(const CscMatrix& A, const MatrixProperties& properties) override {
    Timer t;
    A_ = A;
    symmetric_ = properties.symmetric;
    if (properties.near_null_space.size() != 0 && properties.near_null_space.rows() != A.n)
      throw std::logic_error("pcg: near_null_space has the wrong number of rows");
    preconditioner_ = std::make_unique<Preconditioning>(options_.preconditioner, properties);
    built_ = false;
    factored_ = false;
    ++stats_.analyses;
    stats_.seconds_analysis += t.seconds();
  }

  void factor(const CscMatrix& A) override {
    if (!preconditioner_ || A.n != A_.n || A.nonzeros() != A_.nonzeros())
      throw std::logic_error("pcg: factor before analyze");
    Timer t;
    A_.values = A.values;  // the operator of the next solves
    factored_ = true;
    indefinite_ = false;
    operator_version_++;
    if (!built_ || rebuild_) build();
    stats_.seconds_factorization += t.seconds();
  }

  using LinearSolver::solve;
  void solve(Vector& b) override {
    Vector x = Vector::Zero(b.size());
    solve(b, x, options_.rtol);
    b.swap(x);
  }

  void solve(const Vector& b, Vector& x, double tolerance) override {
    if (!factored_) throw std::logic_error("pcg: solve before factor");
    Timer t;
    if (x.size() != A_.n) x.setZero(A_.n);
    int iterations = 0;
    Outcome outcome = run(b, x, tolerance, iterations);
    if (outcome != Outcome::converged && built_version_ != operator_version_) {
      // The preconditioner of an older matrix may be the reason: build it
      // on this one and try again from the start.
      const Timer setup;
      build();
      stats_.seconds_factorization += setup.seconds();
      x.setZero();
      int more = 0;
      outcome = run(b, x, tolerance, more);
      iterations += more;
    }
    ++stats_.solves;
    stats_.iterations += iterations;
    stats_.last_iterations = iterations;
    stats_.seconds_solve += t.seconds();
    if (outcome != Outcome::converged) {
      rebuild_ = true;
      std::ostringstream s;
      s << "pcg: no convergence to the relative residual " << tolerance << " in " << options_.max_iterations
        << " iterations (" << method_name() << ", preconditioner " << preconditioner_key(options_.preconditioner)
        << ", reached " << last_relative_residual_ << ")";
      throw SolverError(s.str());
    }
    // The growth test (file comment).
    if (baseline_ < 0) {
      baseline_ = std::max(iterations, 1);
    } else if (iterations > options_.rebuild_growth * baseline_ ||
               (options_.rebuild_iterations > 0 && iterations > options_.rebuild_iterations)) {
      rebuild_ = true;
    }
  }

  bool is_iterative() const override { return true; }
  std::unique_ptr<LinearSolver> another() const override { return make_pcg_solver(options_); }
  const LinearSolverStats& stats() const override { return stats_; }
  std::string name() const override {
    return std::string("pcg (") + method_name() + ", " + preconditioner_key(options_.preconditioner) + ")";
  }

 private:
  const char* method_name() const { return !symmetric_ ? "gmres" : stats_.fallbacks > 0 ? "cg/minres" : "cg"; }

  void build() {
    preconditioner_->setup(A_);
    ++stats_.factorizations;
    built_ = true;
    rebuild_ = false;
    baseline_ = -1;
    built_version_ = operator_version_;
  }

  void multiply(const Vector& x, Vector& y) const {
    if (symmetric_)
      A_.multiply_transposed(x, y);  // the gather product, A^T = A
    else
      A_.multiply(x, y);
  }

  /// One solve from x with the method the matrix calls for; iterations
  /// added to `iterations`.
  Outcome run(const Vector& b, Vector& x, double tolerance, int& iterations) {
    const double bnorm = b.norm();
    if (bnorm == 0) {
      x.setZero();
      last_relative_residual_ = 0;
      return Outcome::converged;
    }
    const double target = tolerance * bnorm;
    if (!symmetric_) return gmres(b, x, target, iterations);
    if (!indefinite_) {
      const Vector x0 = x;
      const Outcome o = cg(b, x, target, iterations);
      if (o != Outcome::indefinite) return o;
      // CG met p.Ap <= 0: A is not positive definite. Restart with MINRES,
      // which the further solves on this matrix use directly.
      indefinite_ = true;
      ++stats_.fallbacks;
      x = x0;
    }
    const Outcome o = minres(b, x, target, iterations);
    if (o != Outcome::indefinite) return o;
    return gmres(b, x, target, iterations);  // the preconditioner is indefinite too
  }

  /// The true residual r = b - A x and whether it meets the target.
  bool confirmed(const Vector& b, const Vector& x, double target, Vector& r) {
    multiply(x, r);
    r = b - r;
    const double rn = r.norm();
    last_relative_residual_ = rn / b.norm();
    return rn <= target;
  }

  // Saad, Alg. 9.1 (preconditioned conjugate gradient).
  Outcome cg(const Vector& b, Vector& x, double target, int& iterations) {
    Vector& r = r_;
    Vector& z = z_;
    Vector& p = p_;
    Vector& q = q_;
    for (int restart = 0; restart < 3; ++restart) {
      if (confirmed(b, x, target, r)) return Outcome::converged;
      preconditioner_->apply(r, z);
      p = z;
      double rz = r.dot(z);
      bool reached = false;
      while (iterations < options_.max_iterations) {
        multiply(p, q);
        const double pq = p.dot(q);
        if (!(pq > 0)) return Outcome::indefinite;
        const double alpha = rz / pq;
        x += alpha * p;
        r -= alpha * q;
        ++iterations;
        if (r.norm() <= target) {
          reached = true;
          break;
        }
        preconditioner_->apply(r, z);
        const double rz_next = r.dot(z);
        p = z + (rz_next / rz) * p;
        rz = rz_next;
      }
      if (!reached) {
        confirmed(b, x, target, r);
        return Outcome::not_converged;
      }
      // The recurrence's residual drifts from b - A x by round-off; a
      // confirmed miss restarts from x.
    }
    return confirmed(b, x, target, r) ? Outcome::converged : Outcome::not_converged;
  }

  // Elman, Silvester and Wathen, Alg. 4.1 (preconditioned MINRES of Paige
  // and Saunders). |eta| is the residual in the P^{-1}-norm; the 2-norm is
  // confirmed at the end, and a miss continues with a fresh Lanczos process
  // from x with a proportionally tighter target.
  Outcome minres(const Vector& b, Vector& x, double target, int& iterations) {
    Vector v_prev(b.size()), v(b.size()), v_next(b.size()), z(b.size()), z_next(b.size()), w_prev(b.size()),
        w(b.size()), w_next(b.size()), Az(b.size());
    double scale = 1;  // the P^{-1}-norm target over the 2-norm one
    for (int restart = 0; restart < 4; ++restart) {
      if (confirmed(b, x, target, v)) return Outcome::converged;
      if (iterations >= options_.max_iterations) return Outcome::not_converged;
      const double r2 = v.norm();
      preconditioner_->apply(v, z);
      double gamma_sq = z.dot(v);
      if (!(gamma_sq > 0)) return Outcome::indefinite;
      double gamma = std::sqrt(gamma_sq), gamma_prev = 1;
      if (restart == 0) scale = gamma / r2;
      const double goal = target * scale;
      double eta = gamma, s_prev = 0, s = 0, c_prev = 1, c = 1;
      v_prev.setZero();
      w_prev.setZero();
      w.setZero();
      while (iterations < options_.max_iterations) {
        z /= gamma;
        multiply(z, Az);
        const double delta = Az.dot(z);
        v_next = Az - (delta / gamma) * v - (gamma / gamma_prev) * v_prev;
        preconditioner_->apply(v_next, z_next);
        const double gamma_next_sq = z_next.dot(v_next);
        if (gamma_next_sq < 0) return Outcome::indefinite;
        const double gamma_next = std::sqrt(gamma_next_sq);
        const double a0 = c * delta - c_prev * s * gamma;
        const double a1 = std::sqrt(a0 * a0 + gamma_next_sq);
        const double a2 = s * delta + c_prev * c * gamma;
        const double a3 = s_prev * gamma;
        const double c_next = a0 / a1, s_next = gamma_next / a1;
        w_next = (z - a3 * w_prev - a2 * w) / a1;
        x += (c_next * eta) * w_next;
        eta = -s_next * eta;
        ++iterations;
        if (std::abs(eta) <= goal || gamma_next == 0) break;
        v_prev.swap(v);
        v.swap(v_next);
        z.swap(z_next);
        w_prev.swap(w);
        w.swap(w_next);
        gamma_prev = gamma;
        gamma = gamma_next;
        s_prev = s;
        s = s_next;
        c_prev = c;
        c = c_next;
      }
      // The P^{-1}-norm and the 2-norm of the residual differ: where the
      // 2-norm misses, the next cycle aims at half the ratio found here.
      multiply(x, v);
      const double rn = (b - v).norm();
      if (rn > target && std::abs(eta) > 0) scale = 0.5 * std::abs(eta) / rn;
    }
    return confirmed(b, x, target, v) ? Outcome::converged : Outcome::not_converged;
  }

  // Saad, Alg. 9.5 (GMRES with right preconditioning), restarted every m
  // iterations; the least-squares residual by Givens rotations (Saad 6.5.3).
  Outcome gmres(const Vector& b, Vector& x, double target, int& iterations) {
    const int m = options_.gmres_restart;
    const int n = static_cast<int>(b.size());
    Eigen::MatrixXd V(n, m + 1), Z(n, m);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
    Vector cs(m), sn(m), g(m + 1), w(n), r(n), zj(n);
    while (true) {
      if (confirmed(b, x, target, r)) return Outcome::converged;
      if (iterations >= options_.max_iterations) return Outcome::not_converged;
      const double beta = r.norm();
      V.col(0) = r / beta;
      g.setZero();
      g[0] = beta;
      H.setZero();
      int k = 0;
      for (; k < m && iterations < options_.max_iterations; ++k) {
        preconditioner_->apply(V.col(k), zj);
        Z.col(k) = zj;
        multiply(zj, w);
        for (int i = 0; i <= k; ++i) {  // modified Gram-Schmidt
          H(i, k) = w.dot(V.col(i));
          w -= H(i, k) * V.col(i);
        }
        H(k + 1, k) = w.norm();
        if (H(k + 1, k) > 0) V.col(k + 1) = w / H(k + 1, k);
        for (int i = 0; i < k; ++i) {  // the previous rotations on the new column
          const double t = cs[i] * H(i, k) + sn[i] * H(i + 1, k);
          H(i + 1, k) = -sn[i] * H(i, k) + cs[i] * H(i + 1, k);
          H(i, k) = t;
        }
        const double d = std::hypot(H(k, k), H(k + 1, k));
        cs[k] = d > 0 ? H(k, k) / d : 1;
        sn[k] = d > 0 ? H(k + 1, k) / d : 0;
        H(k, k) = d;
        H(k + 1, k) = 0;
        g[k + 1] = -sn[k] * g[k];
        g[k] = cs[k] * g[k];
        ++iterations;
        if (std::abs(g[k + 1]) <= target || d == 0) {
          ++k;
          break;
        }
      }
      // x += Z y with H y = g (upper triangular k x k).
      const Vector y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
      x += Z.leftCols(k) * y;
    }
  }

  IterativeSolveOptions options_;
  CscMatrix A_;  // the analysed pattern with the values of the last factor()
  bool symmetric_ = false;
  std::unique_ptr<Preconditioning> preconditioner_;
  bool built_ = false;      // the preconditioner exists (on some matrix of this pattern)
  bool rebuild_ = false;    // the next factor() builds it anew
  bool factored_ = false;   // a factor() since the analysis
  bool indefinite_ = false; // CG found the current matrix indefinite
  long operator_version_ = 0, built_version_ = -1;
  int baseline_ = -1;       // iterations of the first solve after the last setup
  double last_relative_residual_ = 0;
  Vector r_, z_, p_, q_;
  LinearSolverStats stats_;
};

}  // namespace

std::unique_ptr<LinearSolver> make_pcg_solver(const IterativeSolveOptions& options) {
  return std::make_unique<PcgSolver>(options);
}

}  // namespace bbfem
