// Large-deflection cantilever under a dead tip load against the elastica.
//
// Reference: the inextensible Euler-Bernoulli elastica of a cantilever with
// a dead (non-follower) tip force P, K. E. Bisshopp and D. C. Drucker,
// "Large deflection of cantilever beams", Quart. Appl. Math. 3 (1945)
// 272-275; tip displacements tabulated by K. Mattiasson, "Numerical results
// from large deflection beam and frame problems analysed by means of
// elliptic integrals", Int. J. Numer. Meth. Eng. 17 (1981) 145-153. With s
// the arc length over L and theta the slope, the moment balance
// EI theta'(s) = P (x(L) - x(s)) differentiated once gives
//   theta'' = -k cos(theta),  theta(0) = 0,  theta'(1) = 0,  k = P L^2 / EI,
// and the tip displacements are v = int_0^1 sin(theta) ds (down) and
// u = 1 - int_0^1 cos(theta) ds (shortening), in units of L.
// elastica_tip (lib/fem/beam_theory.hpp) solves it by shooting on
// theta'(0) (RK4 + bisection); the test checks that against Mattiasson's
// table before using it.
//
// The FE side: P2 corotational (consistent force, exact symmetric Hessian)
// beam L = 1, section 0.02 x 0.02, E = 1e9, nu = 0 (no anticlastic
// curvature, so the 3D solid is the beam of the elastica up to its shear
// and axial strain, each a few 1e-4 of the tip displacement), clamped at x = 0, the
// tip force a uniform traction on the end face. Static equilibrium
// f(u) = lambda f_ext by Newton with load stepping, written here.
#include "model_fixtures.hpp"
#include <bbfem/fem/beam_theory.hpp>
#include <bbfem/fem/boundary.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/fem/probe.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/util/timer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace bbfem {
namespace {

constexpr double kLength = 1.0, kSide = 0.02, kYoung = 1e9;
constexpr double kInertia = kSide * kSide * kSide * kSide / 12;
constexpr double kBendingStiffness = kYoung * kInertia;  // EI = 13.33 N m^2

// The elastica by shooting on theta'(0), shared with the accuracy study
// (lib/fem/beam_theory.hpp).
using TipDisplacement = ElasticaTip;
TipDisplacement elastica(double k) { return elastica_tip(k); }

TEST(Elastica, ShootingReproducesMattiassonsTable) {
  struct Row { double k, vertical, shortening; };
  // Mattiasson 1981, Table I (dead tip load): v / L and u / L.
  for (const Row& r : {Row{1, 0.30172, 0.05643}, Row{2, 0.49346, 0.16064}, Row{5, 0.71379, 0.38763}}) {
    const TipDisplacement tip = elastica(r.k);
    std::printf("elastica k = %g: v/L = %.6f (Mattiasson %.5f), u/L = %.6f (Mattiasson %.5f)\n", r.k,
                tip.vertical, r.vertical, tip.shortening, r.shortening);
    EXPECT_NEAR(tip.vertical, r.vertical, 6e-6);  // the table has 5 decimals
    EXPECT_NEAR(tip.shortening, r.shortening, 6e-6);
  }
}

FixedSpec clamp() {
  FixedSpec f;
  f.box = {Vec3(-1e-9, -1, -1), Vec3(1e-9, 1, 1)};
  return f;
}

struct Beam {
  Model model;
  Eigen::VectorXd unit_load;  // total tip force 1 N in -z, free DOFs
  ProbeLocation tip;          // centre of the end face
  explicit Beam(const std::array<int, 3>& cells) {
    MaterialSpec mat;
    mat.model = MaterialSpec::Model::corotational;
    mat.young = kYoung;
    mat.poisson = 0;
    model = make_model(box_mesh(Vec3(kLength, kSide, kSide), cells), 2, mat, {clamp()});
    LoadSpec load;
    load.box = {Vec3(kLength - 1e-9, -1, -1), Vec3(kLength + 1e-9, 1, 1)};
    load.total_force = Vec3(0, 0, -1);
    unit_load = restrict_to_free(model, traction_load(model, boundary_faces(model.mesh), load, 0));
    tip = *locate_point(model.mesh, Vec3(kLength, kSide / 2, kSide / 2));
  }
  TipDisplacement tip_of(const Eigen::VectorXd& u) const {
    const Vec3 d = evaluate_field(model, tip, expand_from_free(model, u));
    return {-d.z() / kLength, -d.x() / kLength};
  }
};

TEST(Elastica, LinearTipDeflectionMatchesBeamTheory) {
  // delta = P L^3 / (3 EI); with nu = 0 the shear term P L / (kappa G A)
  // adds t^2 / (2 kappa L^2) = 2.4e-4 of it (t the side). Measured: 20x1x1
  // -1.7e-4, 40x1x1 +1.5e-4, 20x2x2 -1.3e-4 against P L^3 / 3 EI: 20x1x1
  // is already within the beam theory's own error.
  const double P = 1, beam = P * kLength * kLength * kLength / (3 * kBendingStiffness);
  const double shear = P * kLength / (5.0 / 6.0 * kYoung / 2 * kSide * kSide);
  for (const std::array<int, 3>& cells : {std::array<int, 3>{20, 1, 1}, {40, 1, 1}, {20, 2, 2}}) {
    Beam b(cells);
    auto klu = make_klu_solver();
    const StaticResult r = solve_linear_static(b.model, b.unit_load, *klu);
    const double delta = b.tip_of(r.u).vertical * kLength;
    std::printf("linear tip deflection, %dx%dx%d cells: %.6e; PL^3/3EI = %.6e (error %+.2e), with shear %.6e "
                "(error %+.2e)\n", cells[0], cells[1], cells[2], delta, beam, delta / beam - 1, beam + shear,
                delta / (beam + shear) - 1);
    EXPECT_LT(std::abs(delta / beam - 1), 2e-3);
  }
}

struct NewtonCounts {
  int increments = 0, max_iterations = 0, total_iterations = 0;
  double worst_residual = 0;  // largest ||f(u) - f_ext|| / ||f_ext|| at convergence
  std::vector<double> first_corrections;  // ||du|| / ||u|| in the first increment
};

/// Newton on f(u) = P f_unit from the current u to load P_end in
/// `increments` equal increments, each iterated until the Newton correction
/// is below step_tol ||u||. A residual test would not do: in double
/// precision ||f(u) - f_ext|| floors at 1e-9..2e-8 ||f_ext|| here (the
/// element forces come from positions of size L, whose round-off eps L
/// times the element stiffness, ~E h = 5e7 N/m, is already ~1e-8 of a
/// nodal load at k = 0.25), while the correction keeps falling
/// quadratically (measured 1, 4.5e-2, 2.1e-3, 1.8e-7, 2e-12 ||u|| in the
/// first increment) to its own floor of ~3e-14 ||u||. Returns false if an
/// increment needs more than max_iterations.
bool load_steps(MechanicalSystem& system, const Eigen::VectorXd& f_unit, double P_begin, double P_end,
                int increments, int max_iterations, double step_tol, Eigen::VectorXd& u, NewtonCounts& counts) {
  auto klu = make_klu_solver();
  Eigen::VectorXd f, du;
  CscMatrix K;
  bool analysed = false;
  for (int inc = 1; inc <= increments; ++inc) {
    const Eigen::VectorXd f_ext = (P_begin + (P_end - P_begin) * inc / increments) * f_unit;
    int it = 0;
    do {
      if (++it > max_iterations) return false;
      system.internal_force_and_tangent(u, f, K);
      if (!analysed) klu->analyze(K), analysed = true;
      klu->factor(K);
      du = f_ext - f;
      klu->solve(du);
      u += du;
      if (counts.increments == 0) counts.first_corrections.push_back(du.norm() / u.norm());
    } while (du.norm() > step_tol * u.norm());
    system.internal_force(u, f);
    counts.worst_residual = std::max(counts.worst_residual, (f - f_ext).norm() / f_ext.norm());
    ++counts.increments;
    counts.total_iterations += it;
    counts.max_iterations = std::max(counts.max_iterations, it);
  }
  return true;
}

struct Case {
  double k;
  TipDisplacement tip;
  NewtonCounts newton;
};

/// The load path k = 0 -> ks[0] -> ks[1] ... in increments of at most dk.
std::vector<Case> deflect(const Beam& beam, CorotationForce force, const std::vector<double>& ks, double dk,
                          int max_iterations) {
  MechanicalOptions o;
  o.tangent = CorotationTangent::exact;
  MechanicalSystem system(testing::with_material(beam.model, MaterialSpec::Model::corotational, force), o,
                          Eigen::VectorXd::Zero(beam.model.num_free()));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(system.size());
  std::vector<Case> cases;
  double k_done = 0;
  for (double k : ks) {
    Case c{k, {}, {}};
    const int increments = static_cast<int>(std::ceil((k - k_done) / dk - 1e-9));
    const bool ok = load_steps(system, beam.unit_load, k_done * kBendingStiffness / (kLength * kLength),
                               k * kBendingStiffness / (kLength * kLength), increments, max_iterations, 1e-11, u,
                               c.newton);
    EXPECT_TRUE(ok) << "Newton did not converge on the way to k = " << k;
    if (!ok) break;
    EXPECT_EQ(system.counters().last_inverted, 0);
    c.tip = beam.tip_of(u);
    cases.push_back(c);
    k_done = k;
  }
  return cases;
}

double relative_error(double value, double reference) { return std::abs(value - reference) / reference; }

void print(const char* name, const std::array<int, 3>& cells, const Case& c, const TipDisplacement& ref) {
  std::printf("%-10s %2dx%dx%d k = %g: v/L = %.5f (elastica %.5f, error %5.2f %%), u/L = %.5f (elastica %.5f, "
              "error %5.2f %%); Newton %d increments, <= %d iterations each, %d in all, residual <= %.1e\n",
              name, cells[0], cells[1], cells[2], c.k, c.tip.vertical, ref.vertical,
              100 * relative_error(c.tip.vertical, ref.vertical), c.tip.shortening, ref.shortening,
              100 * relative_error(c.tip.shortening, ref.shortening), c.newton.increments, c.newton.max_iterations,
              c.newton.total_iterations, c.newton.worst_residual);
}

struct Errors {
  double vertical = 0, shortening = 0;
};

/// Consistent and paper force on one mesh along k = 0 -> 1 -> 2 -> 5
/// (increments dk = 0.25): the largest relative errors of the consistent
/// force, and checks that the paper force is at least 10 times worse.
Errors compare_forces(const std::array<int, 3>& cells) {
  const std::vector<double> ks = {1, 2, 5};
  Timer timer;
  const Beam beam(cells);
  const std::vector<Case> consistent = deflect(beam, CorotationForce::consistent, ks, 0.25, 8);
  const std::vector<Case> paper = deflect(beam, CorotationForce::paper, ks, 0.25, 30);
  const auto history = [](const char* name, const NewtonCounts& c) {
    std::printf("  %s: Newton corrections of the first increment, ||du|| / ||u||:", name);
    for (double d : c.first_corrections) std::printf(" %.1e", d);
    std::printf("\n");
  };
  if (!consistent.empty()) history("consistent", consistent[0].newton);
  if (!paper.empty()) history("paper", paper[0].newton);
  Errors worst;
  for (std::size_t i = 0; i < consistent.size(); ++i) {
    const TipDisplacement ref = elastica(ks[i]);
    print("consistent", cells, consistent[i], ref);
    EXPECT_LE(consistent[i].newton.max_iterations, 8);
    worst.vertical = std::max(worst.vertical, relative_error(consistent[i].tip.vertical, ref.vertical));
    worst.shortening = std::max(worst.shortening, relative_error(consistent[i].tip.shortening, ref.shortening));
    if (i >= paper.size()) continue;
    print("paper", cells, paper[i], ref);
    EXPECT_GT(relative_error(paper[i].tip.vertical, ref.vertical),
              10 * relative_error(consistent[i].tip.vertical, ref.vertical));
    EXPECT_GT(relative_error(paper[i].tip.shortening, ref.shortening),
              10 * relative_error(consistent[i].tip.shortening, ref.shortening));
  }
  EXPECT_EQ(paper.size(), ks.size());
  std::printf("  %dx%dx%d cells: %.2f s\n", cells[0], cells[1], cells[2], timer.seconds());
  return worst;
}

// Measured (v/L and u/L errors; consistent: Newton <= 6 iterations per
// increment, the last one the check that the correction fell below
// 1e-11 ||u||; paper: <= 7):
//   20x1x1  consistent k = 1: 0.07 %, 0.19 %; k = 2: 0.13 %, 0.33 %; k = 5: 0.19 %, 0.48 %
//           paper      k = 1: 25 %, 55 %;    k = 2: 28 %, 67 %;    k = 5: 16 %, 40 %
//   40x1x1  consistent <= 0.02 % at every k
//           paper      k = 1: 11 %, 22 %;    k = 2: 13 %, 28 %;    k = 5: 8 %, 20 %
//   20x2x2  (not run here: 15 s) consistent 0.06-0.17 %, 0.18-0.46 %; paper as 40x1x1.
// The consistent error is the mesh's: it falls 10-fold from 20 to 40
// cells, to the level of the shear and axial strain the elastica leaves
// out. The paper force's comes from its non-gradient torque term and
// about halves when the elements are halved along the beam or across it.
TEST(Elastica, ConsistentForceMatchesTheElasticaOn20Cells) {
  const Errors e = compare_forces({20, 1, 1});
  EXPECT_LT(e.vertical, 0.005);
  EXPECT_LT(e.shortening, 0.01);
}

TEST(Elastica, ConsistentErrorFallsTenfoldOn40Cells) {
  const Errors e = compare_forces({40, 1, 1});
  EXPECT_LT(e.vertical, 0.001);
  EXPECT_LT(e.shortening, 0.001);
}

}  // namespace
}  // namespace bbfem
