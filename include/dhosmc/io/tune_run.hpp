// dhosmc tune on a scenario file: the arguments (--vary, --minimize, --subject-to), the points
// (the scenario with the values applied, the tuned controller only), their evaluation over the
// seeds with run_sweep, the journal that a rerun resumes from, and the output files.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "dhosmc/analysis/tune.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {

/// The arguments of one tune.
struct TuneSpec {
  std::string scenario_path;
  std::vector<std::string> sets;        ///< --set, applied before the tuned values
  std::vector<TuneAxis> axes;           ///< --vary
  std::vector<std::string> minimize;    ///< metric names
  std::vector<std::string> subject_to;  ///< as given, e.g. "ultimate_bound<=0.05"
  int seeds = 1;
  int evaluations = 200;
  int global = 0;          ///< --global: points of the Halton stage; 0: half the budget
  std::string controller;  ///< --controller; empty: the one the varied keys touch
  TuneAggregate aggregate = TuneAggregate::kMean;
  int threads = 1;
};

/// Parses "key=lo:hi" or "key=lo:hi:log". Throws InputError naming the --vary argument on a
/// missing '=', an empty key, a bound that is not a finite number, lo ≥ hi, lo ≤ 0 on a log axis.
TuneAxis parse_vary(const std::string& arg);

/// Parses "METRIC<=VALUE" or "METRIC>=VALUE" against `metrics` (metric_names). Throws InputError
/// naming the --subject-to argument.
TuneConstraint parse_subject_to(const std::string& arg, const std::vector<std::string>& metrics);

/// The shortest text that reads back as exactly `v` (std::to_chars), a TOML number.
std::string exact_number(double v);

/// A tune ready to run: the scenario, the tuned controller, the problem, the evaluator.
class TuneSession {
 public:
  /// Validates everything before anything is run or written: the scenario with each axis at lo,
  /// at hi and at its midpoint (an error names the --vary argument), the metrics, the controller.
  explicit TuneSession(const TuneSpec& spec);

  const TuneSpec& spec() const { return spec_; }
  const TuneProblem& problem() const { return problem_; }
  const std::vector<std::string>& metric_names() const { return names_; }
  const ScenarioFile& base() const { return base_; }
  int controller() const { return controller_; }  ///< index in the scenario's controllers
  /// The axes' values in the scenario (after --set); NaN where the key is not set in the file
  /// (a default), or is not a number.
  const std::vector<double>& original() const { return original_; }
  /// 16 hex digits over what the evaluations depend on: the files' bytes, --set, the --vary keys,
  /// --seeds, the controller. (Not the ranges or the objectives: a journal of one tune serves
  /// another of the same points.)
  const std::string& hash() const { return hash_; }
  std::vector<std::uint64_t> seeds() const;

  /// The --set list of the point x: spec().sets then key=exact_number(x) per axis.
  std::vector<std::string> point_sets(const std::vector<double>& x) const;
  /// The scenario at x with the tuned controller only.
  SweepPoint point(const std::vector<double>& x) const;

  /// The points of a batch (point(x) for each x).
  std::vector<SweepPoint> points(const std::vector<std::vector<double>>& xs) const;

  /// The metric vector of one seed as a tune keeps it: metric_values of the tuned controller, all
  /// NaN when it diverged, then the `diverged` flag (1 or 0).
  static std::vector<double> seed_metrics(const SweepRun& run);

  /// Runs the tasks t = point·seeds + seed index of `points` (points(xs)) on spec().threads
  /// threads; on_seed(t, seed_metrics) and idle on this thread, as run_sweep calls on_run and
  /// idle. Tasks not started are skipped once `stop` is set. Throws as run_sweep does.
  void run_seeds(
      const std::vector<SweepPoint>& points, const std::vector<std::int64_t>& tasks,
      const std::atomic<bool>& stop,
      const std::function<void(std::int64_t, std::vector<double>&&)>& on_seed,
      const std::function<void()>& idle = [] {}, double idle_seconds = 0.1) const;

  /// Per-seed metric vectors (seeds × metric_names) of a batch of points, in seed order; runs
  /// the seeds of all points of the batch on spec().threads threads. Throws TuneInterrupted once
  /// `stop` is set (the finished points were reported to `on_point` first).
  using PointRuns = std::vector<std::vector<double>>;
  std::vector<PointRuns> run_points(
      const std::vector<std::vector<double>>& xs, const std::atomic<bool>& stop,
      const std::function<void(std::size_t, const PointRuns&)>& on_point = {}) const;

 private:
  TuneSpec spec_;
  TuneProblem problem_;
  std::vector<std::string> names_;
  ScenarioFile base_;
  int controller_ = 0;
  std::vector<double> original_;
  std::string hash_;
};

/// Thrown when a tune is stopped (SIGINT, SIGTERM) between evaluations.
struct TuneInterrupted : std::runtime_error {
  TuneInterrupted() : std::runtime_error("tune interrupted") {}
};

/// DIR/journal.csv: every evaluated point with its per-seed metrics, appended point by point
/// (one write(2) each, synced), so that a rerun of the same tune reuses them. DIR is locked
/// (flock) while the object lives.
class TuneJournal {
 public:
  /// Creates DIR and the journal, or reads it (a torn last line is dropped). Throws InputError
  /// naming --out if DIR is locked by another tune or the journal belongs to another one.
  TuneJournal(const std::filesystem::path& dir, const TuneSession& session);
  ~TuneJournal();
  TuneJournal(const TuneJournal&) = delete;
  TuneJournal& operator=(const TuneJournal&) = delete;

  /// The runs of x if journaled.
  const TuneSession::PointRuns* find(const std::vector<double>& x) const;
  void append(const std::vector<double>& x, const TuneSession::PointRuns& runs);
  std::size_t size() const { return entries_.size(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path dir_, path_;
  int fd_ = -1, lock_fd_ = -1;
  std::size_t metrics_ = 0;
  int seeds_ = 0, axes_ = 0;
  std::map<std::vector<double>, TuneSession::PointRuns> entries_;  // by the exact values
};

/// What the tune found, for the output files.
struct TuneReport {
  TuneResult result;
  std::vector<int> front;
  std::vector<TuneSession::PointRuns> runs;  ///< per evaluation, per seed
  std::size_t reused = 0;                    ///< evaluations taken from the journal
};

/// What runs the seeds of the points a batch does not find in the journal: the contract of
/// TuneSession::run_points (its default), e.g. spread over MPI ranks by `dhosmc tune`.
using TuneBatchRunner = std::function<std::vector<TuneSession::PointRuns>(
    const std::vector<std::vector<double>>& xs, const std::atomic<bool>& stop,
    const std::function<void(std::size_t, const TuneSession::PointRuns&)>& on_point)>;

/// Runs the tune: run_tune with an evaluator that takes each point from `journal` if it is there
/// (counted in `reused`), else runs its seeds (with `runner`, default session.run_points) and
/// appends it (journal may be null: nothing kept), and aggregates the seeds in seed order.
/// `progress` gets the evaluations done after each batch. Throws TuneInterrupted once `stop` is
/// set, SweepInputError for a signal refused mid-run.
TuneReport run_tune_session(const TuneSession& session, TuneJournal* journal,
                            const std::atomic<bool>& stop,
                            const std::function<void(std::size_t)>& progress = {},
                            const TuneBatchRunner& runner = {});

/// Writes evaluations.csv, tune.json and, when a feasible point exists, pareto.csv, best.toml
/// (checked first: read back, its seeds rerun, the metrics equal bit for bit) and pareto.png
/// (when `figures`), each atomically. When none is feasible, best.toml, pareto.csv and
/// pareto.png of an earlier tune in DIR are removed. Throws NumericalError if best.toml does not
/// reproduce the metrics.
void write_tune_outputs(const std::filesystem::path& dir, const TuneSession& session,
                        const TuneReport& report, bool figures, const std::atomic<bool>& stop);

}  // namespace dhosmc
