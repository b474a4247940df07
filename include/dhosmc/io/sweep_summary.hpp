// DIR/summary.json of a finished sweep: the spread of every metric per point and controller.
#pragma once

#include <filesystem>
#include <string>

#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {

/// Writes DIR/summary.json from DIR/runs.csv: per point, its grid values and, per controller,
/// runs, diverged and min / median / max of every metric (null when undefined).
void write_sweep_summary(const std::filesystem::path& dir, const SweepSpec& spec,
                         const Scenario& scenario, const std::string& hash);

}  // namespace dhosmc
