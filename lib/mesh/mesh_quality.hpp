// Statistics of a tet mesh for `bbfem info`: counts, volume, bounding box,
// element quality (dihedral angles, radius ratio), inverted and nearly
// degenerate tets, connected components. Works on any mesh whose vertex
// indices are in range: inverted, flat or duplicated tets are counted, not
// rejected (no validate_mesh).
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <array>
#include <iosfwd>
#include <vector>

namespace bbfem {

/// The six dihedral angles of the tet (a, b, c, d), in degrees, at the
/// edges ab, ac, ad, bc, bd, cd; independent of the orientation. A tet with
/// a face of zero area gives NaN for the angles of that face.
std::array<double, 6> dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Radius ratio 3 r_in / r_circ in [0, 1]: 1 for the regular tet, 0 for a
/// flat one; independent of the orientation.
double radius_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Number of connected components of the mesh's tets, two tets being
/// connected when they share a face (three vertices).
int connected_components(const TetMesh& mesh);

struct MeshQualityOptions {
  int histogram_bins = 10;              ///< radius ratio bins over [0, 1]
  double degenerate_radius_ratio = 0.01; ///< non-inverted tets below this are near-degenerate
};

struct MeshQuality {
  int vertices = 0;
  int tets = 0;
  int unused_vertices = 0;       ///< vertices of no tet
  int boundary_faces = 0;        ///< faces of exactly one tet
  int nonmanifold_faces = 0;     ///< faces of more than two tets
  int components = 0;            ///< through shared faces
  double volume = 0;             ///< sum of signed tet volumes
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< bounding box of the vertices
  double min_edge = 0, max_edge = 0;
  double min_dihedral = 0, max_dihedral = 0;  ///< degrees, over tets with no flat face
  double min_radius_ratio = 0, mean_radius_ratio = 0;
  double degenerate_radius_ratio = 0.01;      ///< the threshold used
  std::vector<int> radius_ratio_histogram;    ///< bin k: [k/n, (k+1)/n), the last bin closed
  int inverted = 0;              ///< signed volume < 0
  int degenerate = 0;            ///< not inverted, radius ratio < degenerate_radius_ratio
};

/// Throws std::invalid_argument if a vertex index is out of range, or if
/// the mesh has no vertices.
MeshQuality mesh_quality(const TetMesh& mesh, const MeshQualityOptions& options = {});

/// The report of `bbfem info`: one "key: value" line per statistic, then
/// the histogram, one line per bin.
void print_mesh_quality(const MeshQuality& q, std::ostream& out);

}  // namespace bbfem
