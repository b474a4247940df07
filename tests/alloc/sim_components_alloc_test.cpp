// The simulation components of issue 17 allocate nothing per sample: the actuator, the sensor's
// quantizer, the reference generator (with Levant's differentiator) and state-dependent signals.
#include <gtest/gtest.h>

#include <cmath>

#include "counting_malloc.hpp"
#include "dhosmc/sim/actuator.hpp"
#include "dhosmc/sim/reference.hpp"
#include "dhosmc/sim/sensor.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

TEST(NoAllocation, ActuatorAndSensor) {
  Actuator a({.u_max = 2.0, .rate_max = 50.0, .delay_samples = 7}, 5e-3);
  SensorSpec s;
  s.quantization = Vector::Constant(3, 1e-3);
  StateVector y = StateVector::Constant(3, 0.123456);
  double acc = 0;
  {
    test::CountingScope scope;
    for (int k = 0; k < 1000; ++k) {
      acc += a.apply(10 * std::sin(0.01 * k)) + a.limited();
      y[0] += 1e-4;
      quantize(s, y);
    }
    a.reset();
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc + y[0]));
}

TEST(NoAllocation, ReferenceWithDifferentiator) {
  ReferenceGenerator g({.r = "sin(t)", .derivatives = {"cos(t)"}, .differentiate = true}, 3, 5e-3);
  double out[4], acc = 0;
  g.sample(0.0, out);  // muparser's first evaluation builds its bytecode
  {
    test::CountingScope scope;
    for (int k = 1; k < 1000; ++k) {
      g.sample(k * 5e-3, out);
      acc += out[3];
    }
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(NoAllocation, StateDependentSignals) {
  SignalSpec spec;
  spec.let = {"r = randn()"};
  spec.d = "0.3*sign(x2) + 0.1*r";
  spec.delta = {"0.01*x1*rand()", "-x2/0.05", "0"};
  spec.w = {"1e-3*rand()", "1e-3*randn()", "0.01*x3"};
  SignalGenerator g(spec, 3, 4);
  const StageTimes stages{9, 1.25e-3};  // rk4, 4 substeps at h = 5e-3
  g.reserve(stages);
  StateVector x = StateVector::Constant(3, 0.5), delta, w;
  double d, acc = 0;
  {
    test::CountingScope scope;
    for (int k = 0; k < 200; ++k) {
      g.begin_sample(k * 5e-3, stages);
      for (int loop = 0; loop < 2; ++loop) {
        x[1] = loop ? -0.5 : 0.5;
        g.noise(x, w);
        for (int i = 0; i < stages.count; ++i) {
          g.disturbances(i, x, d, delta);
          acc += d + delta[1] + w[2];
        }
      }
    }
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace dhosmc
