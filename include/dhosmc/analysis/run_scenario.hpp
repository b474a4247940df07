// Running a scenario as one library call: its run objects built once, and the sinks its samples
// go to (the metrics, an in-memory trace, a fan-out to several observers). The CLI, the Python
// and Octave front-ends and the sweep only marshal what these give.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/sim/scenario.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {

/// Feeds one MetricsAccumulator per loop (second half: t ≥ duration/2) and hands every sample it
/// accepts on to `next`. It is the one place that drops the sample at which a loop diverges (a
/// non-finite control u): that sample is in no metric, no trace and no CSV row, and the loop's
/// LoopStatus reports it. on_sample allocates nothing.
class MetricsSink final : public Observer {
 public:
  explicit MetricsSink(const Scenario& scenario, const MetricsOptions& options = {},
                       Observer* next = nullptr);
  void on_sample(int loop, const Sample& s) override;
  /// Per loop, the metrics of the samples so far.
  std::vector<RunMetrics> metrics() const;

 private:
  std::vector<MetricsAccumulator> accumulators_;
  Observer* next_;
  StateVector e_;  // with a reference: the tracking error x − x_ref the metrics are taken on
};

/// Hands every sample to each of its observers, in the order given (borrowed, not owned).
class Tee final : public Observer {
 public:
  Tee(std::initializer_list<Observer*> observers) : observers_(observers) {}
  void on_sample(int loop, const Sample& s) override {
    for (Observer* o : observers_) o->on_sample(loop, s);
  }

 private:
  std::vector<Observer*> observers_;
};

/// The samples of one loop, as its CSV file holds them; x, y and xhat are row-major, n values a
/// sample.
struct Trace {
  std::vector<double> t, x, y, u, d, V, psi;
  /// The estimate x̂ of the controller's observer (output feedback), NaN where the controller
  /// gave none; empty for a loop whose controller has no observer.
  std::vector<double> xhat;
  bool has_observer = false;
  /// With a [reference]: x_ref, as the CSV's xref columns hold it; empty without one.
  std::vector<double> x_ref;
  bool has_reference = false;
  std::int64_t received = 0;  ///< samples seen, recorded or not
};

/// Records in memory, per loop, every `every`-th sample it receives (counted per loop from the
/// first, exactly as the CSV writer counts its rows): t, x, y, u, d, V, psi and, for a loop whose
/// controller has an observer, xhat, and with a [reference] x_ref. Reserves room for a whole run at
/// construction, so that on_sample allocates nothing. Put it behind a MetricsSink to leave out the
/// diverging sample.
class TraceRecorder final : public Observer {
 public:
  explicit TraceRecorder(const Scenario& scenario, int every = 1);
  void on_sample(int loop, const Sample& s) override;
  int order() const { return n_; }
  int every() const { return every_; }
  const std::vector<Trace>& traces() const { return traces_; }
  /// Mutable, so that a front-end can move the vectors out (Python hands them to numpy).
  std::vector<Trace>& traces() { return traces_; }

 private:
  int n_, every_;
  std::vector<Trace> traces_;
};

/// What a run gives, per loop.
struct RunResult {
  std::vector<LoopStatus> status;   ///< diverged, when and why
  std::vector<RunMetrics> metrics;  ///< over the samples before a divergence
  /// The CLI's message naming every diverged loop (`controller "hosmc" diverged at t = 1.25:
  /// the control u is not finite; …`), or "" when every loop ran to the end.
  std::string divergence;
};

/// The run objects of a scenario — signal generator, controllers, simulator — built once, at
/// construction: check_scenario first, so that it throws the InputErrors (naming the key) that
/// validate_scenario would, in the same order.
class ScenarioRun {
 public:
  explicit ScenarioRun(const Scenario& scenario, const MetricsOptions& options = {});
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;

  /// Simulates every loop in lockstep into `observer`, behind a MetricsSink (which drops each
  /// loop's diverging sample). A later run repeats the first exactly (the signals reseeded, the
  /// controllers reset). Throws InputError if δ_n ≠ 0 at a time the signals' trial evaluation
  /// missed.
  RunResult run(Observer& observer);
  /// The metrics alone.
  RunResult run();
  const Scenario& scenario() const { return scenario_; }

 private:
  Scenario scenario_;
  MetricsOptions options_;
  std::unique_ptr<SignalGenerator> signals_;
  std::vector<std::unique_ptr<Controller>> controllers_;
  std::vector<Controller*> loops_;
  std::optional<Simulator> simulator_;  // of the next run (a run uses it up)
};

/// ScenarioRun(scenario, options).run(observer), in one call.
RunResult run_scenario(const Scenario& scenario, const MetricsOptions& options, Observer& observer);
RunResult run_scenario(const Scenario& scenario, const MetricsOptions& options);

}  // namespace dhosmc
