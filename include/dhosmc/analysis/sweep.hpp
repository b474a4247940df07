// Monte-Carlo sweeps: runs of every controller of a scenario at grid points × seeds, on a pool
// of threads. A run's result depends only on its point and seed index, never on the schedule.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/scenario.hpp"

namespace dhosmc {

/// One point of a sweep: the scenario with the grid values applied, and its metric settings.
struct SweepPoint {
  Scenario scenario;
  MetricsOptions metrics;
};

/// The result of one run: every controller of one point on one signal realization.
struct SweepRun {
  std::int64_t index = 0;  ///< point · seeds + seed_index (the canonical order)
  int point = 0, seed_index = 0;
  std::uint64_t seed = 0;
  std::vector<RunMetrics> metrics;  ///< per controller
  std::vector<LoopStatus> status;   ///< per controller
};

/// Seed of the seed_index-th run from the point's simulation.seed (SplitMix64 of both): the same
/// realization for every controller, every grid point and every schedule.
std::uint64_t run_seed(std::uint64_t base_seed, int seed_index);

/// Simulates runs. Keeps the signal generators and the controllers of the last point it saw, so
/// consecutive runs of one point only reseed. One per thread.
class SweepWorker {
 public:
  SweepRun run(const std::vector<SweepPoint>& points, int seeds, std::int64_t index);
  /// Two runs of one point in lockstep (step_lockstep: their ILF norms share a vector); each is
  /// bit for bit what run() gives it.
  std::pair<SweepRun, SweepRun> run_pair(const std::vector<SweepPoint>& points, int seeds,
                                         std::int64_t a, std::int64_t b);

 private:
  struct Slot {  // one realization's signals and controllers
    int point = -1;
    std::unique_ptr<SignalGenerator> signals;
    std::vector<std::unique_ptr<Controller>> controllers;
    std::vector<Controller*> loops;
  };
  SweepRun start(const std::vector<SweepPoint>& points, int seeds, std::int64_t index,
                 Slot& slot) const;
  Slot slots_[2];
  std::vector<detail::NormJob> jobs_;
};

/// The most threads run_sweep starts (docs/limits.md); more only compete for the cores, each
/// with its stack. A fixed number, so that a command means the same on every machine.
inline constexpr int kMaxSweepThreads = 1024;

/// Bad input first noticed during a run (δₙ ≠ 0 at a time the trial evaluation missed): the
/// message names the key; `run` and `point` say where.
struct SweepInputError : InputError {
  SweepInputError(const std::string& message, std::int64_t run_index, int point_index)
      : InputError(message), run(run_index), point(point_index) {}
  std::int64_t run;
  int point;
};

/// Runs `tasks` (run indices) on `threads` threads. `on_run` and `idle` are called on the calling
/// thread only: `on_run` for each finished run (in completion order), `idle` at least every
/// `idle_seconds`. Tasks not yet started are skipped once `stop` becomes true. Rethrows the first
/// exception of a worker (a refused signal as SweepInputError), after every run finished before
/// it has reached `on_run`. Throws InputError if `threads` exceeds kMaxSweepThreads (before
/// any run) or a thread cannot be started (after the runs of those started).
///
/// `shared` (empty, or one flag per controller): the controllers whose inputs are the same at
/// every point (the grid touches only other controllers' keys). Each of them runs once per seed
/// index of `tasks`, at point 0, before the others; its metrics and status are then given to
/// on_run with every point of that seed, bit for bit what a run at that point gives (the loops
/// of one realization do not interact). Ignored for a single point or when none or all are
/// shared.
void run_sweep(const std::vector<SweepPoint>& points, int seeds,
               const std::vector<std::int64_t>& tasks, int threads, const std::atomic<bool>& stop,
               const std::function<void(SweepRun&&)>& on_run, const std::function<void()>& idle,
               double idle_seconds = 0.1, const std::vector<char>& shared = {});

/// min, median (mean of the two middle values for an even count) and max of the non-NaN values;
/// all NaN when there are none.
struct Spread {
  double min, median, max;
  std::size_t count;
};
Spread spread(std::vector<double> values);

/// Scalar metrics of a run, by name, in table order: final_norm, ultimate_bound, settle_time,
/// max_abs_u, u_l1, u_l2, chattering, rms_u_plus_d, hf_share, exp_rate, exp_r2, hyperexp_rate,
/// hyperexp_r2, then ultimate_x1 … ultimate_xn.
std::vector<std::string> metric_names(int n);
std::vector<double> metric_values(const RunMetrics& m);

}  // namespace dhosmc
