// ScenarioRun and its sinks: built once with validate_scenario's errors, the trace recorder and
// the CSV writer agree on `every` and x̂, a run repeats exactly, the diverging sample is dropped.
#include "dhosmc/analysis/run_scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

using testing::example;
using testing::fresh_dir;
using testing::read_csv;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_same_metrics(const std::vector<RunMetrics>& a, const std::vector<RunMetrics>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto va = metric_values(a[i]), vb = metric_values(b[i]);
    ASSERT_EQ(va.size(), vb.size());
    for (std::size_t k = 0; k < va.size(); ++k)
      EXPECT_TRUE(same_bits(va[k], vb[k])) << "loop " << i << " metric " << k;
    EXPECT_EQ(a[i].samples, b[i].samples);
  }
}

TEST(ScenarioRun, ThrowsWhatValidateScenarioThrowsNamingTheKey) {
  const Scenario paper = load_scenario(example("paper.toml"), {});
  struct Case {
    const char* key;
    std::function<void(Scenario&)> spoil;
  };
  const std::vector<Case> cases{
      {"chi", [](Scenario& s) { s.controllers[0].chi = 0.9; }},
      {"K has 2 entries", [](Scenario& s) { s.controllers[1].K = Vector::Ones(2); }},
      {"already used", [](Scenario& s) { s.controllers[1].name = "delayed"; }},
      {"signals.d", [](Scenario& s) { s.signals.d = "sin("; }},
      {"plant.x0", [](Scenario& s) { s.x0 = Vector::Zero(2); }},
      {"simulation.step", [](Scenario& s) { s.simulation.step = -1; }},
  };
  for (const Case& c : cases) {
    Scenario s = paper;
    c.spoil(s);
    const std::string validated = message_of([&] { validate_scenario(s); });
    const std::string built = message_of([&] { ScenarioRun run(s); });
    EXPECT_NE(validated.find(c.key), std::string::npos) << validated;
    EXPECT_EQ(built, validated) << c.key;
  }
}

TEST(ScenarioRun, TraceRecorderAndCsvWriterAgreeOnEveryAndXhat) {
  const auto dir = fresh_dir("");
  const ScenarioFile f =
      read_scenario_file(example("compare.toml"), {"simulation.duration=1", "output.every=3"});
  const Scenario& s = f.scenario;
  ScenarioRun run(s, metrics_options(f));
  OutputWriter writer(dir, s, f.output.every);
  TraceRecorder recorder(s, f.output.every);
  Tee both{&writer, &recorder};
  const RunResult r = run.run(both);
  writer.close();
  EXPECT_TRUE(r.divergence.empty()) << r.divergence;
  const int n = s.order;
  int observers = 0;
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    const Trace& tr = recorder.traces()[i];
    const auto rows = read_csv(dir / (s.controllers[i].name + ".csv"));
    const bool estimates = s.controllers[i].observer.kind != ObserverKind::kNone;
    observers += estimates;
    EXPECT_EQ(tr.has_observer, estimates);
    EXPECT_EQ(tr.xhat.size(), estimates ? tr.t.size() * n : 0u);
    ASSERT_EQ(rows[0].size(), static_cast<std::size_t>(2 * n + 4 + 1 + (estimates ? n : 0)));
    // Samples 0, 3, …, 198 of 0 … 200.
    ASSERT_EQ(tr.t.size(), 67u) << s.controllers[i].name;
    ASSERT_EQ(rows.size(), 1 + tr.t.size());
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      std::vector<double> want{tr.t[k]};
      for (int j = 0; j < n; ++j) want.push_back(tr.x[k * n + j]);
      for (int j = 0; j < n; ++j) want.push_back(tr.y[k * n + j]);
      want.insert(want.end(), {tr.u[k], tr.d[k], tr.V[k], tr.psi[k]});
      if (estimates)
        for (int j = 0; j < n; ++j) want.push_back(tr.xhat[k * n + j]);
      ASSERT_EQ(rows[k + 1].size(), want.size());
      for (std::size_t j = 0; j < want.size(); ++j) {
        const double parsed = std::strtod(rows[k + 1][j].c_str(), nullptr);
        ASSERT_TRUE(same_bits(parsed, want[j]) || (std::isnan(parsed) && std::isnan(want[j])))
            << s.controllers[i].name << " row " << k << " column " << j;
      }
    }
    EXPECT_EQ(tr.t[1], 3 * s.simulation.step);
    EXPECT_EQ(r.metrics[i].samples, 201);  // the metrics see every sample
  }
  EXPECT_EQ(observers, 1);  // delayed-output
  // x̂ is the observer's estimate, not the measurement y.
  const Trace& out = recorder.traces()[4];
  EXPECT_NE(out.xhat[10 * n + 2], out.y[10 * n + 2]);
}

TEST(ScenarioRun, ARunRepeatsExactlyAndMatchesTheOneCallAndTheSweep) {
  const ScenarioFile f = read_scenario_file(example("paper.toml"), {"simulation.duration=1"});
  const MetricsOptions options = metrics_options(f);
  ScenarioRun run(f.scenario, options);
  TraceRecorder first(f.scenario), second(f.scenario);
  const RunResult a = run.run(first), b = run.run(second);
  expect_same_metrics(a.metrics, b.metrics);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &x = first.traces()[i].x, &y = second.traces()[i].x;
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(double)), 0);
  }
  expect_same_metrics(run_scenario(f.scenario, options).metrics, a.metrics);
  // The sweep's runs (signals replayed, controllers reused) give the same metrics.
  const std::vector<SweepPoint> points{{f.scenario, options}};
  SweepWorker worker;
  for (int seed_index : {0, 1}) {
    const SweepRun swept = worker.run(points, 2, seed_index);
    Scenario s = f.scenario;
    s.simulation.seed = swept.seed;
    expect_same_metrics(swept.metrics, run_scenario(s, options).metrics);
  }
}

// Counts what reaches it.
struct Counter final : Observer {
  void on_sample(int, const Sample&) override { ++count; }
  int count = 0;
};

TEST(MetricsSink, DropsOnlyTheSampleWithANonFiniteControl) {
  Scenario s = load_scenario(example("paper.toml"), {});
  Counter after;
  MetricsSink sink(s, {}, &after);
  const StateVector x = StateVector::Ones(3);
  for (double u : {1.0, 2.0, std::nan(""), 3.0, HUGE_VAL})
    sink.on_sample(0, Sample{0.1, x, x, u, 0.0, 1.0, 0.0});
  EXPECT_EQ(after.count, 3);
  EXPECT_EQ(sink.metrics()[0].samples, 3);
  EXPECT_EQ(sink.metrics()[0].max_abs_u, 3.0);
  EXPECT_EQ(sink.metrics()[1].samples, 0);
}

TEST(ScenarioRun, TheDivergenceMessageNamesEachDivergedLoop) {
  const std::string toml = testing::paper_toml() + R"(
[[controller]]
name = "unstable"
kind = "linear"
K = [1, 1, 1]
)";
  const ScenarioFile f = read_scenario_text(toml, "<test>", {"simulation.duration=10"});
  const RunResult r = run_scenario(f.scenario, metrics_options(f));
  ASSERT_EQ(r.status.size(), 3u);
  EXPECT_FALSE(r.status[0].diverged);
  EXPECT_TRUE(r.status[2].diverged);
  EXPECT_EQ(r.divergence.rfind("controller \"unstable\" diverged at t = ", 0), 0u) << r.divergence;
  EXPECT_NE(r.divergence.find(r.status[2].reason), std::string::npos);
  EXPECT_EQ(r.divergence.find("delayed"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc
