// Modal analysis (lib/fem/modal_analysis.hpp) and the Lanczos method of
// lowest_eigenpairs (lib/linalg/generalized_eigen.hpp): a cantilever's
// bending frequencies against Euler-Bernoulli and Timoshenko beam theory,
// the zero modes of a free and a partly free body, M-orthonormal shapes,
// and agreement with the subspace iteration and a dense solve on small
// models.
#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/fem/modal_analysis.hpp>
#include <bbfem/fem/model.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>
#include <bbfem/mesh/tet_mesh.hpp>
#include <bbfem/util/error.hpp>

#include "../examples/studies/beam_modes.hpp"
#include "model_fixtures.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace bbfem {
namespace {

#define SKIP_WITHOUT_SPECTRA() \
  if (!lanczos_available()) GTEST_SKIP() << "this build has no Spectra (libspectra-dev)"

// The aluminium-like cantilever of examples/studies/beam_modes.hpp (1 x 0.1
// x 0.05, bending directions separated by the 2:1 section) with nu = 0:
// the 3-D solid then has none of the Poisson effects beam theory leaves
// out (the clamp's restraint of the lateral contraction, anticlastic
// bending) and converges to Timoshenko's frequencies (README, "Modal
// analysis": with nu = 0.3 it settles 0.3-0.7 % above them).
const study::ModalBeam kBeam;

Model cantilever(const std::array<int, 3>& cells, int degree = 2) { return study::modal_beam_model(kBeam, cells, degree); }

/// A block with no clamp, or with only its bottom face's z clamped (free
/// to slide and spin in its plane: 3 rigid modes left).
Model block(const std::array<int, 3>& cells, bool clamp_bottom_z = false) {
  MaterialSpec m;
  m.young = 1e6;
  m.density = 1000;
  std::vector<FixedSpec> fixed;
  if (clamp_bottom_z) {
    FixedSpec f;
    f.box.min = Eigen::Vector3d(-1, -1, -1e-9);
    f.box.max = Eigen::Vector3d(1, 1, 1e-9);
    f.components = {false, false, true};
    fixed.push_back(f);
  }
  return make_model(box_mesh(Eigen::Vector3d(0.5, 0.3, 0.2), cells), 2, m, fixed);
}

ModalResult modes_of(Model model, int count) {
  ModalOptions o;
  o.count = count;
  return modal_analysis(std::make_shared<const Model>(std::move(model)), o);
}

TEST(BeamTheory, HigherBendingFrequencies) {
  // beta_n L, the roots of cos x cosh x = -1 (Blevins, Formulas for
  // Natural Frequency and Mode Shape, table 8-1): with EI = rho A = L = 1,
  // omega_n = (beta_n L)^2.
  BeamSection unit;
  unit.young = unit.inertia = unit.density = unit.area = unit.length = 1;
  const double roots[] = {1.87510407, 4.69409113, 7.85475744, 10.99554073};
  for (int n = 1; n <= 4; ++n) EXPECT_NEAR(euler_bernoulli_omega(unit, n), roots[n - 1] * roots[n - 1], 1e-6) << n;
  EXPECT_DOUBLE_EQ(euler_bernoulli_first_omega(unit), euler_bernoulli_omega(unit, 1));
  EXPECT_THROW(euler_bernoulli_omega(unit, 0), InputError);
  // Shear and rotary inertia lower each frequency by a fraction that grows
  // like (beta_n r)^2 (r = t / sqrt(12) the radius of gyration; Han,
  // Benaroya and Wei, J. Sound Vib. 225 (1999), the slender limit): so
  // the gap divided by beta_n^2 is about the same for every n, asserted to
  // 20 % at L / t = 100 (measured 0.37, 0.36, 0.35 x (t / L)^2 for n = 1,
  // 2, 3 with nu = 0), and Timoshenko's mode n lies below Euler-Bernoulli's.
  const BeamSection b = rectangular_beam(1, 0.01, 0.01, 1e9, 0, 1000);
  std::vector<double> scaled;
  for (int n = 1; n <= 3; ++n) {
    const double eb = euler_bernoulli_omega(b, n), ti = timoshenko_omega(b, n);
    EXPECT_LT(ti, eb) << n;
    scaled.push_back((1 - ti / eb) / std::pow(roots[n - 1] * 0.01, 2));
    std::printf("n = %d: (1 - omega_T / omega_EB) / (beta_n t)^2 = %.4f\n", n, scaled.back());
  }
  EXPECT_NEAR(scaled[1] / scaled[0], 1, 0.2);
  EXPECT_NEAR(scaled[2] / scaled[0], 1, 0.2);
  EXPECT_DOUBLE_EQ(timoshenko_first_omega(b), timoshenko_omega(b, 1));
}

TEST(Modes, CantileverBendingAgainstBeamTheory) {
  SKIP_WITHOUT_SPECTRA();
  const Model model = cantilever({24, 4, 2});
  ModalOptions o;
  o.count = 6;  // z1, y1, z2, y2, torsion, z3 (measured)
  const ModalResult r = modal_analysis(std::make_shared<const Model>(model), o);
  EXPECT_EQ(r.zero_modes, 0);
  const BeamSection weak = kBeam.section(2), strong = kBeam.section(1);
  // Tolerance against Timoshenko: 0.3 %, twice the worst measured gap
  // (0.01, 0.05, 0.13 % for z1, z2, z3 and 0.004 % for y1 on this mesh);
  // the mesh error is most of it: 48 x 4 x 2 cells lower these by 0.005,
  // 0.04, 0.09 %. Against Euler-Bernoulli the same 0.3 % on top of the
  // EB/Timoshenko gap, which grows with the mode (0.16, 1.1, 2.6 % for z1,
  // z2, z3; Euler-Bernoulli leaves out shear and rotary inertia).
  const double tolerance = 3e-3;
  std::vector<int> found_z, found_y;
  for (int i = 0; i < o.count; ++i) {
    EXPECT_LT(r.backward_errors[i], 1e-14) << i;
    const int z = study::bending_order(kBeam, model, r.shapes.col(i), 2);
    const int y = study::bending_order(kBeam, model, r.shapes.col(i), 1);
    if (!z && !y) continue;
    ASSERT_FALSE(z && y) << "mode " << i + 1 << " bends both ways";
    const BeamSection& beam = z ? weak : strong;
    const int n = z ? z : y;
    (z ? found_z : found_y).push_back(n);
    const double eb = euler_bernoulli_omega(beam, n), ti = timoshenko_omega(beam, n);
    std::printf("mode %d (%s%d): %.6g Hz, Euler-Bernoulli %.6g Hz (%+.2f %%), Timoshenko %.6g Hz (%+.3f %%)\n", i + 1,
                z ? "z" : "y", n, r.frequency_hz[i], eb / (2 * M_PI), 100 * (r.omega[i] / eb - 1), ti / (2 * M_PI),
                100 * (r.omega[i] / ti - 1));
    EXPECT_NEAR(r.omega[i] / ti, 1, tolerance) << "mode " << i + 1;
    EXPECT_LE(std::abs(r.omega[i] / eb - 1), std::abs(ti / eb - 1) + tolerance) << "mode " << i + 1;
  }
  EXPECT_EQ(found_z, (std::vector<int>{1, 2, 3}));  // the first three z bending modes, in order
  EXPECT_EQ(found_y, (std::vector<int>{1, 2}));
}

TEST(Modes, FreeBodyHasSixZeroModes) {
  SKIP_WITHOUT_SPECTRA();
  const Model model = block({4, 2, 2});
  const ModalResult r = modes_of(model, 8);
  ASSERT_EQ(r.zero_modes, 6);
  const double s = r.eigenvalue_scale;
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(r.zero[i]);
    EXPECT_EQ(r.frequency_hz[i], 0.0);
    // Round-off: measured |lambda| <= 3e-17 s, against the threshold 1e-12 s.
    EXPECT_LT(std::abs(r.eigenvalues[i]), 1e-15 * s) << i;
  }
  // The seventh is the first elastic mode, ten orders above the threshold
  // (measured lambda_7 = 3.0e-3 s).
  EXPECT_FALSE(r.zero[6]);
  EXPECT_GT(r.eigenvalues[6], 1e-4 * s);
  for (int i = 0; i < 8; ++i) EXPECT_LT(r.backward_errors[i], 1e-13) << i;
  // The zero modes span the rigid motions: each of the six rigid modes is
  // its M-projection onto them.
  const Eigen::MatrixXd N = matrix_properties(model, true).near_null_space;
  CscMatrix M;
  assemble_mass(model, M);
  const Eigen::MatrixXd Z = r.shapes.leftCols(6), MN = M.to_dense() * N;
  EXPECT_LT((N - Z * (Z.transpose() * MN)).norm() / N.norm(), 1e-9);
}

TEST(Modes, PartlyFreeBodyHasThreeZeroModes) {
  SKIP_WITHOUT_SPECTRA();
  // Only the bottom face's z is clamped: x and y translation and the
  // rotation about z stay free.
  const ModalResult r = modes_of(block({4, 2, 2}, true), 5);
  EXPECT_EQ(r.zero_modes, 3);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(r.zero[i]) << i;
  EXPECT_GT(r.eigenvalues[3], 1e-4 * r.eigenvalue_scale);
}

TEST(Modes, ShapesAreMassOrthonormal) {
  SKIP_WITHOUT_SPECTRA();
  for (bool free : {false, true}) {
    const Model model = free ? block({3, 2, 2}) : cantilever({12, 2, 2});
    const ModalResult r = modes_of(model, 10);
    CscMatrix M;
    assemble_mass(model, M);
    const Eigen::MatrixXd G = r.shapes.transpose() * (M.to_dense() * r.shapes);
    // Also inside the six-fold zero eigenvalue of the free body, where
    // only the M inner product of the Lanczos basis keeps them apart.
    EXPECT_LT((G - Eigen::MatrixXd::Identity(10, 10)).cwiseAbs().maxCoeff(), 1e-12) << (free ? "free" : "clamped");
  }
}

TEST(Modes, LanczosAgreesWithSubspaceIterationAndDense) {
  SKIP_WITHOUT_SPECTRA();
  for (bool free : {false, true}) {
    const Model model = free ? block({2, 1, 1}) : cantilever({6, 1, 1});
    CscMatrix K, M;
    assemble_stiffness(model, K);
    assemble_mass(model, M);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(K.to_dense(), M.to_dense());
    const ModalResult modal = modes_of(model, 10);
    EigenOptions o;
    o.count = 10;
    o.shift = modal.shift;  // the free body needs it: K is singular
    o.method = EigenMethod::lanczos;
    auto klu = make_klu_solver();
    const EigenResult lanczos = lowest_eigenpairs(K, M, *klu, o);
    // Its test is on the change of each eigenvalue relative to its distance
    // from the shift: round-off moves a zero eigenvalue by about eps s, 1e-10
    // |sigma|, so the free body's six need a looser tolerance than 1e-12.
    o.method = EigenMethod::subspace_iteration;
    o.tolerance = free ? 1e-9 : 1e-12;
    auto klu2 = make_klu_solver();
    const EigenResult subspace = lowest_eigenpairs(K, M, *klu2, o);
    ASSERT_TRUE(lanczos.converged && subspace.converged);
    const double s = modal.eigenvalue_scale;
    for (int i = 0; i < 10; ++i) {
      const char* what = free ? " free" : " clamped";
      // Lanczos against the subspace iteration: 1e-10 of the distance from
      // the shift (measured: 2e-15 clamped, 1e-12 for the elastic modes of
      // the free body). Both against the dense solver to 1e-14 s (about 50
      // eps s) + 1e-10 of the eigenvalue: a dense solve's eigenvalues carry
      // errors of order eps s, s = max K_ii / M_ii, which for the lowest
      // ones of the clamped beam is 1e-9 of their value (measured 4e-17 s);
      // the free body's elastic modes, next to six eigenvalues at 1 /
      // |sigma| = 1e6 / s in the shifted operator, are found to 2e-12
      // (Lanczos) and 1.2e-11 (subspace iteration, to its looser tolerance).
      const double ref = dense.eigenvalues()[i], distance = lanczos.values[i] - o.shift;
      const double dense_tolerance = 1e-14 * s + 1e-10 * std::abs(ref);
      EXPECT_NEAR(subspace.values[i], lanczos.values[i], 1e-10 * distance) << i << what;
      EXPECT_NEAR(lanczos.values[i], ref, dense_tolerance) << i << what;
      EXPECT_NEAR(subspace.values[i], ref, dense_tolerance) << i << what;
      EXPECT_EQ(modal.eigenvalues[i], lanczos.values[i]) << i << what;
      const double scale = std::max(std::abs(ref), 1e-9 * s);
      // The same vectors (each with its largest entry positive) where the
      // eigenvalue is simple.
      const bool simple = (i == 0 || dense.eigenvalues()[i] - dense.eigenvalues()[i - 1] > 1e-6 * scale) &&
                          dense.eigenvalues()[i + 1] - dense.eigenvalues()[i] > 1e-6 * scale;
      if (simple && ref > 1e-9 * s) {
        EXPECT_LT((lanczos.vectors.col(i) - subspace.vectors.col(i)).norm() / lanczos.vectors.col(i).norm(), 1e-5)
            << i;
      }
    }
    EXPECT_EQ(modal.zero_modes, free ? 6 : 0);
  }
}

TEST(Modes, EveryMaterialHasTheSameModesAtRest) {
  SKIP_WITHOUT_SPECTRA();
  // At rest R = I and there is no stress: the corotational tangent (both
  // forces) is the linear stiffness.
  const Model linear = cantilever({8, 2, 1});
  const ModalResult reference = modes_of(linear, 6);
  for (CorotationForce force : {CorotationForce::consistent, CorotationForce::paper}) {
    const ModalResult r = modes_of(testing::with_material(linear, MaterialSpec::Model::corotational, force), 6);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.omega[i] / reference.omega[i], 1, 1e-10) << i;
  }
}

TEST(Modes, RejectsBadOptions) {
  const auto model = std::make_shared<const Model>(cantilever({2, 1, 1}, 1));
  const int n = model->num_free();
  const auto rejects = [&](auto change) {
    ModalOptions o;
    change(o);
    EXPECT_THROW(modal_analysis(model, o), InputError);
  };
  rejects([](ModalOptions& o) { o.count = 0; });
  rejects([n](ModalOptions& o) { o.count = n; });
  rejects([](ModalOptions& o) { o.linear_solver = LinearSolverKind::pcg; });
  rejects([](ModalOptions& o) { o.shift_fraction = 0; });
  rejects([](ModalOptions& o) { o.zero_threshold = 2 * o.shift_fraction; });
  rejects([](ModalOptions& o) { o.max_restarts = 0; });
  CscMatrix K, M;
  assemble_stiffness(*model, K);
  assemble_mass(*model, M);
  auto solver = make_klu_solver();
  EigenOptions o;
  o.method = EigenMethod::lanczos;
  o.count = n;  // Spectra needs count < n
  EXPECT_THROW(lowest_eigenpairs(K, M, *solver, o), InputError);
  o.count = 1;
  o.shift = std::nan("");
  EXPECT_THROW(lowest_eigenpairs(K, M, *solver, o), InputError);
}

}  // namespace
}  // namespace bbfem
