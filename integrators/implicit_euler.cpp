#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/integrators/implicit_euler.hpp>

#include <bbfem/integrators/details/step_matrix.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/util/error.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace bbfem {

/// One step's g(w) = 0, w = v+, for the shared Newton solver.
class ImplicitEuler::StepProblem final : public NewtonProblem {
 public:
  StepProblem(MechanicalSystem& system, LinearSolver& solver, ImplicitEulerStats& stats)
      : system_(system),
        stats_(stats),
        matrix_(system, solver, stats.linear_setups, stats.seconds_factorization, stats.seconds_solve) {}

  /// The step of size h starts at (u, v); the Newton matrix M + h D + h^2 K
  /// takes `tangent` (a new h or tangent forgets the factored one).
  void begin(const Eigen::VectorXd& u, const Eigen::VectorXd& v, double h, CorotationTangent tangent) {
    u_ = &u;
    v_ = &v;
    h_ = h;
    matrix_.begin(1.0, h, h * h, tangent);
  }

  /// After a failed attempt: the retry sets its matrix up afresh.
  void forget() { matrix_.forget(); }

  bool may_lag() override { return matrix_.may_lag(); }

  void residual(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    u_new_ = *u_ + h_ * w;
    system_.internal_force(u_new_, f_);
    assemble_residual(w, g);
  }

  void setup(const Eigen::VectorXd& w, Eigen::VectorXd* g) override {
    u_new_ = *u_ + h_ * w;
    matrix_.setup(u_new_, g ? &f_ : nullptr);
    if (g) assemble_residual(w, *g);
  }

  /// The incremental potential whose gradient is g (see the header),
  ///   Pi(w) = 1/2 (w - v).M (w - v) + h/2 w.D w + E(u + h w) - h f_ext.w,
  /// when there is one: a force that is the gradient of the elastic energy
  /// (not the paper force) and a constant D (mass damping, or a linear
  /// material's stiffness damping: not a rotating one, whose D(u) w has no
  /// potential).
  bool merit(const Eigen::VectorXd& w, double& value) override {
    if (!system_.symmetric_tangent() || system_.damping_rotates()) return false;
    u_new_ = *u_ + h_ * w;
    const Eigen::VectorXd dw = w - *v_;
    system_.mass().multiply(dw, work_);
    value = 0.5 * dw.dot(work_) + system_.elastic_energy(u_new_) - h_ * system_.external_force().dot(w);
    if (system_.has_damping()) {
      system_.damping_force(u_new_, w, work_);
      value += 0.5 * h_ * w.dot(work_);
    }
    return true;
  }

  /// ||M w|| + ||M v|| + h (F_s(u+) + ||f_ext|| + ||D w||), F_s the
  /// internal force's round-off scale (MechanicalSystem::internal_force_scale):
  /// the terms g sums.
  double residual_scale(const Eigen::VectorXd& w) override {
    u_new_ = *u_ + h_ * w;
    system_.mass().multiply(w, work_);
    double scale = work_.norm();
    system_.mass().multiply(*v_, work_);
    scale += work_.norm();
    double forces = system_.internal_force_scale(u_new_) + system_.external_force().norm();
    if (system_.has_damping()) {
      system_.damping_force(u_new_, w, work_);
      forces += work_.norm();
    }
    return scale + h_ * forces;
  }

  void solve(Eigen::VectorXd& rhs) override {
    matrix_.solve(rhs);
    ++stats_.newton_iterations;  // one solve per iteration, failed steps' included
  }

 private:
  // g = M (w - v) + h (D(u+) w + f(u+) - f_ext), f(u+) in f_.
  void assemble_residual(const Eigen::VectorXd& w, Eigen::VectorXd& g) {
    system_.mass().multiply(w - *v_, g);
    system_.damping_force(u_new_, w, work_);
    g += h_ * (work_ + f_ - system_.external_force());
  }

  MechanicalSystem& system_;
  ImplicitEulerStats& stats_;
  details::StepMatrix matrix_;
  double h_ = 0;
  const Eigen::VectorXd* u_ = nullptr;
  const Eigen::VectorXd* v_ = nullptr;
  Eigen::VectorXd u_new_, f_, work_;
};

ImplicitEuler::ImplicitEuler(MechanicalSystem& system, const ImplicitEulerOptions& options,
                             std::unique_ptr<LinearSolver> solver)
    : FixedStepIntegrator("implicit Euler", options.dt, options.control),
      system_(system),
      options_(options),
      solver_(solver ? std::move(solver)
                     : make_linear_solver(LinearSolverKind::automatic, system.size(), system.symmetric_tangent())) {
  if (!(options.tol > 0)) throw InputError("implicit Euler: tol must be > 0");
  if (!(options.atol >= 0)) throw InputError("implicit Euler: atol must be >= 0");
  if (options.max_iterations < 1) throw InputError("implicit Euler: max_iterations must be >= 1");
  if (!(options.lag_ratio >= 0 && options.lag_ratio < 1))
    throw InputError("implicit Euler: lag_ratio must be in [0, 1)");
  solver_->analyze(system.model().pattern, matrix_properties(system.model(), system.symmetric_tangent()));
  problem_ = std::make_unique<StepProblem>(system_, *solver_, stats_);
}

ImplicitEuler::~ImplicitEuler() = default;

void ImplicitEuler::start(const State& state) {
  if (state.u.size() != system_.size())
    throw InputError("implicit Euler: the state has " + std::to_string(state.u.size()) + " entries, the system " +
                     std::to_string(system_.size()));
}

void ImplicitEuler::attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) {
  take_step(u, v, h, !options_.full_newton);
}

bool ImplicitEuler::fallback_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) {
  if (!options_.full_newton) return false;  // its attempt was the fallback already
  take_step(u, v, h, true);
  return true;
}

void ImplicitEuler::take_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h, bool linearized) {
  // Newton on g(w) for w = v+, from w = 0 (u+ = u): its first iteration,
  // with the semidefinite tangent, is the linearized scheme, where that
  // variant (and the fallback of full Newton) stops.
  NewtonOptions newton;
  newton.tol = options_.tol;
  newton.atol = options_.atol;
  newton.step_tol = options_.tol;
  newton.max_iterations = options_.max_iterations;
  newton.single_iteration = linearized;
  newton.lag_ratio = options_.lag_ratio;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(v.size());
  // The balance at t_{n+1}: loads and prescribed motion there, with the
  // slopes of the step's own segment at a kink.
  const double t_end = step_time() + h;
  system_.set_time(t_end, Side::before);
  problem_->begin(u, v, h, linearized ? system_.semidefinite_tangent() : tangent());
  NewtonResult result;
  try {
    result = solve_newton(*problem_, w, newton);
  } catch (const InputError&) {
    throw;
  } catch (const Error&) {
    ++stats_.convergence_failures;
    problem_->forget();
    throw;
  }
  stats_.last_residuals = std::move(result.residuals);
  const Eigen::VectorXd u_new = u + h * w;
  if (!u_new.allFinite() || !w.allFinite()) throw StateError("the state is not finite");
  last_step_.v_start = v;
  last_step_.h = h;
  last_step_.t = t_end;
  u = u_new;
  v = w;
  last_step_.u = u;
  last_step_.v = v;
  ++stats_.steps;
  stats_.iterations_per_step.push_back(result.iterations);
  if (system_.has_damping()) dissipated_ += h * system_.dissipation_power(u, v);
}

double ImplicitEuler::residual_norm() {
  if (last_step_.h == 0) return std::numeric_limits<double>::quiet_NaN();
  const auto& [u, v, v_start, h, t] = last_step_;
  system_.set_time(t, Side::before);
  Eigen::VectorXd r, f, d;
  system_.mass().multiply((v - v_start) / h, r);
  system_.internal_force(u, f);
  system_.damping_force(u, v, d);
  return (r + d + f - system_.external_force()).norm();
}

CorotationTangent ImplicitEuler::tangent() const {
  return options_.full_newton ? system_.options().tangent : system_.semidefinite_tangent();
}

void ImplicitEuler::method_summary(IntegratorSummary& s) const {
  s.newton_iterations = stats_.newton_iterations;
  s.jacobian_evaluations = stats_.linear_setups;
  s.linear_setups = stats_.linear_setups;
  s.linear_iterations = solver_->stats().iterations;
  s.convergence_failures = stats_.convergence_failures;
  s.last_order = 1;
  s.seconds_factorization = stats_.seconds_factorization;
  s.seconds_solve = stats_.seconds_solve;
}

}  // namespace bbfem
