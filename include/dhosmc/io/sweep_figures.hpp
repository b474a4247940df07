// DIR/figures of a finished sweep: each metric against each swept key (gnuplot data and script).
#pragma once

#include <filesystem>
#include <vector>

#include "dhosmc/analysis/certificate_curves.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {

/// Writes DIR/figures/sweep.gp (relative paths only: a copied folder redraws where it is) and runs
/// gnuplot on it, in PNG, SVG and PDF, labelled in words and symbols ("noise scale", "step h
/// [s]", "χ of delayed"; metrics as "ultimate bound: max |x(t)|, t ≥ T/2"). One or three and
/// more swept keys: <metric>_vs_<key> per key and metric, per controller the median (line) and
/// the min–max band over the runs at each value of the key (pooled over the other keys), log
/// axes where the values span a decade or more (max ≥ 10 min > 0), the reference curves
/// included (non-finite or, on log axes, non-positive reference values are left out). Two keys:
/// <metric>_vs_<key1>_and_<key2>__<controller>, a heat map of the median per metric and
/// controller (colour range shared by the controllers, log when it spans a decade; cells with no
/// defined median grey, "n/a"); reference curves do not apply. Metrics with no finite value
/// get no figure. Throws std::runtime_error if gnuplot fails (with its stderr).
void write_sweep_figures(const std::filesystem::path& dir, const SweepSpec& spec,
                         const Scenario& scenario,
                         const std::vector<ReferenceCurve>& references = {});

}  // namespace dhosmc
