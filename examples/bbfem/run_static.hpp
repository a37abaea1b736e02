// `integrator.method = "static"`: linear equilibrium K u = f for a linear
// material; for a corotational one, f(u) = f_ext by load stepping with
// Newton in every increment (lib/fem/static_solver.hpp).
#pragma once

#include "scene_setup.hpp"

#include <string>

namespace bbfem::cli {

/// Solves, writes the output folder, prints a summary line on stdout. A
/// nonlinear solve that stops short of the full load writes the
/// equilibrium it reached, stats.json with "completed": false, and throws
/// naming the load factor reached.
void run_static(const Problem& problem, const std::string& out_dir);

}  // namespace bbfem::cli
