// The sinks of a scenario run (metrics, CSV writer, trace recorder, behind a tee) allocate nothing
// per sample once built, to the last sample; a whole run allocates the same for any duration.
#include <gtest/gtest.h>

#include <filesystem>

#include "counting_malloc.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

std::string compare_toml() {
  return std::string(DHOSMC_SOURCE_DIR) + "/examples/compare.toml";
}

TEST(NoAllocation, MetricsTraceAndCsvSinksWithAnObserverLoop) {
  const Scenario s = load_scenario(compare_toml(), {"simulation.duration=4"});
  const auto dir = std::filesystem::temp_directory_path() / "dhosmc_alloc_run_scenario";
  std::filesystem::create_directories(dir);
  auto signals = make_signal_generator(s);
  auto owned = make_controllers(s);
  std::vector<Controller*> loops;
  for (auto& c : owned) loops.push_back(c.get());
  Simulator sim(s.simulation, s.x0, *signals, loops);
  OutputWriter writer(dir, s, 2);
  TraceRecorder recorder(s, 1);  // every sample: its reservation must hold all of them
  Tee tee{&writer, &recorder};
  MetricsSink sink(s, {}, &tee);
  for (int k = 0; k < 5; ++k) sim.step(sink);
  {
    test::CountingScope scope;
    while (sim.step(sink)) {
    }
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_EQ(recorder.traces()[4].t.size(), 801u);
  EXPECT_EQ(recorder.traces()[4].xhat.size(), 801u * 3);
  writer.close();
  std::filesystem::remove_all(dir);
}

// With a [reference] (dc_motor.toml: a linear plant tracking r = 0.5 sin 2t) the recorder also
// keeps x_ref, within its reservation.
TEST(NoAllocation, TraceRecorderWithAReference) {
  const Scenario s = load_scenario(std::string(DHOSMC_SOURCE_DIR) + "/examples/dc_motor.toml",
                                   {"simulation.duration=0.5"});
  auto signals = make_signal_generator(s);
  auto owned = make_controllers(s);
  std::vector<Controller*> loops;
  for (auto& c : owned) loops.push_back(c.get());
  Simulator sim(s.simulation, s.x0, *signals, loops, s.plant, s.hardware());
  TraceRecorder recorder(s, 1);
  MetricsSink sink(s, {}, &recorder);
  for (int k = 0; k < 5; ++k) sim.step(sink);
  {
    test::CountingScope scope;
    while (sim.step(sink)) {
    }
    EXPECT_EQ(scope.count(), 0);
  }
  ASSERT_TRUE(recorder.traces()[3].has_reference);
  EXPECT_EQ(recorder.traces()[3].x_ref.size(), 501u * 2);
}

struct Discard final : Observer {
  void on_sample(int, const Sample&) override {}
};

TEST(NoAllocation, ARunAllocatesTheSameForAnyDuration) {
  long counts[2];
  for (int i = 0; i < 2; ++i) {
    const std::string duration = "simulation.duration=" + std::to_string(i + 1);
    ScenarioRun run(load_scenario(compare_toml(), {duration}));
    Discard discard;
    run.run(discard);  // the first run of the process sets up what lasts (static tables)
    test::CountingScope scope;
    const RunResult r = run.run(discard);  // a fresh simulator, the metrics, the result
    counts[i] = scope.count();
    EXPECT_TRUE(r.divergence.empty());
  }
  EXPECT_EQ(counts[0], counts[1]);
}

}  // namespace
}  // namespace dhosmc
