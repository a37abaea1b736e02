// Test-only helpers: an independent tetrahedral quadrature rule and
// independent tet geometry (nothing here calls into bbfem), plus a generator
// of random well-shaped tetrahedra.
//
// Quadrature: Stroud's conical product rule (A. H. Stroud, "Approximate
// Calculation of Multiple Integrals", Prentice-Hall 1971, sec. 2.7 / rule
// Tn: n^3-1), built here from tensor Gauss–Legendre rules through the Duffy
// collapse of the unit cube onto the reference tet
//   xi   = u,
//   eta  = v (1 - u),
//   zeta = w (1 - u)(1 - v),        dxi deta dzeta = (1-u)^2 (1-v) du dv dw,
// with (u, v, w) in [0, 1]^3. A polynomial of total degree d in (xi, eta,
// zeta) becomes, after multiplication by the Jacobian, of degree <= d + 2 in
// u, d + 1 in v and d in w, so n Gauss–Legendre points per direction (exact
// to degree 2n - 1) integrate total degree d <= 2n - 3 exactly. The default
// n = 8 is exact to degree 13; the tests need at most 6.
//
// Gauss–Legendre nodes: roots of P_n by Newton's method on the three-term
// recurrence (n+1) P_{n+1} = (2n+1) x P_n - n P_{n-1}, initial guesses
// cos(pi (i - 1/4) / (n + 1/2)); weights 2 / ((1 - x^2) P_n'(x)^2)
// (Abramowitz & Stegun 25.4.29; Press et al., Numerical Recipes, 4.6).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace bbfem_test {

/// Gauss–Legendre rule on [0, 1]: (nodes, weights), weights summing to 1.
inline std::pair<std::vector<double>, std::vector<double>> gauss_legendre_01(int n) {
  std::vector<double> x(n), w(n);
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;  // P_0, P_1
      for (int k = 1; k < n; ++k) {
        const double p2 = ((2.0 * k + 1) * z * p1 - k * p0) / (k + 1);
        p0 = p1;
        p1 = p2;
      }
      // p1 = P_n(z), p0 = P_{n-1}(z); P_n' = n (z P_n - P_{n-1}) / (z^2 - 1).
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    {
      double p0 = 1, p1 = z;
      for (int k = 1; k < n; ++k) {
        const double p2 = ((2.0 * k + 1) * z * p1 - k * p0) / (k + 1);
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
    }
    const double wi = 2.0 / ((1 - z * z) * dp * dp);
    x[i] = 0.5 * (1 - z);  // map [-1, 1] -> [0, 1]
    w[i] = 0.5 * wi;
  }
  return {x, w};
}

/// One point of a rule on the reference tet {xi, eta, zeta >= 0, sum <= 1}:
/// barycentric coordinates (1 - xi - eta - zeta, xi, eta, zeta) and weight.
/// Weights sum to 1/6 (the reference volume).
struct QuadPoint {
  Eigen::Vector4d lambda;
  double weight;
};

inline std::vector<QuadPoint> reference_tet_rule(int n = 8) {
  const auto [x, w] = gauss_legendre_01(n);
  std::vector<QuadPoint> out;
  out.reserve(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double u = x[i], v = x[j], s = x[k];
        const double xi = u, eta = v * (1 - u), zeta = s * (1 - u) * (1 - v);
        QuadPoint q;
        q.lambda << 1 - xi - eta - zeta, xi, eta, zeta;
        q.weight = w[i] * w[j] * w[k] * (1 - u) * (1 - u) * (1 - v);
        out.push_back(q);
      }
  return out;
}

using Corners = Eigen::Matrix<double, 3, 4>;

/// Signed volume det(x1 - x0, x2 - x0, x3 - x0) / 6, computed here directly.
inline double tet_volume(const Corners& x) {
  Eigen::Matrix3d J;
  J << x.col(1) - x.col(0), x.col(2) - x.col(0), x.col(3) - x.col(0);
  return J.determinant() / 6.0;
}

/// Barycentric coordinates as volume ratios, lambda_c(p) = V(x with corner c
/// replaced by p) / V(x): every determinant is of edge differences, so this
/// stays accurate for small tets far from the origin.
inline Eigen::Vector4d barycentric(const Corners& x, const Eigen::Vector3d& p) {
  const double V = tet_volume(x);
  Eigen::Vector4d l;
  for (int c = 0; c < 4; ++c) {
    Corners y = x;
    y.col(c) = p;
    l[c] = tet_volume(y) / V;
  }
  return l;
}

/// Barycentric gradients (row c = grad lambda_c) from face normals:
/// grad lambda_c = n_c / (6 V), n_c the cross product of two edges of the
/// face opposite corner c, oriented towards corner c. Independent of bbfem.
inline Eigen::Matrix<double, 4, 3> barycentric_gradients(const Corners& x) {
  const double six_v = 6.0 * tet_volume(x);
  const Eigen::Vector3d x0 = x.col(0), x1 = x.col(1), x2 = x.col(2), x3 = x.col(3);
  Eigen::Matrix<double, 4, 3> G;
  G.row(0) = -((x2 - x1).cross(x3 - x1)) / six_v;
  G.row(1) = ((x2 - x0).cross(x3 - x0)) / six_v;
  G.row(2) = ((x3 - x0).cross(x1 - x0)) / six_v;
  G.row(3) = ((x1 - x0).cross(x2 - x0)) / six_v;
  return G;
}

/// Physical quadrature point: position and weight (weights sum to |V|).
struct PhysicalPoint {
  Eigen::Vector3d x;
  double weight;
};

inline std::vector<PhysicalPoint> physical_rule(const Corners& corners, int n = 8) {
  const double scale = 6.0 * std::abs(tet_volume(corners));
  std::vector<PhysicalPoint> out;
  for (const QuadPoint& q : reference_tet_rule(n))
    out.push_back({corners * q.lambda, q.weight * scale});
  return out;
}

/// Random positively oriented tet with corners spread over a box of random
/// size and position; rejects flat or badly shaped ones: the ratio
/// V / (longest edge)^3 must be at least a quarter of the regular tet's
/// 1/(6 sqrt 2), and the shortest edge at least a fifth of the longest.
inline Corners random_tet(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> log_scale(-1.0, 1.0);
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const double scale = std::pow(10.0, log_scale(rng));
    Eigen::Vector3d offset(unit(rng), unit(rng), unit(rng));
    offset *= 5.0;
    Corners x;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) x(r, c) = unit(rng);
    x *= scale;
    x.colwise() += offset;
    double lmax = 0, lmin = 1e300;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        const double l = (x.col(a) - x.col(b)).norm();
        lmax = std::max(lmax, l);
        lmin = std::min(lmin, l);
      }
    double v = tet_volume(x);
    if (v < 0) {
      x.col(2).swap(x.col(3));
      v = -v;
    }
    const double regular = 1.0 / (6.0 * std::sqrt(2.0));
    if (v / (lmax * lmax * lmax) < 0.25 * regular) continue;
    if (lmin < 0.2 * lmax) continue;
    return x;
  }
  throw std::runtime_error("random_tet: no acceptable tet found");
}

/// Random point strictly inside the tet, as barycentric coordinates
/// (uniform on the simplex: normalized exponential variates).
inline Eigen::Vector4d random_barycentric(std::mt19937& rng) {
  std::exponential_distribution<double> e(1.0);
  Eigen::Vector4d l(e(rng), e(rng), e(rng), e(rng));
  return l / l.sum();
}

}  // namespace bbfem_test
