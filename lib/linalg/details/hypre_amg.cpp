// BoomerAMG (hypre; Henson and Yang, Appl. Numer. Math. 41, 2002) as the
// preconditioner of the Krylov solvers: one V-cycle from a zero guess per
// application, so the preconditioner is a fixed linear operator (symmetric
// with the symmetric l1 Gauss-Seidel smoother), as CG and MINRES need.
//
// Elasticity is a system: coarsening the 3n unknowns as if they were
// scalar couples x with y and loses the rigid rotations, so the hierarchy
// is built with the systems options:
// - HYPRE_BoomerAMGSetNumFunctions(3) with the unknown-to-function map
//   (interleaved x, y, z per node, which is how lib/fem/dof_map.hpp numbers
//   the free DOFs when every node keeps its three components; a node with
//   one or two clamped components breaks the interleaving, and then the
//   map goes through HYPRE_BoomerAMGSetDofFunc);
// - nodal coarsening (HYPRE_BoomerAMGSetNodal: the strength of a node pair
//   from the row sums of the 3x3 blocks), with every node's unknowns coarse
//   or fine together; only when no node is partially clamped, because the
//   nodal strength matrix needs whole node blocks;
// - the rigid rotations added to the interpolation (the GM approach of
//   Baker, Kolev and Yang, Numer. Linear Algebra Appl. 17, 2010:
//   HYPRE_BoomerAMGSetInterpVectors, InterpVecVariant 2); the translations
//   are the per-function constants that unknown-based interpolation already
//   reproduces, so only the columns after the first three of
//   MatrixProperties::near_null_space (the rotations) are given.
// The measured effect of each option on P2 elasticity effective matrices is
// in the README ("Iterative solvers").
//
// Debian's hypre is built with MPI. One rank: MPI is initialised here at the
// first use when the program has not done it (MPI_Init_thread, funneled:
// only the thread that calls hypre uses MPI), and finalised at exit. With
// OpenMPI a process started without mpirun runs as a singleton; the
// isolated singleton (OMPI_MCA_ess_singleton_isolated=1, set unless the
// environment says otherwise) starts no orted daemon and needs no network
// beyond the process itself, and works when run as root (mpirun itself
// refuses root without --allow-run-as-root; the singleton does not ask).
//
// Tested in tests/test_iterative_solver.cpp (AMG-preconditioned CG against
// KLU on P2 elasticity effective matrices, with and without the rigid
// modes, on a partially clamped model).
// MPI's C interface only (OpenMPI's and MPICH's mpi.h otherwise pull in the
// deprecated C++ bindings, and with them a link dependency on libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1

#include <bbfem/linalg/details/hypre_amg.hpp>

#include <bbfem/util/error.hpp>

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <HYPRE_utilities.h>
#include <mpi.h>

#if defined(__SANITIZE_ADDRESS__)
#define BBFEM_LEAK_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BBFEM_LEAK_SANITIZER 1
#endif
#endif
#ifdef BBFEM_LEAK_SANITIZER
#include <sanitizer/lsan_interface.h>
#endif

#include <cstdlib>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>

namespace bbfem::details {

namespace {

void check(HYPRE_Int flag, const char* what) {
  if (flag != 0) {
    char message[256] = {0};
    HYPRE_DescribeError(flag, message);
    HYPRE_ClearAllErrors();
    throw SolverError(std::string("hypre: ") + what + " failed: " + message);
  }
}

bool g_we_initialised_mpi = false;
/// Set when hypre and MPI have been finalised at exit: a preconditioner
/// destroyed after that (one held by a static object) must not call them
/// (OpenMPI aborts a process that frees a communicator after
/// MPI_Finalize); the process is ending, so its memory goes with it.
bool g_finalised = false;

void finalise_at_exit() {
  g_finalised = true;
  HYPRE_Finalize();
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (g_we_initialised_mpi && !finalised) MPI_Finalize();
}

/// MPI (one rank) and hypre, once per process.
void initialise_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
#ifdef BBFEM_LEAK_SANITIZER
      // OpenMPI keeps what MPI_Init allocates until the process ends, partly
      // from plugins it has unloaded by then (frames no suppression file can
      // name): LeakSanitizer ignores this thread's allocations in the call.
      __lsan::ScopedDisabler mpi_keeps_its_memory;
#endif
      int provided = 0;
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw SolverError("hypre: MPI_Init_thread failed (AMG needs MPI, one rank)");
      g_we_initialised_mpi = true;
    }
    check(HYPRE_Init(), "HYPRE_Init");
    std::atexit(finalise_at_exit);
  });
}

/// A hypre vector of n entries on one rank.
struct Vector {
  HYPRE_IJVector ij = nullptr;
  HYPRE_ParVector par = nullptr;
  explicit Vector(int n) {
    check(HYPRE_IJVectorCreate(MPI_COMM_WORLD, 0, n - 1, &ij), "HYPRE_IJVectorCreate");
    check(HYPRE_IJVectorSetObjectType(ij, HYPRE_PARCSR), "HYPRE_IJVectorSetObjectType");
    check(HYPRE_IJVectorInitialize(ij), "HYPRE_IJVectorInitialize");
    check(HYPRE_IJVectorAssemble(ij), "HYPRE_IJVectorAssemble");
    void* object = nullptr;
    check(HYPRE_IJVectorGetObject(ij, &object), "HYPRE_IJVectorGetObject");
    par = static_cast<HYPRE_ParVector>(object);
  }
  ~Vector() {
    if (ij && !g_finalised) HYPRE_IJVectorDestroy(ij);
  }
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  void set(const std::vector<HYPRE_BigInt>& index, const double* values) {
    check(HYPRE_IJVectorSetValues(ij, static_cast<HYPRE_Int>(index.size()), index.data(), values),
          "HYPRE_IJVectorSetValues");
  }
  void get(const std::vector<HYPRE_BigInt>& index, double* values) const {
    check(HYPRE_IJVectorGetValues(ij, static_cast<HYPRE_Int>(index.size()), index.data(), values),
          "HYPRE_IJVectorGetValues");
  }
};

}  // namespace

struct AmgPreconditioner::Impl {
  AmgSettings settings;
  MatrixProperties properties;
  int n = 0;
  std::vector<HYPRE_BigInt> index;  // 0 .. n-1
  HYPRE_IJMatrix matrix = nullptr;
  HYPRE_Solver amg = nullptr;
  std::unique_ptr<Vector> b, x;
  std::vector<std::unique_ptr<Vector>> modes;  // the rotations, for the interpolation
  std::vector<HYPRE_ParVector> handles;       // of modes, as hypre takes them
  bool used_modes = false;                    // by the last hierarchy

  ~Impl() { release(); }

  void release() {
    if (g_finalised) return;  // see g_finalised
    if (amg) HYPRE_BoomerAMGDestroy(amg);
    amg = nullptr;
    if (matrix) HYPRE_IJMatrixDestroy(matrix);
    matrix = nullptr;
  }

  void setup(const CscMatrix& A) {
    release();
    if (A.n != n) {
      n = A.n;
      index.resize(n);
      std::iota(index.begin(), index.end(), HYPRE_BigInt{0});
      b = std::make_unique<Vector>(n);
      x = std::make_unique<Vector>(n);
      modes.clear();
    }
    // Rows of A: for a symmetric A its CSC columns; otherwise those of the
    // transpose, gathered once per setup.
    std::vector<HYPRE_Int> row_size(n);
    std::vector<HYPRE_BigInt> cols;
    std::vector<double> vals;
    const HYPRE_BigInt* col_data;
    const double* val_data;
    if (properties.symmetric) {
      for (int c = 0; c < n; ++c) row_size[c] = A.col_start[c + 1] - A.col_start[c];
      cols.assign(A.row_index.begin(), A.row_index.end());
      col_data = cols.data();
      val_data = A.values.data();
    } else {
      std::vector<int> start(n + 1, 0);
      for (int k = 0; k < A.nonzeros(); ++k) ++start[A.row_index[k] + 1];
      std::partial_sum(start.begin(), start.end(), start.begin());
      cols.resize(A.nonzeros());
      vals.resize(A.nonzeros());
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int c = 0; c < n; ++c)
        for (int k = A.col_start[c]; k < A.col_start[c + 1]; ++k) {
          const int at = fill[A.row_index[k]]++;
          cols[at] = c;
          vals[at] = A.values[k];
        }
      for (int r = 0; r < n; ++r) row_size[r] = start[r + 1] - start[r];
      col_data = cols.data();
      val_data = vals.data();
    }
    check(HYPRE_IJMatrixCreate(MPI_COMM_WORLD, 0, n - 1, 0, n - 1, &matrix), "HYPRE_IJMatrixCreate");
    check(HYPRE_IJMatrixSetObjectType(matrix, HYPRE_PARCSR), "HYPRE_IJMatrixSetObjectType");
    check(HYPRE_IJMatrixSetRowSizes(matrix, row_size.data()), "HYPRE_IJMatrixSetRowSizes");
    check(HYPRE_IJMatrixInitialize(matrix), "HYPRE_IJMatrixInitialize");
    check(HYPRE_IJMatrixSetValues(matrix, n, row_size.data(), index.data(), col_data, val_data),
          "HYPRE_IJMatrixSetValues");
    check(HYPRE_IJMatrixAssemble(matrix), "HYPRE_IJMatrixAssemble");
    void* object = nullptr;
    check(HYPRE_IJMatrixGetObject(matrix, &object), "HYPRE_IJMatrixGetObject");
    auto* parcsr = static_cast<HYPRE_ParCSRMatrix>(object);

    // The rigid rotations in the interpolation: hypre 2.26's setup fails
    // on some mass-dominated matrices with them (an error in argument 1
    // from the GM interpolation on a coarse level, measured on P2 boxes);
    // the hierarchy is then built again without, as unknown-based systems
    // AMG with nodal coarsening.
    try {
      build(parcsr, true);
      used_modes = true;
    } catch (const SolverError&) {
      HYPRE_BoomerAMGDestroy(amg);
      amg = nullptr;
      HYPRE_ClearAllErrors();
      build(parcsr, false);
      used_modes = false;
    }
  }

  void build(HYPRE_ParCSRMatrix parcsr, bool with_modes) {
    check(HYPRE_BoomerAMGCreate(&amg), "HYPRE_BoomerAMGCreate");
    check(HYPRE_BoomerAMGSetPrintLevel(amg, 0), "HYPRE_BoomerAMGSetPrintLevel");
    check(HYPRE_BoomerAMGSetMaxIter(amg, 1), "HYPRE_BoomerAMGSetMaxIter");  // one V-cycle per application
    check(HYPRE_BoomerAMGSetTol(amg, 0.0), "HYPRE_BoomerAMGSetTol");
    check(HYPRE_BoomerAMGSetMaxLevels(amg, settings.max_levels), "HYPRE_BoomerAMGSetMaxLevels");
    check(HYPRE_BoomerAMGSetStrongThreshold(amg, settings.strong_threshold), "HYPRE_BoomerAMGSetStrongThreshold");
    check(HYPRE_BoomerAMGSetCoarsenType(amg, settings.coarsen_type), "HYPRE_BoomerAMGSetCoarsenType");
    check(HYPRE_BoomerAMGSetInterpType(amg, settings.interp_type), "HYPRE_BoomerAMGSetInterpType");
    check(HYPRE_BoomerAMGSetAggNumLevels(amg, settings.agg_levels), "HYPRE_BoomerAMGSetAggNumLevels");
    check(HYPRE_BoomerAMGSetPMaxElmts(amg, settings.p_max_elements), "HYPRE_BoomerAMGSetPMaxElmts");
    check(HYPRE_BoomerAMGSetRelaxType(amg, settings.relax_type), "HYPRE_BoomerAMGSetRelaxType");
    check(HYPRE_BoomerAMGSetRelaxOrder(amg, 0), "HYPRE_BoomerAMGSetRelaxOrder");  // lexicographic: the symmetric sweep stays symmetric
    const bool whole_nodes = properties.dof_component.empty();
    if (settings.num_functions > 1) {
      check(HYPRE_BoomerAMGSetNumFunctions(amg, settings.num_functions), "HYPRE_BoomerAMGSetNumFunctions");
      if (!whole_nodes) {
        // hypre takes ownership of the map (frees it with the solver).
        auto* map = static_cast<HYPRE_Int*>(std::malloc(sizeof(HYPRE_Int) * static_cast<std::size_t>(n)));
        for (int i = 0; i < n; ++i) map[i] = properties.dof_component[i];
        check(HYPRE_BoomerAMGSetDofFunc(amg, map), "HYPRE_BoomerAMGSetDofFunc");
      }
      if (whole_nodes && settings.nodal > 0) {
        check(HYPRE_BoomerAMGSetNodal(amg, settings.nodal), "HYPRE_BoomerAMGSetNodal");
        const int rotations = static_cast<int>(properties.near_null_space.cols()) - settings.num_functions;
        if (with_modes && settings.interp_vec_variant > 0 && rotations > 0 &&
            properties.near_null_space.rows() == n) {
          if (modes.empty())
            for (int k = 0; k < rotations; ++k) {
              modes.push_back(std::make_unique<Vector>(n));
              modes.back()->set(index, properties.near_null_space.col(settings.num_functions + k).data());
            }
          handles.clear();
          for (auto& m : modes) handles.push_back(m->par);
          check(HYPRE_BoomerAMGSetInterpVecVariant(amg, settings.interp_vec_variant), "HYPRE_BoomerAMGSetInterpVecVariant");
          // hypre keeps the handles' array and the fine-level vectors
          // without taking ownership (it frees only the coarse levels' own).
          check(HYPRE_BoomerAMGSetInterpVectors(amg, rotations, handles.data()), "HYPRE_BoomerAMGSetInterpVectors");
        }
      }
    }
    check(HYPRE_BoomerAMGSetup(amg, parcsr, b->par, x->par), "HYPRE_BoomerAMGSetup");
  }

  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    void* object = nullptr;
    check(HYPRE_IJMatrixGetObject(matrix, &object), "HYPRE_IJMatrixGetObject");
    b->set(index, r.data());
    z.setZero(n);
    x->set(index, z.data());
    HYPRE_BoomerAMGSolve(amg, static_cast<HYPRE_ParCSRMatrix>(object), b->par, x->par);
    HYPRE_ClearAllErrors();  // "not converged" after the one cycle asked for is not an error
    x->get(index, z.data());
  }
};

AmgPreconditioner::AmgPreconditioner(const MatrixProperties& properties, const AmgSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  initialise_once();
  impl_->settings = settings;
  impl_->properties = properties;
}

AmgPreconditioner::~AmgPreconditioner() = default;

void AmgPreconditioner::setup(const CscMatrix& A) { impl_->setup(A); }

void AmgPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) { impl_->apply(r, z); }

}  // namespace bbfem::details
