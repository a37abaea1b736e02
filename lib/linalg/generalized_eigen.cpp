#include <bbfem/linalg/generalized_eigen.hpp>

#include <bbfem/util/error.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace bbfem {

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

}  // namespace

EigenResult lowest_eigenpairs(const CscMatrix& K, const CscMatrix& M, LinearSolver& solver,
                              const EigenOptions& options) {
  const int n = K.n;
  if (M.n != n) throw InputError("lowest_eigenpairs: K and M differ in size");
  if (options.count < 1 || options.count > n)
    throw InputError("lowest_eigenpairs: count must be in [1, " + std::to_string(n) + "]");
  if (!(options.tolerance > 0) || options.max_iterations < 1)
    throw InputError("lowest_eigenpairs: tolerance must be > 0 and max_iterations >= 1");
  const int p = options.count;
  int q = options.subspace > 0 ? options.subspace : std::max(2 * p, p + 8);
  q = std::min(std::max(q, p), n);

  MatrixProperties properties;
  properties.symmetric = true;
  solver.analyze(K, properties);
  solver.factor(K);

  // Random start vectors (seeded): they contain every mode, unlike unit
  // vectors, so no wanted eigenvalue can be missed by a start orthogonal to it.
  std::mt19937 gen(options.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd X(n, q);
  for (int j = 0; j < q; ++j)
    for (int i = 0; i < n; ++i) X(i, j) = uniform(gen);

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
    const Eigen::MatrixXd KX = multiply(K, Xbar), MX = multiply(M, Xbar);
    Eigen::MatrixXd Kr = Xbar.transpose() * KX, Mr = Xbar.transpose() * MX;
    Kr = 0.5 * (Kr + Kr.transpose()).eval();
    Mr = 0.5 * (Mr + Mr.transpose()).eval();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ritz(Kr, Mr);
    if (ritz.info() != Eigen::Success) throw SolverError("lowest_eigenpairs: the Ritz problem failed");
    X = Xbar * ritz.eigenvectors();  // M-orthonormal: Q^T Mr Q = I
    const Eigen::VectorXd values = ritz.eigenvalues().head(p);
    const double change = ((values - previous).array().abs() / values.array().abs()).maxCoeff();
    previous = values;
    if (change < options.tolerance) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, options.max_iterations);
  r.values = previous;
  r.vectors = X.leftCols(p);
  r.rayleigh.resize(p);
  r.residuals.resize(p);
  Eigen::VectorXd phi, Kphi, Mphi;
  for (int j = 0; j < p; ++j) {
    phi = r.vectors.col(j);
    K.multiply(phi, Kphi);
    M.multiply(phi, Mphi);
    r.rayleigh[j] = phi.dot(Kphi) / phi.dot(Mphi);
    r.residuals[j] = (Kphi - r.values[j] * Mphi).norm() / Kphi.norm();
  }
  return r;
}

}  // namespace bbfem
