// Time-dependent scenes: the loop over output times shared by every
// integrator, with progress on stderr and the output folder.
#pragma once

#include "scene_setup.hpp"

#include <string>
#include <vector>

namespace bbfem::cli {

/// Runs integrator.method (any time integrator) from t = 0 to time.end, writing
/// at every time.output_every.
void run_dynamic(const Problem& problem, const std::string& out_dir);

}  // namespace bbfem::cli
