#include <bbfem/integrators/arkode_stepper.hpp>

#include <bbfem/integrators/details/sundials_support.hpp>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace bbfem {

using namespace sundials;

ArkodeOptions arkode_options(const IntegratorSpec& spec) {
  ArkodeOptions o;
  o.rtol = spec.rtol;
  o.atol = spec.atol;
  o.table = spec.table;
  o.max_step = spec.max_step;
  return o;
}

const std::vector<std::string>& arkode_implicit_tables() {
  // ARKODE_DIRKTableID of SUNDIALS 6.4 (arkode_butcher_dirk.h), by name.
  static const std::vector<std::string> names = {
      "ARKODE_SDIRK_2_1_2",          "ARKODE_BILLINGTON_3_3_2",       "ARKODE_TRBDF2_3_3_2",
      "ARKODE_KVAERNO_4_2_3",        "ARKODE_ARK324L2SA_DIRK_4_2_3",  "ARKODE_CASH_5_2_4",
      "ARKODE_CASH_5_3_4",           "ARKODE_SDIRK_5_3_4",            "ARKODE_KVAERNO_5_3_4",
      "ARKODE_ARK436L2SA_DIRK_6_3_4", "ARKODE_KVAERNO_7_4_5",         "ARKODE_ARK548L2SA_DIRK_8_4_5",
      "ARKODE_ARK437L2SA_DIRK_7_3_4", "ARKODE_ARK548L2SAb_DIRK_8_4_5", "ARKODE_ESDIRK324L2SA_4_2_3",
      "ARKODE_ESDIRK325L2SA_5_2_3",  "ARKODE_ESDIRK32I5L2SA_5_2_3",   "ARKODE_ESDIRK436L2SA_6_3_4",
      "ARKODE_ESDIRK43I6L2SA_6_3_4", "ARKODE_QESDIRK436L2SA_6_3_4",   "ARKODE_ESDIRK437L2SA_7_3_4",
      "ARKODE_ESDIRK547L2SA_7_4_5",  "ARKODE_ESDIRK547L2SA2_7_4_5"};
  return names;
}

namespace {

void validate(const ArkodeOptions& o) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("ARKODE: " + what); };
  if (!(o.rtol > 0)) fail("rtol must be > 0");
  if (!(o.atol > 0)) fail("atol must be > 0");
  if (!(o.max_step >= 0)) fail("max_step must be >= 0");
  if (!(o.fixed_step >= 0)) fail("fixed_step must be >= 0");
  if (o.max_steps < 1) fail("max_steps must be >= 1");
  const auto& names = arkode_implicit_tables();
  // Checked here rather than by SUNDIALS, which prints to stderr on an
  // unknown name.
  if (std::find(names.begin(), names.end(), o.table) == names.end())
    throw std::invalid_argument("integrator.table: unknown implicit Butcher table '" + o.table +
                                "' (expected a SUNDIALS DIRK table name such as ARKODE_ESDIRK436L2SA_6_3_4, "
                                "ARKODE_ESDIRK324L2SA_4_2_3, ARKODE_ESDIRK547L2SA_7_4_5, ARKODE_SDIRK_2_1_2 "
                                "or ARKODE_TRBDF2_3_3_2)");
}

int table_order(const std::string& name) {
  ARKodeButcherTable B =
      check_created(ARKodeButcherTable_LoadDIRKByName(name.c_str()), "ARKodeButcherTable_LoadDIRKByName");
  const int q = B->q;
  ARKodeButcherTable_Free(B);
  return q;
}

std::string flag_name(int flag) {
  char* name = ARKStepGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string s = name ? name : "?";
  std::free(name);
  return s;
}

}  // namespace

struct ArkodeStepper::Impl {
  MechanicalSystem& system;
  const ArkodeOptions options;
  const int n;
  int order = 0;
  double t = 0;  // the latest output time
  DissipationLedger ledger;  // damping work, only with damping
  CallbackGuard guard;
  ErrorMessage message;

  // Declared in dependency order: destroyed in reverse, ARKODE memory first.
  Context context;
  Vector y;
  Vector dense_y;  // y(t) at the quadrature nodes, only with damping
  BlockPattern pattern, mass_pattern;
  Matrix A, M;
  LinearSolverTimes times, mass_times;
  LinearSolverPtr linear_solver, mass_solver;
  ArkodeMem mem;

  Eigen::VectorXd u, v, f, work, damping;
  CscMatrix K, B;
  bool tangent_valid = false;

  Impl(MechanicalSystem& s, const ArkodeOptions& o, const Eigen::VectorXd& u0, const Eigen::VectorXd& v0)
      : system(s),
        options(o),
        n(s.size()),
        context(make_context()),
        pattern(s.model().pattern, true),
        mass_pattern(s.model().pattern, false) {
    validate(o);
    if (u0.size() != n || v0.size() != n) throw std::invalid_argument("ARKODE: initial state of the wrong size");
    order = table_order(o.table);
    y = make_vector(2 * n, context.get());
    view(y.get()) << u0, v0;
    if (system.has_damping()) dense_y = make_vector(2 * n, context.get());

    mem.reset(check_created(ARKStepCreate(nullptr, &Impl::rhs_callback, 0.0, y.get(), context.get()), "ARKStepCreate"));
    check(ARKStepSetErrHandlerFn(mem.get(), &ErrorMessage::handler, &message), "ARKStepSetErrHandlerFn");
    check(ARKStepSetUserData(mem.get(), this), "ARKStepSetUserData");
    check(ARKStepSStolerances(mem.get(), o.rtol, o.atol), "ARKStepSStolerances");
    check(ARKStepSetTableName(mem.get(), o.table.c_str(), "ARKODE_ERK_NONE"), "ARKStepSetTableName");

    M = mass_pattern.make_matrix(context.get());
    mass_solver = make_timed_klu(y.get(), M.get(), o.ordering, context.get(), &mass_times);
    check(ARKStepSetMassLinearSolver(mem.get(), mass_solver.get(), M.get(), SUNFALSE), "ARKStepSetMassLinearSolver");
    check(ARKStepSetMassFn(mem.get(), &Impl::mass_callback), "ARKStepSetMassFn");

    A = pattern.make_matrix(context.get());
    linear_solver = make_timed_klu(y.get(), A.get(), o.ordering, context.get(), &times);
    check(ARKStepSetLinearSolver(mem.get(), linear_solver.get(), A.get()), "ARKStepSetLinearSolver");
    check(ARKStepSetLinSysFn(mem.get(), &Impl::linear_system_callback), "ARKStepSetLinSysFn");
    if (o.jacobian_every_step) check(ARKStepSetLSetupFrequency(mem.get(), 1), "ARKStepSetLSetupFrequency");

    if (o.max_step > 0) check(ARKStepSetMaxStep(mem.get(), o.max_step), "ARKStepSetMaxStep");
    if (o.fixed_step > 0) check(ARKStepSetFixedStep(mem.get(), o.fixed_step), "ARKStepSetFixedStep");
    check(ARKStepSetMaxNumSteps(mem.get(), o.max_steps), "ARKStepSetMaxNumSteps");
  }

  /// fi(y) = [v; -(D v + f(u) - f_ext)] into ydot.
  void rhs(const double* y_data, double* ydot_data) {
    const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n);
    Eigen::Map<Eigen::VectorXd> ydot(ydot_data, 2 * n);
    require_finite(yv);
    u = yv.head(n);
    v = yv.tail(n);
    system.internal_force(u, f);  // refreshes the rotations
    require_inverted_at_most(system, options.max_inverted_elements);
    work = f - system.external_force();
    if (system.has_damping()) {
      system.damping_force(u, v, damping);
      work += damping;
    }
    ydot.head(n) = v;
    ydot.tail(n) = -work;
  }

  /// Keeps K = K(u) of y (re-evaluated unless jok and K is there).
  bool update_tangent(const double* y_data, bool jok) {
    if (jok && tangent_valid) return false;
    if (system.is_linear() && tangent_valid) return true;  // K never changes
    const Eigen::Map<const Eigen::VectorXd> yv(y_data, 2 * n);
    require_finite(yv);
    u = yv.head(n);
    system.internal_force_and_tangent(u, f, K);
    tangent_valid = true;
    return true;
  }

  /// M_big - gamma J = [[I, -gamma I], [gamma K, M + gamma D]] into Anew.
  void linear_system(const double* y_data, bool jok, double gamma, SUNMatrix Anew, booleantype* jcur) {
    const bool fresh = update_tangent(y_data, jok && !options.jacobian_every_step);
    *jcur = fresh ? SUNTRUE : SUNFALSE;
    system.effective_matrix(1.0, gamma, 0.0, K, B);  // M + gamma D
    pattern.write(1.0, -gamma, gamma, &K, B, Anew);
  }

  static int rhs_callback(realtype, N_Vector yy, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->rhs(N_VGetArrayPointer(yy), N_VGetArrayPointer(ydot)); });
  }

  static int linear_system_callback(realtype, N_Vector yy, N_Vector, SUNMatrix Anew, SUNMatrix, booleantype jok,
                                    booleantype* jcur, realtype gamma, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->linear_system(N_VGetArrayPointer(yy), jok, gamma, Anew, jcur); });
  }

  static int mass_callback(realtype, SUNMatrix Mnew, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->mass_pattern.write(1.0, 0.0, 0.0, nullptr, self->system.mass(), Mnew); });
  }

  StepperStatus status() const {
    StepperStatus st;
    void* m = mem.get();
    ARKStepGetNumSteps(m, &st.steps);
    ARKStepGetNumNonlinSolvIters(m, &st.newton_iterations);
    ARKStepGetNumJacEvals(m, &st.jacobian_evaluations);
    ARKStepGetNumLinSolvSetups(m, &st.linear_setups);
    ARKStepGetNumErrTestFails(m, &st.error_test_failures);
    ARKStepGetNumNonlinSolvConvFails(m, &st.convergence_failures);
    ARKStepGetLastStep(m, &st.last_step);
    st.last_order = order;
    st.seconds_factorization = times.seconds_setup + mass_times.seconds_setup;
    st.seconds_solve = times.seconds_solve + mass_times.seconds_solve;
    return st;
  }

  /// Throws the failure of ARKODE function `function` that returned `flag`.
  [[noreturn]] void fail(const char* function, int flag) {
    realtype t_current = t;
    ARKStepGetCurrentTime(mem.get(), &t_current);
    throw std::runtime_error(solve_failure(function, flag, flag_name(flag), t_current, status(), message, guard));
  }

  void evolve(double t_out, realtype* t_reached, int mode) {
    const int flag = ARKStepEvolve(mem.get(), t_out, y.get(), t_reached, mode);
    guard.rethrow_if_any();
    if (flag < 0) fail("ARKStepEvolve", flag);
  }

  /// With damping: ARK_ONE_STEP steps with the damping work summed over
  /// each step (step_with_dissipation), then ARK_NORMAL returns y(t_out)
  /// from the dense output without stepping.
  void step_with_dissipation(double t_out, realtype* t_reached) {
    OneStepper ark;
    ark.current_time = [&] {
      realtype tn = 0;
      check(ARKStepGetCurrentTime(mem.get(), &tn), "ARKStepGetCurrentTime");
      return double(tn);
    };
    ark.steps = [&] {
      long nst = 0;
      check(ARKStepGetNumSteps(mem.get(), &nst), "ARKStepGetNumSteps");
      return nst;
    };
    ark.step = [&] {
      realtype t_step = 0;
      evolve(t_out, &t_step, ARK_ONE_STEP);
    };
    // The Hermite interpolant of degree > 3 evaluates fi, so the callbacks
    // may run (and fail) here too.
    ark.dense = [&](double tq, N_Vector out) {
      const int flag = ARKStepGetDky(mem.get(), tq, 0, out);
      guard.rethrow_if_any();
      if (flag < 0) fail("ARKStepGetDky", flag);
    };
    ark.too_much_work = [&](double tn) {
      message.text = "at t = " + std::to_string(tn) + ", mxstep steps taken before reaching tout";
      fail("ARKStepEvolve", ARK_TOO_MUCH_WORK);
    };
    sundials::step_with_dissipation(system, t_out, options.max_steps, ark, dense_y.get(), ledger);
    evolve(t_out, t_reached, ARK_NORMAL);
  }

  void advance_to(double t_out, Eigen::VectorXd& u_out, Eigen::VectorXd& v_out) {
    if (t_out > t) {
      message.text.clear();
      realtype t_reached = t;
      if (system.has_damping()) {
        step_with_dissipation(t_out, &t_reached);
      } else {
        // ARK_NORMAL: ARKODE steps past t_out and interpolates y(t_out).
        evolve(t_out, &t_reached, ARK_NORMAL);
      }
      t = t_reached;
    }
    const auto yv = view(y.get());
    u_out = yv.head(n);
    v_out = yv.tail(n);
  }
};

ArkodeStepper::ArkodeStepper(MechanicalSystem& system, const ArkodeOptions& options, const Eigen::VectorXd& u0,
                             const Eigen::VectorXd& v0)
    : impl_(std::make_unique<Impl>(system, options, u0, v0)) {}

ArkodeStepper::~ArkodeStepper() = default;

void ArkodeStepper::advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) {
  impl_->advance_to(t_out, u, v);
}

double ArkodeStepper::time() const { return impl_->t; }

double ArkodeStepper::dissipated() const { return impl_->ledger.dissipated; }

StepperStatus ArkodeStepper::status() const { return impl_->status(); }

int ArkodeStepper::order() const { return impl_->order; }

nlohmann::json ArkodeStepper::settings() const {
  const ArkodeOptions& o = impl_->options;
  nlohmann::json s = {
      {"rtol", o.rtol},
      {"atol", o.atol},
      {"table", o.table},
      {"order", impl_->order},
      {"max_step", o.max_step},
      {"linear_solver", "SUNLinSol_KLU on the 2n x 2n Newton matrix; mass matrix diag(I, M) factored once"},
      {"ordering", ordering_name(o.ordering)},
      {"jacobian", o.jacobian_every_step ? "every step"
                                         : "ARKODE default (K every 51 steps or after a convergence failure; "
                                           "setup every 20 steps or when gamma changes by more than 20%)"},
      {"max_inverted_elements", o.max_inverted_elements}};
  if (o.fixed_step > 0) s["fixed_step"] = o.fixed_step;
  return s;
}

Eigen::VectorXd ArkodeStepper::rhs(double, const Eigen::VectorXd& y) {
  if (y.size() != 2 * impl_->n) throw std::invalid_argument("ArkodeStepper::rhs: wrong size");
  Eigen::VectorXd ydot(y.size());
  impl_->rhs(y.data(), ydot.data());
  return ydot;
}

Eigen::MatrixXd ArkodeStepper::jacobian(double, const Eigen::VectorXd& y) {
  if (y.size() != 2 * impl_->n) throw std::invalid_argument("ArkodeStepper::jacobian: wrong size");
  Impl& m = *impl_;
  m.tangent_valid = false;
  m.update_tangent(y.data(), false);
  m.tangent_valid = false;
  m.system.effective_matrix(0.0, -1.0, 0.0, m.K, m.B);  // -D
  Matrix J = m.pattern.make_matrix(m.context.get());
  m.pattern.write(0.0, 1.0, -1.0, &m.K, m.B, J.get());
  return to_dense(J.get());
}

Eigen::MatrixXd ArkodeStepper::mass_matrix() {
  Matrix Mnew = impl_->mass_pattern.make_matrix(impl_->context.get());
  impl_->mass_pattern.write(1.0, 0.0, 0.0, nullptr, impl_->system.mass(), Mnew.get());
  return to_dense(Mnew.get());
}

Eigen::MatrixXd ArkodeStepper::newton_matrix(double, const Eigen::VectorXd& y, double gamma) {
  if (y.size() != 2 * impl_->n) throw std::invalid_argument("ArkodeStepper::newton_matrix: wrong size");
  Matrix Anew = impl_->pattern.make_matrix(impl_->context.get());
  booleantype jcur = SUNFALSE;
  impl_->tangent_valid = false;
  impl_->linear_system(y.data(), false, gamma, Anew.get(), &jcur);
  impl_->tangent_valid = false;
  return to_dense(Anew.get());
}

}  // namespace bbfem
