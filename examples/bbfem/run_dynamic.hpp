// Time-dependent scenes: the loop over output times shared by every
// integrator, with progress on stderr and the output folder.
#pragma once

#include "run_control.hpp"
#include "scene_setup.hpp"

#include <string>
#include <vector>

namespace bbfem::cli {

/// Runs integrator.method (any time integrator) from t = 0 to time.end, writing
/// at every time.output_every, with checkpoints and resume as `control`
/// asks (run_control.hpp). Returns the exit status: 0 when the run reached
/// time.end, kInterruptedStatus when a signal stopped it (after its
/// checkpoint); throws when it failed (stats.json then says why).
int run_dynamic(const Problem& problem, const std::string& out_dir, const RunControl& control = {});

}  // namespace bbfem::cli
