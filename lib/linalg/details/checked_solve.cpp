#include <bbfem/linalg/details/checked_solve.hpp>

#include <algorithm>
#include <limits>

namespace bbfem {

double forward_error_bound(const LinearSolverStats& stats) {
  if (!(stats.condition_estimate > 0)) return 0;
  return stats.condition_estimate * std::max(stats.max_backward_error, std::numeric_limits<double>::epsilon());
}

namespace details {

void CheckedSolve::analyze(const CscMatrix& A, Storage storage) {
  storage_ = storage;
  A_.n = A.n;
  A_.col_start = A.col_start;
  A_.row_index = A.row_index;
  A_.values.clear();
  estimated_rcond_ = 0;
}

bool CheckedSolve::factored(const CscMatrix& A, double cheap_rcond) {
  // Row and column sums of |A| as the solver sees it.
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(A.n), columns = Eigen::VectorXd::Zero(A.n);
  for (int c = 0; c < A.n; ++c)
    for (int p = A.col_start[c]; p < A.col_start[c + 1]; ++p) {
      const int r = A.row_index[p];
      const double a = std::abs(A.values[p]);
      if (storage_ == Storage::upper) {
        if (r > c) continue;
        if (r < c) {  // the mirrored entry (c, r)
          rows[c] += a;
          columns[r] += a;
        }
      }
      rows[r] += a;
      columns[c] += a;
    }
  inf_norm_ = A.n ? rows.maxCoeff() : 0;
  one_norm_ = A.n ? columns.maxCoeff() : 0;
  if (options_.check_solves) A_.values = A.values;
  solves_since_factor_ = 0;
  refine_all_ = false;
  const bool estimate = estimated_rcond_ == 0 || cheap_rcond < 0.5 * estimated_rcond_;
  if (estimate) estimated_rcond_ = estimated_rcond_ == 0 ? cheap_rcond : std::min(estimated_rcond_, cheap_rcond);
  return estimate;
}

void CheckedSolve::record_condition(double kappa, LinearSolverStats& stats) const {
  ++stats.condition_estimates;
  if (!(kappa <= stats.condition_estimate)) stats.condition_estimate = kappa;
}

double CheckedSolve::backward_error(const Eigen::VectorXd& b, const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
  if (storage_ == Storage::full) {
    A_.multiply(x, r);
  } else {
    // The symmetric matrix whose upper triangle is stored: each stored
    // entry (i, j), i <= j, acts as (i, j) and (j, i).
    r.setZero(A_.n);
    for (int c = 0; c < A_.n; ++c) {
      double sum = 0;
      for (int p = A_.col_start[c]; p < A_.col_start[c + 1]; ++p) {
        const int i = A_.row_index[p];
        if (i > c) break;  // sorted rows: the rest is the lower triangle
        const double a = A_.values[p];
        sum += a * x[i];
        if (i < c) r[i] += a * x[c];
      }
      r[c] += sum;
    }
  }
  r = b - r;
  const double scale = inf_norm_ * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>();
  const double rn = r.lpNorm<Eigen::Infinity>();
  return scale > 0 ? rn / scale : rn;
}

}  // namespace details
}  // namespace bbfem
