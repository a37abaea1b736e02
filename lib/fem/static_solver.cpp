#include <bbfem/fem/static_solver.hpp>

#include <bbfem/util/timer.hpp>

namespace bbfem {

namespace {

/// f(u) - f_ext = 0 with the tangent as Newton matrix: either the system's
/// K(u), or a fixed stiffness (set_fixed) whose force is K u.
class EquilibriumProblem final : public NewtonProblem {
 public:
  EquilibriumProblem(LinearSolver& solver, const Eigen::VectorXd& f_ext, StaticResult& result)
      : solver_(solver), f_ext_(f_ext), result_(result) {}

  void use_system(MechanicalSystem& system) { system_ = &system; }
  void use_fixed(const CscMatrix& K) { fixed_ = &K; }

  void residual(const Eigen::VectorXd& u, Eigen::VectorXd& g) override {
    force(u, g);
    g -= f_ext_;
  }

  void setup(const Eigen::VectorXd& u, Eigen::VectorXd* g) override {
    const CscMatrix* K = fixed_;
    if (system_) {
      Timer t;
      system_->internal_force_and_tangent(u, f_, K_);
      result_.seconds_assembly += t.seconds();
      if (g) *g = f_ - f_ext_;
      K = &K_;
      if (system_->is_linear() && factored_) return;
    } else {
      if (g) residual(u, *g);
      if (factored_) return;
    }
    Timer t;
    solver_.factor(*K);
    result_.seconds_factorization += t.seconds();
    factored_ = true;
  }

  void solve(Eigen::VectorXd& rhs) override {
    Timer t;
    solver_.solve(rhs);
    result_.seconds_solve += t.seconds();
  }

  /// E(u) - f_ext.u when the force is the gradient of the system's elastic
  /// energy (every material but the paper force).
  bool merit(const Eigen::VectorXd& u, double& value) override {
    if (system_) {
      if (!system_->symmetric_tangent()) return false;
      value = system_->elastic_energy(u) - f_ext_.dot(u);
    } else {
      fixed_->multiply(u, f_);
      value = 0.5 * u.dot(f_) - f_ext_.dot(u);
    }
    return true;
  }

  void force(const Eigen::VectorXd& u, Eigen::VectorXd& f) {
    if (system_) system_->internal_force(u, f);
    else fixed_->multiply(u, f);
  }

 private:
  LinearSolver& solver_;
  const Eigen::VectorXd& f_ext_;
  StaticResult& result_;
  MechanicalSystem* system_ = nullptr;
  const CscMatrix* fixed_ = nullptr;
  Eigen::VectorXd f_;
  CscMatrix K_;
  bool factored_ = false;
};

void finish(EquilibriumProblem& problem, const Eigen::VectorXd& f_ext, const NewtonResult& newton,
            StaticResult& r) {
  r.newton_iterations = newton.iterations;
  Eigen::VectorXd g;
  problem.residual(r.u, g);
  r.residual_norm = g.norm();
  const double fn = f_ext.norm();
  r.relative_residual = fn > 0 ? r.residual_norm / fn : r.residual_norm;
}

}  // namespace

StaticResult solve_static(MechanicalSystem& system, LinearSolver& solver, const NewtonOptions& newton,
                          Eigen::VectorXd u) {
  StaticResult r;
  r.u = u.size() ? std::move(u) : Eigen::VectorXd::Zero(system.size());
  MatrixProperties properties;
  properties.symmetric = system.symmetric_tangent();
  solver.analyze(system.model().pattern, properties);
  EquilibriumProblem problem(solver, system.external_force(), r);
  problem.use_system(system);
  NewtonOptions options = newton;
  options.single_iteration = options.single_iteration || system.is_linear();  // K u = f in one solve
  const NewtonResult result = solve_newton(problem, r.u, options);
  finish(problem, system.external_force(), result, r);
  return r;
}

StaticResult solve_linear_static(const Model& model, const Eigen::VectorXd& f, LinearSolver& solver) {
  StaticResult r;
  Timer t;
  CscMatrix K;
  assemble_stiffness(model, K);
  r.seconds_assembly = t.seconds();
  MatrixProperties properties;
  properties.symmetric = true;
  solver.analyze(K, properties);
  EquilibriumProblem problem(solver, f, r);
  problem.use_fixed(K);
  r.u = Eigen::VectorXd::Zero(model.num_free());
  // One Newton iteration from u = 0 is the solve K u = f.
  NewtonOptions newton;
  newton.single_iteration = true;
  const NewtonResult result = solve_newton(problem, r.u, newton);
  finish(problem, f, result, r);
  return r;
}

}  // namespace bbfem
