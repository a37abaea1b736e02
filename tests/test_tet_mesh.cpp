// The box generator (lib/mesh/tet_mesh): both splits fill the box with
// positive tets whose faces match across cells, the Kuhn split is the same
// mesh as before the option existed, and only the mirrored split is
// symmetric under reflections about the box's mid-planes.
#include <bbfem/mesh/tet_mesh.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

namespace bbfem {
namespace {

using Face = std::array<int, 3>;

/// How many tets share each face (sorted vertex triple).
std::map<Face, int> face_counts(const TetMesh& m) {
  std::map<Face, int> count;
  for (const Tet& t : m.tets)
    for (int skip = 0; skip < 4; ++skip) {
      Face f;
      int k = 0;
      for (int v = 0; v < 4; ++v)
        if (v != skip) f[k++] = t[v];
      std::sort(f.begin(), f.end());
      ++count[f];
    }
  return count;
}

/// The tets as sets of vertex indices after mapping every vertex through
/// `map` (an index permutation).
std::set<std::array<int, 4>> tet_set(const TetMesh& m, const std::vector<int>& map) {
  std::set<std::array<int, 4>> s;
  for (const Tet& t : m.tets) {
    std::array<int, 4> q = {map[t[0]], map[t[1]], map[t[2]], map[t[3]]};
    std::sort(q.begin(), q.end());
    s.insert(q);
  }
  return s;
}

std::vector<int> unchanged(std::size_t n) {
  std::vector<int> map(n);
  for (std::size_t i = 0; i < n; ++i) map[i] = static_cast<int>(i);
  return map;
}

/// The vertex permutation of the reflection x_axis -> -x_axis about the
/// box's mid-plane.
std::vector<int> reflection(const std::array<int, 3>& cells, int axis) {
  const int nx = cells[0] + 1, ny = cells[1] + 1, nz = cells[2] + 1;
  std::vector<int> map(static_cast<std::size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        int c[3] = {i, j, k};
        c[axis] = cells[axis] - c[axis];
        map[i + nx * (j + ny * k)] = c[0] + nx * (c[1] + ny * c[2]);
      }
  return map;
}

TEST(BoxMesh, BothSplitsFillTheBoxConformingly) {
  const std::array<int, 3> cells = {3, 2, 4};
  const Vec3 size(1.5, 0.5, 2.0);
  for (BoxSplit split : {BoxSplit::kuhn, BoxSplit::mirrored}) {
    SCOPED_TRACE(static_cast<int>(split));
    const TetMesh m = box_mesh(size, cells, Vec3(0.1, -0.2, 0.3), split);
    ASSERT_EQ(m.tets.size(), 6u * 3 * 2 * 4);
    double volume = 0;
    for (const Tet& t : m.tets) {
      const double v = signed_volume(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], m.vertices[t[3]]);
      EXPECT_NEAR(v, size.prod() / (6 * 3 * 2 * 4), 1e-12);  // every tet has a sixth of a cell
      volume += v;
    }
    EXPECT_NEAR(volume, size.prod(), 1e-12);
    // Conforming: every face is shared by two tets, except the boundary
    // ones, two triangles per cell face on the box's surface.
    int boundary = 0;
    for (const auto& [face, n] : face_counts(m)) {
      EXPECT_LE(n, 2);
      boundary += n == 1;
    }
    EXPECT_EQ(boundary, 2 * 2 * (3 * 2 + 2 * 4 + 3 * 4));
  }
}

TEST(BoxMesh, EveryTetHoldsItsCellsDiagonal) {
  // Kuhn (the default): the diagonal from the cell's (min, min, min)
  // corner to the opposite one, in every cell; mirrored: that diagonal
  // reflected along each axis where the cell index is odd.
  const std::array<int, 3> cells = {2, 3, 2};
  const int nx = cells[0] + 1, ny = cells[1] + 1;
  auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (BoxSplit split : {BoxSplit::kuhn, BoxSplit::mirrored}) {
    const TetMesh m = split == BoxSplit::kuhn ? box_mesh(Vec3(1, 1, 1), cells)
                                              : box_mesh(Vec3(1, 1, 1), cells, Vec3::Zero(), split);
    std::size_t t = 0;
    for (int k = 0; k < cells[2]; ++k)
      for (int j = 0; j < cells[1]; ++j)
        for (int i = 0; i < cells[0]; ++i)
          for (int n = 0; n < 6; ++n, ++t) {
            const bool flip = split == BoxSplit::mirrored;
            const int a[3] = {flip && i % 2 ? i + 1 : i, flip && j % 2 ? j + 1 : j, flip && k % 2 ? k + 1 : k};
            const int b[3] = {2 * i + 1 - a[0], 2 * j + 1 - a[1], 2 * k + 1 - a[2]};
            const Tet& tet = m.tets[t];
            EXPECT_NE(std::find(tet.begin(), tet.end(), id(a[0], a[1], a[2])), tet.end());
            EXPECT_NE(std::find(tet.begin(), tet.end(), id(b[0], b[1], b[2])), tet.end());
          }
  }
}

TEST(BoxMesh, OnlyTheMirroredSplitIsMirrorSymmetric) {
  const std::array<int, 3> cells = {4, 2, 2};
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    const std::vector<int> mirror = reflection(cells, axis);
    const std::vector<int> same = unchanged(mirror.size());
    const TetMesh mirrored = box_mesh(Vec3(1, 1, 1), cells, Vec3::Zero(), BoxSplit::mirrored);
    const TetMesh kuhn = box_mesh(Vec3(1, 1, 1), cells, Vec3::Zero(), BoxSplit::kuhn);
    EXPECT_EQ(tet_set(mirrored, mirror), tet_set(mirrored, same));
    EXPECT_NE(tet_set(kuhn, mirror), tet_set(kuhn, same));
  }
  // An odd number of cells across an axis cannot be symmetric about it.
  const std::array<int, 3> odd = {4, 1, 2};
  const TetMesh m = box_mesh(Vec3(1, 1, 1), odd, Vec3::Zero(), BoxSplit::mirrored);
  const std::vector<int> same = unchanged(reflection(odd, 1).size());
  EXPECT_NE(tet_set(m, reflection(odd, 1)), tet_set(m, same));
  EXPECT_EQ(tet_set(m, reflection(odd, 2)), tet_set(m, same));
}

}  // namespace
}  // namespace bbfem
