// VegaFEM's .veg volumetric mesh files: vertices, tetrahedra, materials,
// element sets and the regions that give each set a material.
//
// The format, as VegaFEM's volumetric-mesh library reads it (one entry per
// line; '#' starts a comment; keywords start with '*', in any case; fields
// are separated by spaces, tabs or commas):
//
//   *VERTICES
//   <count> [3 [0 [0]]]             count line (dimension 3; the rest ignored)
//   1 x y z                         one line per vertex, numbered from 1
//   *ELEMENTS
//   TET                             the element type (only TET is read)
//   <count> [4 [0]]                 count line (4 vertices per element)
//   1 v1 v2 v3 v4                   one line per element, vertices from 1
//   *MATERIAL <name>
//   ENU, <density>, <E>, <nu>       the one parameter line
//   *SET <name>
//   1, 2, 3,                        element numbers (from 1), any number of
//   4, 5                            lines, a trailing comma allowed
//   *REGION
//   <set>, <material>               one line per region
//   *INCLUDE <path>                 another .veg file's entries, read here
//
// The set `allElements` (every element) is predefined, as in VegaFEM. Each
// section ends at the next keyword line or at the end of its file (a section
// does not continue into or out of an included file); *VERTICES comes before
// *ELEMENTS, and *ELEMENTS before any *SET. Included paths are relative to
// the including file's folder.
//
// VegaFEM computes element volumes without sign, so its files may list a
// tet's corners in either orientation: negatively oriented tets are
// reoriented (corners 3 and 4 swapped) with one warning; flat, repeated or
// out-of-range tets are errors, as for the other readers.
//
// Every problem throws InputError "<file>:<line>: <what>" naming the file
// (the included one where it lies) and line: malformed or short counts,
// numbers out of sequence or range, an unknown section, an element type other
// than TET (cubic / hex meshes), a material type other than ENU or out of
// range parameters, a duplicate name, a region naming a set or material
// that no section defines.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace bbfem {

/// An isotropic material of the file ("ENU": density, Young's modulus, Poisson ratio).
struct VegMaterial {
  std::string name;
  double density = 0;
  double young = 0;
  double poisson = 0;
};

/// A named element set: 0-based indices into TetMesh::tets, ascending, each once.
struct VegElementSet {
  std::string name;
  std::vector<int> elements;
};

/// A region: the set's elements get the material.
struct VegRegion {
  std::string set;
  std::string material;
};

struct VegFile {
  TetMesh mesh;
  std::vector<VegMaterial> materials;  // in file order
  std::vector<VegElementSet> sets;     // `allElements` first, then in file order
  std::vector<VegRegion> regions;      // in file order; both names resolve

  /// The set or material of that name, or nullptr.
  const VegElementSet* find_set(const std::string& name) const;
  const VegMaterial* find_material(const std::string& name) const;
};

/// Reads a .veg text named `source` in messages; *INCLUDE paths resolve
/// against `include_dir` (the working directory when empty). Warnings
/// ("<file>:<line>: warning: ...") are appended to `*warnings` when given.
VegFile read_veg(std::istream& in, const std::string& source, const std::string& include_dir = "",
                 std::vector<std::string>* warnings = nullptr);

/// Reads the .veg file at `path` (includes relative to its folder); warnings
/// go to `*warnings` when given, else to stderr.
VegFile read_veg(const std::string& path, std::vector<std::string>* warnings = nullptr);

}  // namespace bbfem
