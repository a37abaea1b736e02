// `bbfem mesh` (a tet mesh of the volume inside a surface, by CGAL Mesh_3)
// and `bbfem info` (counts and quality of a mesh, or the checks of a
// surface). Both throw std::runtime_error with one line naming the file or
// the option on bad input; they return the exit status otherwise.
#pragma once

#include <string>
#include <vector>

namespace bbfem::cli {

/// Usage lines of both commands, for the program's help text.
extern const char* const kMeshUsage;

/// bbfem mesh SURFACE --out MESH [options]; args exclude the word "mesh".
int mesh_command(const std::vector<std::string>& args);

/// bbfem info MESH|SURFACE [--bins N]; args exclude the word "info".
int info_command(const std::vector<std::string>& args);

}  // namespace bbfem::cli
