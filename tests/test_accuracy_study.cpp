// The accuracy-per-cost study (examples/studies/element_study.cpp) in its
// reduced form, with the same computations (cantilever_cases.hpp), and the
// two pieces it rests on: the generalized eigensolver and the beam-theory
// references.
//
// What theory says the rates must be (Strang and Fix, An Analysis of the
// Finite Element Method, 1973, sections 3.4 and 6.3): for degree p the
// energy-norm error is O(h^p) on a smooth solution, and the compliance
// f . u and the eigenvalues converge at twice that, O(h^(2p)): h^2 for P1
// and h^4 for P2.
// - P1 bends by locking: its discrete compliance delta_h is far below
//   delta on these meshes (relative error 0.15-0.73), so the relative
//   error e = 1 - delta_h / delta saturates towards 1 and its local slope
//   is below 2; the h^2 law holds for the stiffness excess
//   x = delta / delta_h - 1 = e / (1 - e) (the energy error over the
//   discrete energy), and for the frequency for lambda_h / lambda - 1.
//   The test asserts those rates in [1.7, 2.3] and the raw slopes in
//   [1.0, 2.2] (2 (1 - e) with e <= 0.45 on the three finest meshes).
// - P2: asserted in [3.0, 4.5] around 2p = 4. The clamped face and the
//   edges of the loaded end face make the solution not quite smooth;
//   with nu = 0 (no Poisson restraint at the clamp) their influence is
//   small on these meshes, while with nu = 0.3 the clamp's edge
//   singularity sets the rate (about 1.4 for both degrees, the full study's
//   second table), which this band would catch.
// Measured (idle machine): P1 deflection slope 1.44 (stiffness excess
// 2.0), P1 frequency 1.86 (eigenvalue excess 1.9-2.1), P2 deflection 3.44,
// P2 frequency 3.32; Richardson's observed orders 3.38 and 3.71.
#include "../examples/studies/cantilever_cases.hpp"

#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/linalg/generalized_eigen.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>

namespace bbfem {
namespace {

using study::Cantilever;
using study::Measurement;

TEST(GeneralizedEigen, MatchesTheDenseSolverOnASmallCantilever) {
  Cantilever c;
  const Model model = study::cantilever_model(c, 2, {6, 1, 1});
  CscMatrix K, M;
  assemble_stiffness(model, K);
  assemble_mass(model, M);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(K.to_dense(), M.to_dense());
  auto solver = make_klu_solver();
  EigenOptions o;
  o.method = EigenMethod::subspace_iteration;  // (Lanczos: tests/test_modes.cpp)
  o.count = 4;
  const EigenResult r = lowest_eigenpairs(K, M, *solver, o);
  ASSERT_TRUE(r.converged);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.values[i], dense.eigenvalues()[i], 1e-9 * dense.eigenvalues()[i]) << i;
    EXPECT_NEAR(r.rayleigh[i], r.values[i], 1e-10 * r.values[i]) << i;
    // Eigenvalues converged to 1e-12 leave the vectors accurate to about
    // sqrt(1e-12) (the eigenvalue error is second order in the vector's),
    // so the residual sits near 1e-6 at most; measured <= 5e-8.
    EXPECT_LT(r.residuals[i], 1e-6) << i;
  }
  // The square section's two bending modes share one eigenvalue (to the
  // mesh's asymmetry): the subspace iteration finds both.
  EXPECT_NEAR(r.values[1] / r.values[0], 1.0, 1e-2);
  const Eigen::MatrixXd MPhi = M.to_dense() * r.vectors;
  EXPECT_LT((r.vectors.transpose() * MPhi - Eigen::MatrixXd::Identity(4, 4)).norm(), 1e-10);
}

TEST(GeneralizedEigen, RejectsBadOptions) {
  CscMatrix K, M;
  const Model model = study::cantilever_model(Cantilever{}, 1, {2, 1, 1});
  assemble_stiffness(model, K);
  assemble_mass(model, M);
  auto solver = make_klu_solver();
  EigenOptions o;
  o.count = 0;
  EXPECT_THROW(lowest_eigenpairs(K, M, *solver, o), InputError);
}

TEST(BeamTheory, ClosedFormsAndTheirLimits) {
  // omega_1 = (beta_1 L)^2 sqrt(EI / (rho A L^4)), beta_1 L = 1.87510407
  // (Blevins, table 8-1): with EI = rho A = L = 1, omega = 3.5160153.
  BeamSection unit;
  unit.young = unit.inertia = unit.density = unit.area = unit.length = 1;
  EXPECT_NEAR(euler_bernoulli_first_omega(unit), 1.87510407 * 1.87510407, 1e-7);
  // Timoshenko tends to Euler-Bernoulli as the beam gets slender: shear
  // and rotary inertia lower the frequency by a fraction proportional to
  // (r / L)^2 to first order (r the radius of gyration; Timoshenko 1921;
  // Han, Benaroya and Wei 1999), so (1 - omega_T / omega_EB) / (t / L)^2
  // is the same for every slenderness: asserted to 1 % between L / t =
  // 1000 and 100 and to 3 % at L / t = 10 (measured 0.657, 0.658, 0.651).
  // That the shooting solution is Timoshenko's frequency itself is checked
  // by the 3-D solid below (nu = 0: they agree to 1.2e-5).
  std::vector<double> scaled;
  for (double side : {0.001, 0.01, 0.1}) {
    const BeamSection b = rectangular_beam(1, side, side, 1e9, 0, 1000);
    const double eb = euler_bernoulli_first_omega(b), ti = timoshenko_first_omega(b);
    scaled.push_back((1 - ti / eb) / (side * side));
    std::printf("L/t = %g: omega EB %.8g, Timoshenko %.8g, (1 - ratio) / (t/L)^2 = %.4f\n", 1 / side, eb, ti,
                scaled.back());
    EXPECT_LT(ti, eb);
  }
  EXPECT_NEAR(scaled[1] / scaled[0], 1.0, 1e-2);
  EXPECT_NEAR(scaled[2] / scaled[0], 1.0, 3e-2);
  EXPECT_NEAR(cowper_shear_coefficient_rectangle(0.3), 10 * 1.3 / 15.3, 1e-15);
}

struct Study {
  std::vector<Measurement> p1, p2;
  study::Extrapolation ref;
  std::vector<double> e1, e2;  // relative errors against ref.limit
};

/// The quick study's refinement: P1 and P2 on 10r x r x r cells, r = 1..4;
/// the reference from the three finest P2 results.
Study refine(bool frequency) {
  const Cantilever c;  // nu = 0
  Study s;
  for (int r = 1; r <= 4; ++r) {
    const std::array<int, 3> cells = {10 * r, r, r};
    const study::Repeats once{1, 0};
    for (int degree : {1, 2}) {
      const Measurement m = frequency ? study::first_omega(c, degree, cells, once) : study::tip_deflection(c, degree, cells, once);
      (degree == 1 ? s.p1 : s.p2).push_back(m);
    }
  }
  s.ref = study::richardson({s.p2[1].h, s.p2[2].h, s.p2[3].h}, {s.p2[1].value, s.p2[2].value, s.p2[3].value});
  for (const Measurement& m : s.p1) s.e1.push_back(std::abs(m.value - s.ref.limit) / s.ref.limit);
  for (const Measurement& m : s.p2) s.e2.push_back(std::abs(m.value - s.ref.limit) / s.ref.limit);
  for (int i = 0; i < 4; ++i)
    std::printf("%s r = %d: P1 %5d DOFs error %.3e | P2 %5d DOFs error %.3e\n", frequency ? "omega" : "deflection",
                i + 1, s.p1[i].dofs, s.e1[i], s.p2[i].dofs, s.e2[i]);
  std::printf("reference %.9g, Richardson order %.2f\n", s.ref.limit, s.ref.order);
  return s;
}

double slope(const std::vector<Measurement>& runs, const std::vector<double>& err, int first, int last) {
  std::vector<double> h, e;
  for (int i = first; i <= last; ++i) h.push_back(runs[i].h), e.push_back(err[i]);
  return study::loglog_slope(h, e);
}

/// The three finest P1 meshes, with the errors transformed as `excess`.
template <class Excess>
double p1_excess_slope(const Study& s, Excess&& excess) {
  std::vector<double> x;
  for (const Measurement& m : s.p1) x.push_back(excess(m.value));
  return slope(s.p1, x, 1, 3);
}

/// The bands of the file comment.
void check_rates(double p1_raw, double p1_excess, double p2) {
  EXPECT_GE(p1_raw, 1.0);
  EXPECT_LE(p1_raw, 2.2);
  EXPECT_GE(p1_excess, 1.7);
  EXPECT_LE(p1_excess, 2.3);
  EXPECT_GE(p2, 3.0);
  EXPECT_LE(p2, 4.5);
}

void check_p2_against_p1(const Study& s) {
  // At 3000 DOFs both degrees have a mesh (P1 40x4x4, P2 20x2x2).
  ASSERT_EQ(s.p1[3].dofs, s.p2[1].dofs);
  EXPECT_LT(s.e2[1], s.e1[3] / 100) << "P2 at equal DOFs";
  // 1e-2: P2 reaches it on its coarsest mesh (540 DOFs), P1 not on its
  // finest (3000).
  EXPECT_LT(s.e2[0], 1e-2);
  EXPECT_GT(s.e1[3], 1e-2);
  EXPECT_LT(s.p2[0].dofs, s.p1[3].dofs);
}

TEST(AccuracyStudy, TipDeflectionRatesAndP2AgainstP1) {
  const Study s = refine(false);
  const Cantilever c;
  const double timoshenko = timoshenko_tip_deflection(c.section(), 1);
  // The 3-D solid against Timoshenko's beam: the terms beam theory leaves
  // out are of order (t / L)^2 = 1e-2 times a small constant; measured 1e-5.
  EXPECT_NEAR(s.ref.limit / timoshenko, 1.0, 2e-3);
  EXPECT_GE(s.ref.order, 3.0);
  EXPECT_LE(s.ref.order, 4.5);
  const double p1_raw = slope(s.p1, s.e1, 1, 3);
  const double p1_excess = p1_excess_slope(s, [&](double d) { return s.ref.limit / d - 1; });
  const double p2 = slope(s.p2, s.e2, 0, 2);  // the finest P2 run is the reference's own
  std::printf("slopes in h: P1 %.2f (stiffness excess %.2f), P2 %.2f\n", p1_raw, p1_excess, p2);
  check_rates(p1_raw, p1_excess, p2);
  check_p2_against_p1(s);
}

TEST(AccuracyStudy, FrequencyRatesAndP2AgainstP1) {
  const Study s = refine(true);
  const Cantilever c;
  EXPECT_NEAR(s.ref.limit / timoshenko_first_omega(c.section()), 1.0, 2e-3);
  EXPECT_GE(s.ref.order, 3.0);
  EXPECT_LE(s.ref.order, 4.5);
  const double p1_raw = slope(s.p1, s.e1, 1, 3);
  const double p1_excess = p1_excess_slope(s, [&](double w) { return (w / s.ref.limit) * (w / s.ref.limit) - 1; });
  const double p2 = slope(s.p2, s.e2, 0, 2);
  std::printf("slopes in h: P1 %.2f (eigenvalue excess %.2f), P2 %.2f\n", p1_raw, p1_excess, p2);
  check_rates(p1_raw, p1_excess, p2);
  check_p2_against_p1(s);
}

// Large deflection at k = 2 on the Kuhn split (10, 20, 40 cells along):
// measured v/L errors consistent 2.0e-2, 1.3e-3, 1.6e-4 (and 2.7e-4 on
// 80 cells, in the full study), paper 0.54, 0.28, 0.13 (0.061). The
// consistent force is the gradient of the P2 energy, so its error is the
// discretization's, O(h^3) for a P2 displacement away from singularities,
// until it meets the difference between the 3-D solid and the
// inextensible, shear-rigid elastica: the shear share of the linear
// deflection, 3 E I / (kappa G A L^2) = 0.6 (t / L)^2 = 2.4e-4 here (nu =
// 0), where it stays (the sign of the error changes between 20 and 40
// cells). Asserted: >= 4x smaller from 10 to 20 cells (h^2 at least), and
// within twice that shear term on 40 cells. The paper force adds a torque
// of the internal forces (README, "Corotation and inversion recovery")
// that is first order in h: its error halves with h (asserted 1.5x-3x per
// halving; measured 1.9x, 2.2x) and stays more than 100 times the shear
// term, the level of the model's own error, on every mesh here.
TEST(AccuracyStudy, ConsistentForceConvergesToTheElasticaThePaperForceLags) {
  Cantilever c;
  c.side = 0.02;
  c.poisson = 0;
  const ElasticaTip exact = elastica_tip(2);
  std::vector<double> consistent, paper;
  for (int n : {10, 20, 40})
    for (CorotationForce f : {CorotationForce::consistent, CorotationForce::paper}) {
      const Measurement m = study::large_deflection(c, f, {n, 1, 1}, 2, BoxSplit::kuhn);
      const double e = std::abs(m.value - exact.vertical) / exact.vertical;
      (f == CorotationForce::consistent ? consistent : paper).push_back(e);
      std::printf("%dx1x1 %s: v/L %.6f (elastica %.6f), error %.3e\n", n,
                  f == CorotationForce::consistent ? "consistent" : "paper", m.value, exact.vertical, e);
    }
  const BeamSection b = c.section();
  const double shear = 3 * b.young * b.inertia / (b.shear_coefficient * b.shear_modulus * b.area * b.length * b.length);
  EXPECT_GT(consistent[0] / consistent[1], 4.0);
  EXPECT_LT(consistent[2], 2 * shear);
  for (int i = 0; i < 3; ++i) EXPECT_GT(paper[i], 100 * shear) << i;
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(paper[i] / paper[i + 1], 1.5) << i;
    EXPECT_LT(paper[i] / paper[i + 1], 3.0) << i;
  }
}

// The paper force's error is a bias of the mesh, not of the force alone:
// on the mirrored split (every other cell reflected, so the torque terms
// of mirror-image elements cancel in pairs) it converges with the
// consistent force to the solid's limit. Measured on 40 x 1 x 1 cells:
// consistent 1.35e-4, paper 3.2e-4, both within the 2.4e-4 shear term's
// order (and both 2.7e-4 on 80 cells, in the full study). Asserted: both
// below twice the shear term.
TEST(AccuracyStudy, ThePaperForceConvergesOnTheMirroredSplit) {
  Cantilever c;
  c.side = 0.02;
  c.poisson = 0;
  const ElasticaTip exact = elastica_tip(2);
  const BeamSection b = c.section();
  const double shear = 3 * b.young * b.inertia / (b.shear_coefficient * b.shear_modulus * b.area * b.length * b.length);
  for (CorotationForce f : {CorotationForce::consistent, CorotationForce::paper}) {
    const Measurement m = study::large_deflection(c, f, {40, 1, 1}, 2, BoxSplit::mirrored);
    const double e = std::abs(m.value - exact.vertical) / exact.vertical;
    std::printf("mirrored 40x1x1 %s: v/L %.6f, error %.3e (shear term %.2e)\n",
                f == CorotationForce::consistent ? "consistent" : "paper", m.value, e, shear);
    EXPECT_LT(e, 2 * shear);
  }
}

}  // namespace
}  // namespace bbfem
