#include <bbfem/integrators/arkode_integrator.hpp>

#include <bbfem/integrators/details/condensed_newton.hpp>
#include <bbfem/integrators/details/sundials_adapter.hpp>
#include <bbfem/integrators/details/sundials_support.hpp>
#include <bbfem/linalg/solver_choice.hpp>

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_dirk.h>

#include <algorithm>
#include <optional>

namespace bbfem {

using namespace sundials;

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
  validate_common("ArkodeOptions", common_settings(o));
  if (o.lsetup_frequency < 0)
    throw InputError("ArkodeOptions::lsetup_frequency: must be >= 0 (0: SUNDIALS' 20)", {}, 0, "lsetup_frequency");
  if (!(o.delta_gamma_max >= 0))
    throw InputError("ArkodeOptions::delta_gamma_max: must be >= 0 (0: SUNDIALS' 0.2)", {}, 0, "delta_gamma_max");
  if (!(o.fixed_step >= 0))
    throw InputError("ArkodeOptions::fixed_step: must be >= 0 (0: adaptive steps)", {}, 0, "fixed_step");
  const auto& names = arkode_implicit_tables();
  // Checked here rather than by SUNDIALS, which prints to stderr on an
  // unknown name.
  if (std::find(names.begin(), names.end(), o.table) == names.end())
    throw InputError("ArkodeOptions::table: unknown implicit Butcher table '" + o.table +
                         "' (expected a SUNDIALS DIRK table name such as ARKODE_ESDIRK436L2SA_6_3_4, "
                         "ARKODE_ESDIRK324L2SA_4_2_3, ARKODE_ESDIRK547L2SA_7_4_5, ARKODE_SDIRK_2_1_2 "
                         "or ARKODE_TRBDF2_3_3_2)",
                     {}, 0, "table");
}

int table_order(const std::string& name) {
  ARKodeButcherTable B =
      check_created(ARKodeButcherTable_LoadDIRKByName(name.c_str()), "ARKodeButcherTable_LoadDIRKByName");
  const int q = B->q;
  ARKodeButcherTable_Free(B);
  return q;
}

}  // namespace

struct ArkodeIntegrator::Impl final : Adapter {
  ArkodeOptions options;  // as given, with the default atol_velocity filled in
  const int order;

  // Declared in dependency order: destroyed in reverse, ARKODE memory first.
  std::optional<CondensedNewton> condensed, condensed_mass;  // unless full2n
  // full2n: the 2n x 2n Newton and mass matrices and SUNLinSol_KLU for each.
  std::optional<BlockPattern> pattern, mass_pattern;
  Matrix A, M;
  LinearSolverTimes times, mass_times;
  LinearSolverPtr klu2n, mass_klu2n;
  ArkodeMem mem;

  CscMatrix B;

  Impl(MechanicalSystem& s, const ArkodeOptions& o, std::unique_ptr<LinearSolver> solver)
      : Adapter(s, "ARKODE", (validate(o), common_settings(o))), options(o), order(table_order(o.table)) {
    options.atol_velocity = settings.atol_velocity;
    if (o.full2n) {
      pattern.emplace(system.model().pattern, true);
      mass_pattern.emplace(system.model().pattern, false);
      A = pattern->make_matrix(context.get());
      M = mass_pattern->make_matrix(context.get());
      klu2n = make_timed_klu(y.get(), A.get(), o.ordering, context.get(), &times);
      mass_klu2n = make_timed_klu(y.get(), M.get(), o.ordering, context.get(), &mass_times);
    } else {
      // The mass matrix is solved by a solver of the kind given for A (ARKODE
      // solves with M several times per step: with CHOLMOD for A and KLU for
      // M, KLU's mass solves took most of the solve time).
      if (!solver)
        solver = make_linear_solver(LinearSolverKind::automatic, s.size(), s.symmetric_tangent(), true, o.ordering,
                                    adaptive_iterative_options(o.rtol));
      condensed_mass.emplace(system, NewtonForm::mass, K, solver->another(), guard, context.get());
      condensed.emplace(system, NewtonForm::arkode, K, std::move(solver), guard, context.get());
    }
  }

  SUNMatrix newton_matrix() const { return condensed ? condensed->matrix() : A.get(); }
  SUNMatrix mass_matrix() const { return condensed ? condensed_mass->matrix() : M.get(); }

  void start(double t0, bool first) override {
    invalidate_tangent();
    if (!first) {
      check(ARKStepReInit(mem.get(), nullptr, &Impl::rhs_callback, t0, y.get()), "ARKStepReInit");
      return;
    }
    mem.reset(check_created(ARKStepCreate(nullptr, &Impl::rhs_callback, t0, y.get(), context.get()), "ARKStepCreate"));
    check(ARKStepSetErrHandlerFn(mem.get(), &ErrorMessage::handler, &message), "ARKStepSetErrHandlerFn");
    check(ARKStepSetUserData(mem.get(), this), "ARKStepSetUserData");
    check(ARKStepSVtolerances(mem.get(), options.rtol, abs_tolerances.get()), "ARKStepSVtolerances");
    check(ARKStepSetTableName(mem.get(), options.table.c_str(), "ARKODE_ERK_NONE"), "ARKStepSetTableName");

    SUNLinearSolver mass_solver = condensed ? condensed_mass->linear_solver() : mass_klu2n.get();
    check(ARKStepSetMassLinearSolver(mem.get(), mass_solver, mass_matrix(), SUNFALSE), "ARKStepSetMassLinearSolver");
    check(ARKStepSetMassFn(mem.get(), &Impl::mass_callback), "ARKStepSetMassFn");

    SUNLinearSolver solver = condensed ? condensed->linear_solver() : klu2n.get();
    check(ARKStepSetLinearSolver(mem.get(), solver, newton_matrix()), "ARKStepSetLinearSolver");
    check(ARKStepSetLinSysFn(mem.get(), &Impl::linear_system_callback), "ARKStepSetLinSysFn");
    if (options.jacobian_every_step)
      check(ARKStepSetLSetupFrequency(mem.get(), 1), "ARKStepSetLSetupFrequency");
    else if (options.lsetup_frequency > 0)
      check(ARKStepSetLSetupFrequency(mem.get(), options.lsetup_frequency), "ARKStepSetLSetupFrequency");
    if (options.delta_gamma_max > 0)
      check(ARKStepSetDeltaGammaMax(mem.get(), options.delta_gamma_max), "ARKStepSetDeltaGammaMax");

    if (options.max_step > 0) check(ARKStepSetMaxStep(mem.get(), options.max_step), "ARKStepSetMaxStep");
    if (options.min_step > 0) check(ARKStepSetMinStep(mem.get(), options.min_step), "ARKStepSetMinStep");
    if (options.fixed_step > 0) check(ARKStepSetFixedStep(mem.get(), options.fixed_step), "ARKStepSetFixedStep");
  }

  /// fi(y) = [v; -(D v + f(u) - f_ext)] into ydot.
  void rhs(double t, const double* y_data, double* ydot_data) {
    Eigen::Map<Eigen::VectorXd> ydot(ydot_data, 2 * n);
    forces(t, y_data);  // work = D v + f(u) - f_ext(t)
    ydot.head(n) = v;
    ydot.tail(n) = -work;
  }

  /// K at y (unless jok) and gamma to the linear solver: the condensed seam
  /// keeps gamma for its setup; full2n writes [[I, -gamma I], [gamma K,
  /// M + gamma D]] into Anew.
  void linear_system(double t, const double* y_data, bool jok, double gamma, SUNMatrix Anew, booleantype* jcur) {
    at_time(t);  // a moving clamp's position enters K(u)
    const bool fresh = update_tangent(y_data, jok && !options.jacobian_every_step);
    *jcur = fresh ? SUNTRUE : SUNFALSE;
    if (condensed) {
      condensed->set_coefficient(gamma);
    } else {
      system.effective_matrix(1.0, gamma, 0.0, K, B);  // M + gamma D
      pattern->write(1.0, -gamma, gamma, &K, B, Anew);
    }
  }

  static int rhs_callback(realtype t, N_Vector yy, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->rhs(t, N_VGetArrayPointer(yy), N_VGetArrayPointer(ydot)); });
  }

  static int linear_system_callback(realtype t, N_Vector yy, N_Vector, SUNMatrix Anew, SUNMatrix, booleantype jok,
                                    booleantype* jcur, realtype gamma, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] { self->linear_system(t, N_VGetArrayPointer(yy), jok, gamma, Anew, jcur); });
  }

  /// The condensed mass matrix reads M from the system: nothing to fill.
  static int mass_callback(realtype, SUNMatrix Mnew, void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guard.run([&] {
      if (!self->condensed) self->mass_pattern->write(1.0, 0.0, 0.0, nullptr, self->system.mass(), Mnew);
    });
  }

  int advance(double t_out, bool one_step, double* t_reached) override {
    realtype t = 0;
    const int flag = ARKStepEvolve(mem.get(), t_out, y.get(), &t, one_step ? ARK_ONE_STEP : ARK_NORMAL);
    *t_reached = t;
    return flag;
  }
  int dense(double t, N_Vector out) override { return ARKStepGetDky(mem.get(), t, 0, out); }
  double current_time() const override {
    realtype t = 0;
    ARKStepGetCurrentTime(mem.get(), &t);
    return t;
  }
  long current_steps() const override {
    long steps = 0;
    ARKStepGetNumSteps(mem.get(), &steps);
    return steps;
  }
  void set_step_limit(long steps) override {
    check(ARKStepSetMaxNumSteps(mem.get(), steps), "ARKStepSetMaxNumSteps");
  }
  void set_stop_time(double t) override { check(ARKStepSetStopTime(mem.get(), t), "ARKStepSetStopTime"); }
  double current_step() const override {
    realtype h = 0;
    ARKStepGetCurrentStep(mem.get(), &h);
    return h;
  }
  IntegratorSummary integrator_counters() const override {
    IntegratorSummary st;
    void* m = mem.get();
    ARKStepGetNumSteps(m, &st.steps);
    ARKStepGetNumNonlinSolvIters(m, &st.newton_iterations);
    ARKStepGetNumJacEvals(m, &st.jacobian_evaluations);
    ARKStepGetNumErrTestFails(m, &st.error_test_failures);
    ARKStepGetNumNonlinSolvConvFails(m, &st.convergence_failures);
    ARKStepGetLastStep(m, &st.last_step);
    st.last_order = order;
    return st;
  }
  void add_linear_counters(IntegratorSummary& st) const override {
    if (condensed) {
      const LinearSolverStats& s = condensed->stats();
      const LinearSolverStats& ms = condensed_mass->stats();
      st.linear_setups = s.factorizations + s.refactorizations;
      st.linear_iterations = s.iterations;
      st.seconds_factorization =
          s.seconds_analysis + s.seconds_factorization + ms.seconds_analysis + ms.seconds_factorization;
      st.seconds_solve = s.seconds_solve + ms.seconds_solve;
    } else {
      st.linear_setups = times.setups;
      st.seconds_factorization = times.seconds_setup + mass_times.seconds_setup;
      st.seconds_solve = times.seconds_solve + mass_times.seconds_solve;
    }
  }
  std::string flag_name(int flag) const override { return take_flag_name(ARKStepGetReturnFlagName(flag)); }
  const char* solve_function() const override { return "ARKStepEvolve"; }
  const char* dense_function() const override { return "ARKStepGetDky"; }
  int too_much_work_flag() const override { return ARK_TOO_MUCH_WORK; }

  /// M_big - gamma J at y in the linear solver in use, as ARKODE makes it
  /// (the linear-system callback), for the diagnostics.
  void set_up_newton(const Eigen::VectorXd& y_at, double gamma, SUNMatrix* Anew, SUNLinearSolver* S) {
    invalidate_tangent();
    *Anew = newton_matrix();
    *S = condensed ? condensed->linear_solver() : klu2n.get();
    booleantype jcur = SUNFALSE;
    linear_system(system.time(), y_at.data(), false, gamma, *Anew, &jcur);
    invalidate_tangent();
  }

  void require_size(const Eigen::VectorXd& x, const char* what) const {
    if (x.size() != 2 * n)
      throw InputError(std::string("ArkodeIntegrator::") + what + ": expected a vector of length 2n");
  }
};

ArkodeIntegrator::ArkodeIntegrator(MechanicalSystem& system, const ArkodeOptions& options,
                                   std::unique_ptr<LinearSolver> solver)
    : impl_(std::make_unique<Impl>(system, options, std::move(solver))) {}

ArkodeIntegrator::~ArkodeIntegrator() = default;

void ArkodeIntegrator::step_to(State& state, double t_out) { impl_->step_to(state, t_out); }

double ArkodeIntegrator::dissipated() const { return impl_->dissipated(); }

IntegratorSummary ArkodeIntegrator::summary() const { return impl_->summary(); }

const LinearSolver* ArkodeIntegrator::linear_solver() const {
  return impl_->condensed ? &impl_->condensed->solver() : nullptr;
}

const ArkodeOptions& ArkodeIntegrator::options() const { return impl_->options; }

int ArkodeIntegrator::order() const { return impl_->order; }

Eigen::VectorXd ArkodeIntegrator::rhs(double t, const Eigen::VectorXd& y) {
  impl_->require_size(y, "rhs");
  Eigen::VectorXd ydot(y.size());
  impl_->rhs(t, y.data(), ydot.data());
  return ydot;
}

Eigen::MatrixXd ArkodeIntegrator::jacobian(double, const Eigen::VectorXd& y) {
  Impl& m = *impl_;
  m.require_size(y, "jacobian");
  m.invalidate_tangent();
  m.update_tangent(y.data(), false);
  m.invalidate_tangent();
  m.system.effective_matrix(0.0, -1.0, 0.0, m.K, m.B);  // -D
  const BlockPattern pattern(m.system.model().pattern, true);
  Matrix J = pattern.make_matrix(m.context.get());
  pattern.write(0.0, 1.0, -1.0, &m.K, m.B, J.get());
  return to_dense(J.get());
}

Eigen::MatrixXd ArkodeIntegrator::mass_matrix() {
  const BlockPattern pattern(impl_->system.model().pattern, false);
  Matrix Mnew = pattern.make_matrix(impl_->context.get());
  pattern.write(1.0, 0.0, 0.0, nullptr, impl_->system.mass(), Mnew.get());
  return to_dense(Mnew.get());
}

Eigen::MatrixXd ArkodeIntegrator::newton_matrix(double, const Eigen::VectorXd& y, double gamma) {
  Impl& m = *impl_;
  m.require_size(y, "newton_matrix");
  m.invalidate_tangent();
  m.update_tangent(y.data(), false);
  m.invalidate_tangent();
  m.system.effective_matrix(1.0, gamma, 0.0, m.K, m.B);  // M + gamma D
  const BlockPattern pattern(m.system.model().pattern, true);
  Matrix Anew = pattern.make_matrix(m.context.get());
  pattern.write(1.0, -gamma, gamma, &m.K, m.B, Anew.get());
  return to_dense(Anew.get());
}

Eigen::VectorXd ArkodeIntegrator::newton_multiply(const Eigen::VectorXd& y, double gamma, const Eigen::VectorXd& x) {
  Impl& m = *impl_;
  m.require_size(y, "newton_multiply");
  m.require_size(x, "newton_multiply");
  SUNMatrix A = nullptr;
  SUNLinearSolver S = nullptr;
  m.set_up_newton(y, gamma, &A, &S);
  return m.multiply_with(A, x);
}

Eigen::VectorXd ArkodeIntegrator::newton_solve(const Eigen::VectorXd& y, double gamma, const Eigen::VectorXd& b) {
  Impl& m = *impl_;
  m.require_size(y, "newton_solve");
  m.require_size(b, "newton_solve");
  SUNMatrix A = nullptr;
  SUNLinearSolver S = nullptr;
  m.set_up_newton(y, gamma, &A, &S);
  return m.solve_with(S, A, b);
}

}  // namespace bbfem
