// Which LinearSolver an effective matrix gets when nobody names one
// (`linear_solver: "auto"`, the default of every method, and every
// integrator constructed without a solver): a rule on the number of DOFs,
// the symmetry of the tangent and whether the steps are error-controlled.
//
//   not symmetric (the paper force's tangent)          -> KLU (an LU;
//                                                         Cholesky does not apply)
//   symmetric, fewer than kCholmodMinDofs DOFs         -> KLU
//   symmetric, IDA / ARKODE, kPcgMinDofs DOFs or more  -> pcg (Jacobi), then
//                                                         CHOLMOD if a solve
//                                                         needs too many
//                                                         iterations
//   symmetric, otherwise                               -> CHOLMOD
//
// KLU against CHOLMOD comes from bench/bench_solver_choice (README, the
// `linear_solver` key under "Scene file"): the refactorization plus one
// solve of M + h^2 K on clamped P2 boxes, the cost an integrator pays per
// setup after its first. KLU's refactorization on the previous pivot order
// is faster up to about 600 DOFs (180 DOFs: 0.20 vs 0.30 ms; 600 DOFs: 4.4
// vs 9.5 ms), the two are within the machine's noise at 900-1,080 DOFs,
// and CHOLMOD is 3x faster at 2,160 DOFs and 13x at 10,000 (1.5 s vs
// 0.12 s).
//
// CHOLMOD against pcg comes from whole `bbfem run`s of corotational P2
// boxes falling under gravity (README, "Iterative solvers"): IDA and ARKODE
// choose their steps for accuracy, so their Newton matrices (cj^2 M + K,
// M + gamma^2 K) carry enough mass for Jacobi-preconditioned CG to converge
// in tens of iterations with one preconditioner for the whole run, while
// CHOLMOD pays a factorization per setup. ARKODE to 0.02 s was 1.7x faster
// with pcg at 8,424 DOFs, 2.4x at 19,404 and 2.9x at 50,400, IDA 5.1x at
// 50,400 (E = 2 MPa); a steel box (E = 200 GPa) broke even at 19,404 DOFs.
// The fixed-step schemes take the user's step, which may leave K far above
// the mass (iterations in the hundreds), and the static solve has K alone:
// both stay with CHOLMOD.
//
// How much mass the adaptive steps leave depends on the step against the
// time a wave takes to cross an element (gamma c / h), which no DOF count
// tells: the 23,557-tet elephant (112,737 DOFs, elements of 2 cm) needed
// 160 CG iterations per solve and ran 1.2x slower with pcg than with
// CHOLMOD, while the boxes (elements of 10 cm) needed tens. So the
// automatic pcg watches itself: a Newton solve that needs more than
// kPcgMaxAutoIterations iterations switches the rest of the run to CHOLMOD
// (make_switching_solver).
#pragma once

#include <bbfem/linalg/linear_solver.hpp>

#include <memory>
#include <string>

namespace bbfem {

enum class LinearSolverKind { automatic, klu, cholmod, pcg };

/// The DOF count from which choose_linear_solver sends a symmetric matrix
/// to CHOLMOD (see the file comment for the measurement).
constexpr int kCholmodMinDofs = 1000;

/// The DOF count from which choose_linear_solver sends the symmetric Newton
/// matrices of error-controlled steps (IDA, ARKODE) to pcg.
constexpr int kPcgMinDofs = 20000;

/// Iterations of one solve above which the automatic pcg hands the run to
/// CHOLMOD: the break-even measured on whole runs (see the file comment;
/// 160 iterations per solve lost 1.2x on the elephant, 162 tied on the
/// steel box, tens won 2-5x).
constexpr int kPcgMaxAutoIterations = 100;

/// The relative residual of pcg's solves inside IDA and ARKODE, times their
/// rtol: SUNDIALS' matrix-based Newton assumes exact solves and passes no
/// tolerance, and 1e-3 rtol stays well inside the error test's weights
/// rtol |y| + atol (README, "Iterative solvers").
constexpr double kAdaptiveLinearTolerance = 1e-3;

/// The solver for an n x n effective matrix with `dofs` rows whose values
/// are `symmetric` (MechanicalSystem::symmetric_tangent()), the Newton
/// matrix of IDA or ARKODE when `adaptive_steps`: never
/// LinearSolverKind::automatic.
LinearSolverKind choose_linear_solver(int dofs, bool symmetric, bool adaptive_steps = false);

/// The pcg settings of the automatic choice for IDA and ARKODE with
/// relative tolerance `rtol`: Jacobi (the cheapest measured on their
/// mass-carrying matrices, README "Iterative solvers") and a relative
/// residual of kAdaptiveLinearTolerance * rtol.
IterativeSolveOptions adaptive_iterative_options(double rtol);

/// A solver of `kind`, automatic resolved by choose_linear_solver(dofs,
/// symmetric, adaptive_steps) (its pcg is make_switching_solver); KLU
/// takes `ordering`, pcg `iterative`.
std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind, int dofs, bool symmetric,
                                                 bool adaptive_steps = false,
                                                 KluOrdering ordering = KluOrdering::amd,
                                                 const IterativeSolveOptions& iterative = {});

/// The automatic pcg: pcg with `iterative` until a solve needs more than
/// `max_iterations` iterations, then CHOLMOD (analysed and factored at once
/// on the matrix of the last factor(), and every factor() after) for the
/// rest of its life. name() says which ran ("cholmod (supernodal) after
/// pcg (...)" once switched), stats() sums both (iterations and the
/// preconditioner are pcg's, the factor and accuracy figures CHOLMOD's);
/// another() is a plain pcg (the mass matrix: well conditioned).
std::unique_ptr<LinearSolver> make_switching_solver(const IterativeSolveOptions& iterative,
                                                    int max_iterations = kPcgMaxAutoIterations);

/// "auto", "klu", "cholmod" or "pcg": the scene file's names.
std::string linear_solver_name(LinearSolverKind kind);

}  // namespace bbfem
