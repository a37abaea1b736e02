// `integrator.method = "static"`: linear equilibrium K u = f.
#pragma once

#include "scene_setup.hpp"

#include <string>

namespace bbfem::cli {

/// Solves, writes the output folder, prints a summary line on stdout.
void run_static(const Problem& problem, const std::string& out_dir);

}  // namespace bbfem::cli
