// Stresses, strains and reaction forces (lib/fem/stress, lib/fem/reactions,
// Material::stress_strain) against closed forms: a uniform stretch (patch
// test: Hooke's sigma, its von Mises value and the principal strains at
// every element and every node, P1 and P2, linear and corotational), a
// rigidly rotated stretched body (R sigma R^T), a static cantilever whose
// reactions balance its load, a hanging bar held by its weight, and a
// suddenly loaded bar whose support force grows as rho g A c t (the 1-D
// wave solution) and equals the rate of change of the momentum.
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/reactions.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/fem/stress.hpp>
#include <bbfem/integrators/make_integrator.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace bbfem {
namespace {

constexpr double kYoung = 2e6, kPoisson = 0.3, kDensity = 1000;

Model make(TetMesh mesh, int degree, MaterialSpec::Model kind, const std::vector<FixedSpec>& fixed = {},
           double poisson = kPoisson) {
  MaterialSpec mat;
  mat.model = kind;
  mat.young = kYoung;
  mat.poisson = poisson;
  mat.density = kDensity;
  return make_model(std::move(mesh), degree, mat, fixed);
}

/// BB coefficients (all DOFs) of the displacement of the affine map
/// x = G X: the map's values at the control points' rest positions (the
/// identity's control points are its domain points, and an affine map of
/// them is again exact).
Eigen::VectorXd affine_displacement(const Model& m, const Eigen::Matrix3d& G) {
  Eigen::VectorXd u(3 * m.space.num_control_points());
  for (int n = 0; n < m.space.num_control_points(); ++n)
    u.segment<3>(3 * n) = (G - Eigen::Matrix3d::Identity()) * m.space.rest_positions[n];
  return u;
}

double max_error(const std::vector<Eigen::Matrix3d>& values, const Eigen::Matrix3d& expected) {
  double e = 0;
  for (const Eigen::Matrix3d& v : values) e = std::max(e, (v - expected).norm());
  return e / expected.norm();
}

/// A symmetric strain with known principal values: Q diag(p) Q^T.
struct Stretch {
  Eigen::Vector3d principal{3e-3, 1e-3, -2e-3};
  Eigen::Matrix3d Q = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d eps() const { return Q * principal.asDiagonal() * Q.transpose(); }
};

/// Hooke's law from the principal strains (in the principal frame) and the
/// von Mises value from the principal stresses, written out independently
/// of the code under test.
void closed_form(const Stretch& s, Eigen::Matrix3d& sigma, double& vm) {
  const double mu = kYoung / (2 * (1 + kPoisson));
  const double lambda = kYoung * kPoisson / ((1 + kPoisson) * (1 - 2 * kPoisson));
  const double tr = s.principal.sum();
  Eigen::Vector3d sp;
  for (int i = 0; i < 3; ++i) sp[i] = lambda * tr + 2 * mu * s.principal[i];
  sigma = s.Q * sp.asDiagonal() * s.Q.transpose();
  vm = std::sqrt(0.5 * ((sp[0] - sp[1]) * (sp[0] - sp[1]) + (sp[1] - sp[2]) * (sp[1] - sp[2]) +
                        (sp[2] - sp[0]) * (sp[2] - sp[0])));
}

class UniformStretch : public ::testing::TestWithParam<std::tuple<int, MaterialSpec::Model>> {};

TEST_P(UniformStretch, GivesHookesStressVonMisesAndPrincipalStrainsEverywhere) {
  const auto [degree, kind] = GetParam();
  const Model model = make(testing::macneal_harder_cube(), degree, kind);
  MechanicalSystem system(model, {}, Eigen::VectorXd::Zero(model.num_free()));
  const Stretch s;
  // F = I + eps is symmetric positive definite: its rotation is I, so the
  // corotational strain is eps exactly, as the linear one.
  const StressField field = stress_field(system, affine_displacement(model, Eigen::Matrix3d::Identity() + s.eps()));
  Eigen::Matrix3d sigma;
  double vm;
  closed_form(s, sigma, vm);
  EXPECT_LT(max_error(field.element_stress, sigma), 1e-12);
  EXPECT_LT(max_error(field.node_stress, sigma), 1e-12);
  EXPECT_LT(max_error(field.element_strain, s.eps()), 1e-12);
  EXPECT_LT(max_error(field.node_strain, s.eps()), 1e-12);
  ASSERT_EQ(static_cast<int>(field.node_stress.size()), model.space.num_control_points());
  ASSERT_EQ(static_cast<int>(field.element_stress.size()), model.mesh.num_tets());
  for (const auto* list : {&field.element_stress, &field.node_stress})
    for (const Eigen::Matrix3d& t : *list) ASSERT_NEAR(von_mises(t), vm, 1e-12 * vm);
  for (const auto* list : {&field.element_strain, &field.node_strain})
    for (const Eigen::Matrix3d& t : *list) ASSERT_LT((principal_values(t) - s.principal).norm(), 1e-12 * s.principal.norm());
  // The VTU arrays: 9, 1 and 3 components per cell and per point.
  VtuFields vtu;
  add_stress_arrays(field, vtu);
  ASSERT_EQ(vtu.cell_arrays.size(), 3u);
  ASSERT_EQ(vtu.point_arrays.size(), 3u);
  const int counts[3] = {9, 1, 3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(vtu.cell_arrays[k].components, counts[k]);
    EXPECT_EQ(vtu.cell_arrays[k].values.size(), counts[k] * field.element_stress.size());
    EXPECT_EQ(vtu.point_arrays[k].values.size(), counts[k] * field.node_stress.size());
  }
  EXPECT_EQ(vtu.cell_arrays[0].values[1], field.element_stress[0](0, 1));  // row-major
}

INSTANTIATE_TEST_SUITE_P(Materials, UniformStretch,
                         ::testing::Combine(::testing::Values(1, 2),
                                            ::testing::Values(MaterialSpec::Model::linear,
                                                              MaterialSpec::Model::corotational)));

TEST(Stress, RotatedStretchedBodyGivesRotatedStressForTheCorotationalMaterial) {
  for (int degree : {1, 2}) {
    const Model model = make(testing::macneal_harder_cube(), degree, MaterialSpec::Model::corotational);
    MechanicalSystem system(model, {}, Eigen::VectorXd::Zero(model.num_free()));
    const Stretch s;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(2.0, Eigen::Vector3d(-1, 0.5, 2).normalized()).toRotationMatrix();
    const StressField field =
        stress_field(system, affine_displacement(model, R * (Eigen::Matrix3d::Identity() + s.eps())));
    Eigen::Matrix3d sigma;
    double vm;
    closed_form(s, sigma, vm);
    const Eigen::Matrix3d rotated = R * sigma * R.transpose();
    // R^T F - I cancels the rotation: its round-off, eps |F| ~ 1e-16, is
    // relative to a strain of 3e-3 (measured up to 1.5e-12).
    EXPECT_LT(max_error(field.element_stress, rotated), 1e-11) << "P" << degree;
    EXPECT_LT(max_error(field.node_stress, rotated), 1e-11) << "P" << degree;
    EXPECT_LT(max_error(field.node_strain, R * s.eps() * R.transpose()), 1e-11) << "P" << degree;
    for (const Eigen::Matrix3d& t : field.node_stress) ASSERT_NEAR(von_mises(t), vm, 1e-11 * vm);
  }
}

TEST(Stress, NodeValuesAreTheElementsValuesAtTheNodeNotTheirCentroids) {
  // A quadratic displacement u = (c x^2, 0, 0) (exact in P2) has the strain
  // eps_xx = 2 c x, linear in x: the node average at a vertex is 2 c x_v,
  // not the mean of the centroid values of the elements around it.
  const Model model = make(testing::macneal_harder_cube(), 2, MaterialSpec::Model::linear);
  MechanicalSystem system(model, {}, Eigen::VectorXd::Zero(model.num_free()));
  const double c = 1e-3;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * model.space.num_control_points());
  const int nv = model.mesh.num_vertices();
  for (int v = 0; v < nv; ++v) u[3 * v] = c * model.mesh.vertices[v].x() * model.mesh.vertices[v].x();
  for (std::size_t k = 0; k < model.space.edges.size(); ++k) {
    // BB edge coefficient 2 f(mid) - (f_a + f_b)/2 of f = c x^2: c x_a x_b.
    const auto& e = model.space.edges[k];
    u[3 * (nv + k)] = c * model.mesh.vertices[e[0]].x() * model.mesh.vertices[e[1]].x();
  }
  const StressField field = stress_field(system, u);
  for (int n = 0; n < model.space.num_control_points(); ++n)
    ASSERT_NEAR(field.node_strain[n](0, 0), 2 * c * model.space.rest_positions[n].x(), 1e-14) << n;
}

TEST(Stress, CantileverTopFibreFollowsTheFlexureFormula) {
  // A P2 cantilever (L = 1, b = h = 0.1, clamped at x = 0) under a tip force
  // P: away from the clamp and the loaded end (Saint-Venant), sigma_xx on
  // the top fibre is M c / I = P (L - x) (h / 2) / (b h^3 / 12) (the
  // flexure formula, Gere & Timoshenko, Mechanics of Materials).
  const double L = 1, b = 0.1, h = 0.1, P = 10;
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}}};
  const Model model = make(box_mesh(Vec3(L, b, h), {20, 2, 2}, Vec3::Zero(), BoxSplit::mirrored), 2,
                           MaterialSpec::Model::linear, fixed);
  LoadSpec tip;
  tip.box = {Eigen::Vector3d(L - 1e-9, -1, -1), Eigen::Vector3d(L + 1e-9, 1, 1)};
  tip.total_force = Eigen::Vector3d(0, 0, -P);
  const Eigen::VectorXd f = restrict_to_free(model, traction_load(model, boundary_faces(model.mesh), tip, 0));
  auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
  const Eigen::VectorXd u = expand_from_free(model, solve_linear_static(model, f, *solver).u);
  MechanicalSystem system(model, {}, f);
  const StressField field = stress_field(system, u);
  const double I = b * h * h * h / 12;
  int checked = 0;
  double worst = 0;
  for (int n = 0; n < model.space.num_control_points(); ++n) {
    const Vec3& X = model.space.rest_positions[n];
    if (std::abs(X.z() - h) > 1e-9 || std::abs(X.y() - b / 2) > 1e-9 || X.x() < 0.2 || X.x() > 0.8) continue;
    const double expected = P * (L - X.x()) * (h / 2) / I;
    worst = std::max(worst, std::abs(field.node_stress[n](0, 0) - expected) / expected);
    ++checked;
  }
  EXPECT_GE(checked, 20);
  // Saint-Venant's flexure solution has exactly this sigma_xx for any nu;
  // what is left is the clamp's disturbance decaying along the beam and
  // the discretisation (measured 0.05 % here; stress_study measures
  // 0.22 % on 40 x 4 x 4 cells, a difference not investigated).
  EXPECT_LT(worst, 0.005);
  std::printf("flexure formula: worst %.3f %% over %d top-fibre nodes\n", 100 * worst, checked);
}

// --- reactions ---------------------------------------------------------

Eigen::Vector3d total_load(const Eigen::VectorXd& f_full) {
  return f_full.reshaped(3, f_full.size() / 3).rowwise().sum();
}

TEST(Reactions, StaticCantileverReactionsBalanceItsLoad) {
  // Clamped at x = 0, tip traction and gravity; linear (one solve) and
  // corotational (Newton to a tight tolerance), P1 and P2.
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}}};
  LoadSpec tip;
  tip.box = {Eigen::Vector3d(1 - 1e-9, -1, -1), Eigen::Vector3d(1 + 1e-9, 1, 1)};
  tip.total_force = Eigen::Vector3d(0, 3, -10);
  for (int degree : {1, 2})
    for (auto kind : {MaterialSpec::Model::linear, MaterialSpec::Model::corotational}) {
      const Model model = make(box_mesh(Vec3(1, 0.1, 0.1), {10, 2, 2}), degree, kind, fixed);
      const Eigen::VectorXd f_full =
          traction_load(model, boundary_faces(model.mesh), tip, 0) + gravity_load(model, Eigen::Vector3d(0, 0, -9.81));
      const Eigen::VectorXd f = restrict_to_free(model, f_full);
      MechanicalSystem system(model, {}, f);
      auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
      StaticOptions options;
      options.newton.tol = 1e-13;
      const StaticResult r = kind == MaterialSpec::Model::linear ? solve_linear_static(model, f, *solver)
                                                                 : solve_static(system, *solver, options);
      const ReactionForces reactions(system, fixed);
      const auto R = reactions.forces(expand_from_free(model, r.u), {}, {}, f_full);
      ASSERT_EQ(R.size(), 1u);
      const Eigen::Vector3d load = total_load(f_full);
      EXPECT_LT((R[0] + load).norm(), 1e-10 * load.norm()) << "P" << degree << " " << static_cast<int>(kind)
                                                           << ": R = " << R[0].transpose();
    }
}

TEST(Reactions, HangingBarIsHeldByItsWeight) {
  // A bar of 0.1 x 0.1 x 1 m hanging from its top face z = 1 under gravity:
  // the support pulls up with rho g V (the sign convention: the force on
  // the body).
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1, -1, 1 - 1e-9), Eigen::Vector3d(1, 1, 1 + 1e-9)}}};
  const double g = 9.81, V = 0.1 * 0.1 * 1.0;
  for (int degree : {1, 2}) {
    const Model model = make(box_mesh(Vec3(0.1, 0.1, 1), {2, 2, 10}), degree, MaterialSpec::Model::linear, fixed);
    const Eigen::VectorXd f_full = gravity_load(model, Eigen::Vector3d(0, 0, -g));
    const Eigen::VectorXd f = restrict_to_free(model, f_full);
    MechanicalSystem system(model, {}, f);
    auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
    const StaticResult r = solve_linear_static(model, f, *solver);
    const auto R = ReactionForces(system, fixed).forces(expand_from_free(model, r.u), {}, {}, f_full);
    const double weight = kDensity * g * V;
    EXPECT_NEAR(R[0].z(), weight, 1e-10 * weight) << "P" << degree;
    EXPECT_LT(R[0].head<2>().norm(), 1e-10 * weight) << "P" << degree;
  }
}

TEST(Reactions, APointInTwoClampsCountsInTheFirst) {
  // fixed[0]: the face x = 0; fixed[1]: the slab 0 <= x <= 0.1, which holds
  // that face too. The face's DOFs report to entry 0, the rest of the slab
  // to entry 1, and the two together still balance the load.
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}},
                                        {{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(0.1 + 1e-9, 1, 1)}}};
  const Model model = make(box_mesh(Vec3(1, 0.1, 0.1), {10, 2, 2}), 2, MaterialSpec::Model::linear, fixed);
  const Eigen::VectorXd f_full = gravity_load(model, Eigen::Vector3d(0, 0, -9.81));
  const Eigen::VectorXd f = restrict_to_free(model, f_full);
  MechanicalSystem system(model, {}, f);
  auto solver = make_linear_solver(LinearSolverKind::automatic, model.num_free(), true);
  const StaticResult r = solve_linear_static(model, f, *solver);
  const ReactionForces reactions(system, fixed);
  int first = 0, second = 0;
  for (int n = 0; n < model.space.num_control_points(); ++n) {
    const double x = model.space.rest_positions[n].x();
    const int entry = reactions.entry_of_dof()[3 * n];
    if (x < 1e-9) EXPECT_EQ(entry, 0) << n;
    else if (x <= 0.1 + 1e-9) EXPECT_EQ(entry, 1) << n;
    else EXPECT_EQ(entry, -1) << n;
    first += entry == 0;
    second += entry == 1;
  }
  EXPECT_GT(first, 0);
  EXPECT_GT(second, 0);
  const auto R = reactions.forces(expand_from_free(model, r.u), {}, {}, f_full);
  ASSERT_EQ(R.size(), 2u);
  const Eigen::Vector3d load = total_load(f_full);
  EXPECT_LT((R[0] + R[1] + load).norm(), 1e-10 * load.norm());
  // Only the slab's weight beyond the face is held by entry 1... and the
  // face gets the rest: both carry part of it.
  EXPECT_GT(R[0].z(), 0);
  EXPECT_GT(R[1].z(), 0);
}

TEST(Reactions, FreeAccelerationSatisfiesTheEquationsOfMotion) {
  // At a random state, with Rayleigh damping: M a + D v + f(u) - f_ext = 0
  // over the free DOFs (the system's own residual) for the acceleration
  // free_acceleration gives, linear (assembled K) and corotational
  // (element loop), P1 and P2.
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}}};
  for (int degree : {1, 2})
    for (auto kind : {MaterialSpec::Model::linear, MaterialSpec::Model::corotational}) {
      const Model model = make(box_mesh(Vec3(1, 0.1, 0.1), {6, 1, 1}), degree, kind, fixed);
      const Eigen::VectorXd f_full = gravity_load(model, Eigen::Vector3d(0, 0, -9.81));
      MechanicalOptions options;
      options.damping_mass = 0.7;
      options.damping_stiffness = 1e-3;
      MechanicalSystem system(model, options, restrict_to_free(model, f_full));
      const Eigen::VectorXd u = 0.01 * bbfem_test::random_vector(model.num_free(), 3);
      const Eigen::VectorXd v = bbfem_test::random_vector(model.num_free(), 4);
      const Eigen::VectorXd u_full = expand_from_free(model, u), v_full = expand_from_free(model, v);
      Eigen::VectorXd a_full = Eigen::VectorXd::Zero(u_full.size());
      ReactionForces(system, fixed).free_acceleration(u_full, v_full, a_full, f_full);
      Eigen::VectorXd r, f;
      system.residual(u, v, restrict_to_free(model, a_full), r);
      system.internal_force(u, f);
      EXPECT_LT(r.norm(), 1e-10 * f.norm()) << "P" << degree << " " << static_cast<int>(kind);
    }
}

TEST(Reactions, SuddenlyLoadedBarFollowsTheWaveSolutionAndTheMomentum) {
  // A bar 0 <= x <= L (nu = 0: the 1-D bar is an exact 3-D solution),
  // clamped at x = 0, at rest when an axial body force g is switched on at
  // t = 0. The 1-D wave solution (the relief wave from the clamp): the
  // stress at the clamp grows as rho g c t until the wave has gone to the
  // free end and back, so the support force is
  //   R_x(t) = -rho g A c t  for 0 <= t <= 2 L / c,  c = sqrt(E / rho),
  // twice the static -W at t = 2 L / c (the dynamic overshoot of a
  // suddenly applied load). And by Newton's second law for the whole body
  // R + W = dP/dt, with P from the integrated trajectory.
  const double L = 1, A = 0.1 * 0.1, g = 9.81;
  const std::vector<FixedSpec> fixed = {{{Eigen::Vector3d(-1e-9, -1, -1), Eigen::Vector3d(1e-9, 1, 1)}}};
  const Model model = make(box_mesh(Vec3(L, 0.1, 0.1), {20, 1, 1}), 2, MaterialSpec::Model::linear, fixed, 0.0);
  const Eigen::VectorXd f_full = gravity_load(model, Eigen::Vector3d(g, 0, 0));
  MechanicalSystem system(model, {}, restrict_to_free(model, f_full));
  IdaOptions ida;
  ida.rtol = 1e-7;
  ida.atol = 1e-12;
  auto integrator = make_integrator(ida, system);
  ReactionForces reactions(system, fixed);
  const double c = std::sqrt(kYoung / kDensity), T = L / c;
  State s{0.0, Eigen::VectorXd::Zero(model.num_free()), Eigen::VectorXd::Zero(model.num_free())};
  const double dt = 1e-3 * T;
  for (double fraction : {0.5, 1.0, 1.5}) {
    const double t = fraction * T;
    integrator->step_to(s, t - dt);
    const Eigen::Vector3d p0 = system.momentum(s.u, s.v).linear;
    integrator->step_to(s, t);
    const Eigen::VectorXd u = expand_from_free(model, s.u), v = expand_from_free(model, s.v);
    Eigen::VectorXd a = Eigen::VectorXd::Zero(u.size());
    reactions.free_acceleration(u, v, a, f_full);
    const Eigen::Vector3d R = reactions.forces(u, v, a, f_full)[0];
    integrator->step_to(s, t + dt);
    const Eigen::Vector3d p1 = system.momentum(s.u, s.v).linear;
    const double exact = -kDensity * g * A * c * t, weight = kDensity * g * A * L;
    // The P2 mesh of 20 cells smooths the wave's kink: measured within
    // 0.02 % of the wave solution at these times.
    EXPECT_NEAR(R.x(), exact, 0.01 * std::abs(exact)) << "t = " << fraction << " L/c";
    // dP/dt by a central difference over +-1e-3 L/c: O(dt^2) and the
    // integrator's error. All three components: the Kuhn split has no
    // mirror symmetry and couples the axial wave into a little bending
    // (measured |R_y, R_z| up to 3e-4 W), which the momentum carries too.
    const Eigen::Vector3d dPdt = (p1 - p0) / (2 * dt);
    EXPECT_LT((R + Eigen::Vector3d(weight, 0, 0) - dPdt).norm(), 1e-4 * weight) << "t = " << fraction << " L/c";
    std::printf("t = %.1f L/c: R = (%.6g, %.3g, %.3g), wave solution %.6g (%.3g %%), R_x + W = %.6g, dP/dt = %.6g\n",
                fraction, R.x(), R.y(), R.z(), exact, 100 * (R.x() - exact) / exact, R.x() + weight, dPdt.x());
  }
}

}  // namespace
}  // namespace bbfem
