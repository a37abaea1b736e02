#include <bbfem/linalg/solver_choice.hpp>

namespace bbfem {

LinearSolverKind choose_linear_solver(int dofs, bool symmetric) {
  if (!symmetric) return LinearSolverKind::klu;
  if (dofs >= kCholmodMinDofs) return LinearSolverKind::cholmod;
  return LinearSolverKind::klu;
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind, int dofs, bool symmetric,
                                                 KluOrdering ordering) {
  if (kind == LinearSolverKind::automatic) kind = choose_linear_solver(dofs, symmetric);
  switch (kind) {
    case LinearSolverKind::cholmod: return make_cholmod_solver();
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
  }
  return "?";
}

}  // namespace bbfem
