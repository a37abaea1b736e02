// The thread count of bbfem's parallel loops (element forces, tangents and
// their assembly; see lib/fem/parallel_assembly.hpp). With OpenMP it is
// OpenMP's own setting: OMP_NUM_THREADS, or the number of cores when that
// is unset, or the latest set_max_threads. A build without OpenMP
// (BBFEM_WITH_OPENMP=OFF, or no OpenMP found) runs every loop serially.
// Results never depend on the count: every parallel sum is added in an
// order fixed by the mesh alone.
#pragma once

namespace bbfem {

/// Sizes below which a loop runs serially (OpenMP's `if` clause): a
/// parallel region costs more than it saves on small meshes, and far more
/// when the cores are shared and a barrier waits for a descheduled thread.
/// The results are the same either way.
constexpr int kMinParallelElements = 512;
constexpr int kMinParallelNonzeros = 1 << 18;  // sparse-matrix loops

/// Whether bbfem was built with OpenMP.
bool openmp_enabled();
/// Threads the next parallel loop will use (1 without OpenMP).
int max_threads();
/// Sets the thread count of later parallel loops (omp_set_num_threads);
/// n >= 1. Ignored without OpenMP.
void set_max_threads(int n);

}  // namespace bbfem
