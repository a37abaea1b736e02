// What the parallel element loops need to assemble without atomics and with
// results that do not depend on the thread count, built once per model.
//
// Matrices (tangent, damping): the elements are cut into blocks of a fixed
// size, spatially compact (consecutive along a Morton curve through the
// element centroids), and the blocks are coloured so that no two blocks of
// one colour share a control point. The blocks of one colour write
// disjoint entries of every global matrix and run in parallel, each block's
// elements serially in increasing order; colours run one after another.
// So each entry receives its contributions in an order fixed by the mesh
// alone: the sum is the same with any number of threads (though its order
// differs from a plain loop over the elements, so the matrix differs from
// such a loop's in the last bits). Colouring blocks rather than elements
// keeps the number of colours, each a barrier, small: about 35 colours for
// single P2 elements, 8-12 for blocks, which matters when the cores are
// shared and a barrier waits for a descheduled thread.
//
// Vectors (forces): every element writes its local vector into a buffer in
// parallel, and each DOF gathers its elements' entries in increasing
// element order, the order of a serial loop: the same bits as a serial
// scatter, with any thread count.
//
// Tested in tests/test_parallel.cpp (a valid colouring; force, tangent,
// damping and energy bitwise equal with 1 and 2 threads).
#pragma once

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/fem/dof_map.hpp>
#include <bbfem/util/parallel.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

/// Blocks of elements grouped by colour: colour c holds blocks
/// colour_start[c] .. colour_start[c + 1]), block b the elements
/// elements[block_start[b] .. block_start[b + 1]) in increasing order; no
/// two blocks of one colour share a control point.
struct ElementColouring {
  std::vector<int> colour_start;
  std::vector<int> block_start;
  std::vector<int> elements;

  int num_colours() const { return colour_start.empty() ? 0 : static_cast<int>(colour_start.size()) - 1; }
  int num_blocks() const { return block_start.empty() ? 0 : static_cast<int>(block_start.size()) - 1; }
};

/// Elements per block of colour_elements.
constexpr int kColouringBlockSize = 32;

/// Blocks of kColouringBlockSize elements along a Morton curve through the
/// element centroids, coloured greedily in curve order (each block takes
/// the least used colour none of its neighbours has, so colours are of
/// about equal size).
ElementColouring colour_elements(const BBSpace& space);

/// For every control point n, the element slots e * N + i (local node i of
/// element e) that touch it: slot[start[n] .. start[n + 1]), in increasing
/// element order.
struct NodeIncidence {
  std::vector<int> start;
  std::vector<int> slot;
};

NodeIncidence node_incidence(const BBSpace& space);

/// f[dof(n, a)] += element_vectors[3 * s + a] over the slots s of each
/// control point n with a free component a, added in increasing element
/// order (element_vectors holds 3N entries per element, in slot order).
/// Called inside a parallel region, the team shares the control points
/// (an orphaned `omp for`, with its barrier); outside one it runs serially.
void gather_add(const NodeIncidence& incidence, const DofMap& dofs, const std::vector<double>& element_vectors,
                Eigen::VectorXd& f);

}  // namespace bbfem
