// Scenario files (TOML) with command-line overrides, strictly validated. Every error is a
// dhosmc::InputError whose message names the offending key and the problem.
//
// Schema (all keys optional unless marked required):
//   [plant]       order (integer 1..20, required), x0 (array of `order` numbers, required)
//   [signals]     d (expression), delta, w (arrays of `order` expressions), let (array of
//                 "name = expr" strings), d_scale, delta_scale, w_scale (numbers); expressions are
//                 muparser strings in t with rand() and randn() (a number is taken as a constant)
//   [simulation]  step, duration (numbers > 0), method ("euler" | "rk4"), substeps (integer),
//                 seed (integer ≥ 0), divergence_limit (number > 0)
//   [output]      every (integer ≥ 1: write every k-th sample), figures (bool, default true),
//                 settle_radius (number > 0, default 0.1: the ball of the settling time),
//                 settle_dwell (seconds >= 0, default 10 % of the duration: the least stay in
//                 the ball after the settling time for the run to count as settled),
//                 hf_cutoff (number > 0 [Hz], default 10: the high-frequency share of u)
//   [[controller]] (one table per controller, at least one)
//                 kind (required) and the keys of that kind: the table
//                 controller_parameters() (dhosmc/control/controller_parameters.hpp), listed in
//                 examples/README.md ("Controller keys", generated from it); observer.<key> is
//                 <key> of the sub-table [controller.observer]. A design = "file.json" is
//                 relative to the scenario file; design = "inline" takes K and P from [design].
//   [design]      method = "homogeneous" with rho (> 0), or method = "lmi" with rho1, rho2, delta
//                 (> 0, rho1 > rho2·delta²), objective ("balanced" | "trace" | "gain" |
//                 "feasibility") and time_limit (CPU seconds, default 0.95): the design of
//                 `dhosmc design homogeneous|lmi` for plant.order, computed at load (once per
//                 process for each parameter set) and checked as a design file is. Every
//                 controller with design = "inline" uses it; a [design] no controller uses is an
//                 error. Its provenance ("[design] homogeneous rho=2") is the controller's
//                 design path and a source of the scenario (sweep.json "files").
// Integers are accepted where numbers are expected, not the reverse. Every number is checked where
// it is read (dhosmc/input.hpp): finite (inf only for v_max) and |x| <= 1e150, or the key's own
// range; every integer is checked against its range before it is narrowed. The scenario file and
// each design file must be regular files of at most 16 MiB.
//
// Overrides are "key=value" with a TOML value (strings quoted): "simulation.step=1e-3",
// 'signals.w=["0","0","0"]', 'simulation.method="rk4"'. A controller is addressed by its index
// in the file or by its name: "controller.0.chi=1.2" or "controller.delayed.chi=1.2" (an
// all-digit selector is always an index, which is why names may not be all digits).
// "design.rho=2" sets a key of [design] (creating the table); 'design={method="lmi", rho1=1,
// rho2=0.5, delta=1}' replaces the table (how the method is switched); "controller.X.design.rho=2"
// a key of X's own design table (design = {method = …}).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dhosmc/input.hpp"  // nearest_name
#include "dhosmc/sim/scenario.hpp"

namespace dhosmc {

/// The [output] table: what the simulate command writes.
struct OutputSpec {
  int every = 1;               ///< write every k-th sample to the CSV files
  bool figures = true;         ///< run gnuplot for the figures
  double settle_radius = 0.1;  ///< r of the settling time (MetricsOptions)
  /// Least stay in the ball after the settling time [s]; NaN: 10 % of simulation.duration.
  double settle_dwell = std::numeric_limits<double>::quiet_NaN();
  double hf_cutoff = 10.0;  ///< cutoff [Hz] of the high-frequency share of u
};

/// A scenario file as read: the scenario itself plus the output settings.
struct ScenarioFile {
  std::string path;
  Scenario scenario;
  OutputSpec output;
  /// Every file read, as (path, bytes): the scenario file (read_scenario_file only), then the
  /// design files, so that a sweep's identity covers exactly what was parsed.
  std::vector<std::pair<std::string, std::string>> sources;
};

/// The provenance (ControllerSpec::design.path) of a design from the [design] table starts so.
inline constexpr const char* kInlineDesignPrefix = "[design] ";
/// Whether the controller's K, P come from the scenario's [design] table (design = "inline").
bool uses_inline_design(const ControllerSpec& c);

/// How far read_scenario_file and read_scenario_text check the scenario they convert.
enum class ScenarioChecks {
  kAll,   ///< validate_scenario: every run object is built once and discarded
  kData,  ///< check_scenario only, for a caller that builds the run objects once to run them
          ///< (ScenarioRun throws the InputErrors validate_scenario would, in the same order)
};

/// Reads `path`, applies `overrides` in order, converts and validates everything
/// (validate_scenario, or check_scenario with ScenarioChecks::kData). Throws InputError.
ScenarioFile read_scenario_file(const std::string& path, const std::vector<std::string>& overrides,
                                ScenarioChecks checks = ScenarioChecks::kAll);

/// The same from TOML text; `path` names the source in messages and anchors relative design paths.
ScenarioFile read_scenario_text(const std::string& text, const std::string& path,
                                const std::vector<std::string>& overrides,
                                ScenarioChecks checks = ScenarioChecks::kAll);

/// The TOML text of the scenario file `path` with `overrides` applied (toml++'s formatting:
/// comments are dropped), each relative `design` file path made absolute, so that the text reads
/// the same from any folder (dhosmc tune's best.toml). Throws InputError as read_scenario_file.
std::string scenario_toml(const std::string& path, const std::vector<std::string>& overrides);

/// The number at `key` (as --set takes it) of the file `path` with `overrides` applied; nullopt
/// when the key is not in the file (its default applies) or is not a number.
std::optional<double> scenario_number(const std::string& path,
                                      const std::vector<std::string>& overrides,
                                      const std::string& key);

/// The [plant] table of a scenario file alone, read and checked as read_scenario_file does
/// (plant.order, plant.kind, A, b, …; plant.x0 not required), for `design --plant`: the rest of
/// the scenario is not read (its controllers may name the very design being made). Throws
/// InputError naming the key.
struct ScenarioPlant {
  int order = 0;
  PlantSpec plant;
};
ScenarioPlant read_scenario_plant(const std::string& path);

/// read_scenario_file(path, overrides).scenario.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace dhosmc
