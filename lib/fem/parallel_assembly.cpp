#include <bbfem/fem/parallel_assembly.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>

namespace bbfem {

NodeIncidence node_incidence(const BBSpace& space) {
  const int N = space.nodes_per_element, ne = space.num_elements(), nn = space.num_control_points();
  NodeIncidence inc;
  inc.start.assign(nn + 1, 0);
  for (int e = 0; e < ne; ++e)
    for (int i = 0; i < N; ++i) ++inc.start[space.nodes(e)[i] + 1];
  std::partial_sum(inc.start.begin(), inc.start.end(), inc.start.begin());
  inc.slot.resize(inc.start.back());
  std::vector<int> fill(inc.start.begin(), inc.start.end() - 1);
  for (int e = 0; e < ne; ++e)  // increasing e: each node's slots come out sorted by element
    for (int i = 0; i < N; ++i) inc.slot[fill[space.nodes(e)[i]]++] = e * N + i;
  return inc;
}

namespace {
/// The bits of a 10-bit integer spread to every third bit.
std::uint32_t spread_bits(std::uint32_t v) {
  std::uint32_t r = 0;
  for (int b = 0; b < 10; ++b) r |= ((v >> b) & 1u) << (3 * b);
  return r;
}
}  // namespace

ElementColouring colour_elements(const BBSpace& space) {
  const int ne = space.num_elements(), nn = space.num_control_points();
  // Element centroids (the corner control points are local nodes 0..3) on
  // a 1024^3 grid over their bounding box, ordered by Morton key.
  std::vector<Eigen::Vector3d> centroid(ne);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int e = 0; e < ne; ++e) {
    centroid[e].setZero();
    for (int c = 0; c < 4; ++c) centroid[e] += 0.25 * space.rest_positions[space.nodes(e)[c]];
    lo = lo.cwiseMin(centroid[e]);
    hi = hi.cwiseMax(centroid[e]);
  }
  std::vector<std::uint32_t> key(ne);
  for (int e = 0; e < ne; ++e) {
    std::uint32_t k = 0;
    for (int a = 0; a < 3; ++a) {
      const double t = hi[a] > lo[a] ? (centroid[e][a] - lo[a]) / (hi[a] - lo[a]) : 0.0;
      k |= spread_bits(static_cast<std::uint32_t>(std::min(1023.0, std::max(0.0, 1023.0 * t)))) << a;
    }
    key[e] = k;
  }
  std::vector<int> order(ne);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });

  const int nb = (ne + kColouringBlockSize - 1) / kColouringBlockSize;
  std::vector<int> block_of(ne);
  for (int q = 0; q < ne; ++q) block_of[order[q]] = q / kColouringBlockSize;
  // Blocks touching each control point (sorted, unique).
  std::vector<std::vector<int>> node_blocks(nn);
  for (int e = 0; e < ne; ++e)
    for (int i = 0; i < space.nodes_per_element; ++i) {
      std::vector<int>& list = node_blocks[space.nodes(e)[i]];
      if (list.empty() || list.back() != block_of[e]) list.push_back(block_of[e]);
    }
  for (std::vector<int>& list : node_blocks) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<int> colour(nb, -1);
  std::vector<int> taken;  // taken[c] == b: a neighbour of block b has colour c
  std::vector<int> size;   // blocks per colour so far
  for (int b = 0; b < nb; ++b) {
    const int first = b * kColouringBlockSize, last = std::min(ne, first + kColouringBlockSize);
    for (int q = first; q < last; ++q)
      for (int i = 0; i < space.nodes_per_element; ++i)
        for (int other : node_blocks[space.nodes(order[q])[i]])
          if (colour[other] >= 0) taken[colour[other]] = b;
    // The admissible colour with the fewest blocks so far (a new colour
    // only when none is admissible): colours of even size, so that no
    // colour is left with one block and one busy thread.
    int c = -1;
    for (int k = 0; k < static_cast<int>(taken.size()); ++k)
      if (taken[k] != b && (c < 0 || size[k] < size[c])) c = k;
    if (c < 0) {
      c = static_cast<int>(taken.size());
      taken.push_back(-1);
      size.push_back(0);
    }
    colour[b] = c;
    ++size[c];
  }

  ElementColouring out;
  out.colour_start.assign(taken.size() + 1, 0);
  for (int b = 0; b < nb; ++b) ++out.colour_start[colour[b] + 1];
  std::partial_sum(out.colour_start.begin(), out.colour_start.end(), out.colour_start.begin());
  std::vector<int> blocks(nb);  // by colour, then curve order
  {
    std::vector<int> fill(out.colour_start.begin(), out.colour_start.end() - 1);
    for (int b = 0; b < nb; ++b) blocks[fill[colour[b]]++] = b;
  }
  out.block_start.assign(nb + 1, 0);
  out.elements.reserve(ne);
  for (int k = 0; k < nb; ++k) {
    const int b = blocks[k];
    const int first = b * kColouringBlockSize, last = std::min(ne, first + kColouringBlockSize);
    std::vector<int> members(order.begin() + first, order.begin() + last);
    std::sort(members.begin(), members.end());
    out.elements.insert(out.elements.end(), members.begin(), members.end());
    out.block_start[k + 1] = static_cast<int>(out.elements.size());
  }
  return out;
}

void gather_add(const NodeIncidence& inc, const DofMap& dofs, const std::vector<double>& element_vectors,
                Eigen::VectorXd& f) {
  const int nn = static_cast<int>(inc.start.size()) - 1;
#pragma omp for schedule(static)
  for (int n = 0; n < nn; ++n)
    for (int a = 0; a < 3; ++a) {
      const int dof = dofs(n, a);
      if (dof < 0) continue;
      double sum = f[dof];
      for (int k = inc.start[n]; k < inc.start[n + 1]; ++k) sum += element_vectors[3 * static_cast<std::size_t>(inc.slot[k]) + a];
      f[dof] = sum;
    }
}

}  // namespace bbfem
