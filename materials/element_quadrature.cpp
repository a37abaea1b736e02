// Tetrahedral quadrature rules and Bernstein gradients; see
// element_quadrature.hpp.
//
// Sources of the rules (barycentric points, weights relative to the volume):
// - degree 1: the centroid, weight 1.
// - degree 2: P. C. Hammer, O. J. Marlowe, A. H. Stroud, "Numerical
//   integration over simplexes and cones", MTAC 10 (1956): the 4 points
//   (a, b, b, b) and permutations, a = (5 + 3 sqrt 5) / 20, b = (5 - sqrt 5)
//   / 20, weights 1/4.
// - degree 5: 14 points, positive weights: the orbits (a, a, a, 1 - 3a) for
//   two values of a and (c, c, 1/2 - c, 1/2 - c); P. Keast, "Moderate-degree
//   tetrahedral quadrature formulas", CMAME 55 (1986), and N. Walkington,
//   "Quadrature on simplices of arbitrary dimension" (CMU 2000).
// The tests (test_neo_hookean) integrate every monomial of the barycentric
// coordinates up to the rule's degree against the exact
// int lambda^alpha dV = V 3! alpha! / (|alpha| + 3)!.
#include <bbfem/materials/element_quadrature.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace bbfem {

namespace {

/// The 4 permutations of (a, a, a, 1 - 3a).
void add_orbit4(TetRule& r, double a, double w) {
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d p = Eigen::Vector4d::Constant(a);
    p[k] = 1 - 3 * a;
    r.points.push_back(p);
    r.weights.push_back(w);
  }
}

/// The 6 permutations of (c, c, 1/2 - c, 1/2 - c).
void add_orbit6(TetRule& r, double c, double w) {
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      Eigen::Vector4d p = Eigen::Vector4d::Constant(0.5 - c);
      p[i] = p[j] = c;
      r.points.push_back(p);
      r.weights.push_back(w);
    }
}

TetRule make_rule(int degree) {
  TetRule r;
  r.degree = degree;
  if (degree <= 1) {
    r.points.push_back(Eigen::Vector4d::Constant(0.25));
    r.weights.push_back(1.0);
  } else if (degree == 2) {
    add_orbit4(r, (5 - std::sqrt(5.0)) / 20, 0.25);
  } else {
    add_orbit4(r, 0.0927352503108912264, 0.0734930431163619495);
    add_orbit4(r, 0.3108859192633006098, 0.1126879257180158508);
    add_orbit6(r, 0.0455037041256496494, 0.0425460207770814664);
  }
  return r;
}

}  // namespace

const TetRule& tet_rule(int degree) {
  if (degree < 0 || degree > 5) throw std::invalid_argument("tet_rule: degree " + std::to_string(degree) + " is not in 0..5");
  static const TetRule rules[] = {make_rule(0), make_rule(1), make_rule(2), make_rule(5), make_rule(5), make_rule(5)};
  return rules[degree];
}

template <int N>
Eigen::Matrix<double, N, 3> bernstein_gradients(const Eigen::Matrix<double, 4, 3>& G, const Eigen::Vector4d& b) {
  static_assert(N == 4 || N == 10, "P1 (4 nodes) or P2 (10 nodes)");
  Eigen::Matrix<double, N, 3> out;
  if constexpr (N == 4) {
    out = G;
  } else {
    // d(lambda_c^2) = 2 lambda_c grad lambda_c; d(2 lambda_i lambda_j) =
    // 2 (lambda_i grad lambda_j + lambda_j grad lambda_i).
    for (int c = 0; c < 4; ++c) out.row(c) = 2 * b[c] * G.row(c);
    constexpr int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    for (int k = 0; k < 6; ++k) {
      const int i = edges[k][0], j = edges[k][1];
      out.row(4 + k) = 2 * (b[i] * G.row(j) + b[j] * G.row(i));
    }
  }
  return out;
}

template <int N>
std::vector<QuadraturePoint<N>> element_quadrature(const TetRule& rule, const Eigen::Matrix<double, 4, 3>& grad_lambda,
                                                   double volume) {
  std::vector<QuadraturePoint<N>> out(rule.points.size());
  for (std::size_t q = 0; q < out.size(); ++q) {
    out[q].weight = rule.weights[q] * volume;
    out[q].grad_B = bernstein_gradients<N>(grad_lambda, rule.points[q]);
  }
  return out;
}

template Eigen::Matrix<double, 4, 3> bernstein_gradients<4>(const Eigen::Matrix<double, 4, 3>&, const Eigen::Vector4d&);
template Eigen::Matrix<double, 10, 3> bernstein_gradients<10>(const Eigen::Matrix<double, 4, 3>&, const Eigen::Vector4d&);
template std::vector<QuadraturePoint<4>> element_quadrature<4>(const TetRule&, const Eigen::Matrix<double, 4, 3>&, double);
template std::vector<QuadraturePoint<10>> element_quadrature<10>(const TetRule&, const Eigen::Matrix<double, 4, 3>&,
                                                                 double);

}  // namespace bbfem
