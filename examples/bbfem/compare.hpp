// `bbfem compare`: a work-precision study. Every time integrator at several
// steps or tolerances against one cached, cross-checked reference; error
// against the wall time of the integration.
#pragma once

#include "scene_setup.hpp"

#include <string>
#include <vector>

namespace bbfem::cli {

/// The command-line options of `bbfem compare` beyond --out and --set.
struct CompareOptions {
  std::string cache_dir;             // --cache DIR; empty: reference_cache_dir's rule
  bool use_cache = true;             // --no-cache: neither read nor write the cache
  std::vector<std::string> methods;  // --methods a,b: restricts the scene's (or the default) methods
};

/// Runs the study on the problem's scene: a table and the fastest run per
/// target error on stdout, a progress line per run on stderr,
/// work_precision.csv, work_precision.svg and work_precision.md in out_dir.
/// Throws (before any output) on a bad option or compare key, and when the
/// reference fails or its two methods disagree.
void run_compare(const Problem& problem, const std::string& out_dir, const CompareOptions& options);

}  // namespace bbfem::cli
