// Compressed sparse column matrices over the free DOFs, a pattern built once
// from the element connectivity, and the element-to-CSC scatter map that
// lets every refill be one pass over the elements with no searching.
#pragma once

#include <bbfem/bb/bb_space.hpp>
#include <bbfem/fem/dof_map.hpp>

#include <Eigen/Core>

#include <vector>

namespace bbfem {

/// Square CSC matrix with sorted row indices in each column (the layout of
/// KLU, CHOLMOD and SUNDIALS' CSC SUNSparseMatrix).
struct CscMatrix {
  int n = 0;
  std::vector<int> col_start;  // n + 1
  std::vector<int> row_index;  // nnz
  std::vector<double> values;  // nnz

  int nonzeros() const { return static_cast<int>(row_index.size()); }
  void set_zero() { std::fill(values.begin(), values.end(), 0.0); }
  /// y = A x.
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// y += s A x.
  void multiply_add(double s, const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// y = A^T x, which is A x for a symmetric A: one dot product per column
  /// (a gather), faster than multiply's scatter into y, and run in parallel
  /// (OpenMP) with results independent of the thread count. For a bitwise
  /// symmetric A it adds the same products in the same order as multiply.
  void multiply_transposed(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// Entry (r, c) by binary search: for tests and diagnostics only.
  double coeff(int r, int c) const;
  /// Dense copy, for tests on small matrices.
  Eigen::MatrixXd to_dense() const;
};

/// Where each element's local entries go. For element e and local nodes
/// (i, j), block_offset[(e * N + i) * N + j] is the position of node i's
/// first free row inside any free column of node j, counted from that
/// column's start (the same for the 3 columns of a node, since the pattern
/// is made of whole node blocks). Entry (3i + a, 3j + b) then lives at
/// col_start[dof(j, b)] + block_offset + rank of a among i's free components.
struct ScatterMap {
  int nodes_per_element = 0;
  std::vector<int> block_offset;
  /// rank[3 * node + a]: number of free components of node before a.
  std::vector<signed char> rank;
};

/// Pattern of the free-DOF matrix coupling every pair of nodes that share an
/// element (values zero), with its scatter map.
void build_pattern(const BBSpace& space, const DofMap& dofs, CscMatrix& pattern,
                   ScatterMap& scatter);

namespace details {
/// The one scatter loop: A += entry(i, a, j, b) for every free pair of
/// (local node i, component a) and (local node j, component b) of element
/// e; with kDiagonalBlocks only a == b is visited (node-scalar matrices).
template <bool kDiagonalBlocks, typename Entry>
void scatter_add_entries(const BBSpace& space, const DofMap& dofs, const ScatterMap& map, int e,
                         const Entry& entry, CscMatrix& A) {
  constexpr int kMaxNodes = 10;  // p <= 2
  const int N = map.nodes_per_element;
  const int* nodes = space.nodes(e);
  const int* offsets = map.block_offset.data() + static_cast<std::size_t>(e) * N * N;
  // Each local row's rank among its node's free rows (-1: clamped), looked
  // up once per element rather than once per entry.
  int row_rank[3 * kMaxNodes];
  for (int i = 0; i < N; ++i)
    for (int a = 0; a < 3; ++a) row_rank[3 * i + a] = dofs(nodes[i], a) < 0 ? -1 : map.rank[3 * nodes[i] + a];
  for (int j = 0; j < N; ++j)
    for (int b = 0; b < 3; ++b) {
      const int col = dofs(nodes[j], b);
      if (col < 0) continue;
      double* column = A.values.data() + A.col_start[col];
      for (int i = 0; i < N; ++i) {
        double* block = column + offsets[i * N + j];
        for (int a = kDiagonalBlocks ? b : 0; a < (kDiagonalBlocks ? b + 1 : 3); ++a) {
          if (row_rank[3 * i + a] < 0) continue;
          block[row_rank[3 * i + a]] += entry(i, a, j, b);
        }
      }
    }
}
}  // namespace details

/// A += s * Ke for element e (Ke dense 3N x 3N in local node order); rows
/// and columns of clamped DOFs are skipped.
template <typename Derived>
void scatter_add(const BBSpace& space, const DofMap& dofs, const ScatterMap& map, int e,
                 const Eigen::MatrixBase<Derived>& Ke, double s, CscMatrix& A) {
  details::scatter_add_entries<false>(
      space, dofs, map, e, [&](int i, int a, int j, int b) { return s * Ke(3 * i + a, 3 * j + b); }, A);
}

/// Adds the node-scalar matrix Me (N x N) times I_3 for element e.
template <typename Derived>
void scatter_add_scalar(const BBSpace& space, const DofMap& dofs, const ScatterMap& map, int e,
                        const Eigen::MatrixBase<Derived>& Me, double s, CscMatrix& A) {
  details::scatter_add_entries<true>(
      space, dofs, map, e, [&](int i, int, int j, int) { return s * Me(i, j); }, A);
}

}  // namespace bbfem
