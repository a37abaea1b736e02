#include <bbfem/linalg/generalized_eigen.hpp>

#include <bbfem/util/error.hpp>

#include <Eigen/Eigenvalues>

#if BBFEM_HAVE_SPECTRA
#include <Spectra/SymGEigsShiftSolver.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace bbfem {

bool lanczos_available() {
#if BBFEM_HAVE_SPECTRA
  return true;
#else
  return false;
#endif
}

namespace {

Eigen::MatrixXd multiply(const CscMatrix& A, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd Y(X.rows(), X.cols());
  Eigen::VectorXd x, y;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    x = X.col(j);
    A.multiply(x, y);
    Y.col(j) = y;
  }
  return Y;
}

/// K - sigma M, on K's pattern when M shares it (the model's matrices do),
/// else on the union of the two patterns.
CscMatrix shifted(const CscMatrix& K, const CscMatrix& M, double sigma) {
  if (sigma == 0) return K;
  CscMatrix A;
  if (K.col_start == M.col_start && K.row_index == M.row_index) {
    A = K;
    for (std::size_t k = 0; k < A.values.size(); ++k) A.values[k] -= sigma * M.values[k];
    return A;
  }
  A.n = K.n;
  A.col_start.assign(K.n + 1, 0);
  for (int j = 0; j < K.n; ++j) {
    int a = K.col_start[j], b = M.col_start[j];
    const int a_end = K.col_start[j + 1], b_end = M.col_start[j + 1];
    while (a < a_end || b < b_end) {
      const int ra = a < a_end ? K.row_index[a] : std::numeric_limits<int>::max();
      const int rb = b < b_end ? M.row_index[b] : std::numeric_limits<int>::max();
      const int row = std::min(ra, rb);
      double value = 0;
      if (ra == row) value += K.values[a++];
      if (rb == row) value -= sigma * M.values[b++];
      A.row_index.push_back(row);
      A.values.push_back(value);
    }
    A.col_start[j + 1] = static_cast<int>(A.row_index.size());
  }
  return A;
}

void analyze_and_factor(const CscMatrix& A, LinearSolver& solver) {
  MatrixProperties properties;
  properties.symmetric = true;
  solver.analyze(A, properties);
  solver.factor(A);
}

double norm_1(const CscMatrix& A) {
  double norm = 0;
  for (int j = 0; j < A.n; ++j) {
    double column = 0;
    for (int k = A.col_start[j]; k < A.col_start[j + 1]; ++k) column += std::abs(A.values[k]);
    norm = std::max(norm, column);
  }
  return norm;
}

Eigen::VectorXd random_vector(int n, std::mt19937& gen) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = uniform(gen);
  return x;
}

/// M-normalizes r.vectors, gives each its largest entry positive (so the
/// result does not depend on the method's sign), and fills the checks.
void finish(const CscMatrix& K, const CscMatrix& M, EigenResult& r) {
  const Eigen::Index p = r.values.size();
  r.rayleigh.resize(p);
  r.residuals.resize(p);
  r.backward_errors.resize(p);
  const double norm_K = norm_1(K), norm_M = norm_1(M);
  Eigen::VectorXd phi, Kphi, Mphi;
  for (Eigen::Index j = 0; j < p; ++j) {
    phi = r.vectors.col(j);
    Eigen::Index largest = 0;
    phi.cwiseAbs().maxCoeff(&largest);
    if (phi[largest] < 0) phi = -phi;
    M.multiply(phi, Mphi);
    const double scale = 1 / std::sqrt(phi.dot(Mphi));
    phi *= scale;
    Mphi *= scale;
    r.vectors.col(j) = phi;
    K.multiply(phi, Kphi);
    r.rayleigh[j] = phi.dot(Kphi) / phi.dot(Mphi);
    const double residual = (Kphi - r.values[j] * Mphi).norm();
    r.residuals[j] = residual / Kphi.norm();
    r.backward_errors[j] = residual / ((norm_K + std::abs(r.values[j]) * norm_M) * phi.norm());
  }
}

EigenResult subspace_iteration(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver,
                               const EigenOptions& options) {
  const int n = K.n, p = options.count;
  int q = options.subspace > 0 ? options.subspace : std::max(2 * p, p + 8);
  q = std::min(std::max(q, p), n);
  analyze_and_factor(shifted(K, M, options.shift), solver);

  // Random start vectors (seeded): they contain every mode, unlike unit
  // vectors, so no wanted eigenvalue can be missed by a start orthogonal to it.
  std::mt19937 gen(options.seed);
  Eigen::MatrixXd X(n, q);
  for (int j = 0; j < q; ++j) X.col(j) = random_vector(n, gen);

  EigenResult r;
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::infinity());
  Eigen::VectorXd column;
  Eigen::MatrixXd Xbar(n, q);
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    Xbar = multiply(M, X);
    for (int j = 0; j < q; ++j) {
      column = Xbar.col(j);
      solver.solve(column);
      Xbar.col(j) = column;
    }
    r.operator_applications += q;
    const Eigen::MatrixXd KX = multiply(K, Xbar), MX = multiply(M, Xbar);
    Eigen::MatrixXd Kr = Xbar.transpose() * KX, Mr = Xbar.transpose() * MX;
    Kr = 0.5 * (Kr + Kr.transpose()).eval();
    Mr = 0.5 * (Mr + Mr.transpose()).eval();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ritz(Kr, Mr);
    if (ritz.info() != Eigen::Success) throw SolverError("lowest_eigenpairs: the Ritz problem failed");
    X = Xbar * ritz.eigenvectors();  // M-orthonormal: Q^T Mr Q = I
    const Eigen::VectorXd values = ritz.eigenvalues().head(p);
    // Relative to the distance from the shift: an eigenvalue at zero (a
    // rigid mode) converges too.
    const double change =
        ((values - previous).array().abs() / (values.array() - options.shift).abs()).maxCoeff();
    previous = values;
    if (change < options.tolerance) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, options.max_iterations);
  r.values = previous;
  r.vectors = X.leftCols(p);
  return r;
}

#if BBFEM_HAVE_SPECTRA
/// Spectra's operator y = (K - sigma M)^{-1} x, solved through the
/// LinearSolver seam. Spectra calls set_shift once per solver object; the
/// factor is kept for a retry with the same shift.
class ShiftInvertOperator {
 public:
  using Scalar = double;
  ShiftInvertOperator(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver)
      : K_(K), M_(M), solver_(solver) {}
  Eigen::Index rows() const { return K_.n; }
  Eigen::Index cols() const { return K_.n; }
  void set_shift(double sigma) {
    if (factored_ && sigma == sigma_) return;
    analyze_and_factor(shifted(K_, M_, sigma), solver_);
    factored_ = true;
    sigma_ = sigma;
  }
  void perform_op(const double* x_in, double* y_out) const {
    work_ = Eigen::Map<const Eigen::VectorXd>(x_in, K_.n);
    solver_.solve(work_);
    Eigen::Map<Eigen::VectorXd>(y_out, K_.n) = work_;
    ++applications_;
  }
  long applications() const { return applications_; }

 private:
  const CscMatrix& K_;
  const CscMatrix& M_;
  LinearSolver& solver_;
  bool factored_ = false;
  double sigma_ = 0;
  mutable Eigen::VectorXd work_;
  mutable long applications_ = 0;
};

/// Spectra's B product, y = M x. Serial: Spectra calls it for every M
/// inner product of its reorthogonalization, many times per solve, and
/// the OpenMP product of multiply_transposed made the whole eigensolve
/// 4x slower on a loaded 2-core machine (P2 cantilever of 6,480 DOFs, 27
/// solves: 3.3 s against 0.8 s serial).
class MassOperator {
 public:
  using Scalar = double;
  explicit MassOperator(const CscMatrix& M) : M_(M) {}
  Eigen::Index rows() const { return M_.n; }
  Eigen::Index cols() const { return M_.n; }
  void perform_op(const double* x_in, double* y_out) const {
    x_ = Eigen::Map<const Eigen::VectorXd>(x_in, M_.n);
    M_.multiply(x_, y_);
    Eigen::Map<Eigen::VectorXd>(y_out, M_.n) = y_;
  }

 private:
  const CscMatrix& M_;
  mutable Eigen::VectorXd x_, y_;
};

EigenResult lanczos(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver, const EigenOptions& options) {
  const int n = K.n, p = options.count;
  int ncv = options.subspace > 0 ? options.subspace : std::max(2 * p + 1, p + 20);
  ncv = std::min(std::max(ncv, p + 1), n);
  ShiftInvertOperator op(K, M, solver);
  MassOperator mass(M);
  std::mt19937 gen(options.seed);
  const Eigen::VectorXd start = random_vector(n, gen);
  EigenResult r;
  for (;;) {
    Spectra::SymGEigsShiftSolver<ShiftInvertOperator, MassOperator, Spectra::GEigsMode::ShiftInvert> eigs(
        op, mass, p, ncv, options.shift);
    eigs.init(start.data());
    // The largest |nu| = 1 / |lambda - sigma| are the eigenvalues nearest
    // the shift, returned with lambda ascending.
    const Eigen::Index found = eigs.compute(Spectra::SortRule::LargestMagn, options.max_iterations,
                                            options.tolerance, Spectra::SortRule::SmallestAlge);
    r.iterations += static_cast<int>(eigs.num_iterations());
    if (eigs.info() == Spectra::CompInfo::Successful && found >= p) {
      r.values = eigs.eigenvalues();
      r.vectors = eigs.eigenvectors();
      r.converged = true;
      break;
    }
    if (ncv == n)
      throw SolverError("lowest_eigenpairs: Lanczos found " + std::to_string(found) + " of " + std::to_string(p) +
                        " eigenpairs in " + std::to_string(options.max_iterations) + " restarts");
    ncv = std::min(2 * ncv, n);
  }
  r.operator_applications = op.applications();
  return r;
}
#endif

}  // namespace

EigenResult lowest_eigenpairs(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver,
                              const EigenOptions& options) {
  const int n = K.n;
  if (M.n != n) throw InputError("lowest_eigenpairs: K and M differ in size");
  const bool lanczos_method = options.method == EigenMethod::lanczos;
  const int max_count = lanczos_method ? n - 1 : n;
  if (options.count < 1 || options.count > max_count)
    throw InputError("lowest_eigenpairs: count must be in [1, " + std::to_string(max_count) + "]");
  if (!(options.tolerance > 0) || options.max_iterations < 1)
    throw InputError("lowest_eigenpairs: tolerance must be > 0 and max_iterations >= 1");
  if (!std::isfinite(options.shift)) throw InputError("lowest_eigenpairs: the shift must be finite");
  EigenResult r;
  if (lanczos_method) {
#if BBFEM_HAVE_SPECTRA
    r = lanczos(K, M, solver, options);
#else
    throw InputError(
        "lowest_eigenpairs: the Lanczos method needs Spectra (Debian package libspectra-dev), "
        "which this build of bbfem was configured without");
#endif
  } else {
    r = subspace_iteration(K, M, solver, options);
  }
  finish(K, M, r);
  return r;
}

}  // namespace bbfem
