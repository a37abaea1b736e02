#include "integrator_setup.hpp"

#include <bbfem/linalg/solver_choice.hpp>

#include <sstream>

namespace bbfem::cli {

MechanicalOptions mechanical_options(const Scene& s) {
  MechanicalOptions o;
  switch (s.integrator.tangent) {
    case IntegratorSpec::Tangent::warped: o.tangent = CorotationTangent::warped; break;
    case IntegratorSpec::Tangent::exact: o.tangent = CorotationTangent::exact; break;
    case IntegratorSpec::Tangent::projected: o.tangent = CorotationTangent::projected; break;
  }
  o.damping_mass = s.damping_mass;
  o.damping_stiffness = s.damping_stiffness;
  return o;
}

namespace {
/// The keys IDA and ARKODE share.
template <class Options>
Options adaptive_options(const IntegratorSpec& spec) {
  Options o;
  o.rtol = spec.rtol;
  o.atol = spec.atol;
  o.atol_velocity = spec.atol_velocity;  // 0: the integrator applies the default rule
  o.max_step = spec.max_step;
  o.min_step = spec.min_step;
  o.max_steps = spec.max_steps;
  o.full2n = spec.linear_solver == IntegratorSpec::LinearSolver::full2n;
  return o;
}
}  // namespace

double lag_ratio(const IntegratorSpec& spec) {
  return spec.newton_matrix == IntegratorSpec::NewtonMatrix::lagged ? kNewtonLagRatio : 0.0;
}

StepControl step_control(const IntegratorSpec& spec) {
  StepControl c;
  c.max_cuts = spec.max_step_cuts;
  c.fallback = spec.fallback_step;
  c.max_steps = spec.max_steps;
  return c;
}

IntegratorOptions integrator_options(const IntegratorSpec& spec) {
  switch (spec.method) {
    case IntegratorSpec::Method::ida: {
      IdaOptions o = adaptive_options<IdaOptions>(spec);
      o.max_order = spec.max_order;
      return o;
    }
    case IntegratorSpec::Method::arkode: {
      ArkodeOptions o = adaptive_options<ArkodeOptions>(spec);
      o.table = spec.table;
      return o;
    }
    case IntegratorSpec::Method::implicit_euler: {
      ImplicitEulerOptions o;
      o.dt = spec.dt;
      o.full_newton = spec.newton == IntegratorSpec::Newton::full;
      o.tol = spec.tol;
      o.max_iterations = spec.max_newton_iterations;
      o.control = step_control(spec);
      o.lag_ratio = lag_ratio(spec);
      return o;
    }
    case IntegratorSpec::Method::generalized_alpha: {
      GeneralizedAlphaOptions o;
      o.dt = spec.dt;
      o.rho_inf = spec.rho_inf;
      o.tol = spec.tol;
      o.max_iterations = spec.max_newton_iterations;
      o.control = step_control(spec);
      o.lag_ratio = lag_ratio(spec);
      return o;
    }
    case IntegratorSpec::Method::static_solve: break;
  }
  throw InputError("integrator.method: 'static' is not a time integrator");
}

StaticOptions static_options(const IntegratorSpec& spec) {
  StaticOptions o;
  o.load_steps = spec.load_steps;
  o.newton.tol = spec.tol;
  o.newton.max_iterations = spec.max_newton_iterations;
  return o;
}

namespace {
bool adaptive_steps(const IntegratorSpec& spec) {
  return spec.method == IntegratorSpec::Method::ida || spec.method == IntegratorSpec::Method::arkode;
}
}  // namespace

IterativeSolveOptions iterative_options(const IntegratorSpec& spec) {
  IterativeSolveOptions o;
  switch (spec.preconditioner) {
    case IntegratorSpec::Preconditioner::automatic:
      // Measured at 30,720 P2 tets (README, "Iterative solvers"): on the
      // mass-dominated effective matrices of the time integrators Jacobi
      // is the cheapest per solve (32 iterations of 22 ms against AMG's 16
      // of 250 ms and IC's 12 of 89 ms per ARKODE Newton iteration); on the
      // static solve's stiffness AMG keeps the count at about 30 where IC
      // and Jacobi need hundreds.
      o.preconditioner = spec.method != IntegratorSpec::Method::static_solve ? Preconditioner::jacobi
                         : amg_available()                                ? Preconditioner::amg
                                                                          : Preconditioner::incomplete_cholesky;
      break;
    case IntegratorSpec::Preconditioner::amg: o.preconditioner = Preconditioner::amg; break;
    case IntegratorSpec::Preconditioner::ic: o.preconditioner = Preconditioner::incomplete_cholesky; break;
    case IntegratorSpec::Preconditioner::jacobi: o.preconditioner = Preconditioner::jacobi; break;
  }
  // The linear tolerance from the nonlinear one (README, "Iterative
  // solvers"): the Newton schemes test ||g|| <= tol ||g0||, and a linear
  // residual of 1e-2 tol ||g_k|| <= 1e-2 tol ||g0|| stays two orders below
  // that threshold; IDA and ARKODE: kAdaptiveLinearTolerance rtol.
  o.rtol = adaptive_steps(spec) ? kAdaptiveLinearTolerance * spec.rtol : 1e-2 * spec.tol;
  return o;
}

std::unique_ptr<LinearSolver> linear_solver(const IntegratorSpec& spec, int dofs, bool symmetric) {
  switch (spec.linear_solver) {
    case IntegratorSpec::LinearSolver::automatic:
      return make_linear_solver(LinearSolverKind::automatic, dofs, symmetric, adaptive_steps(spec), KluOrdering::amd,
                                iterative_options(spec));
    case IntegratorSpec::LinearSolver::klu: return make_klu_solver();
    case IntegratorSpec::LinearSolver::cholmod: return make_cholmod_solver();
    case IntegratorSpec::LinearSolver::pcg: {
      const IterativeSolveOptions o = iterative_options(spec);
      if (o.preconditioner == Preconditioner::amg && !amg_available())
        throw InputError("integrator.preconditioner: 'amg' needs hypre, and this bbfem was built without it "
                         "(CMake option BBFEM_WITH_HYPRE); expected 'ic' or 'jacobi'");
      return make_pcg_solver(o);
    }
    case IntegratorSpec::LinearSolver::full2n: break;
  }
  return nullptr;
}

std::string linear_solver_key(const LinearSolver& solver) {
  const std::string name = solver.name();
  return name.substr(0, name.find(' '));
}

const char* linear_solver_choice(const IntegratorSpec& spec) {
  return spec.linear_solver == IntegratorSpec::LinearSolver::automatic ? "auto" : "given";
}

namespace {
/// The solver key in use ("klu", "cholmod", ...), or "full2n".
std::string linear_solver_key(const TimeIntegrator& integrator) {
  const LinearSolver* s = integrator.linear_solver();
  return s ? cli::linear_solver_key(*s) : "full2n";
}

/// How a fixed-step scheme sets its Newton matrix up, for stats.json.
std::string newton_matrix(double lag_ratio) {
  if (lag_ratio == 0) return "every iteration";
  std::ostringstream s;
  s << "lagged: set up again when an iteration leaves ||g|| above " << lag_ratio
    << " of its value before, at a new step size, and after a failed step";
  return s.str();
}

/// The tolerances and step limits IDA and ARKODE share, as used: `used`
/// holds atol_velocity after the default rule.
template <class Options>
nlohmann::json step_control_settings(const Options& given, const Options& used) {
  nlohmann::json s = {{"rtol", used.rtol},
                      {"atol", used.atol},
                      {"atol_velocity", used.atol_velocity},
                      {"max_step", used.max_step},
                      {"min_step", used.min_step},
                      {"max_steps", used.max_steps}};
  if (given.atol_velocity == 0) {
    std::ostringstream rule;
    rule << "default: atol * c / h = atol * " << used.atol_velocity / used.atol
         << " rad/s (c: largest P-wave speed, h: edge of the regular tet of the mean element volume)";
    s["atol_velocity_rule"] = rule.str();
  } else {
    s["atol_velocity_rule"] = "given";
  }
  return s;
}

const char* newton_systems(bool full2n) {
  return full2n ? "SUNLinSol_KLU on the 2n x 2n Newton matrix"
                : "condensed to the n x n effective matrix, solved by the bbfem linear solver";
}
}  // namespace

nlohmann::json integrator_settings(const IntegratorOptions& options, const TimeIntegrator& integrator) {
  return std::visit(
      [&](const auto& o) -> nlohmann::json {
        using O = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<O, ImplicitEulerOptions>) {
          return {{"dt", o.dt},
                  {"newton", o.full_newton ? "full" : "linearized"},
                  {"tol", o.tol},
                  {"max_newton_iterations", o.max_iterations},
                  {"max_steps", o.control.max_steps},
                  {"max_step_cuts", o.control.max_cuts},
                  {"fallback_step", o.control.fallback && o.full_newton ? "linearized step" : "none"},
                  {"newton_matrix", o.full_newton ? newton_matrix(o.lag_ratio) : "every step (linearized)"},
                  {"linear_solver", linear_solver_key(integrator)}};
        } else if constexpr (std::is_same_v<O, GeneralizedAlphaOptions>) {
          const GeneralizedAlphaParameters p = GeneralizedAlphaParameters::from_rho_inf(o.rho_inf);
          return {{"dt", o.dt},
                  {"rho_inf", o.rho_inf},
                  {"alpha_m", p.alpha_m},
                  {"alpha_f", p.alpha_f},
                  {"gamma", p.gamma},
                  {"beta", p.beta},
                  {"newton", "full"},
                  {"internal_force", "f(u_{n+1-alpha_f})"},
                  {"tol", o.tol},
                  {"max_newton_iterations", o.max_iterations},
                  {"max_steps", o.control.max_steps},
                  {"max_step_cuts", o.control.max_cuts},
                  {"newton_matrix", newton_matrix(o.lag_ratio)},
                  {"linear_solver", linear_solver_key(integrator)}};
        } else if constexpr (std::is_same_v<O, IdaOptions>) {
          nlohmann::json s = step_control_settings(o, dynamic_cast<const IdaIntegrator&>(integrator).options());
          s.update({{"max_order", o.max_order},
                    {"linear_solver", linear_solver_key(integrator)},
                    {"newton_systems", newton_systems(o.full2n)},
                    {"jacobian", o.jacobian_every_step ? "every step"
                                                       : "when cj changes by a factor outside (0.6, 1.67) or "
                                                         "Newton fails (SUNDIALS default)"},
                    {"max_inverted_elements", o.max_inverted_elements}});
          return s;
        } else {
          nlohmann::json s = step_control_settings(o, dynamic_cast<const ArkodeIntegrator&>(integrator).options());
          s.update({{"table", o.table},
                    {"order", integrator.summary().last_order},
                    {"linear_solver", linear_solver_key(integrator)},
                    {"newton_systems", newton_systems(o.full2n)},
                    {"mass_matrix", "diag(I, M) factored once"},
                    {"jacobian", o.jacobian_every_step
                                     ? "every step"
                                     : "ARKODE default (K every 51 steps or after a convergence failure; "
                                       "setup every 20 steps or when gamma changes by more than 20%)"},
                    {"max_inverted_elements", o.max_inverted_elements}});
          if (o.fixed_step > 0) s["fixed_step"] = o.fixed_step;
          return s;
        }
      },
      options);
}

}  // namespace bbfem::cli
