// Files of a sweep (dhosmc sweep): the grid from --grid arguments, the sweep's identity (hash),
// DIR/runs.csv (appended run by run, canonical order once complete), DIR/summary.json and the
// figures of each metric against each swept key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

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

/// Reads the scenario at every point (sets, then key=value of each axis), validated. Throws
/// InputError naming the --grid argument for unknown keys, wrong types or invalid values, and
/// for duplicate keys, no values, seeds < 1, and for a value that changes the controllers (names,
/// kinds) or plant.order: the columns of runs.csv. `output` receives the [output] table of the
/// file, `sources` every file read (in the order first read); a file whose bytes differ between
/// two reads is an InputError.
std::vector<SweepPoint> load_sweep_points(const SweepSpec& spec, OutputSpec* output = nullptr,
                                          std::vector<SweepSource>* sources = nullptr);

/// 16 hex digits identifying the sweep: the bytes of every file it reads (`sources`, as from
/// load_sweep_points), the sets, the grid, the seeds.
std::string sweep_hash(const SweepSpec& spec, const std::vector<SweepSource>& sources);

/// The CSV rows (one per controller, '\n'-terminated) of a finished run.
std::string sweep_rows(const SweepSpec& spec, const Scenario& scenario, const SweepRun& run);

/// DIR/runs.csv of one sweep, opened for appending. DIR itself is locked (flock) before anything
/// in it is read or written and stays locked while the object lives: a second sweep into DIR is
/// refused, whatever its arguments. Every file but runs.csv's appends is written to a .tmp file,
/// fsynced and renamed, so a kill at any point leaves a directory that a rerun resumes.
class SweepTable {
 public:
  /// Creates DIR, sweep.json, then runs.csv (header only), or checks that they belong to this
  /// sweep and reads which runs are done (all controllers' rows present); incomplete runs and a
  /// torn last line are dropped. Throws InputError naming --out if DIR holds a different sweep
  /// (naming the file that changed) or another sweep holds its lock; nothing is changed then.
  SweepTable(const std::filesystem::path& dir, const SweepSpec& spec, const Scenario& scenario,
             const std::vector<SweepSource>& sources);
  ~SweepTable();
  SweepTable(const SweepTable&) = delete;
  SweepTable& operator=(const SweepTable&) = delete;

  /// done()[run index] is true when the run's rows are in the table.
  const std::vector<bool>& done() const { return done_; }
  std::int64_t done_count() const { return done_count_; }
  /// Appends the rows of one run with a single write(2): a killed sweep leaves whole rows only.
  void append(std::int64_t run, const std::string& rows);
  /// Rewrites runs.csv in canonical order (run, then controller) via a rename; no appends after.
  void finish();
  const std::filesystem::path& path() const { return path_; }

 private:
  void open_table(const SweepSpec& spec, const Scenario& scenario,
                  const std::vector<SweepSource>& sources);
  std::filesystem::path dir_, path_;
  std::string header_;
  int fd_ = -1, lock_fd_ = -1;
  std::vector<bool> done_;
  std::int64_t done_count_ = 0;
  int controllers_;
  std::size_t table_limit_;  // the most runs.csv may hold when read back
};

/// A reference curve drawn on the figure of `metric` against `key` (e.g. Theorem 3's ISS
/// certificate for ultimate_bound against signals.w_scale, from the design engineer).
struct ReferenceCurve {
  std::string key, metric, title;
  std::vector<double> x, y;
};

/// Theorem 3's certified ultimate bound (design/certificate.hpp) as reference curves of the metric
/// ultimate_bound (max |x| over the second half; the certificate bounds limsup |x|, the same
/// Euclidean norm) against each swept noise scale, signals.w_scale or signals.delta_scale: one
/// curve "Theorem 3 certificate (<name>)" per delayed-hosmc controller whose design certify()
/// accepts (flags theorem3 and gains) with the controller's chi. The design: the controller's
/// `design` file (from the scenario or a --set, when its K and P are the controller's), else K, P
/// with ρ = decay_rate (certify's homogeneous default). Δ: the design's Delta if ≥ the measured
/// sup |d|, else the measured one. sup |w|, sup |δ|, sup |d| (Euclidean, at every time the
/// simulator evaluates them) are measured by replaying the signal generator of each point for its
/// first min(seeds, 8) run seeds, exactly as the runs draw them; a curve's value at a grid value
/// is the largest bound over the points with that value. One certify() per controller. Lines
/// explaining why a controller or key has no curve go to `notes`. Reads no runs and writes
/// nothing: runs.csv and summary.json do not depend on it.
std::vector<ReferenceCurve> certificate_curves(const SweepSpec& spec,
                                               const std::vector<SweepPoint>& points,
                                               std::vector<std::string>* notes = nullptr);

/// Crash-consistency tests: with DHOSMC_FAULT_AT=<boundary>[#n] set, the process kills itself
/// (SIGKILL) the n-th time (default 1) it reaches that write/rename boundary of the sweep's files;
/// with DHOSMC_FAULT_TRACE=<file>, every boundary reached is appended to that file, one a line.
/// Boundaries: "locked"; "<file>.tmp" (written, not renamed) and "<file>" (renamed) for
/// sweep.json, runs.csv, summary.json and the figures' files; "append" (after a run's rows) and
/// "append.torn" (half of them written). Inert unless set.
void sweep_fault_point(const char* boundary);

/// Writes DIR/summary.json from DIR/runs.csv: per point, its grid values and, per controller,
/// runs, diverged and min / median / max of every metric (null when undefined).
void write_sweep_summary(const std::filesystem::path& dir, const SweepSpec& spec,
                         const Scenario& scenario, const std::string& hash);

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
