// hypre's BoomerAMG as a preconditioner of the Krylov solvers in
// lib/linalg/pcg_solver.cpp: one V-cycle per application. Built only with
// BBFEM_WITH_HYPRE (the one translation unit that includes hypre and MPI
// headers is hypre_amg.cpp); see there for the settings and why.
#pragma once

#include <bbfem/linalg/linear_solver.hpp>

#include <Eigen/Core>

#include <memory>

namespace bbfem::details {

/// The systems-AMG settings (measured in the README, "Iterative solvers").
struct AmgSettings {
  int num_functions = 3;        // displacement components per node
  int nodal = 4;                // HYPRE_BoomerAMGSetNodal (0: unknown-based coarsening)
  int interp_vec_variant = 2;   // rigid modes in the interpolation: 0 none, 1-3 (hypre's GM1, GM2, LN)
  double strong_threshold = 0.5;
  int coarsen_type = 8;         // PMIS
  int interp_type = 6;          // extended+i
  int agg_levels = 1;           // aggressive coarsening on the first level(s)
  int relax_type = 8;           // l1-symmetric Gauss-Seidel (a symmetric V-cycle for CG)
  int max_levels = 25;
  int p_max_elements = 4;       // interpolation truncated to this many entries per row (0: none)
};

class AmgPreconditioner {
 public:
  /// Initialises MPI (one rank) and hypre at the first use in the process.
  /// properties.near_null_space (n x k, k <= 6) and dof_component are kept
  /// for the setups.
  AmgPreconditioner(const MatrixProperties& properties, const AmgSettings& settings = {});
  ~AmgPreconditioner();
  AmgPreconditioner(const AmgPreconditioner&) = delete;
  AmgPreconditioner& operator=(const AmgPreconditioner&) = delete;

  /// The AMG hierarchy of A (full CSC storage; symmetric or not).
  void setup(const CscMatrix& A);
  /// z = one V-cycle on A z = r from z = 0.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbfem::details
