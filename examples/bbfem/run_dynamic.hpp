// Time-dependent scenes: the loop over output times shared by every
// integrator, with progress on stderr and the output folder.
#pragma once

#include <bbfem/fem/mechanical_system.hpp>
#include "scene_setup.hpp"

#include <string>
#include <vector>

namespace bbfem::cli {

/// The material, damping and tangent choices of the scene.
MechanicalOptions mechanical_options(const Scene& scene);

/// Output times after t = 0: every output_every up to end (end included).
std::vector<double> output_times(const TimeSpec& time);

/// Runs integrator.method (implicit-euler) from t = 0 to time.end, writing
/// at every time.output_every.
void run_dynamic(const Problem& problem, const std::string& out_dir);

}  // namespace bbfem::cli
