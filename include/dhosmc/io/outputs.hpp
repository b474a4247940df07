// Output files of a simulation: one CSV per controller (streamed), metrics.json, and the figures
// of Section 6 drawn by gnuplot (Figs 1–2: states and control per controller; Fig 3: all controls
// with −d(t)).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {

/// Streams `<dir>/<name>.csv` per controller with the header t,x1..xn,y1..yn,u,d,V,Psi (then
/// xhat1..xhatn for a controller with an observer, and xref1..xrefn, x_ref in the plant's
/// coordinates, for a scenario with a [reference]; values printed as %.17g, round-trip exact;
/// NaN where undefined): every `every`-th sample it receives, per loop from the first. Buffers are
/// allocated once; on_sample allocates nothing. It writes what it is given: `dhosmc simulate`
/// puts it behind a MetricsSink (ScenarioRun::run), which drops the sample at which a loop
/// diverges.
class OutputWriter final : public Observer {
 public:
  /// Creates the CSV files; throws IoError naming the file if one cannot be created. Every
  /// write is checked: on_sample throws IoError (no space, an I/O error) as soon as one fails.
  OutputWriter(const std::filesystem::path& dir, const Scenario& scenario, int every = 1);
  ~OutputWriter() override;
  OutputWriter(const OutputWriter&) = delete;
  OutputWriter& operator=(const OutputWriter&) = delete;

  void on_sample(int loop, const Sample& s) override;
  /// Flushes, syncs (fsync) and closes the CSV files; throws IoError on a failure.
  void close();
  std::filesystem::path csv_path(int loop) const;

 private:
  struct Stream {
    int fd = -1;
    std::vector<char> buffer;  // written out when full (one write(2) a MiB)
    std::size_t used = 0;
    std::filesystem::path path;
    bool estimates = false;  // output feedback: xhat1..xhatn appended
  };
  int n_;
  int every_;
  bool reference_;  // tracking: xref1..xrefn appended
  std::vector<Stream> streams_;
  std::vector<std::int64_t> count_;
  std::vector<char> row_;
  void put_row(Stream& st, const char* data, std::size_t size);
  void flush(Stream& st);
};

/// For a linear plant: how the signals split in chain coordinates z = T x, as sup over a loop's
/// samples (Sample::beta_d, Sample::delta_chain; the true d and δ at each sample time and the
/// loop's state): T (b d + δ) = e_n (β d + (T δ)_n) + (δ_z, 0). d enters through b, so all of
/// it is matched (β d); of δ, (T δ)_n is matched (it acts as d does) and δ_z = ((T δ)_1, …,
/// (T δ)_{n−1}) is the mismatched δ of Theorem 3 (whose δ_n = 0 holds by construction).
struct SignalSplit {
  double beta_d = 0.0;             ///< sup |β d|
  double matched_delta = 0.0;      ///< sup |(T δ)_n|
  std::vector<double> mismatched;  ///< sup |(T δ)_i|, i = 1 … n−1
  std::int64_t samples = 0;
};

/// Accumulates SignalSplit per loop from the samples that carry it (a linear plant) and hands
/// every sample on to `next`. on_sample allocates nothing.
class SignalSplitSink final : public Observer {
 public:
  SignalSplitSink(const Scenario& scenario, Observer* next = nullptr);
  void on_sample(int loop, const Sample& s) override;
  const std::vector<SignalSplit>& splits() const { return splits_; }

 private:
  std::vector<SignalSplit> splits_;
  Observer* next_;
};

/// The lines `simulate` prints under its table for a linear plant: per controller the sup of
/// the matched parts and of each mismatched component. "" when no split was recorded.
std::string signal_split_text(const Scenario& scenario, const std::vector<SignalSplit>& splits);

/// MetricsOptions of a scenario file: [output] settle_radius, hf_cutoff and the step h.
MetricsOptions metrics_options(const ScenarioFile& file);

/// Bytes of the CSV files of a run at most (each value at most 24 characters and a separator):
/// rows (samples / every + 1) × columns × 25 per controller.
std::uint64_t projected_csv_bytes(const Scenario& scenario, int every);

/// Writes `<dir>/metrics.json` (synced; IoError on a failure): seed, step, duration and, per
/// controller (by name), kind, final_norm, max_abs_u, chattering, rms_u_plus_d, ultimate,
/// ultimate_bound, settle_time, u_l1, u_l2, u_linf, hf_share, exp_rate, exp_r2, hyperexp_rate,
/// hyperexp_r2 (null where undefined or infinite), samples, diverged and, for a diverged loop,
/// diverged_at and reason. The kind is kind_name ("lqr" for a law resolved from it). With a
/// [reference] a top-level "of" says that the state metrics are of the tracking error
/// (kTrackingErrorText); `splits` (a linear plant) adds "signal_split" per controller.
void write_metrics_json(const std::filesystem::path& file, const Scenario& scenario,
                        const std::vector<RunMetrics>& metrics,
                        const std::vector<LoopStatus>& status,
                        const std::vector<SignalSplit>* splits = nullptr);

/// What the state metrics are of with a [reference] (metrics.json's "of", the table's header).
inline constexpr const char* kTrackingErrorText =
    "tracking error e = x − x_ref (plant coordinates)";

/// A short table of the metrics, one line per controller; with a [reference] a first line says
/// the state metrics are of the tracking error and the column is |e(T)|.
std::string metrics_table(const Scenario& scenario, const std::vector<RunMetrics>& metrics,
                          const std::vector<LoopStatus>& status);

/// Full path of `program` found on PATH, or "" if it is not there.
std::string find_program(const std::string& program);

/// Runs gnuplot on `script` with the script's folder as working directory, its stderr captured;
/// throws std::runtime_error if gnuplot is missing or fails (the message holds gnuplot's stderr).
void run_gnuplot(const std::filesystem::path& script);

/// Writes `<dir>/figures.gp` and runs gnuplot on it in `dir` (the script uses relative paths
/// only, so a copied folder redraws where it is). In PNG, SVG and PDF: `<name>` per controller
/// (one panel per state for n ≤ 4, then u with −d; Figs 1–2), `controls` (one panel per
/// controller: u with −d; Fig 3), `identification` (u + d and its moving mean over 0.2 s, with
/// ±max|d|) and `convergence` (|x|, V and Ψ on log scales). With a [reference] the state
/// panels add x_ref (dotted) and the convergence figure draws the tracking error |e| = |x − x_ref|
/// (the CSVs' xref columns), what the metrics are of. The y-ranges are computed from the
/// CSVs of `dir` and shared by the controllers that did not diverge (`status`; a diverged loop
/// gets its own); controllers without samples are left out. Throws std::runtime_error if
/// gnuplot is missing or fails, with gnuplot's stderr (which is otherwise discarded).
void write_figures(const std::filesystem::path& dir, const Scenario& scenario,
                   const std::vector<RunMetrics>& metrics,
                   const std::vector<LoopStatus>& status = {});

}  // namespace dhosmc
