#include <bbfem/linalg/solver_choice.hpp>

namespace bbfem {

LinearSolverKind choose_linear_solver(int dofs, bool symmetric, bool adaptive_steps) {
  if (!symmetric || dofs < kCholmodMinDofs) return LinearSolverKind::klu;
  if (adaptive_steps && dofs >= kPcgMinDofs) return LinearSolverKind::pcg;
  return LinearSolverKind::cholmod;
}

IterativeSolveOptions adaptive_iterative_options(double rtol) {
  IterativeSolveOptions o;
  o.preconditioner = Preconditioner::jacobi;
  o.rtol = kAdaptiveLinearTolerance * rtol;
  return o;
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind, int dofs, bool symmetric,
                                                 bool adaptive_steps, KluOrdering ordering,
                                                 const IterativeSolveOptions& iterative) {
  if (kind == LinearSolverKind::automatic) kind = choose_linear_solver(dofs, symmetric, adaptive_steps);
  switch (kind) {
    case LinearSolverKind::cholmod: return make_cholmod_solver();
    case LinearSolverKind::pcg: return make_pcg_solver(iterative);
    case LinearSolverKind::klu:
    case LinearSolverKind::automatic: break;
  }
  return make_klu_solver(ordering);
}

std::string linear_solver_name(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::automatic: return "auto";
    case LinearSolverKind::klu: return "klu";
    case LinearSolverKind::cholmod: return "cholmod";
    case LinearSolverKind::pcg: return "pcg";
  }
  return "?";
}

}  // namespace bbfem
