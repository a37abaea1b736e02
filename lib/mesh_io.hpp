// Reading and writing tet meshes: the ASCII medit format (.mesh) of
// Frey's medit, libMeshb, Gmsh, TetGen and MMG.
//
// Every reading problem is reported as a std::runtime_error whose message is
// one line of the form "<source>:<line>: <what was expected / found>", where
// entry numbers (vertex 3, tetrahedron 12) are 1-based as in the file.
#pragma once

#include "tet_mesh.hpp"

#include <iosfwd>
#include <string>

namespace bbfem {

/// Reads a tet mesh, choosing the format by the extension of `path` (only
/// ".mesh" for now, in any letter case; any other extension throws
/// "<path>: unsupported mesh format '<ext>' (expected .mesh)"). The mesh is
/// validated (validate_mesh) before it is returned.
TetMesh read_mesh(const std::string& path);

/// Reads an ASCII medit mesh: "MeshVersionFormatted" first, then "Dimension 3",
/// "Vertices" before "Tetrahedra", an optional "End". Keywords are
/// case-insensitive, tokens are separated by any whitespace (CRLF included),
/// '#' comments run to the end of the line, and the other known sections
/// (Edges, Triangles, Corners, Normals, ...) are checked for numbers and
/// skipped. Vertex and element references are read and dropped. `source`
/// names the input in error messages. The result passes validate_mesh; its
/// failures are reported at the line of the offending tetrahedron.
TetMesh read_medit(std::istream& in, const std::string& source);

/// Writes the mesh as ASCII medit (MeshVersionFormatted 2, references 0,
/// 1-based indices, coordinates with 17 significant digits so that reading
/// the file back gives bit-identical vertices). Independent of the stream's
/// locale. Does not throw on stream failure: the caller checks `out`.
void write_medit(const TetMesh& mesh, std::ostream& out);

/// Writes the mesh in the format of the extension of `path` (".mesh"), first
/// to path + ".tmp" and then renaming it over `path`, so that no
/// half-written file is ever found under the final name. Throws
/// std::runtime_error naming `path` on failure, leaving no ".tmp" behind.
void write_mesh(const TetMesh& mesh, const std::string& path);

}  // namespace bbfem
