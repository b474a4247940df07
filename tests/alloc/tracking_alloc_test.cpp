// The simulator's general per-loop path allocates nothing per sample with everything on: a
// linear plant, an actuator, a quantizing sensor, noise and a reference with Levant's
// differentiator, under the paper's delayed HOSMC and a linear law, into the split sink.
#include <gtest/gtest.h>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

struct SumObserver : Observer {
  double acc = 0;
  void on_sample(int, const Sample& s) override { acc += s.u + (s.x_ref ? (*s.x_ref)[0] : 0.0); }
};

TEST(NoAllocation, TrackingWithActuatorAndSensorOnALinearPlant) {
  PlantSpec p;
  p.kind = PlantKind::kLinear;
  p.A.resize(3, 3);
  p.A << 0, 1, 0, 0, 0, 1, -1, -2, -3;
  p.b.setZero(3);
  p.b[2] = 2;
  p.c.setZero(3);
  p.c[0] = 1;
  p.form = chain_form(p.A, p.b);
  SignalSpec s;
  s.d = "0.5*sin(10*t)";
  s.w = {"1e-4*rand()", "1e-4*rand()", "1e-4*randn()"};
  SignalGenerator sig(s, 3, 1, true);
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  Vector K(3);
  K << -8, -12, -6;
  LinearFeedback lin(K);
  LoopHardware hw;
  hw.actuator = {.u_max = 50.0, .rate_max = 1e4, .delay_samples = 2};
  hw.sensor.quantization = Vector::Constant(3, 1e-4);
  hw.reference = {.r = "0.2*sin(t)", .derivatives = {"0.2*cos(t)"}, .differentiate = true, .L = 1};
  SimulationSpec spec;
  spec.method = Method::kRk4;
  spec.substeps = 2;
  Vector x0(3);
  x0 << 0.1, 0, 0;
  Simulator sim(spec, x0, sig, {&d, &lin}, p, hw);
  SumObserver obs;
  Scenario scenario;  // what SignalSplitSink sizes itself by: the order and two loops
  scenario.order = 3;
  scenario.controllers.resize(2);
  SignalSplitSink split(scenario, &obs);        // simulate's sink of the matched/mismatched split
  for (int k = 0; k < 5; ++k) sim.step(split);  // warm up
  {
    test::CountingScope scope;
    for (int k = 0; k < 1000; ++k) ASSERT_TRUE(sim.step(split));
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(obs.acc));
  EXPECT_EQ(split.splits()[1].samples, 1005);
}

}  // namespace
}  // namespace dhosmc
