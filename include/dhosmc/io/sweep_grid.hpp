// The grid of a sweep (dhosmc sweep): its axes from --grid arguments, the points (the scenario
// read with each combination of values) and the sweep's identity (hash).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dhosmc/analysis/certificate_curves.hpp"
#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {

/// One --grid argument: a scenario key (as in --set) and its values (TOML text each).
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

inline constexpr std::int64_t kMaxSweepPoints = 100000;   ///< grid points of one sweep
inline constexpr std::int64_t kMaxSweepRuns = 100000000;  ///< points × seeds of one sweep

struct SweepSpec {
  std::string scenario_path;
  std::vector<std::string> sets;  ///< --set overrides applied at every point, before the grid
  std::vector<GridAxis> axes;     ///< the cartesian product, the last axis fastest
  int seeds = 1;
};

/// A file a sweep reads (the scenario, design files) and the FNV-1a hash of its bytes.
struct SweepSource {
  std::string path, hash;
};

/// Parses "key=v1,v2,…" (commas inside [...], {...} or quotes do not split). Throws InputError
/// naming the argument on a missing '=', an empty key, an empty value or a control character
/// (a line break would split the rows of runs.csv).
GridAxis parse_grid(const std::string& arg);

std::int64_t point_count(const SweepSpec& spec);
/// Index of each axis' value at `point`.
std::vector<int> point_coordinates(const SweepSpec& spec, std::int64_t point);

/// 16 hex digits: the 64-bit FNV-1a hash of `text` (sweep and tune hashes, source checks).
std::string fnv1a(const std::string& text);

/// Whether `a` and `b` have the same plant.order and the same controllers (names, kinds, in
/// order): the columns of runs.csv and of a tune's journal, which every point shares.
bool same_columns(const Scenario& a, const Scenario& b);

/// Reads the scenario at every point (sets, then key=value of each axis), validated. Throws
/// InputError naming the --grid argument for unknown keys, wrong types or invalid values, and
/// for duplicate keys, no values, seeds < 1, and for a value that changes the controllers (names,
/// kinds) or plant.order: the columns of runs.csv. `output` receives the [output] table of the
/// file, `sources` every file read (in the order first read); a file whose bytes differ between
/// two reads is an InputError.
std::vector<SweepPoint> load_sweep_points(const SweepSpec& spec, OutputSpec* output = nullptr,
                                          std::vector<SweepSource>* sources = nullptr);

/// One flag per controller of `base`: 1 when no axis can change its inputs, i.e. every axis is
/// a controller.<sel>.key of other controllers, or a design.key ([design]) and the controller does
/// not use the inline design (run_sweep then runs it once per seed). Empty when
/// some axis is not a controller key (then every controller may change) or there is no axis.
std::vector<char> shared_controllers(const SweepSpec& spec, const Scenario& base);

/// 16 hex digits identifying the sweep: the bytes of every file it reads (`sources`, as from
/// load_sweep_points), the sets, the grid, the seeds.
std::string sweep_hash(const SweepSpec& spec, const std::vector<SweepSource>& sources);

/// The axes as certificate_curves takes them: the grid values as numbers (none when one of them
/// is not a number) and each point's value.
std::vector<CurveAxis> curve_axes(const SweepSpec& spec);

}  // namespace dhosmc
