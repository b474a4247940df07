// DIR/runs.csv of a sweep: appended run by run, resumed after a kill, rewritten in canonical order
// once complete; and the crash-consistent writing every file of a sweep goes through.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {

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

/// A row of runs.csv as read back.
struct SweepRow {
  std::int64_t run = 0;
  std::string controller;
  bool diverged = false;
  std::vector<double> metrics;  ///< in the order of metric_names
  std::string line;             ///< the row as written
};

/// The rows of DIR/runs.csv in file order (a torn last line or a malformed row is dropped; none
/// when its header is not this sweep's).
std::vector<SweepRow> read_sweep_rows(const std::filesystem::path& dir, const SweepSpec& spec,
                                      const Scenario& scenario);

/// Crash-consistency tests: with DHOSMC_FAULT_AT=<boundary>[#n] set, the process kills itself
/// (SIGKILL) the n-th time (default 1) it reaches that write/rename boundary of the sweep's files;
/// with DHOSMC_FAULT_TRACE=<file>, every boundary reached is appended to that file, one a line.
/// Boundaries: "locked"; "<file>.tmp" (written, not renamed) and "<file>" (renamed) for
/// sweep.json, runs.csv, summary.json and the figures' files; "append" (after a run's rows) and
/// "append.torn" (half of them written). Inert unless set.
void sweep_fault_point(const char* boundary);

/// Writes `text` to `path`.tmp, fsyncs it and renames it over `path` (boundaries "<file>.tmp" and
/// "<file>"): `path` is either the old or the new file, never a part. Throws IoError.
void write_sweep_file(const std::filesystem::path& path, const std::string& text);

}  // namespace dhosmc
