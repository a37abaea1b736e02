#include <bbfem/linalg/sparse_matrix.hpp>

#include <bbfem/util/parallel.hpp>

#include <algorithm>
#include <numeric>

namespace bbfem {

void CscMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.setZero(n);
  multiply_add(1.0, x, y);
}

void CscMatrix::multiply_add(double s, const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  for (int c = 0; c < n; ++c) {
    const double xc = s * x[c];
    for (int k = col_start[c]; k < col_start[c + 1]; ++k) y[row_index[k]] += values[k] * xc;
  }
}

void CscMatrix::multiply_transposed(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(n);
  // One independent dot product per entry of y: parallel, and the same sums
  // with any thread count.
#pragma omp parallel for schedule(static) if (nonzeros() >= kMinParallelNonzeros)
  for (int c = 0; c < n; ++c) {
    double sum = 0;
    for (int k = col_start[c]; k < col_start[c + 1]; ++k) sum += values[k] * x[row_index[k]];
    y[c] = sum;
  }
}

double CscMatrix::coeff(int r, int c) const {
  const auto first = row_index.begin() + col_start[c], last = row_index.begin() + col_start[c + 1];
  const auto it = std::lower_bound(first, last, r);
  return (it != last && *it == r) ? values[it - row_index.begin()] : 0.0;
}

Eigen::MatrixXd CscMatrix::to_dense() const {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c)
    for (int k = col_start[c]; k < col_start[c + 1]; ++k) d(row_index[k], c) = values[k];
  return d;
}

void build_pattern(const BBSpace& space, const DofMap& dofs, CscMatrix& A, ScatterMap& map) {
  const int N = space.nodes_per_element;
  const int ne = space.num_elements();
  const int nn = space.num_control_points();

  // Node adjacency (sorted, unique) through a node -> elements list.
  std::vector<int> elem_start(nn + 1, 0);
  for (int e = 0; e < ne; ++e)
    for (int i = 0; i < N; ++i) ++elem_start[space.nodes(e)[i] + 1];
  std::partial_sum(elem_start.begin(), elem_start.end(), elem_start.begin());
  std::vector<int> elems(elem_start.back());
  {
    std::vector<int> fill(elem_start.begin(), elem_start.end() - 1);
    for (int e = 0; e < ne; ++e)
      for (int i = 0; i < N; ++i) elems[fill[space.nodes(e)[i]]++] = e;
  }
  std::vector<int> adj_start(nn + 1, 0);
  std::vector<int> adj;
  std::vector<int> scratch;
  for (int n = 0; n < nn; ++n) {
    scratch.clear();
    for (int k = elem_start[n]; k < elem_start[n + 1]; ++k)
      for (int i = 0; i < N; ++i) scratch.push_back(space.nodes(elems[k])[i]);
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    adj.insert(adj.end(), scratch.begin(), scratch.end());
    adj_start[n + 1] = static_cast<int>(adj.size());
  }

  // free_rows_before[k]: free rows contributed by adj[adj_start[n] .. k) in
  // a column of node n.
  map.rank.assign(3 * static_cast<std::size_t>(nn), 0);
  std::vector<int> free_count(nn, 0);
  for (int n = 0; n < nn; ++n) {
    int r = 0;
    for (int a = 0; a < 3; ++a) {
      map.rank[3 * n + a] = static_cast<signed char>(r);
      if (dofs(n, a) >= 0) ++r;
    }
    free_count[n] = r;
  }
  std::vector<int> rows_before(adj.size());
  std::vector<int> column_height(nn);
  for (int n = 0; n < nn; ++n) {
    int h = 0;
    for (int k = adj_start[n]; k < adj_start[n + 1]; ++k) {
      rows_before[k] = h;
      h += free_count[adj[k]];
    }
    column_height[n] = h;
  }

  A.n = dofs.num_free;
  A.col_start.assign(A.n + 1, 0);
  for (int n = 0; n < nn; ++n)
    for (int b = 0; b < 3; ++b)
      if (dofs(n, b) >= 0) A.col_start[dofs(n, b) + 1] = column_height[n];
  std::partial_sum(A.col_start.begin(), A.col_start.end(), A.col_start.begin());
  A.row_index.resize(A.col_start.back());
  for (int n = 0; n < nn; ++n)
    for (int b = 0; b < 3; ++b) {
      const int col = dofs(n, b);
      if (col < 0) continue;
      int k = A.col_start[col];
      for (int q = adj_start[n]; q < adj_start[n + 1]; ++q)
        for (int a = 0; a < 3; ++a)
          if (dofs(adj[q], a) >= 0) A.row_index[k++] = dofs(adj[q], a);
    }
  A.values.assign(A.row_index.size(), 0.0);

  map.nodes_per_element = N;
  map.block_offset.resize(static_cast<std::size_t>(ne) * N * N);
  for (int e = 0; e < ne; ++e) {
    const int* nodes = space.nodes(e);
    for (int j = 0; j < N; ++j) {
      const int* first = adj.data() + adj_start[nodes[j]];
      const int* last = adj.data() + adj_start[nodes[j] + 1];
      for (int i = 0; i < N; ++i) {
        const int k = static_cast<int>(std::lower_bound(first, last, nodes[i]) - adj.data());
        map.block_offset[(static_cast<std::size_t>(e) * N + i) * N + j] = rows_before[k];
      }
    }
  }
}

}  // namespace bbfem
