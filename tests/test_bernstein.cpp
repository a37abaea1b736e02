// Tests of the Bernstein–Bézier algebra (lib/bernstein.hpp) against
// independent computations: direct monomial formulas, finite differences and
// a tetrahedral quadrature rule (tests/quadrature.hpp) on random tets.
#include <bbfem/bb/bernstein.hpp>

#include "quadrature.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace {

using bbfem::MultiIndex;
using bbfem_test::Corners;

constexpr double kTol = 1e-12;
constexpr int kRandomTets = 8;
constexpr int kRandomPoints = 20;

int support(const MultiIndex& I) {
  return (I[0] > 0) + (I[1] > 0) + (I[2] > 0) + (I[3] > 0);
}

double fact(int n) {
  double r = 1;
  for (int i = 2; i <= n; ++i) r *= i;
  return r;
}

// B_I(lambda) from the definition, independent of bbfem::evaluate.
double bernstein_direct(const MultiIndex& I, const Eigen::Vector4d& l) {
  const int p = I[0] + I[1] + I[2] + I[3];
  double v = fact(p);
  for (int c = 0; c < 4; ++c) v *= std::pow(l[c], I[c]) / fact(I[c]);
  return v;
}

// Analytic gradient in x of B_I(lambda(x)) by the chain rule:
// dB/dx_a = sum_c dB/dlambda_c * G(c, a).
Eigen::Vector3d bernstein_gradient_direct(const MultiIndex& I, const Eigen::Vector4d& l,
                                          const Eigen::Matrix<double, 4, 3>& G) {
  const int p = I[0] + I[1] + I[2] + I[3];
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int c = 0; c < 4; ++c) {
    if (I[c] == 0) continue;
    double d = fact(p) / fact(I[c]) * I[c] * std::pow(l[c], I[c] - 1);
    for (int e = 0; e < 4; ++e)
      if (e != c) d *= std::pow(l[e], I[e]) / fact(I[e]);
    g += d * G.row(c).transpose();
  }
  return g;
}

MultiIndex add(const MultiIndex& I, const MultiIndex& J) {
  return {I[0] + J[0], I[1] + J[1], I[2] + J[2], I[3] + J[3]};
}

// ---------------------------------------------------------------------------
// The quadrature rule itself: exact for monomials over the reference tet,
// int xi^a eta^b zeta^c = a! b! c! / (a + b + c + 3)!, up to total degree 8.
TEST(Quadrature, ExactForMonomialsOnReferenceTet) {
  const auto rule = bbfem_test::reference_tet_rule();
  for (int a = 0; a <= 8; ++a)
    for (int b = 0; a + b <= 8; ++b)
      for (int c = 0; a + b + c <= 8; ++c) {
        double q = 0;
        for (const auto& p : rule)
          q += p.weight * std::pow(p.lambda[1], a) * std::pow(p.lambda[2], b) *
               std::pow(p.lambda[3], c);
        const double exact = fact(a) * fact(b) * fact(c) / fact(a + b + c + 3);
        EXPECT_NEAR(q, exact, 1e-14 * exact) << a << " " << b << " " << c;
      }
}

TEST(Quadrature, PhysicalWeightsSumToVolume) {
  std::mt19937 rng(11);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    double s = 0;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& p : bbfem_test::physical_rule(x)) {
      s += p.weight;
      m += p.weight * p.x;
    }
    const double V = bbfem_test::tet_volume(x);
    EXPECT_NEAR(s, V, kTol * V);
    const Eigen::Vector3d centroid = x.rowwise().mean();
    EXPECT_LE((m / s - centroid).norm(), kTol * (centroid.norm() + x.norm()));
  }
}

// The independent barycentric helpers: lambda(x_c) = e_c, lambda(x) sums to
// 1 and reproduces x, and the gradients are those of lambda(x).
TEST(Quadrature, BarycentricHelpers) {
  std::mt19937 rng(12);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const Eigen::Matrix<double, 4, 3> G = bbfem_test::barycentric_gradients(x);
    for (int c = 0; c < 4; ++c)
      EXPECT_LE((bbfem_test::barycentric(x, x.col(c)) - Eigen::Vector4d::Unit(c)).norm(), kTol);
    for (int c = 0; c < 4; ++c)
      for (int d = 1; d < 4; ++d)
        EXPECT_NEAR(G.row(c).dot(x.col(d) - x.col(0)), (c == d) - (c == 0), kTol);
    for (int k = 0; k < kRandomPoints; ++k) {
      const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
      const Eigen::Vector4d m = bbfem_test::barycentric(x, x * l);
      EXPECT_LE((m - l).norm(), kTol);
      EXPECT_NEAR(m.sum(), 1.0, kTol);
    }
  }
}

// ---------------------------------------------------------------------------
TEST(Bernstein, FactorialAndBinomial) {
  EXPECT_EQ(bbfem::factorial(0), 1);
  EXPECT_EQ(bbfem::factorial(1), 1);
  EXPECT_EQ(bbfem::factorial(5), 120);
  EXPECT_EQ(bbfem::factorial(9), 362880);
  EXPECT_EQ(bbfem::binomial(6, 0), 1);
  EXPECT_EQ(bbfem::binomial(6, 2), 15);
  EXPECT_EQ(bbfem::binomial(6, 3), 20);
  EXPECT_EQ(bbfem::binomial(6, 6), 1);
  EXPECT_EQ(bbfem::binomial(12, 5), 792);
  EXPECT_EQ(bbfem::binomial(4, 5), 0);
  EXPECT_EQ(bbfem::binomial(4, -1), 0);
}

// 1. multi_indices: sizes, degrees, the documented order, index_of.
TEST(Bernstein, MultiIndicesSizesAndDegrees) {
  for (int p = 0; p <= 4; ++p) {
    const auto& idx = bbfem::multi_indices(p);
    ASSERT_EQ(static_cast<int>(idx.size()), (p + 1) * (p + 2) * (p + 3) / 6) << "p=" << p;
    std::set<MultiIndex> unique(idx.begin(), idx.end());
    EXPECT_EQ(unique.size(), idx.size()) << "duplicate multi-index, p=" << p;
    for (const MultiIndex& I : idx) {
      for (int c = 0; c < 4; ++c) EXPECT_GE(I[c], 0);
      EXPECT_EQ(I[0] + I[1] + I[2] + I[3], p);
      EXPECT_EQ(bbfem::degree_of(I), p);
    }
  }
}

TEST(Bernstein, MultiIndicesOrderP2) {
  const std::vector<MultiIndex> expected = {{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2, 0},
                                            {0, 0, 0, 2}, {1, 1, 0, 0}, {1, 0, 1, 0},
                                            {1, 0, 0, 1}, {0, 1, 1, 0}, {0, 1, 0, 1},
                                            {0, 0, 1, 1}};
  const auto& idx = bbfem::multi_indices(2);
  ASSERT_EQ(idx.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(idx[i], expected[i]) << "i=" << i;
}

TEST(Bernstein, MultiIndicesOrderRule) {
  // Documented order: by support size, then lexicographically descending.
  for (int p = 1; p <= 4; ++p) {
    const auto& idx = bbfem::multi_indices(p);
    for (std::size_t i = 1; i < idx.size(); ++i) {
      const int s0 = support(idx[i - 1]), s1 = support(idx[i]);
      EXPECT_LE(s0, s1) << "p=" << p << " i=" << i;
      if (s0 == s1) {
        EXPECT_GT(idx[i - 1], idx[i]) << "p=" << p << " i=" << i;
      }
    }
    // Vertices first, in corner order.
    for (int c = 0; c < 4; ++c) {
      MultiIndex v{0, 0, 0, 0};
      v[c] = p;
      EXPECT_EQ(idx[c], v);
    }
  }
}

TEST(Bernstein, IndexOfInvertsMultiIndices) {
  for (int p = 0; p <= 4; ++p) {
    const auto& idx = bbfem::multi_indices(p);
    for (std::size_t i = 0; i < idx.size(); ++i)
      EXPECT_EQ(bbfem::index_of(idx[i]), static_cast<int>(i)) << "p=" << p;
  }
  EXPECT_EQ(bbfem::index_of({-1, 2, 0, 0}), -1);
  EXPECT_EQ(bbfem::index_of({1, 0, 0, -1}), -1);
}

// evaluate() against the definition; the coefficient form against the sum.
TEST(Bernstein, EvaluateMatchesDefinition) {
  std::mt19937 rng(2);
  for (int p = 0; p <= 4; ++p) {
    const auto& idx = bbfem::multi_indices(p);
    std::uniform_real_distribution<double> coef(-1, 1);
    for (int k = 0; k < kRandomPoints; ++k) {
      const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
      Eigen::VectorXd c(idx.size());
      double sum = 0, scale = 0;
      for (std::size_t i = 0; i < idx.size(); ++i) {
        const double b = bernstein_direct(idx[i], l);
        EXPECT_NEAR(bbfem::evaluate(idx[i], l), b, kTol * std::max(b, 1e-3));
        c[i] = coef(rng);
        sum += c[i] * b;
        scale += std::abs(c[i] * b);
      }
      EXPECT_NEAR(bbfem::evaluate(p, c, l), sum, kTol * scale);
    }
  }
  // Values at the corners: B_I(e_c) = 1 iff I = p e_c.
  for (int p = 1; p <= 3; ++p)
    for (const MultiIndex& I : bbfem::multi_indices(p))
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector4d e = Eigen::Vector4d::Zero();
        e[c] = 1;
        EXPECT_EQ(bbfem::evaluate(I, e), I[c] == p ? 1.0 : 0.0);
      }
}

// 2. Partition of unity.
TEST(Bernstein, PartitionOfUnity) {
  std::mt19937 rng(3);
  for (int p = 1; p <= 3; ++p)
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
      double s = 0;
      for (const MultiIndex& I : bbfem::multi_indices(p)) {
        const double b = bbfem::evaluate(I, l);
        EXPECT_GE(b, 0);
        s += b;
      }
      EXPECT_NEAR(s, 1.0, kTol) << "p=" << p;
    }
}

// 3. integral(p, V) against quadrature of B_I(lambda(x)) on random tets.
TEST(Bernstein, IntegralMatchesQuadrature) {
  std::mt19937 rng(4);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const double V = bbfem_test::tet_volume(x);
    const auto rule = bbfem_test::physical_rule(x);
    for (int p = 0; p <= 4; ++p) {
      const double expected = bbfem::integral(p, V);
      EXPECT_GT(expected, 0);
      for (const MultiIndex& I : bbfem::multi_indices(p)) {
        double q = 0;
        for (const auto& pt : rule)
          q += pt.weight * bbfem::evaluate(I, bbfem_test::barycentric(x, pt.x));
        EXPECT_NEAR(expected, q, kTol * q) << "p=" << p << " tet " << t;
      }
    }
    // The closed forms quoted in DESIGN.md.
    EXPECT_NEAR(bbfem::integral(2, V), V / 10, kTol * V);
    EXPECT_NEAR(bbfem::integral(4, V), V / 35, kTol * V);
  }
}

// 4a. Product rule B_I^p B_J^q = c(I, J) B_{I+J}^{p+q}, pointwise.
TEST(Bernstein, ProductCoefficientPointwise) {
  std::mt19937 rng(5);
  for (int p = 1; p <= 3; ++p)
    for (int q = 1; q <= 3; ++q)
      for (int k = 0; k < kRandomPoints; ++k) {
        const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
        for (const MultiIndex& I : bbfem::multi_indices(p))
          for (const MultiIndex& J : bbfem::multi_indices(q)) {
            const double lhs = bernstein_direct(I, l) * bernstein_direct(J, l);
            const double rhs =
                bbfem::product_coefficient(I, J) * bernstein_direct(add(I, J), l);
            EXPECT_NEAR(lhs, rhs, kTol * std::max(std::abs(lhs), 1e-3))
                << "p=" << p << " q=" << q;
          }
      }
}

// 4b. product_integral and mass_table against quadrature.
TEST(Bernstein, ProductIntegralMatchesQuadrature) {
  std::mt19937 rng(6);
  for (int t = 0; t < 4; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const double V = bbfem_test::tet_volume(x);
    const auto rule = bbfem_test::physical_rule(x);
    std::vector<Eigen::Vector4d> lambdas;
    for (const auto& pt : rule) lambdas.push_back(bbfem_test::barycentric(x, pt.x));
    for (int p = 1; p <= 3; ++p)
      for (int q = 1; q <= 3; ++q)
        for (const MultiIndex& I : bbfem::multi_indices(p))
          for (const MultiIndex& J : bbfem::multi_indices(q)) {
            double s = 0;
            for (std::size_t k = 0; k < rule.size(); ++k)
              s += rule[k].weight * bbfem::evaluate(I, lambdas[k]) * bbfem::evaluate(J, lambdas[k]);
            EXPECT_NEAR(bbfem::product_integral(I, J, V), s, kTol * s)
                << "p=" << p << " q=" << q << " tet " << t;
          }
    for (int p = 0; p <= 3; ++p) {
      const auto& idx = bbfem::multi_indices(p);
      const Eigen::MatrixXd& M = bbfem::mass_table(p);
      ASSERT_EQ(M.rows(), static_cast<Eigen::Index>(idx.size()));
      ASSERT_EQ(M.cols(), static_cast<Eigen::Index>(idx.size()));
      for (std::size_t i = 0; i < idx.size(); ++i)
        for (std::size_t j = 0; j < idx.size(); ++j) {
          double s = 0;
          for (std::size_t k = 0; k < rule.size(); ++k)
            s += rule[k].weight * bbfem::evaluate(idx[i], lambdas[k]) *
                 bbfem::evaluate(idx[j], lambdas[k]);
          EXPECT_NEAR(M(i, j) * V, s, kTol * s) << "p=" << p;
        }
    }
  }
}

// 5. derivative() against the chain rule and central finite differences.
TEST(Bernstein, DerivativeMatchesChainRuleAndFiniteDifferences) {
  std::mt19937 rng(7);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const Eigen::Matrix<double, 4, 3> G = bbfem_test::barycentric_gradients(x);
    double L = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) L = std::max(L, (x.col(a) - x.col(b)).norm());
    const double h = 1e-5 * L;
    for (int p = 1; p <= 3; ++p) {
      const double scale = p * G.cwiseAbs().maxCoeff();
      for (const MultiIndex& I : bbfem::multi_indices(p))
        for (int a = 0; a < 3; ++a) {
          const Eigen::VectorXd d = bbfem::derivative(I, G, a);
          ASSERT_EQ(d.size(), static_cast<Eigen::Index>(bbfem::multi_indices(p - 1).size()));
          for (int k = 0; k < 5; ++k) {
            const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
            const double value = bbfem::evaluate(p - 1, d, l);
            const double exact = bernstein_gradient_direct(I, l, G)[a];
            EXPECT_NEAR(value, exact, kTol * scale) << "p=" << p << " a=" << a;
            // Central difference in x (error h^2/6 f''' for these cubics).
            const Eigen::Vector3d xp = x * l;
            Eigen::Vector3d dx = Eigen::Vector3d::Zero();
            dx[a] = h;
            const double fd = (bernstein_direct(I, bbfem_test::barycentric(x, xp + dx)) -
                               bernstein_direct(I, bbfem_test::barycentric(x, xp - dx))) /
                              (2 * h);
            EXPECT_NEAR(value, fd, 1e-7 * scale) << "p=" << p << " a=" << a;
          }
        }
    }
  }
}

// 6. gradient_product_table: int dB_i/dx_a dB_j/dx_b = V (G^T S G)_ab.
TEST(Bernstein, GradientProductTableMatchesQuadrature) {
  std::mt19937 rng(8);
  for (int t = 0; t < 4; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const double V = bbfem_test::tet_volume(x);
    const Eigen::Matrix<double, 4, 3> G = bbfem_test::barycentric_gradients(x);
    const auto rule = bbfem_test::physical_rule(x);
    for (int p = 1; p <= 3; ++p) {
      const auto& idx = bbfem::multi_indices(p);
      const int n = static_cast<int>(idx.size());
      const auto& table = bbfem::gradient_product_table(p);
      ASSERT_EQ(static_cast<int>(table.size()), n * n);
      // Gradients of every basis function at every quadrature point.
      std::vector<std::vector<Eigen::Vector3d>> grads(rule.size());
      for (std::size_t k = 0; k < rule.size(); ++k) {
        const Eigen::Vector4d l = bbfem_test::barycentric(x, rule[k].x);
        for (const MultiIndex& I : idx) grads[k].push_back(bernstein_gradient_direct(I, l, G));
      }
      const double scale = V * p * p * G.cwiseAbs2().maxCoeff();
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
          for (std::size_t k = 0; k < rule.size(); ++k)
            Q += rule[k].weight * grads[k][i] * grads[k][j].transpose();
          const Eigen::Matrix3d H = V * G.transpose() * table[i * n + j] * G;
          EXPECT_LE((H - Q).cwiseAbs().maxCoeff(), kTol * scale)
              << "p=" << p << " i=" << i << " j=" << j << "\nH=\n" << H << "\nQ=\n" << Q;
        }
    }
  }
}

// 7. domain_point: linear precision of the identity map.
TEST(Bernstein, DomainPointsReproduceLinearFunctions) {
  std::mt19937 rng(9);
  for (int t = 0; t < kRandomTets; ++t) {
    const Corners x = bbfem_test::random_tet(rng);
    const double scale = x.cwiseAbs().maxCoeff();
    for (int p = 1; p <= 3; ++p) {
      const auto& idx = bbfem::multi_indices(p);
      for (const MultiIndex& I : idx) {
        Eigen::Vector3d expected = Eigen::Vector3d::Zero();
        for (int c = 0; c < 4; ++c) expected += (double(I[c]) / p) * x.col(c);
        EXPECT_LE((bbfem::domain_point(I, x) - expected).norm(), kTol * scale);
      }
      for (int k = 0; k < kRandomPoints; ++k) {
        const Eigen::Vector4d l = bbfem_test::random_barycentric(rng);
        Eigen::Vector3d y = Eigen::Vector3d::Zero();
        for (const MultiIndex& I : idx) y += bbfem::domain_point(I, x) * bbfem::evaluate(I, l);
        EXPECT_LE((y - x * l).norm(), kTol * scale) << "p=" << p;
      }
    }
    // p = 2: corner control points at the corners, edge ones at midpoints.
    const auto& idx2 = bbfem::multi_indices(2);
    const int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    for (int c = 0; c < 4; ++c)
      EXPECT_LE((bbfem::domain_point(idx2[c], x) - x.col(c)).norm(), kTol * scale);
    for (int e = 0; e < 6; ++e) {
      const Eigen::Vector3d mid = 0.5 * (x.col(edges[e][0]) + x.col(edges[e][1]));
      EXPECT_LE((bbfem::domain_point(idx2[4 + e], x) - mid).norm(), kTol * scale);
    }
  }
}

}  // namespace
