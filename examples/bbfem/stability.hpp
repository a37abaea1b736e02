// `bbfem stability`: the shipped suite of stiff and extreme scenes, each run
// with every integrator in a child process (the bbfem program itself, with a
// wall-clock timeout), classified PASS / CLEAN-FAIL / BAD; writes
// stability.csv and stability.md (definitions and bounds in stability.cpp
// and in the README's "Stiff and extreme cases").
#pragma once

#include <string>
#include <vector>

namespace bbfem::cli {

/// args: the options after `stability` (--out DIR, --cases a,b, --methods
/// x,y, --timeout S, --suite DIR). Returns the exit status: 1 when any
/// outcome is BAD, 0 otherwise.
int stability_command(const std::vector<std::string>& args);

}  // namespace bbfem::cli
