// `bbfem modes`: the lowest natural frequencies and mode shapes of a
// scene's clamped model linearised at rest (lib/fem/modal_analysis.hpp).
//
//   bbfem modes SCENE.json [--count k] [--out DIR] [--set key.path=value ...]
//
// Writes to DIR (default out/): modes.csv (`mode,frequency_hz`, modes
// numbered from 1), one mode_NNN.vtu per mode (displacement = the mode
// shape scaled for viewing, see kModeShapeScale), modes.pvd (the modes as
// the "time steps" 1, 2, ... of one ParaView collection) and stats.json.
// Everything is computed before the first file is written, and every file
// is written under a temporary name and renamed.
#pragma once

#include <string>
#include <vector>

namespace bbfem::cli {

/// The largest displacement of a written mode shape at a mesh node
/// (vertex or edge midpoint), as a fraction of the diagonal of the rest
/// mesh's bounding box. Mass-normalized shapes have units of m / sqrt(kg)
/// and no meaningful size; this one makes every mode visible in ParaView.
constexpr double kModeShapeScale = 0.1;

/// Runs the command on its arguments (after `modes`); returns the exit
/// status. Throws std::exception with one line naming the option, the
/// scene key or the file on bad input.
int modes_command(const std::vector<std::string>& args);

}  // namespace bbfem::cli
