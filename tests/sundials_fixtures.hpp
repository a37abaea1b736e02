// Fixtures of the SUNDIALS adapter tests (test_sundials.cpp,
// test_condensed_solver.cpp): small corotational P2 bars, deformed or
// falling under gravity, and central differences.
#pragma once

#include "model_fixtures.hpp"
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>

namespace bbfem::testing {

FixedSpec wall() {
  FixedSpec f;
  f.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  return f;
}

MaterialSpec material(MaterialSpec::Model model, double young) {
  MaterialSpec m;
  m.model = model;
  m.young = young;
  m.poisson = 0.3;
  m.density = 1000;
  return m;
}

MechanicalOptions corotational_exact(double damping_mass = 0, double damping_stiffness = 0) {
  MechanicalOptions o;
  o.tangent = bbfem::CorotationTangent::exact;
  o.damping_mass = damping_mass;
  o.damping_stiffness = damping_stiffness;
  return o;
}

Eigen::VectorXd gravity(const Model& m) { return restrict_to_free(m, gravity_load(m, Vec3(0, 0, -9.81))); }

/// A P2 bar 1 x 0.3 x 0.3 (3 x 1 x 1 cells) clamped at x = 0, bent through
/// 0.8 rad about y and twisted, plus random noise: every element rotated far
/// from rest but none inverted.
struct DeformedBar {
  Model model = make_model(box_mesh(Vec3(1, 0.3, 0.3), {3, 1, 1}), 2,
                           material(MaterialSpec::Model::corotational, 1e6), {wall()});
  Eigen::VectorXd u, v;
  DeformedBar() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> noise(-0.02, 0.02);
    Eigen::VectorXd u_full(3 * model.space.num_control_points()), v_full(u_full.size());
    for (int k = 0; k < model.space.num_control_points(); ++k) {
      const Vec3& X = model.space.rest_positions[k];
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.8 * X.x(), Vec3::UnitY()) *
                                 Eigen::AngleAxisd(0.5 * X.x(), Vec3::UnitX())).toRotationMatrix();
      u_full.segment<3>(3 * k) = R * X - X + Vec3(noise(rng), noise(rng), noise(rng));
      v_full.segment<3>(3 * k) = Vec3(noise(rng), noise(rng), noise(rng)) * 50;
    }
    u = restrict_to_free(model, u_full);
    v = restrict_to_free(model, v_full);
  }
};

/// max over columns of ||A_j - B_j||_inf / ||B_j||_inf.
double worst_column_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double worst = 0;
  for (int j = 0; j < B.cols(); ++j) {
    const double scale = B.col(j).lpNorm<Eigen::Infinity>();
    worst = std::max(worst, (A.col(j) - B.col(j)).lpNorm<Eigen::Infinity>() / (scale > 0 ? scale : 1.0));
  }
  return worst;
}

/// Central differences of g around x, column by column, with step h * max(1, |x_j|).
template <typename G>
Eigen::MatrixXd central_differences(G&& g, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd g0 = g(x);
  Eigen::MatrixXd D(g0.size(), x.size());
  for (int j = 0; j < x.size(); ++j) {
    const double step = h * std::max(1.0, std::abs(x[j]));
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    D.col(j) = (g(xp) - g(xm)) / (2 * step);
  }
  return D;
}

/// d(D(u) v)/du by central differences: the one term the Newton matrices
/// leave out (of order beta |v|, from corotated stiffness damping).
Eigen::MatrixXd damping_derivative(MechanicalSystem& system, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
  return central_differences(
      [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd Dv;
        system.damping_force(x, v, Dv);
        return Dv;
      },
      u, 1e-6);
}

/// The bar of test_implicit_euler: 1 x 0.2 x 0.2, P2, 4 x 1 x 1 cells,
/// clamped at x = 0, E = 1e6 (static sag about 0.4 L: large rotations),
/// optionally with mass and corotated stiffness damping.
struct FallingBar {
  explicit FallingBar(double damping_mass = 0, double damping_stiffness = 0)
      : system(model, corotational_exact(damping_mass, damping_stiffness), gravity(model)) {}
  Model model = make_model(box_mesh(Vec3(1, 0.2, 0.2), {4, 1, 1}), 2,
                           material(MaterialSpec::Model::corotational, 1e6), {wall()});
  MechanicalSystem system;
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_free());
  /// kinetic + elastic - f_ext . u + dissipated: constant along the exact motion.
  double balance(const Eigen::VectorXd& u, const Eigen::VectorXd& v, double dissipated) {
    return system.kinetic_energy(v) + system.elastic_energy(u) - system.external_force().dot(u) + dissipated;
  }
};

}  // namespace bbfem::testing
