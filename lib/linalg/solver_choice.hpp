// Which LinearSolver an effective matrix gets when nobody names one
// (`linear_solver: "auto"`, the default of every method, and every
// integrator constructed without a solver): a rule on the number of DOFs
// and the symmetry of the tangent.
//
//   not symmetric (the paper force's tangent)   -> KLU (an LU; Cholesky
//                                                  does not apply)
//   symmetric, fewer than kCholmodMinDofs DOFs  -> KLU
//   symmetric, kCholmodMinDofs DOFs or more     -> CHOLMOD
//
// The crossover comes from bench/bench_solver_choice (README, the
// `linear_solver` key under "Scene file"): the refactorization plus one solve of M + h^2 K on
// clamped P2 boxes, the cost an integrator pays per setup after its first.
// KLU's refactorization on the previous pivot order is faster up to about
// 600 DOFs (180 DOFs: 0.20 vs 0.30 ms; 600 DOFs: 4.4 vs 9.5 ms), the two are
// within the machine's noise at 900-1,080 DOFs, and CHOLMOD is 3x faster at
// 2,160 DOFs and 13x at 10,000 (1.5 s vs 0.12 s). An iterative solver for
// large meshes slots in as one more branch of choose_linear_solver.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>

#include <memory>
#include <string>

namespace bbfem {

enum class LinearSolverKind { automatic, klu, cholmod };

/// The DOF count from which choose_linear_solver sends a symmetric matrix
/// to CHOLMOD (see the file comment for the measurement).
constexpr int kCholmodMinDofs = 1000;

/// The solver for an n x n effective matrix with `dofs` rows whose values
/// are `symmetric` (MechanicalSystem::symmetric_tangent()): never
/// LinearSolverKind::automatic.
LinearSolverKind choose_linear_solver(int dofs, bool symmetric);

/// A solver of `kind`, automatic resolved by choose_linear_solver(dofs,
/// symmetric); KLU takes `ordering`.
std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind, int dofs, bool symmetric,
                                                 KluOrdering ordering = KluOrdering::amd);

/// "auto", "klu" or "cholmod": the scene file's names.
std::string linear_solver_name(LinearSolverKind kind);

}  // namespace bbfem
