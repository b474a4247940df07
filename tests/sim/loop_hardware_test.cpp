// The actuator, the sensor and state-dependent signals wired into the simulator (issue 17),
// each against a hand computation of the sample.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

using Rec = test::Recorder;
using Row = test::Recorder::Row;

Vector K2() {
  Vector K(2);
  K << -4, -4;
  return K;
}

// The chain of order 2 from (x1, 0) under u = K2 x, no signals, h = 0.01, with hardware hw.
Rec run_with(const LoopHardware& hw, double duration, double x1) {
  LinearFeedback c(K2());
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  SimulationSpec spec;
  spec.step = 0.01;
  spec.duration = duration;
  Vector x0(2);
  x0 << x1, 0;
  Simulator sim(spec, x0, s, {&c}, PlantSpec{}, hw);
  Rec r;
  sim.run(r);
  return r;
}

TEST(LoopHardware, SaturationClipsTheAppliedInputAndIsCounted) {
  LoopHardware hw;
  hw.actuator.u_max = 0.5;
  const Rec r = run_with(hw, 3.0, 1.0);
  int limited = 0;
  for (const Row& row : r.loops[0]) {
    const double cmd = K2().dot(row.x);  // no noise: y = x
    EXPECT_EQ(row.v, cmd);
    EXPECT_EQ(row.u, std::max(-0.5, std::min(0.5, cmd)));
    EXPECT_EQ(row.limited, std::abs(cmd) > 0.5);
    limited += row.limited;
  }
  EXPECT_GT(limited, 10);
  // The sample's d is d_eff = d + (u − v): what the chain sees of the clipping.
  EXPECT_EQ(r.loops[0][0].d, -0.5 - (-4.0));
}

TEST(LoopHardware, DelayAppliesTheCommandDSamplesLater) {
  LoopHardware hw;
  hw.actuator.delay_samples = 2;
  const Rec r = run_with(hw, 0.5, 1.0);
  const auto& rows = r.loops[0];
  EXPECT_EQ(rows[0].u, 0.0);
  EXPECT_EQ(rows[1].u, 0.0);
  for (std::size_t k = 2; k < rows.size(); ++k) EXPECT_EQ(rows[k].u, rows[k - 2].v) << k;
  // Euler: x₂ advances by h·u_applied.
  for (std::size_t k = 0; k + 1 < rows.size(); ++k)
    EXPECT_NEAR(rows[k + 1].x[1], rows[k].x[1] + 0.01 * rows[k].u, 1e-15);
}

TEST(LoopHardware, QuantizedMeasurementIsWhatTheControllerSees) {
  LoopHardware hw;
  hw.sensor.quantization = Vector(2);
  hw.sensor.quantization << 0.05, 0;  // x₁ by an encoder of 0.05, x₂ exact
  const Rec r = run_with(hw, 2.0, 0.93);
  for (const Row& row : r.loops[0]) {
    EXPECT_NEAR(row.y[0], 0.05 * std::round(row.x[0] / 0.05), 1e-15);
    EXPECT_EQ(row.y[1], row.x[1]);
    EXPECT_EQ(row.v, K2().dot(row.y));
  }
  EXPECT_NEAR(r.loops[0][0].y[0], 0.95, 1e-15);
}

TEST(LoopHardware, StateDependentDisturbanceUsesEachLoopsOwnState) {
  Vector K(2);
  K << -1, -2;
  LinearFeedback a(K2()), b(K);
  SignalSpec sig;
  sig.d = "-0.3*sign(x2)";  // Coulomb friction
  SignalGenerator s(sig, 2, 1);
  SimulationSpec spec;
  spec.step = 0.01;
  spec.duration = 1.0;
  Vector x0(2);
  x0 << 1, 0.5;
  Simulator sim(spec, x0, s, {&a, &b}, PlantSpec{});
  Rec r;
  sim.run(r);
  for (int j = 0; j < 2; ++j)
    for (std::size_t k = 0; k + 1 < r.loops[j].size(); ++k) {
      const Row& row = r.loops[j][k];
      const double d = row.x[1] > 0 ? -0.3 : (row.x[1] < 0 ? 0.3 : 0.0);
      EXPECT_EQ(row.d, d) << j << " " << k;
      EXPECT_NEAR(r.loops[j][k + 1].x[1], row.x[1] + 0.01 * (row.u + d), 1e-15);
    }
  EXPECT_NE(r.loops[0][20].x[1], r.loops[1][20].x[1]);
}

TEST(LoopHardware, ScenarioKeysAndSaturationShare) {
  const std::string text = R"toml([plant]
order = 2
x0 = [1.0, 0.0]
[actuator]
u_max = 0.5
[sensor]
quantization = [0.01, 0]
[simulation]
step = 0.01
duration = 3.0
[[controller]]
kind = "linear"
K = [-4, -4]
)toml";
  const ScenarioFile f = read_scenario_text(text, "s.toml", {});
  EXPECT_EQ(f.scenario.actuator.u_max, 0.5);
  Rec r;
  const RunResult res = run_scenario(f.scenario, {}, r);
  int limited = 0;
  for (const Row& row : r.loops[0]) limited += row.limited;
  EXPECT_GT(limited, 0);
  EXPECT_DOUBLE_EQ(res.metrics[0].saturation_share,
                   static_cast<double>(limited) / static_cast<double>(r.loops[0].size()));
  auto error_of = [&](const std::string& set) {
    try {
      read_scenario_text(text, "s.toml", {set});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("actuator.u_max=0").rfind("actuator.u_max", 0), 0u)
      << error_of("actuator.u_max=0");
  EXPECT_EQ(error_of("actuator.rate_max=-1").rfind("actuator.rate_max", 0), 0u);
  EXPECT_EQ(error_of("actuator.delay_samples=-1").rfind("actuator.delay_samples", 0), 0u);
  EXPECT_EQ(error_of("sensor.quantization=[0.1]").rfind("sensor.quantization", 0), 0u)
      << error_of("sensor.quantization=[0.1]");
  EXPECT_EQ(error_of("sensor.quantization=[-0.1, 0]").rfind("sensor.quantization", 0), 0u);
  // Without an actuator there is no share to report.
  const ScenarioFile g = read_scenario_text(text, "s.toml", {"actuator.u_max=inf"});
  EXPECT_TRUE(std::isnan(run_scenario(g.scenario, {}).metrics[0].saturation_share));
}

}  // namespace
}  // namespace dhosmc
