// The long needle of the README ("Accuracy of the linear solves"): a steel
// bar 10 x 0.01 x 0.01 m, P2, clamped at x = 0, pulled by an axial force F
// on its end face. By symmetry its tip moves only along x, by about
// F L / (E A) (slightly less: the clamp restrains the Poisson contraction).
// On the Kuhn-split 20 x 1 x 1 box the linear solve returns a lateral tip
// displacement of half the axial one, with a condition number of 8e13.
// These tests pin down the cause: it is the discrete model, not round-off.
// - Round-off: an independent solver (CHOLMOD against KLU) and refinement
//   with the residual in long double (the solution of the stored K and f to
//   far more digits than double) move the lateral displacement by less
//   than 1e-3 of itself, and so does the assembly's round-off (u_y - u_z,
//   zero in the discrete model).
// - The discrete model: the mirrored split, symmetric under y -> -y and
//   z -> -z, gives a lateral displacement at round-off level, 1e-6 of the
//   axial one, while the Kuhn split of the same cells gives 0.36 of it.
// - The mechanism: with symmetry-plane supports instead of the clamp (the
//   exact solution is then the uniform uniaxial state, which P2 holds) the
//   Kuhn mesh is exact; so it is the clamp's restraint of the Poisson
//   contraction, resolved on a mesh without mirror symmetry, that tilts the
//   root, and the bending compliance (4 L^2 / a^2 = 4e6 times the axial
//   one) carries the tilt to the tip.
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace bbfem {
namespace {

constexpr double kLength = 10, kSide = 0.01, kYoung = 2e11, kPoisson = 0.3, kForce = 1e4;

enum class Support { clamp, symmetry_planes };

struct Needle {
  Needle(const std::array<int, 3>& cells, BoxSplit split, Support support = Support::clamp)
      : model(make(cells, split, support)) {
    LoadSpec load;
    load.box = {Vec3(kLength - 1e-9, -1, -1), Vec3(kLength + 1e-9, 1, 1)};
    load.total_force = Vec3(kForce, 0, 0);
    f = restrict_to_free(model, traction_load(model, boundary_faces(model.mesh), load, 0));
    assemble_stiffness(model, K);
  }

  static Model make(const std::array<int, 3>& cells, BoxSplit split, Support support) {
    MaterialSpec steel;
    steel.young = kYoung;
    steel.poisson = kPoisson;
    std::vector<FixedSpec> fixed(1);
    fixed[0].box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
    if (support == Support::symmetry_planes) {
      // u_x = 0 on x = 0, u_y = 0 on y = 0, u_z = 0 on z = 0: the uniform
      // uniaxial state satisfies them exactly.
      fixed[0].components = {true, false, false};
      fixed.resize(3);
      fixed[1].box = {Vec3(-1, -1e-9, -1), Vec3(kLength + 1, 1e-9, 1)};
      fixed[1].components = {false, true, false};
      fixed[2].box = {Vec3(-1, -1, -1e-9), Vec3(kLength + 1, 1, 1e-9)};
      fixed[2].components = {false, false, true};
    }
    return make_model(box_mesh(Vec3(kLength, kSide, kSide), cells, Vec3::Zero(), split), 2, steel, fixed);
  }

  /// The displacement at the centre of the end face (on the bar's axis).
  Vec3 tip(const Eigen::VectorXd& u) const {
    const auto at = locate_point(model.mesh, Vec3(kLength, kSide / 2, kSide / 2));
    EXPECT_TRUE(at.has_value());
    return evaluate_field(model, *at, expand_from_free(model, u));
  }

  Eigen::VectorXd solve(LinearSolver& solver) const {
    MatrixProperties symmetric;
    symmetric.symmetric = true;
    solver.analyze(K, symmetric);
    solver.factor(K);
    Eigen::VectorXd u = f;
    solver.solve(u);
    return u;
  }

  /// u refined with the residual f - K u accumulated in long double (64-bit
  /// mantissa) and the corrections solved by `solver` (factored on K): the
  /// solution of the stored K and f to beyond double's round-off.
  Eigen::VectorXd refined_in_long_double(LinearSolver& solver, const Eigen::VectorXd& u0) const {
    using Long = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
    Long u = u0.cast<long double>();
    for (int step = 0; step < 5; ++step) {
      Long r = f.cast<long double>();
      for (int c = 0; c < K.n; ++c)
        for (int p = K.col_start[c]; p < K.col_start[c + 1]; ++p)
          r[K.row_index[p]] -= static_cast<long double>(K.values[p]) * u[c];
      Eigen::VectorXd d = r.cast<double>();
      solver.solve(d);
      u += d.cast<long double>();
    }
    return u.cast<double>();
  }

  Model model;
  Eigen::VectorXd f;
  CscMatrix K;
};

double axial_reference() { return kForce * kLength / (kYoung * kSide * kSide); }  // F L / (E A)

TEST(Needle, KuhnSplitBendsUnderAnAxialLoadAndRoundOffIsNotTheCause) {
  const Needle needle({20, 1, 1}, BoxSplit::kuhn);
  auto klu = make_klu_solver();
  auto cholmod = make_cholmod_solver();
  const Eigen::VectorXd u_klu = needle.solve(*klu), u_cholmod = needle.solve(*cholmod);
  const Eigen::VectorXd u_precise = needle.refined_in_long_double(*klu, u_klu);
  const Vec3 a = needle.tip(u_klu), b = needle.tip(u_cholmod), c = needle.tip(u_precise);
  std::printf("Kuhn 20x1x1: tip KLU (%.6e, %.6e, %.6e), CHOLMOD (%.6e, %.6e, %.6e), long-double refined "
              "(%.6e, %.6e, %.6e); F L / (E A) = %.6e; condition estimate %.2e\n",
              a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(), axial_reference(),
              klu->stats().condition_estimate);
  // The symptom: lateral displacement of about half the axial one, equal in
  // y and z (the Kuhn split is symmetric under y <-> z).
  for (const Vec3& t : {a, b, c}) {
    EXPECT_LT(t.y(), -0.4 * t.x());
    EXPECT_LT(t.z(), -0.4 * t.x());
  }
  // Round-off moves it by less than 1e-3 of itself: three solutions of the
  // same discrete equations agree.
  for (const Vec3& t : {a, b}) {
    EXPECT_LT(std::abs(t.y() - c.y()), 1e-3 * std::abs(c.y()));
    EXPECT_LT(std::abs(t.z() - c.z()), 1e-3 * std::abs(c.z()));
  }
  // The discrete model is symmetric under y <-> z, so u_y - u_z at the tip
  // is round-off alone, the assembly's included (the stored K is symmetric
  // to 1e-16 per entry, which kappa amplifies too; the long-double
  // refinement removes only the solve's): measured 5e-5 of u_y.
  for (const Vec3& t : {a, b, c}) EXPECT_LT(std::abs(t.y() - t.z()), 1e-3 * std::abs(t.y()));
  // The axial displacement is right: the clamp stiffens by 0.2 %.
  EXPECT_NEAR(a.x(), axial_reference(), 5e-3 * axial_reference());
  EXPECT_LT(a.x(), axial_reference());
  // Ill-conditioned, as the issue measured: kappa_1 about 8e13.
  EXPECT_GT(klu->stats().condition_estimate, 1e13);
  EXPECT_LT(klu->stats().max_backward_error, 1e-15);  // and the solve did its job
}

TEST(Needle, MirroredSplitIsSymmetricAndDoesNotBend) {
  const Needle mirrored({20, 2, 2}, BoxSplit::mirrored), kuhn({20, 2, 2}, BoxSplit::kuhn);
  auto klu = make_klu_solver();
  auto cholmod = make_cholmod_solver();
  const Vec3 m_klu = mirrored.tip(mirrored.solve(*klu)), m_cholmod = mirrored.tip(mirrored.solve(*cholmod));
  const Vec3 k = kuhn.tip(kuhn.solve(*klu));
  std::printf("20x2x2 tip: mirrored KLU (%.6e, %.3e, %.3e), CHOLMOD (%.6e, %.3e, %.3e); Kuhn (%.6e, %.6e, "
              "%.6e)\n",
              m_klu.x(), m_klu.y(), m_klu.z(), m_cholmod.x(), m_cholmod.y(), m_cholmod.z(), k.x(), k.y(), k.z());
  for (const Vec3& t : {m_klu, m_cholmod}) {
    EXPECT_LT(std::abs(t.y()), 1e-5 * t.x());  // round-off: measured 1e-6 of the axial displacement
    EXPECT_LT(std::abs(t.z()), 1e-5 * t.x());
    EXPECT_NEAR(t.x(), axial_reference(), 5e-3 * axial_reference());
  }
  EXPECT_LT(k.y(), -0.3 * k.x());  // the same cells with the Kuhn split still bend
  EXPECT_LT(k.z(), -0.3 * k.x());
}

TEST(Needle, SymmetryPlaneSupportsMakeTheKuhnMeshExact) {
  // Without the clamp the exact solution is u = eps (x, -nu y, -nu z), eps =
  // F / (E A): linear, so the P2 space holds it and the solve returns it.
  const Needle needle({20, 1, 1}, BoxSplit::kuhn, Support::symmetry_planes);
  auto klu = make_klu_solver();
  const Vec3 t = needle.tip(needle.solve(*klu));
  const double eps = kForce / (kYoung * kSide * kSide);
  EXPECT_NEAR(t.x(), eps * kLength, 1e-8 * eps * kLength);
  EXPECT_NEAR(t.y(), -kPoisson * eps * kSide / 2, 1e-8 * eps * kLength);
  EXPECT_NEAR(t.z(), -kPoisson * eps * kSide / 2, 1e-8 * eps * kLength);
}

}  // namespace
}  // namespace bbfem
