#include "dhosmc/analysis/run_scenario.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

namespace dhosmc {

MetricsSink::MetricsSink(const Scenario& s, const MetricsOptions& options, Observer* next)
    : next_(next) {
  accumulators_.reserve(s.controllers.size());
  MetricsOptions o = options;
  o.actuator = !s.actuator.identity();  // saturation_share only with an actuator
  for (std::size_t i = 0; i < s.controllers.size(); ++i)
    accumulators_.emplace_back(s.order, 0.5 * s.simulation.duration, o);
  e_.setZero(s.order);
}

void MetricsSink::on_sample(int loop, const Sample& s) {
  if (!std::isfinite(s.u)) return;  // the diverging sample: reported in the loop's status
  if (s.x_ref) {                    // tracking: every state metric is of the error e = x − x_ref
    e_ = s.x - *s.x_ref;
    accumulators_[loop].add(s.t, e_, s.u, s.d, s.limited);
  } else {
    accumulators_[loop].add(s.t, s.x, s.u, s.d, s.limited);
  }
  if (next_) next_->on_sample(loop, s);
}

std::vector<RunMetrics> MetricsSink::metrics() const {
  std::vector<RunMetrics> out;
  for (const auto& a : accumulators_) out.push_back(a.result());
  return out;
}

TraceRecorder::TraceRecorder(const Scenario& s, int every)
    : n_(s.order), every_(every < 1 ? 1 : every), traces_(s.controllers.size()) {
  // Samples k = 0 … N, of which every k-th from the first: N / every + 1.
  const auto rows = static_cast<std::size_t>(step_count(s.simulation) / every_ + 1);
  const auto n = static_cast<std::size_t>(n_);
  for (std::size_t i = 0; i < traces_.size(); ++i) {
    Trace& tr = traces_[i];
    for (auto* v : {&tr.t, &tr.u, &tr.d, &tr.V, &tr.psi}) v->reserve(rows);
    tr.x.reserve(rows * n);
    tr.y.reserve(rows * n);
    tr.has_observer = s.controllers[i].observer.kind != ObserverKind::kNone;
    if (tr.has_observer) tr.xhat.reserve(rows * n);
    tr.has_reference = !s.reference.r.empty();
    if (tr.has_reference) tr.x_ref.reserve(rows * n);
  }
}

void TraceRecorder::on_sample(int loop, const Sample& s) {
  Trace& tr = traces_[loop];
  if (tr.received++ % every_ != 0) return;
  tr.t.push_back(s.t);
  tr.x.insert(tr.x.end(), s.x.data(), s.x.data() + n_);
  tr.y.insert(tr.y.end(), s.y.data(), s.y.data() + n_);
  tr.u.push_back(s.u);
  tr.d.push_back(s.d);
  tr.V.push_back(s.V);
  tr.psi.push_back(s.psi);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (tr.has_reference) {
    if (s.x_ref)
      tr.x_ref.insert(tr.x_ref.end(), s.x_ref->data(), s.x_ref->data() + n_);
    else
      tr.x_ref.insert(tr.x_ref.end(), static_cast<std::size_t>(n_), nan);
  }
  if (!tr.has_observer) return;
  if (s.xhat)
    tr.xhat.insert(tr.xhat.end(), s.xhat->data(), s.xhat->data() + n_);
  else
    tr.xhat.insert(tr.xhat.end(), static_cast<std::size_t>(n_), nan);
}

ScenarioRun::ScenarioRun(const Scenario& scenario, const MetricsOptions& options)
    : scenario_(scenario), options_(options) {
  check_scenario(scenario_);
  signals_ = make_signal_generator(scenario_);
  controllers_ = make_controllers(scenario_);
  for (auto& c : controllers_) loops_.push_back(c.get());
  simulator_.emplace(scenario_.simulation, scenario_.x0, *signals_, loops_, scenario_.plant,
                     scenario_.hardware());
}

RunResult ScenarioRun::run(Observer& observer) {
  if (!simulator_) {  // a run before: back to the first draw; the simulator resets the loops
    signals_->reseed(scenario_.simulation.seed);
    simulator_.emplace(scenario_.simulation, scenario_.x0, *signals_, loops_, scenario_.plant,
                       scenario_.hardware());
  }
  MetricsSink metrics(scenario_, options_, &observer);
  RunResult r;
  try {
    r.status = simulator_->run(metrics);
  } catch (...) {
    simulator_.reset();
    throw;
  }
  simulator_.reset();
  r.metrics = metrics.metrics();
  for (std::size_t i = 0; i < r.status.size(); ++i) {
    if (!r.status[i].diverged) continue;
    const std::string t = format_g6(r.status[i].time);
    r.divergence += (r.divergence.empty() ? "" : "; ") +
                    ("controller \"" + scenario_.controllers[i].name + "\" diverged at t = " + t +
                     ": " + r.status[i].reason);
  }
  return r;
}

RunResult ScenarioRun::run() {
  struct None final : Observer {
    void on_sample(int, const Sample&) override {}
  } none;
  return run(none);
}

RunResult run_scenario(const Scenario& scenario, const MetricsOptions& options,
                       Observer& observer) {
  return ScenarioRun(scenario, options).run(observer);
}

RunResult run_scenario(const Scenario& scenario, const MetricsOptions& options) {
  return ScenarioRun(scenario, options).run();
}

}  // namespace dhosmc
