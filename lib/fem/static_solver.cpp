// Static equilibrium by load stepping and Newton (see static_solver.hpp).
//
// Why increments at all: Newton with the consistent Hessian and the energy
// line search of newton.hpp usually reaches a large-deflection equilibrium
// from rest in one increment (the elastica cantilever at k = P L^2 / EI =
// 1 ... 20 in 25-34 iterations), and then that is the cheapest way (k = 5:
// 34 iterations in one increment, 111 in ten). Increments are for what one
// Newton solve cannot do: follow a load path (the equilibria between, for a
// load-displacement curve or a problem with more than one equilibrium) and
// recover when Newton fails. Why cutting: where Newton fails is where the
// load path turns hard, so a failed increment is halved there and only
// there, as the fixed-step integrators cut a time step
// (integrators/fixed_step.hpp), and the size grows back after it.
//
// Why the tolerance is relative to the full load: the corotational force
// has a round-off floor of about eps |K_e| |X| per node (u = R^T x - X
// cancels positions of the size of the body), a few 1e-9 N on the elastica
// beam; relative to the first residual of a small increment that floor is
// out of reach, while the accuracy that matters, that of the final
// equilibrium, is set against the load.
//
// Tests: test_static_solver (the linear answer to second order in the
// load, cutting, failures naming the load factor), test_cli (the elastica
// through `bbfem run`; test_elastica checks the force on the same beam
// with a load stepping of its own).
#include <bbfem/fem/static_solver.hpp>

#include <bbfem/fem/matrix_properties.hpp>

#include <bbfem/util/timer.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bbfem {

namespace {

/// f(u) - load = 0 with the tangent as Newton matrix: either the system's
/// K(u), or a fixed stiffness (use_fixed) whose force is K u. Counts the
/// Newton solves and factorizations into the result, also for attempts
/// that fail.
class EquilibriumProblem final : public NewtonProblem {
 public:
  EquilibriumProblem(LinearSolver& solver, StaticResult& result) : solver_(solver), result_(result) {}

  void use_system(MechanicalSystem& system) { system_ = &system; }
  void use_fixed(const CscMatrix& K) { fixed_ = &K; }
  void set_load(Eigen::VectorXd load) { load_ = std::move(load); }
  /// The load factor b of the loads f_ext and of a prescribed motion.
  void set_factor(double b, const Eigen::VectorXd& f_ext) {
    set_load(b * f_ext);
    if (system_ && system_->has_motion()) system_->set_static_motion(b);
  }
  const Eigen::VectorXd& load() const { return load_; }
  /// The size of the forces the full load brings: ||f_ext||, or with a
  /// prescribed motion ||f(0) - f_ext|| at the full motion if larger (a
  /// motion alone loads the body through its clamps).
  double load_scale(const Eigen::VectorXd& f_ext) {
    double scale = f_ext.norm();
    if (system_ && system_->has_motion()) {
      system_->set_static_motion(1.0);
      Eigen::VectorXd f;
      system_->internal_force(Eigen::VectorXd::Zero(system_->size()), f);
      scale = std::max(scale, (f - f_ext).norm());
    }
    return scale;
  }

  void residual(const Eigen::VectorXd& u, Eigen::VectorXd& g) override {
    force(u, g);
    g -= load_;
  }

  void setup(const Eigen::VectorXd& u, Eigen::VectorXd* g) override {
    const CscMatrix* K = fixed_;
    if (system_) {
      Timer t;
      system_->internal_force_and_tangent(u, f_, K_);
      result_.seconds_assembly += t.seconds();
      if (g) *g = f_ - load_;
      K = &K_;
      if (system_->is_linear() && factored_) return;
    } else {
      if (g) residual(u, *g);
      if (factored_) return;
    }
    Timer t;
    solver_.factor(*K);
    result_.seconds_factorization += t.seconds();
    ++result_.linear_setups;
    factored_ = true;
  }

  void solve(Eigen::VectorXd& rhs) override {
    Timer t;
    solver_.solve(rhs);
    result_.seconds_solve += t.seconds();
    ++result_.newton_iterations;  // solve_newton solves once per iteration
  }

  /// E(u) - load.u when the force is the gradient of the system's elastic
  /// energy (every material but the paper force).
  bool merit(const Eigen::VectorXd& u, double& value) override {
    if (system_) {
      if (!system_->symmetric_tangent()) return false;
      value = system_->elastic_energy(u) - load_.dot(u);
    } else {
      fixed_->multiply(u, f_);
      value = 0.5 * u.dot(f_) - load_.dot(u);
    }
    return true;
  }

  /// Without a load the target ||f(u)|| <= tol ||f_ext|| is 0, which a force
  /// with round-off at rest (the neo-Hookean one: F = sum x_I (x) grad B_I
  /// is I only to round-off) never meets: then the absolute test against
  /// the force's round-off scale decides. With a load, none (as before).
  double residual_scale(const Eigen::VectorXd& u) override {
    return system_ && unloaded_ ? system_->internal_force_scale(u) : 0.0;
  }
  void set_unloaded(bool unloaded) { unloaded_ = unloaded; }

  void force(const Eigen::VectorXd& u, Eigen::VectorXd& f) {
    if (system_) system_->internal_force(u, f);
    else fixed_->multiply(u, f);
  }

 private:
  LinearSolver& solver_;
  StaticResult& result_;
  MechanicalSystem* system_ = nullptr;
  const CscMatrix* fixed_ = nullptr;
  Eigen::VectorXd load_;
  Eigen::VectorXd f_;
  CscMatrix K_;
  bool factored_ = false;
  bool unloaded_ = false;
};

/// The residual of the result's u under the current load into the result.
void finish(EquilibriumProblem& problem, StaticResult& r) {
  Eigen::VectorXd g;
  problem.residual(r.u, g);
  r.residual_norm = g.norm();
  const double fn = problem.load().norm();
  r.relative_residual = fn > 0 ? r.residual_norm / fn : r.residual_norm;
}

/// The recursive increments of a nonlinear solve (see the header).
class LoadStepper {
 public:
  LoadStepper(EquilibriumProblem& problem, const Eigen::VectorXd& f_ext, const StaticOptions& options,
              StaticResult& result)
      : problem_(problem), f_ext_(f_ext), options_(options), r_(result), load_(problem.load_scale(f_ext)) {}

  /// From the equilibrium at load factor a (in r_.u) to b, cut as needed.
  void advance(double a, double b, int depth) {
    const Eigen::VectorXd u0 = r_.u;
    problem_.set_factor(b, f_ext_);
    // The tolerance is relative to the full load, ||f(u) - b f_ext|| <= tol
    // ||f_ext||, in every increment, not to the increment's first residual:
    // a small increment must not ask for a residual below the force's
    // round-off floor, and the intermediate equilibria need no more
    // accuracy than the final one.
    // The target is the residual itself, so the update test (newton.hpp),
    // which would accept a point short of it, is off.
    NewtonOptions newton_options = options_.newton;
    newton_options.step_tol = 0;
    problem_.residual(r_.u, g_);
    const double g0 = g_.norm(), load = load_;
    if (g0 > 0 && std::isfinite(g0) && load > 0) newton_options.tol = options_.newton.tol * load / g0;
    NewtonResult newton;
    try {
      newton = solve_newton(problem_, r_.u, newton_options);
    } catch (const SolverError& e) {
      fail(a, b, depth, u0, e);
      return;
    } catch (const StateError& e) {
      fail(a, b, depth, u0, e);
      return;
    }
    LoadStep step;
    step.load_factor = b;
    step.newton_iterations = newton.iterations;
    step.residual_norm = newton.residuals.back();
    r_.load_factor = b;
    ++r_.load_steps;
    r_.steps.push_back(step);
    if (options_.observer) options_.observer(step, r_.u);
  }

 private:
  void fail(double a, double b, int depth, const Eigen::VectorXd& u0, const Error& cause) {
    r_.u = u0;
    if (depth >= options_.max_cuts) {
      problem_.set_factor(a, f_ext_);
      finish(problem_, r_);
      std::ostringstream s;
      s << "static: reached load factor " << a << " of 1: the load increment from " << a << " to " << b
        << " failed at the smallest increment 1/(" << options_.load_steps << " x 2^" << depth
        << ") (load_steps " << options_.load_steps << ", max_cuts " << options_.max_cuts << ") after "
        << r_.load_steps << " load steps, " << r_.load_step_cuts << " cuts and " << r_.newton_iterations
        << " Newton iterations (target residual tol ||f_ext|| = " << options_.newton.tol * load_
        << "): " << cause.what();
      throw StaticSolveError(s.str(), r_);
    }
    ++r_.load_step_cuts;
    const double mid = 0.5 * (a + b);
    advance(a, mid, depth + 1);
    advance(mid, b, depth + 1);
  }

  EquilibriumProblem& problem_;
  const Eigen::VectorXd& f_ext_;
  const StaticOptions& options_;
  StaticResult& r_;
  double load_;  // the scale of the full load's forces (load_scale)
  Eigen::VectorXd g_;
};

}  // namespace

StaticResult solve_static(MechanicalSystem& system, LinearSolver& solver, const StaticOptions& options,
                          Eigen::VectorXd u) {
  if (options.load_steps < 1) throw InputError("solve_static: load_steps must be >= 1");
  if (options.max_cuts < 0 || options.max_cuts > 30) throw InputError("solve_static: max_cuts must be in [0, 30]");
  StaticResult r;
  r.u = u.size() ? std::move(u) : Eigen::VectorXd::Zero(system.size());
  if (r.u.size() != system.size())
    throw InputError("solve_static: the initial guess has " + std::to_string(r.u.size()) + " entries, not " +
                     std::to_string(system.size()));
  solver.analyze(system.model().pattern, matrix_properties(system.model(), system.symmetric_tangent()));
  EquilibriumProblem problem(solver, r);
  problem.use_system(system);
  // At the system's time: its loads, and a prescribed motion's displacement
  // (scaled with the load factor), without inertial coupling.
  if (system.has_motion()) system.set_static_motion(1.0);
  const Eigen::VectorXd f_ext = system.external_force();
  if (system.is_linear()) {
    // K u = f in one solve: load steps would change nothing but the cost.
    NewtonOptions newton = options.newton;
    newton.single_iteration = true;
    problem.set_load(f_ext);
    const NewtonResult result = solve_newton(problem, r.u, newton);
    r.load_factor = 1;
    r.load_steps = 1;
    finish(problem, r);
    r.steps.push_back({1.0, result.iterations, r.residual_norm});
    if (options.observer) options.observer(r.steps.back(), r.u);
    return r;
  }
  problem.set_unloaded(f_ext.norm() == 0);
  LoadStepper stepper(problem, f_ext, options, r);
  const int n = options.load_steps;
  for (int k = 0; k < n; ++k) stepper.advance(double(k) / n, double(k + 1) / n, 0);
  finish(problem, r);
  return r;
}

StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver) {
  StaticResult r;
  Timer t;
  CscMatrix K;
  assemble_stiffness(model, K);
  r.seconds_assembly = t.seconds();
  solver.analyze(K, matrix_properties(model, true));
  EquilibriumProblem problem(solver, r);
  problem.use_fixed(K);
  problem.set_load(f);
  r.u = Eigen::VectorXd::Zero(model.num_free());
  // One Newton iteration from u = 0 is the solve K u = f.
  NewtonOptions newton;
  newton.single_iteration = true;
  const NewtonResult result = solve_newton(problem, r.u, newton);
  r.load_factor = 1;
  r.load_steps = 1;
  finish(problem, r);
  r.steps.push_back({1.0, result.iterations, r.residual_norm});
  return r;
}

}  // namespace bbfem
