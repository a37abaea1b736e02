#include <bbfem/integrators/ida_integrator.hpp>

#include <bbfem/fem/matrix_properties.hpp>
#include <bbfem/integrators/details/condensed_newton.hpp>
#include <bbfem/integrators/details/sundials_adapter.hpp>
#include <bbfem/integrators/details/sundials_support.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <limits>
#include <optional>

namespace bbfem {

using namespace sundials;

namespace {

void validate(const IdaOptions& o) {
  validate_common("IdaOptions", common_settings(o));
  if (o.max_order < 1 || o.max_order > 5)
    throw InputError("IdaOptions::max_order: must be in 1..5 (2 for undamped scenes, see ida_integrator.hpp)", {}, 0,
                     "max_order");
  if (!(o.delta_cj_lsetup >= 0))
    throw InputError("IdaOptions::delta_cj_lsetup: must be >= 0 (0: SUNDIALS' 0.25)", {}, 0, "delta_cj_lsetup");
  if (!(o.init_step >= 0)) throw InputError("IdaOptions::init_step: must be >= 0 (0: IDA's estimate)", {}, 0, "init_step");
}

/// SUNNonlinSol_Newton with callLSetup forced on: IDA then re-evaluates and
/// refactors the Newton matrix at every nonlinear solve.
int newton_with_setup(SUNNonlinearSolver NLS, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
                      booleantype /*callLSetup*/, void* mem) {
  return SUNNonlinSolSolve_Newton(NLS, y0, ycor, w, tol, SUNTRUE, mem);
}

}  // namespace

struct IdaIntegrator::Impl final : Adapter {
  IdaOptions options;  // as given, with the default atol_velocity filled in

  // Declared in dependency order: members are destroyed in reverse, so the
  // IDA memory goes first (and the context, in Adapter, last).
  Vector yp;
  std::unique_ptr<LinearSolver> mass_solver;  // M a0 = ... at each (re)start
  bool mass_factored = false;
  std::optional<CondensedNewton> condensed;  // unless full2n
  // full2n: the 2n x 2n Newton matrix and SUNLinSol_KLU.
  std::optional<BlockPattern> pattern;
  Matrix J;
  LinearSolverTimes times;
  LinearSolverPtr klu2n;
  NonlinearSolverPtr nonlinear_solver;  // only with jacobian_every_step
  IdaMem mem;

  Eigen::VectorXd vp, a0;
  CscMatrix B;

  Impl(MechanicalSystem& s, const IdaOptions& o, std::unique_ptr<LinearSolver> solver)
      : Adapter(s, "IDA", (validate(o), common_settings(o))), options(o) {
    options.atol_velocity = settings.atol_velocity;
    yp = make_vector(2 * n, context.get());
    // The condensed path without a solver given: the automatic choice.
    if (!solver && !o.full2n)
      solver = make_linear_solver(LinearSolverKind::automatic, s.size(), s.symmetric_tangent(), true, o.ordering,
                                  adaptive_iterative_options(o.rtol));
    // M a0 = ... by a solver of the kind given for A.
    mass_solver = solver ? solver->another() : make_klu_solver(o.ordering);
    if (o.full2n) {
      pattern.emplace(system.model().pattern, true);
      J = pattern->make_matrix(context.get());
      klu2n = make_timed_klu(y.get(), J.get(), o.ordering, context.get(), &times);
    } else {
      condensed.emplace(system, NewtonForm::ida, K, std::move(solver), guard, context.get());
    }
  }

  /// Consistent y'(t0) = [v0; a0] with M a0 = f_ext - f(u0) - D v0.
  void consistent_derivative() {
    if (!mass_factored) {
      mass_solver->analyze(system.mass(), matrix_properties(system.model(), true));
      mass_solver->factor(system.mass());
      mass_factored = true;
    }
    const auto yv = view(y.get());
    u = yv.head(n);
    v = yv.tail(n);
    system.internal_force(u, f);
    a0 = system.external_force() - f;
    if (system.has_damping()) {
      system.damping_force(u, v, damping);
      a0 -= damping;
    }
    mass_solver->solve(a0);
    view(yp.get()) << v, a0;
  }

  void start(double t0, bool first) override {
    consistent_derivative();
    invalidate_tangent();
    if (!first) {
      check(IDAReInit(mem.get(), t0, y.get(), yp.get()), "IDAReInit");
      return;
    }
    mem.reset(check_created(IDACreate(context.get()), "IDACreate"));
    check(IDASetErrHandlerFn(mem.get(), &ErrorMessage::handler, &message), "IDASetErrHandlerFn");
    check(IDASetUserData(mem.get(), this), "IDASetUserData");
    check(IDAInit(mem.get(), &Impl::residual_callback, t0, y.get(), yp.get()), "IDAInit");
    check(IDASVtolerances(mem.get(), options.rtol, abs_tolerances.get()), "IDASVtolerances");
    if (condensed) {
      check(IDASetLinearSolver(mem.get(), condensed->linear_solver(), condensed->matrix()), "IDASetLinearSolver");
    } else {
      check(IDASetLinearSolver(mem.get(), klu2n.get(), J.get()), "IDASetLinearSolver");
    }
    check(IDASetJacFn(mem.get(), &Impl::jacobian_callback), "IDASetJacFn");
    if (options.jacobian_every_step) {
      nonlinear_solver.reset(check_created(SUNNonlinSol_Newton(y.get(), context.get()), "SUNNonlinSol_Newton"));
      nonlinear_solver->ops->solve = newton_with_setup;
      check(IDASetNonlinearSolver(mem.get(), nonlinear_solver.get()), "IDASetNonlinearSolver");
    }
    if (options.delta_cj_lsetup > 0)
      check(IDASetDeltaCjLSetup(mem.get(), options.delta_cj_lsetup), "IDASetDeltaCjLSetup");
    check(IDASetMaxOrd(mem.get(), options.max_order), "IDASetMaxOrd");
    if (options.max_step > 0) check(IDASetMaxStep(mem.get(), options.max_step), "IDASetMaxStep");
    if (options.min_step > 0) check(IDASetMinStep(mem.get(), options.min_step), "IDASetMinStep");
    if (options.init_step > 0) check(IDASetInitStep(mem.get(), options.init_step), "IDASetInitStep");
  }

  /// F(y, y') = [u' - v; M v' + D v + f(u) - f_ext] into r.
  void residual(double t, const double* y_data, const double* yp_data, double* r_data) {
    const Eigen::Map<const Eigen::VectorXd> ypv(yp_data, 2 * n);
    Eigen::Map<Eigen::VectorXd> r(r_data, 2 * n);
    require_finite(ypv);
    forces(t, y_data);  // work = D v + f(u) - f_ext(t)
    vp = ypv.tail(n);
    system.mass().multiply_add(1.0, vp, work);
    r.head(n) = ypv.head(n) - v;
    r.tail(n) = work;
  }

  /// Evaluates K at y and hands cj to the linear solver: the condensed seam
  /// keeps cj for its setup; full2n writes [[cj I, -I], [K, cj M + D]] into A.
  void jacobian(double t, double cj, const double* y_data, SUNMatrix A) {
    at_time(t);  // a moving clamp's position enters K(u)
    update_tangent(y_data, false);
    if (condensed) {
      condensed->set_coefficient(cj);
    } else {
      system.effective_matrix(cj, 1.0, 0.0, K, B);  // cj M + D
      pattern->write(cj, -1.0, 1.0, &K, B, A);
    }
  }

  static int residual_callback(realtype t, N_Vector yy, N_Vector ypp, N_Vector rr, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run(
        [&] { self->residual(t, N_VGetArrayPointer(yy), N_VGetArrayPointer(ypp), N_VGetArrayPointer(rr)); });
  }

  static int jacobian_callback(realtype t, realtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix A, void* data,
                               N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->jacobian(t, cj, N_VGetArrayPointer(yy), A); });
  }

  int advance(double t_out, bool one_step, double* t_reached) override {
    realtype t = 0;
    const int flag = IDASolve(mem.get(), t_out, &t, y.get(), yp.get(), one_step ? IDA_ONE_STEP : IDA_NORMAL);
    *t_reached = t;
    return flag;
  }
  int dense(double t, N_Vector out) override { return IDAGetDky(mem.get(), t, 0, out); }
  double current_time() const override {
    realtype t = 0;
    IDAGetCurrentTime(mem.get(), &t);
    return t;
  }
  long current_steps() const override {
    long steps = 0;
    IDAGetNumSteps(mem.get(), &steps);
    return steps;
  }
  void set_step_limit(long steps) override { check(IDASetMaxNumSteps(mem.get(), steps), "IDASetMaxNumSteps"); }
  void set_stop_time(double t) override { check(IDASetStopTime(mem.get(), t), "IDASetStopTime"); }
  double current_step() const override {
    realtype h = 0;
    IDAGetCurrentStep(mem.get(), &h);
    return h;
  }
  IntegratorSummary integrator_counters() const override {
    IntegratorSummary st;
    void* m = mem.get();
    IDAGetNumSteps(m, &st.steps);
    IDAGetNumNonlinSolvIters(m, &st.newton_iterations);
    IDAGetNumJacEvals(m, &st.jacobian_evaluations);
    IDAGetNumErrTestFails(m, &st.error_test_failures);
    IDAGetNumNonlinSolvConvFails(m, &st.convergence_failures);
    IDAGetLastStep(m, &st.last_step);
    IDAGetLastOrder(m, &st.last_order);
    return st;
  }
  void add_linear_counters(IntegratorSummary& st) const override {
    if (condensed) {
      const LinearSolverStats& s = condensed->stats();
      st.linear_setups = s.factorizations + s.refactorizations;
      st.linear_iterations = s.iterations;
      st.seconds_factorization = s.seconds_analysis + s.seconds_factorization;
      st.seconds_solve = s.seconds_solve;
    } else {
      st.linear_setups = times.setups;
      st.seconds_factorization = times.seconds_setup;
      st.seconds_solve = times.seconds_solve;
    }
  }
  std::string flag_name(int flag) const override { return take_flag_name(IDAGetReturnFlagName(flag)); }
  const char* solve_function() const override { return "IDASolve"; }
  const char* dense_function() const override { return "IDAGetDky"; }
  int too_much_work_flag() const override { return IDA_TOO_MUCH_WORK; }

  /// J at (y, cj) in the linear solver in use, as IDA makes it (the
  /// Jacobian callback), for the diagnostics.
  void set_up_newton(const Eigen::VectorXd& y_at, double cj, SUNMatrix* A, SUNLinearSolver* S) {
    invalidate_tangent();
    *A = condensed ? condensed->matrix() : J.get();
    *S = condensed ? condensed->linear_solver() : klu2n.get();
    jacobian(system.time(), cj, y_at.data(), *A);
    invalidate_tangent();
  }

  void require_size(const Eigen::VectorXd& x, const char* what) const {
    if (x.size() != 2 * n) throw InputError(std::string("IdaIntegrator::") + what + ": expected a vector of length 2n");
  }
};

IdaIntegrator::IdaIntegrator(MechanicalSystem& system, const IdaOptions& options, std::unique_ptr<LinearSolver> solver)
    : impl_(std::make_unique<Impl>(system, options, std::move(solver))) {}

IdaIntegrator::~IdaIntegrator() = default;

void IdaIntegrator::step_to(State& state, double t_out) { impl_->step_to(state, t_out); }

double IdaIntegrator::dissipated() const { return impl_->dissipated(); }

IntegratorSummary IdaIntegrator::summary() const { return impl_->summary(); }

const LinearSolver* IdaIntegrator::linear_solver() const {
  return impl_->condensed ? &impl_->condensed->solver() : nullptr;
}

const IdaOptions& IdaIntegrator::options() const { return impl_->options; }

double IdaIntegrator::residual_norm() {
  Impl& m = *impl_;
  long steps = 0;
  if (!m.mem || IDAGetNumSteps(m.mem.get(), &steps) != IDA_SUCCESS || steps == 0)
    return std::numeric_limits<double>::quiet_NaN();
  const double t = m.current_time();
  Vector y = make_vector(2 * m.n, m.context.get()), yp = make_vector(2 * m.n, m.context.get());
  check(IDAGetDky(m.mem.get(), t, 0, y.get()), "IDAGetDky");
  check(IDAGetDky(m.mem.get(), t, 1, yp.get()), "IDAGetDky");
  Eigen::VectorXd r(2 * m.n);
  m.residual(t, N_VGetArrayPointer(y.get()), N_VGetArrayPointer(yp.get()), r.data());
  return r.tail(m.n).norm();
}

Eigen::VectorXd IdaIntegrator::residual(double t, const Eigen::VectorXd& y, const Eigen::VectorXd& yp) {
  impl_->require_size(y, "residual");
  impl_->require_size(yp, "residual");
  Eigen::VectorXd r(y.size());
  impl_->residual(t, y.data(), yp.data(), r.data());
  return r;
}

Eigen::MatrixXd IdaIntegrator::newton_matrix(double, const Eigen::VectorXd& y, double cj) {
  Impl& m = *impl_;
  m.require_size(y, "newton_matrix");
  const BlockPattern pattern(m.system.model().pattern, true);
  Matrix A = pattern.make_matrix(m.context.get());
  m.invalidate_tangent();
  m.update_tangent(y.data(), false);
  m.invalidate_tangent();
  m.system.effective_matrix(cj, 1.0, 0.0, m.K, m.B);
  pattern.write(cj, -1.0, 1.0, &m.K, m.B, A.get());
  return to_dense(A.get());
}

Eigen::VectorXd IdaIntegrator::newton_multiply(const Eigen::VectorXd& y, double cj, const Eigen::VectorXd& x) {
  Impl& m = *impl_;
  m.require_size(y, "newton_multiply");
  m.require_size(x, "newton_multiply");
  SUNMatrix A = nullptr;
  SUNLinearSolver S = nullptr;
  m.set_up_newton(y, cj, &A, &S);
  return m.multiply_with(A, x);
}

Eigen::VectorXd IdaIntegrator::newton_solve(const Eigen::VectorXd& y, double cj, const Eigen::VectorXd& b) {
  Impl& m = *impl_;
  m.require_size(y, "newton_solve");
  m.require_size(b, "newton_solve");
  SUNMatrix A = nullptr;
  SUNLinearSolver S = nullptr;
  m.set_up_newton(y, cj, &A, &S);
  return m.solve_with(S, A, b);
}

}  // namespace bbfem
