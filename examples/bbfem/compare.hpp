// `bbfem compare`: error against run time for implicit Euler at several
// steps and IDA and ARKODE at several tolerances, against a tight reference.
#pragma once

#include "scene_setup.hpp"

#include <string>

namespace bbfem::cli {

/// Runs the study on the problem's scene, prints a table, writes
/// work_precision.csv and work_precision.svg into out_dir.
void run_compare(const Problem& problem, const std::string& out_dir);

}  // namespace bbfem::cli
