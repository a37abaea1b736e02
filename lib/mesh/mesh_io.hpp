// Reading and writing tet meshes:
//   - ASCII medit (.mesh) of Frey's medit, libMeshb, Gmsh, TetGen and MMG
//     (read and write);
//   - Gmsh .msh, ASCII versions 2.2 and 4.1 (read);
//   - TetGen .node + .ele (read);
//   - VTK XML unstructured grid .vtu with ASCII data arrays (read and write);
//   - VegaFEM .veg (read; with its materials and element sets: veg_file.hpp).
//
// Every reading problem is reported as a std::runtime_error whose message is
// one line of the form "<source>:<line>: <what was expected / found>", where
// entries are numbered as in the file (1-based medit entries, gmsh tags,
// TetGen numbers, 0-based VTK indices). Every reader returns a mesh that
// passes validate_mesh; its refusals are reported at the line of the
// offending tetrahedron.
//
// Readers of formats that can hold more than a tet mesh report what they
// dropped as warnings, each one line "<source>:<line>: warning: <what>":
// they are appended to `*warnings` when it is given, and otherwise discarded
// by the stream readers and printed to stderr by read_mesh and read_tetgen.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace bbfem {

/// Reads a tet mesh, choosing the format by the extension of `path`, in any
/// letter case: ".mesh" (medit), ".msh" (gmsh), ".node" or ".ele" (TetGen:
/// both files are read, see read_tetgen), ".vtu" (VTK), ".veg" (VegaFEM:
/// the mesh of read_veg, its materials and sets dropped). Any other extension
/// throws "<path>: unsupported mesh format '<ext>' (expected .mesh, .msh,
/// .node, .ele, .vtu or .veg)". Warnings go to `*warnings` when given, else to
/// stderr.
TetMesh read_mesh(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// read_mesh for looking at a mesh rather than simulating it (`bbfem info`):
/// the file must parse and its indices be in range, but inverted, flat and
/// duplicate tets are accepted so that they can be counted.
TetMesh read_mesh_for_inspection(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Reads an ASCII medit mesh: "MeshVersionFormatted" first, then "Dimension 3",
/// "Vertices" before "Tetrahedra", an optional "End". Keywords are
/// case-insensitive, tokens are separated by any whitespace (CRLF included),
/// '#' comments run to the end of the line, and the other known sections
/// (Edges, Triangles, Corners, Normals, ...) are checked for numbers and
/// skipped. Vertex and element references are read and dropped. `source`
/// names the input in error messages. Vertices that no tet uses are kept.
TetMesh read_medit(std::istream& in, const std::string& source);

/// Reads an ASCII Gmsh mesh, format 2.2 (also 2.0 and 2.1) or 4.1, as
/// `$MeshFormat` announces. 4-node tetrahedra (element type 4) are read;
/// 10-node ones (type 11) as their 4 corners, with a warning; points, lines,
/// triangles and quadrangles (of any order) are skipped; other 3-D elements
/// (hexahedra, prisms, pyramids, higher-order tets) are an error, as is an
/// unknown element type. Node tags may be sparse and in any order: vertices
/// are the nodes in the file's order, all of them (used or not, as in
/// read_medit) except the mid-edge nodes of 10-node tets that are no tet's
/// corner. 4.1
/// node and element entity blocks, $Entities and $PhysicalNames are checked
/// and their contents dropped; sections gmsh may add ($Periodic, $NodeData,
/// $Comments, ...) are skipped up to their $End line, which must be there.
/// Binary files (file-type 1) are rejected with a message saying so.
TetMesh read_gmsh(std::istream& in, const std::string& source,
                  std::vector<std::string>* warnings = nullptr);

/// Reads a TetGen mesh from the .node and .ele contents, named `node_source`
/// and `ele_source` in messages. .node: "<points> [3 [<attributes> [<0|1
/// boundary markers>]]]", then one line per point "<number> x y z
/// [attributes] [marker]"; .ele: "<tets> [<4|10 nodes> [<attributes>]]",
/// then one line per tet "<number> <nodes> [attributes]". Points are numbered
/// consecutively from 0 or 1, as the first point says; the .ele uses the same
/// base. '#' starts a comment; every entry is on one line, with no extra
/// fields. 10-node tets are read as their 4 corners, with a warning, and
/// their mid-edge points that are no tet's corner are dropped; all other
/// points are kept, used or not. Corner order is kept as is
/// (TetGen's tets have the 4th corner on the positive side of 1-2-3).
TetMesh read_tetgen(std::istream& node, std::istream& ele, const std::string& node_source,
                    const std::string& ele_source, std::vector<std::string>* warnings = nullptr);

/// Reads "<base>.node" and "<base>.ele", where `path` is either file (in any
/// letter case; the other gets the same case) or the base name itself (as in
/// "box.1" for TetGen's box.1.node and box.1.ele). Warnings go to
/// `*warnings` when given, else to stderr.
TetMesh read_tetgen(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Reads a VTK XML UnstructuredGrid (.vtu) with one `<Piece>` and ASCII data:
/// the `<Points>` DataArray (Float32 or Float64, NumberOfComponents="3") and
/// the connectivity, offsets and types DataArrays of `<Cells>` (any integer
/// type). Cells of type 10 (tetra) are read; type 24 (quadratic tetra) as
/// its 4 corners, with a warning; 0-, 1- and 2-D cells are skipped, with a
/// warning; any other 3-D cell is an error (mixed meshes are not supported).
/// All points are kept, used or not, but for the mid-edge points of
/// quadratic tets that are no tet's corner. Point and cell data,
/// comments, processing instructions and unknown elements are skipped; an
/// `<AppendedData>` element ends the scan. Binary (base64, compressed or not)
/// and appended data arrays among those read, CDATA and DOCTYPE are rejected
/// with a message saying so. The XML is checked for well-formedness by a small scanner of
/// its own (tags, attributes, the five predefined and numeric entities).
TetMesh read_vtu_mesh(std::istream& in, const std::string& source,
                      std::vector<std::string>* warnings = nullptr);

/// Writes the mesh as ASCII medit (MeshVersionFormatted 2, references 0,
/// 1-based indices, coordinates with 17 significant digits so that reading
/// the file back gives bit-identical vertices). Independent of the stream's
/// locale. Does not throw on stream failure: the caller checks `out`.
void write_medit(const TetMesh& mesh, std::ostream& out);

/// Writes the mesh as a VTK XML unstructured grid: Float64 points with 17
/// significant digits, Int64 connectivity and offsets, cells of type 10
/// (VTK_TETRA), ASCII throughout. Locale-independent; does not throw on
/// stream failure: the caller checks `out`.
void write_vtu_mesh(const TetMesh& mesh, std::ostream& out);

/// write_vtu_mesh to `path` through an AtomicFile (see write_mesh).
void write_vtu_mesh(const TetMesh& mesh, const std::string& path);

/// Writes the mesh in the format of the extension of `path` (".mesh" or
/// ".vtu", any letter case), first to a temporary next to it and then
/// renaming it over `path`, so that no half-written file is ever found under
/// the final name. Throws std::runtime_error naming `path` on failure,
/// leaving no temporary behind.
void write_mesh(const TetMesh& mesh, const std::string& path);

}  // namespace bbfem
