#include <bbfem/bb/bernstein.hpp>
#include <bbfem/util/error.hpp>

#include <algorithm>
#include <cassert>
#include <map>
#include <mutex>
#include <stdexcept>

namespace bbfem {

double factorial(int n) {
  double r = 1;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0;
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

int degree_of(const MultiIndex& I) { return I[0] + I[1] + I[2] + I[3]; }

namespace {
constexpr int kMaxDegree = 8;

std::vector<MultiIndex> make_indices(int p) {
  std::vector<MultiIndex> out;
  for (int i = p; i >= 0; --i)
    for (int j = p - i; j >= 0; --j)
      for (int k = p - i - j; k >= 0; --k) out.push_back({i, j, k, p - i - j - k});
  auto support = [](const MultiIndex& I) {
    return (I[0] > 0) + (I[1] > 0) + (I[2] > 0) + (I[3] > 0);
  };
  std::stable_sort(out.begin(), out.end(), [&](const MultiIndex& a, const MultiIndex& b) {
    return support(a) < support(b);
  });
  return out;
}

struct Tables {
  std::vector<MultiIndex> indices;
  std::map<MultiIndex, int> position;
  std::vector<Eigen::Matrix4d> grad;  // n*n, row-major (i, j)
  Eigen::MatrixXd mass;
};

const Tables& tables(int p) {
  if (p < 0 || p > kMaxDegree) throw InputError("Bernstein degree out of range");
  static Tables cache[kMaxDegree + 1];
  static std::once_flag once[kMaxDegree + 1];
  std::call_once(once[p], [p] {
    Tables& t = cache[p];
    t.indices = make_indices(p);
    for (std::size_t i = 0; i < t.indices.size(); ++i)
      t.position[t.indices[i]] = static_cast<int>(i);
    const int n = static_cast<int>(t.indices.size());
    t.mass.resize(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) t.mass(i, j) = product_integral(t.indices[i], t.indices[j], 1.0);
    t.grad.assign(static_cast<std::size_t>(n) * n, Eigen::Matrix4d::Zero());
    if (p == 0) return;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Eigen::Matrix4d& S = t.grad[static_cast<std::size_t>(i) * n + j];
        for (int c = 0; c < 4; ++c)
          for (int d = 0; d < 4; ++d) {
            MultiIndex I = t.indices[i], J = t.indices[j];
            --I[c];
            --J[d];
            if (I[c] < 0 || J[d] < 0) continue;
            S(c, d) = double(p) * p * product_integral(I, J, 1.0);
          }
      }
  });
  return cache[p];
}
}  // namespace

const std::vector<MultiIndex>& multi_indices(int p) { return tables(p).indices; }

int index_of(const MultiIndex& I) {
  for (int c = 0; c < 4; ++c)
    if (I[c] < 0) return -1;
  const auto& pos = tables(degree_of(I)).position;
  return pos.at(I);
}

double integral(int p, double volume) { return volume * factorial(p) * 6.0 / factorial(p + 3); }

double product_coefficient(const MultiIndex& I, const MultiIndex& J) {
  const int p = degree_of(I), q = degree_of(J);
  double c = 1;
  for (int k = 0; k < 4; ++k) c *= binomial(I[k] + J[k], I[k]);
  return c / binomial(p + q, p);
}

double product_integral(const MultiIndex& I, const MultiIndex& J, double volume) {
  return product_coefficient(I, J) * integral(degree_of(I) + degree_of(J), volume);
}

double evaluate(const MultiIndex& I, const Eigen::Vector4d& lambda) {
  const int p = degree_of(I);
  double v = factorial(p);
  for (int c = 0; c < 4; ++c) {
    v /= factorial(I[c]);
    for (int e = 0; e < I[c]; ++e) v *= lambda[c];
  }
  return v;
}

double evaluate(int p, const Eigen::VectorXd& coefficients, const Eigen::Vector4d& lambda) {
  const auto& idx = multi_indices(p);
  assert(coefficients.size() == static_cast<Eigen::Index>(idx.size()));
  double s = 0;
  for (std::size_t i = 0; i < idx.size(); ++i) s += coefficients[i] * evaluate(idx[i], lambda);
  return s;
}

Eigen::VectorXd derivative(const MultiIndex& I, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                           int a) {
  const int p = degree_of(I);
  if (p == 0) return Eigen::VectorXd::Zero(1);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(multi_indices(p - 1).size());
  for (int c = 0; c < 4; ++c) {
    MultiIndex J = I;
    if (--J[c] < 0) continue;
    out[index_of(J)] += p * grad_lambda(c, a);
  }
  return out;
}

Eigen::Vector3d domain_point(const MultiIndex& I, const Eigen::Matrix<double, 3, 4>& corners) {
  const int p = degree_of(I);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int c = 0; c < 4; ++c) x += corners.col(c) * (double(I[c]) / p);
  return x;
}

const std::vector<Eigen::Matrix4d>& gradient_product_table(int p) { return tables(p).grad; }

const Eigen::MatrixXd& mass_table(int p) { return tables(p).mass; }

}  // namespace bbfem
