#include <bbfem/integrators/ida_stepper.hpp>

#include <bbfem/integrators/details/sundials_support.hpp>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace bbfem {

using namespace sundials;

IdaOptions ida_options(const IntegratorSpec& spec) {
  IdaOptions o;
  o.rtol = spec.rtol;
  o.atol = spec.atol;
  o.max_order = spec.max_order;
  o.max_step = spec.max_step;
  return o;
}

namespace {

void validate(const IdaOptions& o) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("IDA: " + what); };
  if (!(o.rtol > 0)) fail("rtol must be > 0");
  if (!(o.atol > 0)) fail("atol must be > 0");
  if (o.max_order < 1 || o.max_order > 5) fail("max_order must be in 1..5");
  if (!(o.max_step >= 0)) fail("max_step must be >= 0");
  if (!(o.init_step >= 0)) fail("init_step must be >= 0");
  if (o.max_steps < 1) fail("max_steps must be >= 1");
}

/// SUNNonlinSol_Newton with callLSetup forced on: IDA then re-evaluates and
/// refactors the Newton matrix at every nonlinear solve.
int newton_with_setup(SUNNonlinearSolver NLS, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
                      booleantype /*callLSetup*/, void* mem) {
  return SUNNonlinSolSolve_Newton(NLS, y0, ycor, w, tol, SUNTRUE, mem);
}

std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string s = name ? name : "?";
  std::free(name);
  return s;
}

}  // namespace

struct IdaStepper::Impl {
  MechanicalSystem& system;
  const IdaOptions options;
  const int n;
  double t = 0;  // the latest output time
  DissipationLedger ledger;  // damping work, only with damping
  CallbackGuard guard;
  ErrorMessage message;

  // Declared in dependency order: members are destroyed in reverse, so the
  // IDA memory goes first and the context last.
  Context context;
  Vector y, yp;
  Vector dense_y;  // y(t) at the quadrature nodes, only with damping
  BlockPattern pattern;
  Matrix J;
  LinearSolverTimes times;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr nonlinear_solver;  // only with jacobian_every_step
  IdaMem mem;

  // Work space of the callbacks.
  Eigen::VectorXd u, v, vp, f, work, damping;
  CscMatrix K, B;
  bool tangent_valid = false;

  Impl(MechanicalSystem& s, LinearSolver& solver, const IdaOptions& o, const Eigen::VectorXd& u0,
       const Eigen::VectorXd& v0)
      : system(s), options(o), n(s.size()), context(make_context()), pattern(s.model().pattern, true) {
    validate(o);
    if (u0.size() != n || v0.size() != n) throw std::invalid_argument("IDA: initial state of the wrong size");
    y = make_vector(2 * n, context.get());
    yp = make_vector(2 * n, context.get());
    view(y.get()) << u0, v0;
    // Consistent y'(0): u' = v0 and M a0 = f_ext - f(u0) - D v0.
    Eigen::VectorXd a0;
    system.internal_force(u0, f);
    system.damping_force(u0, v0, damping);
    a0 = system.external_force() - f - damping;
    solver.analyze(system.mass());
    solver.factor(system.mass());
    solver.solve(a0);
    view(yp.get()) << v0, a0;
    if (system.has_damping()) dense_y = make_vector(2 * n, context.get());

    mem.reset(check_created(IDACreate(context.get()), "IDACreate"));
    check(IDASetErrHandlerFn(mem.get(), &ErrorMessage::handler, &message), "IDASetErrHandlerFn");
    check(IDASetUserData(mem.get(), this), "IDASetUserData");
    check(IDAInit(mem.get(), &Impl::residual_callback, 0.0, y.get(), yp.get()), "IDAInit");
    check(IDASStolerances(mem.get(), o.rtol, o.atol), "IDASStolerances");
    J = pattern.make_matrix(context.get());
    linear_solver = make_timed_klu(y.get(), J.get(), o.ordering, context.get(), &times);
    check(IDASetLinearSolver(mem.get(), linear_solver.get(), J.get()), "IDASetLinearSolver");
    check(IDASetJacFn(mem.get(), &Impl::jacobian_callback), "IDASetJacFn");
    if (o.jacobian_every_step) {
      nonlinear_solver.reset(check_created(SUNNonlinSol_Newton(y.get(), context.get()), "SUNNonlinSol_Newton"));
      nonlinear_solver->ops->solve = newton_with_setup;
      check(IDASetNonlinearSolver(mem.get(), nonlinear_solver.get()), "IDASetNonlinearSolver");
    }
    check(IDASetMaxOrd(mem.get(), o.max_order), "IDASetMaxOrd");
    if (o.max_step > 0) check(IDASetMaxStep(mem.get(), o.max_step), "IDASetMaxStep");
    if (o.init_step > 0) check(IDASetInitStep(mem.get(), o.init_step), "IDASetInitStep");
    check(IDASetMaxNumSteps(mem.get(), o.max_steps), "IDASetMaxNumSteps");
  }

  /// F(y, y') into r.
  void residual(const double* y_data, const double* yp_data, double* r_data) {
    const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n), ypv(yp_data, 2 * n);
    Eigen::Map<Eigen::VectorXd> r(r_data, 2 * n);
    require_finite(yv);
    require_finite(ypv);
    u = yv.head(n);
    v = yv.tail(n);
    vp = ypv.tail(n);
    system.internal_force(u, f);  // refreshes the rotations
    require_inverted_at_most(system, options.max_inverted_elements);
    system.mass().multiply(vp, work);
    work += f - system.external_force();
    if (system.has_damping()) {
      system.damping_force(u, v, damping);
      work += damping;
    }
    r.head(n) = ypv.head(n) - v;
    r.tail(n) = work;
  }

  /// The Newton matrix [[cj I, -I], [K, cj M + D]] at y into A.
  void jacobian(double cj, const double* y_data, SUNMatrix A) {
    const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n);
    require_finite(yv);
    // A linear material's K never changes.
    if (!(system.is_linear() && tangent_valid)) {
      u = yv.head(n);
      system.internal_force_and_tangent(u, f, K);
      tangent_valid = true;
    }
    system.effective_matrix(cj, 1.0, 0.0, K, B);  // cj M + D
    pattern.write(cj, -1.0, 1.0, &K, B, A);
  }

  static int residual_callback(realtype, N_Vector yy, N_Vector ypp, N_Vector rr, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run(
        [&] { self->residual(N_VGetArrayPointer(yy), N_VGetArrayPointer(ypp), N_VGetArrayPointer(rr)); });
  }

  static int jacobian_callback(realtype, realtype cj, N_Vector yy, N_Vector, N_Vector, SUNMatrix A, void* data,
                               N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->jacobian(cj, N_VGetArrayPointer(yy), A); });
  }

  StepperStatus status() const {
    StepperStatus st;
    void* m = mem.get();
    IDAGetNumSteps(m, &st.steps);
    IDAGetNumNonlinSolvIters(m, &st.newton_iterations);
    IDAGetNumJacEvals(m, &st.jacobian_evaluations);
    IDAGetNumLinSolvSetups(m, &st.linear_setups);
    IDAGetNumErrTestFails(m, &st.error_test_failures);
    IDAGetNumNonlinSolvConvFails(m, &st.convergence_failures);
    IDAGetLastStep(m, &st.last_step);
    IDAGetLastOrder(m, &st.last_order);
    st.seconds_factorization = times.seconds_setup;
    st.seconds_solve = times.seconds_solve;
    return st;
  }

  /// Throws the failure of IDA function `function` that returned `flag`.
  [[noreturn]] void fail(const char* function, int flag) {
    realtype t_current = t;
    IDAGetCurrentTime(mem.get(), &t_current);
    throw std::runtime_error(solve_failure(function, flag, flag_name(flag), t_current, status(), message, guard));
  }

  void solve(double t_out, realtype* t_reached, int mode) {
    const int flag = IDASolve(mem.get(), t_out, t_reached, y.get(), yp.get(), mode);
    guard.rethrow_if_any();
    if (flag < 0) fail("IDASolve", flag);
  }

  /// With damping: IDA_ONE_STEP steps with the damping work summed over
  /// each step (step_with_dissipation), then IDA_NORMAL returns y(t_out)
  /// from the interpolating polynomial without stepping.
  void step_with_dissipation(double t_out, realtype* t_reached) {
    OneStepper ida;
    ida.current_time = [&] {
      realtype tn = 0;
      check(IDAGetCurrentTime(mem.get(), &tn), "IDAGetCurrentTime");
      return double(tn);
    };
    ida.steps = [&] {
      long nst = 0;
      check(IDAGetNumSteps(mem.get(), &nst), "IDAGetNumSteps");
      return nst;
    };
    ida.step = [&] {
      realtype t_step = 0;
      solve(t_out, &t_step, IDA_ONE_STEP);
    };
    ida.dense = [&](double tq, N_Vector out) {
      const int flag = IDAGetDky(mem.get(), tq, 0, out);
      if (flag < 0) fail("IDAGetDky", flag);
    };
    ida.too_much_work = [&](double tn) {
      message.text = "at t = " + std::to_string(tn) + ", mxstep steps taken before reaching tout";
      fail("IDASolve", IDA_TOO_MUCH_WORK);
    };
    sundials::step_with_dissipation(system, t_out, options.max_steps, ida, dense_y.get(), ledger);
    solve(t_out, t_reached, IDA_NORMAL);
  }

  void advance_to(double t_out, Eigen::VectorXd& u_out, Eigen::VectorXd& v_out) {
    if (t_out > t) {
      message.text.clear();
      realtype t_reached = t;
      if (system.has_damping()) {
        step_with_dissipation(t_out, &t_reached);
      } else {
        // IDA_NORMAL: IDA steps past t_out and interpolates y(t_out).
        solve(t_out, &t_reached, IDA_NORMAL);
      }
      t = t_reached;
    }
    const auto yv = view(y.get());
    u_out = yv.head(n);
    v_out = yv.tail(n);
  }
};

IdaStepper::IdaStepper(MechanicalSystem& system, LinearSolver& solver, const IdaOptions& options,
                       const Eigen::VectorXd& u0, const Eigen::VectorXd& v0)
    : impl_(std::make_unique<Impl>(system, solver, options, u0, v0)) {}

IdaStepper::~IdaStepper() = default;

void IdaStepper::advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) { impl_->advance_to(t_out, u, v); }

double IdaStepper::time() const { return impl_->t; }

double IdaStepper::dissipated() const { return impl_->ledger.dissipated; }

StepperStatus IdaStepper::status() const { return impl_->status(); }

nlohmann::json IdaStepper::settings() const {
  const IdaOptions& o = impl_->options;
  return {{"rtol", o.rtol},
          {"atol", o.atol},
          {"max_order", o.max_order},
          {"max_step", o.max_step},
          {"linear_solver", "SUNLinSol_KLU on the 2n x 2n Newton matrix"},
          {"ordering", ordering_name(o.ordering)},
          {"jacobian", o.jacobian_every_step
                           ? "every step"
                           : "when cj changes by a factor outside (0.6, 1.67) or Newton fails (SUNDIALS default)"},
          {"max_inverted_elements", o.max_inverted_elements}};
}

Eigen::VectorXd IdaStepper::residual(double, const Eigen::VectorXd& y, const Eigen::VectorXd& yp) {
  const int n2 = 2 * impl_->n;
  if (y.size() != n2 || yp.size() != n2) throw std::invalid_argument("IdaStepper::residual: wrong sizes");
  Eigen::VectorXd r(n2);
  impl_->residual(y.data(), yp.data(), r.data());
  return r;
}

Eigen::MatrixXd IdaStepper::newton_matrix(double, const Eigen::VectorXd& y, double cj) {
  if (y.size() != 2 * impl_->n) throw std::invalid_argument("IdaStepper::newton_matrix: wrong size");
  Matrix A = impl_->pattern.make_matrix(impl_->context.get());
  impl_->tangent_valid = false;
  impl_->jacobian(cj, y.data(), A.get());
  impl_->tangent_valid = false;
  return to_dense(A.get());
}

}  // namespace bbfem
