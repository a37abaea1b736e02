// The SUNDIALS plumbing of the adapters (SUNDIALS 6.x API): RAII owners of
// the C handles, the one check() that turns a negative return flag into an
// exception naming the function, the guard that keeps exceptions from
// crossing a C callback, a KLU linear solver that times its phases (the
// full2n reference), and the fixed pattern of the 2n x 2n matrices of the
// first-order form y = [u; v].
//
// Internal to integrators/: the integrators' own headers include no SUNDIALS
// header, so nothing outside the adapters depends on the 2n x 2n matrices.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>
#include <bbfem/fem/mechanical_system.hpp>
#include <bbfem/linalg/sparse_matrix.hpp>
#include <bbfem/integrators/time_integrator.hpp>
#include <bbfem/util/error.hpp>

#include <Eigen/Core>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace bbfem::sundials {

/// Throws std::runtime_error("<function> failed with flag <flag>") when
/// flag < 0 (SUNDIALS' convention for errors; positive flags are warnings).
void check(int flag, const char* function);

/// Returns p, or throws naming the constructor when it returned NULL.
template <typename T>
T* check_created(T* p, const char* function) {
  if (!p) throw std::runtime_error(std::string(function) + " failed (returned NULL)");
  return p;
}

// ---- RAII owners: each handle is freed by its own SUNDIALS destructor. ----
struct ContextDeleter { void operator()(SUNContext c) const; };
struct VectorDeleter { void operator()(N_Vector v) const; };
struct MatrixDeleter { void operator()(SUNMatrix A) const; };
struct LinearSolverDeleter { void operator()(SUNLinearSolver S) const; };
struct NonlinearSolverDeleter { void operator()(SUNNonlinearSolver S) const; };
struct IdaMemDeleter { void operator()(void* mem) const; };     // IDAFree
struct ArkodeMemDeleter { void operator()(void* mem) const; };  // ARKStepFree

using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;
using IdaMem = std::unique_ptr<void, IdaMemDeleter>;
using ArkodeMem = std::unique_ptr<void, ArkodeMemDeleter>;

Context make_context();
/// Serial vector of length n, zero.
Vector make_vector(long n, SUNContext context);
/// The entries of a serial vector, without copying.
Eigen::Map<Eigen::VectorXd> view(N_Vector v);

// ---- Exceptions and C callbacks ----

/// A failure SUNDIALS should answer with a smaller step (callbacks return +1):
/// a non-finite state, or more inverted elements than allowed.
using RecoverableError = StateError;

/// Runs the body of a C callback: returns 0 on success; +1 for a
/// StateError (a non-finite state or internal force, too many inverted
/// elements), so that SUNDIALS retries with a smaller step; -1 for any
/// other exception, which is stored (the first one) and rethrown by
/// rethrow_if_any() after the SUNDIALS call returns.
class CallbackGuard {
 public:
  template <typename F>
  int run(F&& body) noexcept {
    try {
      body();
      return 0;
    } catch (const RecoverableError& e) {
      note_recoverable(e.what());
      return 1;
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      return -1;
    }
  }
  /// Rethrows (and forgets) the stored exception, if any.
  void rethrow_if_any();
  /// Why the latest callback asked for a smaller step ("" if none did).
  const std::string& last_recoverable() const { return last_recoverable_; }
  long recoverable_failures() const { return recoverable_failures_; }

 private:
  void note_recoverable(const char* what) noexcept;

  std::exception_ptr error_;
  std::string last_recoverable_;
  long recoverable_failures_ = 0;
};

/// Keeps the latest error message of an integrator (its error handler
/// replaces SUNDIALS' printing to stderr), for the exception thrown when a
/// solve fails.
struct ErrorMessage {
  std::string text;
  /// Matches IDAErrHandlerFn and ARKErrHandlerFn; user_data is an ErrorMessage*.
  static void handler(int error_code, const char* module, const char* function, char* msg,
                      void* user_data) noexcept;
};

/// Throws RecoverableError when y has a non-finite entry.
void require_finite(const Eigen::Ref<const Eigen::VectorXd>& y);
/// Throws RecoverableError when the latest force evaluation of the system
/// met more than max_inverted inverted elements (max_inverted < 0: no limit).
void require_inverted_at_most(const MechanicalSystem& system, int max_inverted);

/// The message of a failed solve, e.g. "IDASolve failed with flag -4
/// (IDA_CONV_FAIL) at t = 0.0123, after 52 steps, 130 Newton iterations,
/// 12 convergence failures, 3 error-test failures: <SUNDIALS' message>",
/// with the reason of the last recoverable callback failure when there was one.
std::string solve_failure(const char* function, int flag, const std::string& flag_name, double t,
                          const IntegratorSummary& summary, const ErrorMessage& message, const CallbackGuard& guard);

// ---- Energy dissipated by damping ----

/// int_a^b v . D(u) v dt inside an integrator's last internal step, by
/// 3-point Gauss-Legendre on its dense output: dense(t, y) fills y with
/// [u; v] at t (IDAGetDky / ARKStepGetDky with k = 0, valid within the last
/// step). The rule is exact for a power of degree <= 5 in t, so its error
/// stays below that of the interpolant (whose order is the method's); a
/// trapezoid over output times would not be.
double damping_work(MechanicalSystem& system, double a, double b,
                    const std::function<void(double, N_Vector)>& dense, N_Vector y);

// ---- Linear solves ----

/// Phase times of a SUNDIALS linear solver, accumulated.
struct LinearSolverTimes {
  long setups = 0;  // factorizations (first one: with the symbolic analysis)
  long solves = 0;
  double seconds_setup = 0;
  double seconds_solve = 0;
};

/// SUNLinSol_KLU for the CSC matrix A (whose pattern must not change), with
/// the given fill-reducing ordering, wrapped in a SUNLinearSolver that times
/// setup (factorization) and solve into *times (which must outlive it).
/// SUNLinSol_KLU factors fresh the first time, then refactors with the same
/// pivot order and factors fresh again when the condition estimate degrades.
LinearSolverPtr make_timed_klu(N_Vector y, SUNMatrix A, KluOrdering ordering, SUNContext context,
                               LinearSolverTimes* times);

// ---- The 2n x 2n matrices of y = [u; v] ----

/// The pattern of 2n x 2n matrices in n x n blocks
///   [[a I, b I],
///    [c K, B  ]]
/// with K and B in the model's n x n pattern P (which holds the diagonal).
/// It is built once; the place of P's entry k of column j is fixed,
/// col_start[j] + 1 + (k - P.col_start[j]) in the K block and
/// col_start[n + j] + 1 + (k - P.col_start[j]) in the B block, so a refill
/// is one pass with no searching. Uncoupled patterns hold only the diagonal
/// blocks (a I and B), for block-diagonal mass matrices.
class BlockPattern {
 public:
  BlockPattern(const CscMatrix& pattern, bool coupled);

  int size() const { return 2 * n_; }
  long nonzeros() const { return static_cast<long>(row_index_.size()); }
  /// A new CSC SUNSparseMatrix with this pattern (values zero).
  Matrix make_matrix(SUNContext context) const;
  /// Writes the pattern (SUNMatZero_Sparse, which IDA and ARKODE call before
  /// the Jacobian and mass callbacks, clears the index arrays too) and the
  /// values. K is ignored (may be null) for uncoupled patterns; B and K must
  /// have the model's pattern.
  void write(double a, double b, double c, const CscMatrix* K, const CscMatrix& B, SUNMatrix A) const;

 private:
  int n_ = 0;
  bool coupled_ = true;
  std::vector<int> pattern_col_start_;  // of P
  std::vector<sunindextype> col_start_, row_index_;
};

/// Dense copy of a CSC SUNSparseMatrix, for tests on small matrices.
Eigen::MatrixXd to_dense(SUNMatrix A);

}  // namespace bbfem::sundials
