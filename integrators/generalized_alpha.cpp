#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/integrators/generalized_alpha.hpp>

#include <bbfem/integrators/details/step_matrix.hpp>
#include <bbfem/linalg/newton.hpp>
#include <bbfem/linalg/solver_choice.hpp>
#include <bbfem/util/error.hpp>

#include <cmath>
#include <limits>
#include <sstream>

namespace bbfem {

GeneralizedAlphaParameters GeneralizedAlphaParameters::from_rho_inf(double rho) {
  if (!(rho >= 0 && rho <= 1)) {
    std::ostringstream s;
    s << "generalized-alpha: rho_inf must be in [0, 1], got " << rho;
    throw InputError(s.str(), {}, 0, "rho_inf");
  }
  // Chung & Hulbert 1993: alpha_m, alpha_f from rho_inf (the spectral
  // radius at infinite frequency), gamma for second order, beta for the
  // most high-frequency dissipation with the least low-frequency one.
  GeneralizedAlphaParameters p;
  p.alpha_m = (2 * rho - 1) / (rho + 1);
  p.alpha_f = rho / (rho + 1);
  p.gamma = 0.5 - p.alpha_m + p.alpha_f;
  const double s = 1 - p.alpha_m + p.alpha_f;
  p.beta = 0.25 * s * s;
  return p;
}

/// One step's balance g(x) = 0 for x = a_{n+1}, for the shared Newton
/// solver (the header's file comment has the Newton matrix and the merit):
///   g = M a_mid + D(u_mid) v_mid + f(u_mid) - f_ext,
/// mid: a at t_{n+1-alpha_m}, u and v at t_{n+1-alpha_f}.
class GeneralizedAlpha::StepProblem final : public NewtonProblem {
 public:
  StepProblem(MechanicalSystem& system, LinearSolver& solver, const GeneralizedAlphaParameters& parameters,
              GeneralizedAlphaStats& stats)
      : system_(system),
        p_(parameters),
        matrix_(system, solver, stats.linear_setups, stats.seconds_factorization, stats.seconds_solve) {}

  /// The step of size h starts at (u, v, a).
  void begin(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& a, double h) {
    u_ = &u;
    v_ = &v;
    a_ = &a;
    h_ = h;
    // A new h forgets the factored matrix.
    matrix_.begin(1 - p_.alpha_m, (1 - p_.alpha_f) * p_.gamma * h, (1 - p_.alpha_f) * p_.beta * h * h,
                  system_.options().tangent);
    // Newmark's u_{n+1} = u_n + h v_n + h^2 (1/2 - beta) a_n + beta h^2 a_{n+1}
    // and v_{n+1} = v_n + h (1 - gamma) a_n + gamma h a_{n+1}: the parts
    // known at the start of the step.
    u_known_ = u + h * v + (h * h * (0.5 - p_.beta)) * a;
    v_known_ = v + (h * (1 - p_.gamma)) * a;
  }

  /// The a_{n+1} for which u_{n+1} = u_n: Newton's start, so that its
  /// first iteration linearizes about the state at the start of the step.
  Eigen::VectorXd initial_guess() const { return (*u_ - u_known_) / (p_.beta * h_ * h_); }

  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& g) override {
    points(x);
    system_.internal_force(u_mid_, f_);
    assemble_residual(g);
  }

  void setup(const Eigen::VectorXd& x, Eigen::VectorXd* g) override {
    points(x);
    matrix_.setup(u_mid_, g ? &f_ : nullptr);
    if (g) assemble_residual(*g);
  }

  /// After a failed attempt: the retry sets its matrix up afresh.
  void forget() { matrix_.forget(); }

  bool may_lag() override { return matrix_.may_lag(); }

  /// The incremental potential Pi(x) whose gradient is g, when there is
  /// one (f the gradient of E, not the paper force; D constant). Each term's
  /// gradient is its force times d(point)/dx, which the divisors cancel.
  bool merit(const Eigen::VectorXd& x, double& value) override {
    if (!system_.symmetric_tangent() || system_.damping_rotates()) return false;
    points(x);
    system_.mass().multiply(a_mid_, work_);
    value = 0.5 * a_mid_.dot(work_) / (1 - p_.alpha_m) +
            system_.elastic_energy(u_mid_) / ((1 - p_.alpha_f) * p_.beta * h_ * h_) -
            system_.external_force().dot(x);
    if (system_.has_damping()) {
      system_.damping_force(u_mid_, v_mid_, work_);
      value += 0.5 * v_mid_.dot(work_) / ((1 - p_.alpha_f) * p_.gamma * h_);
    }
    return true;
  }

  void solve(Eigen::VectorXd& rhs) override { matrix_.solve(rhs); }

  /// The state at t_{n+1} and at the intermediate points for x = a_{n+1}
  /// (after points(x)).
  void points(const Eigen::VectorXd& x) {
    u_new_ = u_known_ + (p_.beta * h_ * h_) * x;
    v_new_ = v_known_ + (p_.gamma * h_) * x;
    u_mid_ = (1 - p_.alpha_f) * u_new_ + p_.alpha_f * *u_;
    v_mid_ = (1 - p_.alpha_f) * v_new_ + p_.alpha_f * *v_;
    a_mid_ = (1 - p_.alpha_m) * x + p_.alpha_m * *a_;
  }
  const Eigen::VectorXd& u_new() const { return u_new_; }
  const Eigen::VectorXd& v_new() const { return v_new_; }
  const Eigen::VectorXd& u_mid() const { return u_mid_; }
  const Eigen::VectorXd& v_mid() const { return v_mid_; }
  const Eigen::VectorXd& a_mid() const { return a_mid_; }

 private:
  // g = M a_mid + D(u_mid) v_mid + f(u_mid) - f_ext, f(u_mid) in f_.
  void assemble_residual(Eigen::VectorXd& g) {
    system_.mass().multiply(a_mid_, g);
    g += f_ - system_.external_force();
    if (system_.has_damping()) {
      system_.damping_force(u_mid_, v_mid_, work_);
      g += work_;
    }
  }

  MechanicalSystem& system_;
  const GeneralizedAlphaParameters& p_;
  details::StepMatrix matrix_;
  double h_ = 0;
  const Eigen::VectorXd* u_ = nullptr;
  const Eigen::VectorXd* v_ = nullptr;
  const Eigen::VectorXd* a_ = nullptr;
  Eigen::VectorXd u_known_, v_known_, u_new_, v_new_, u_mid_, v_mid_, a_mid_, f_, work_;
};

GeneralizedAlpha::GeneralizedAlpha(MechanicalSystem& system, const GeneralizedAlphaOptions& options,
                                   std::unique_ptr<LinearSolver> solver)
    : FixedStepIntegrator("generalized-alpha", options.dt, options.control),
      system_(system),
      options_(options),
      parameters_(GeneralizedAlphaParameters::from_rho_inf(options.rho_inf)),
      solver_(solver ? std::move(solver)
                     : make_linear_solver(LinearSolverKind::automatic, system.size(), system.symmetric_tangent())) {
  if (!(options.tol > 0)) throw InputError("generalized-alpha: tol must be > 0");
  if (options.max_iterations < 1) throw InputError("generalized-alpha: max_iterations must be >= 1");
  if (!(options.lag_ratio >= 0 && options.lag_ratio < 1))
    throw InputError("generalized-alpha: lag_ratio must be in [0, 1)");
  solver_->analyze(system.model().pattern, matrix_properties(system.model(), system.symmetric_tangent()));
  problem_ = std::make_unique<StepProblem>(system_, *solver_, parameters_, stats_);
}

GeneralizedAlpha::~GeneralizedAlpha() = default;

void GeneralizedAlpha::start(const State& state) {
  if (state.u.size() != system_.size())
    throw InputError("generalized-alpha: the state has " + std::to_string(state.u.size()) + " entries, the system " +
                     std::to_string(system_.size()));
  // a_0 from the equations of motion at the start: M a_0 = f_ext - f(u_0) - D(u_0) v_0.
  try {
    if (!mass_solver_) {
      mass_solver_ = solver_->another();
      MatrixProperties properties;
      properties.symmetric = true;
      mass_solver_->analyze(system_.mass(), properties);
      mass_solver_->factor(system_.mass());
    }
    Eigen::VectorXd r;
    system_.set_time(state.t, Side::after);
    system_.residual(state.u, state.v, Eigen::VectorXd::Zero(state.u.size()), r);
    r = -r;
    mass_solver_->solve(r);
    if (!r.allFinite()) throw StateError("the initial acceleration is not finite");
    a_ = std::move(r);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    std::ostringstream s;
    s << "generalized-alpha: the initial acceleration at t = " << state.t << ": " << e.what();
    throw IntegrationError(s.str(), state.t, summary());
  }
}

void GeneralizedAlpha::set_private_state(const Eigen::VectorXd& a) {
  if (a.size() != system_.size())
    throw InputError("generalized-alpha: the private state (the acceleration) has " + std::to_string(a.size()) +
                     " entries, the system " + std::to_string(system_.size()));
  a_ = a;
}

void GeneralizedAlpha::attempt_step(Eigen::VectorXd& u, Eigen::VectorXd& v, double h) {
  if (a_.size() != u.size())
    throw InputError("generalized-alpha: the state has " + std::to_string(u.size()) + " entries, the system " +
                     std::to_string(a_.size()));
  NewtonOptions newton;
  newton.tol = options_.tol;
  newton.max_iterations = options_.max_iterations;
  newton.lag_ratio = options_.lag_ratio;
  // The balance at t_{n+1-alpha_f} (Chung & Hulbert 1993, eq. 6: the
  // loads there, here with the prescribed motion at the same time).
  const double t_mid = step_time() + (1 - parameters_.alpha_f) * h;
  system_.set_time(t_mid, Side::before);
  problem_->begin(u, v, a_, h);
  Eigen::VectorXd x = problem_->initial_guess();
  NewtonResult result;
  try {
    result = solve_newton(*problem_, x, newton);
  } catch (const InputError&) {
    throw;
  } catch (const Error&) {
    ++stats_.convergence_failures;
    stats_.newton_iterations += newton.max_iterations;
    problem_->forget();
    throw;
  }
  stats_.newton_iterations += result.iterations;
  stats_.last_iterations = result.iterations;
  stats_.last_residuals = std::move(result.residuals);
  problem_->points(x);
  if (!problem_->u_new().allFinite() || !problem_->v_new().allFinite()) throw StateError("the state is not finite");
  // Booked before u and v change: the midpoint values refer to the step's start.
  if (system_.has_damping()) dissipated_ += h * system_.dissipation_power(problem_->u_mid(), problem_->v_mid());
  last_u_mid_ = problem_->u_mid();
  last_v_mid_ = problem_->v_mid();
  last_a_mid_ = problem_->a_mid();
  last_t_mid_ = t_mid;
  u = problem_->u_new();
  v = problem_->v_new();
  a_ = std::move(x);
  ++stats_.steps;
}

double GeneralizedAlpha::residual_norm() {
  if (last_u_mid_.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  system_.set_time(last_t_mid_, Side::before);
  Eigen::VectorXd r, f, d;
  system_.mass().multiply(last_a_mid_, r);
  system_.internal_force(last_u_mid_, f);
  system_.damping_force(last_u_mid_, last_v_mid_, d);
  return (r + d + f - system_.external_force()).norm();
}

void GeneralizedAlpha::method_summary(IntegratorSummary& s) const {
  s.newton_iterations = stats_.newton_iterations;
  s.jacobian_evaluations = stats_.linear_setups;
  s.linear_setups = stats_.linear_setups;
  s.linear_iterations = solver_->stats().iterations;
  s.convergence_failures = stats_.convergence_failures;
  s.last_order = 2;
  s.seconds_factorization = stats_.seconds_factorization;
  s.seconds_solve = stats_.seconds_solve;
}

}  // namespace bbfem
