#include <bbfem/integrators/stepper.hpp>

#include <bbfem/integrators/arkode_stepper.hpp>
#include <bbfem/integrators/ida_stepper.hpp>
#include <bbfem/integrators/implicit_euler.hpp>

#include <stdexcept>

namespace bbfem {

namespace {

/// Fixed steps of size dt up to each output time; an output time that is
/// not a multiple of dt is reached by the first step that passes it (within
/// a thousandth of a step), so the step sequence never changes.
///
/// Dissipation: the scheme's own discrete energy balance,
///   E(u+, v+) - E(u, v) = h v+ . (f_ext - D(u+) v+) - (numerical dissipation),
/// charges the physical damping h v+ . D(u+) v+ per step (the right-endpoint
/// rule the scheme itself applies), which is what dissipated() sums; the
/// numerical dissipation of backward Euler is not in it.
class ImplicitEulerStepper final : public Stepper {
 public:
  ImplicitEulerStepper(const IntegratorSpec& spec, MechanicalSystem& system, LinearSolver& solver)
      : spec_(spec), system_(system), euler_(system, solver, options_of(spec)) {}

  std::string method() const override { return "implicit-euler"; }
  void advance_to(double t_out, Eigen::VectorXd& u, Eigen::VectorXd& v) override {
    const double h = euler_.options().dt;
    while (steps_ * h < t_out - 1e-3 * h) {
      euler_.step(u, v);
      ++steps_;
      if (system_.has_damping()) dissipated_ += h * system_.dissipation_power(u, v);
    }
  }
  double time() const override { return steps_ * euler_.options().dt; }
  double dissipated() const override { return dissipated_; }
  StepperStatus status() const override {
    const ImplicitEulerStats& s = euler_.stats();
    StepperStatus st;
    st.steps = s.steps;
    st.newton_iterations = s.newton_iterations;
    st.jacobian_evaluations = s.linear_setups;
    st.linear_setups = s.linear_setups;
    st.convergence_failures = s.convergence_failures;
    st.last_step = euler_.options().dt;
    st.last_order = 1;
    st.seconds_factorization = s.seconds_factorization;
    st.seconds_solve = s.seconds_solve;
    return st;
  }
  nlohmann::json settings() const override {
    return {{"dt", spec_.dt},
            {"newton", spec_.newton == IntegratorSpec::Newton::full ? "full" : "linearized"},
            {"tol", spec_.tol},
            {"max_newton_iterations", spec_.max_newton_iterations}};
  }

 private:
  static ImplicitEulerOptions options_of(const IntegratorSpec& spec) {
    ImplicitEulerOptions o;
    o.dt = spec.dt;
    o.full_newton = spec.newton == IntegratorSpec::Newton::full;
    o.tol = spec.tol;
    o.max_iterations = spec.max_newton_iterations;
    return o;
  }

  IntegratorSpec spec_;
  MechanicalSystem& system_;
  ImplicitEuler euler_;
  long steps_ = 0;
  double dissipated_ = 0;
};

}  // namespace

std::unique_ptr<Stepper> make_stepper(const IntegratorSpec& spec, MechanicalSystem& system, LinearSolver& solver,
                                      const Eigen::VectorXd& u0, const Eigen::VectorXd& v0) {
  switch (spec.method) {
    case IntegratorSpec::Method::implicit_euler:
      return std::make_unique<ImplicitEulerStepper>(spec, system, solver);
    case IntegratorSpec::Method::ida:
      return std::make_unique<IdaStepper>(system, solver, ida_options(spec), u0, v0);
    case IntegratorSpec::Method::arkode:
      return std::make_unique<ArkodeStepper>(system, arkode_options(spec), u0, v0);
    default: break;
  }
  throw std::invalid_argument("make_stepper: this method has no stepper in this build");
}

}  // namespace bbfem
