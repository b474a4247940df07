// The actuator against sequences computed by hand (h = 0.25 and rate_max = 2: a change of at
// most 0.5 per sample; u_max = 1.5; all exact in binary).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/sim/actuator.hpp"

namespace dhosmc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<double> kCommands = {3, 3, 3, 3, -3, 0.2};

struct Expected {
  std::vector<double> u;
  std::vector<bool> limited;
};

void expect_sequence(Actuator& a, const Expected& e) {
  for (std::size_t k = 0; k < kCommands.size(); ++k) {
    EXPECT_EQ(a.apply(kCommands[k]), e.u[k]) << "sample " << k;
    EXPECT_EQ(a.limited(), e.limited[k]) << "sample " << k;
  }
}

TEST(Actuator, SaturationClipsToUMax) {
  Actuator a({.u_max = 1.5}, 0.25);
  expect_sequence(a, {{1.5, 1.5, 1.5, 1.5, -1.5, 0.2}, {true, true, true, true, true, false}});
}

TEST(Actuator, RateLimitMovesAtMostRateTimesStepFromRest) {
  Actuator a({.rate_max = 2.0}, 0.25);
  // From u_{-1} = 0: 0.5, 1, 1.5, 2, then down by 0.5 towards −3, then 0.2 is within reach? No:
  // 1.5 − 0.5 = 1.0 > 0.2, so 1.0.
  expect_sequence(a, {{0.5, 1.0, 1.5, 2.0, 1.5, 1.0}, {true, true, true, true, true, true}});
}

TEST(Actuator, RateLimitThenSaturation) {
  Actuator a({.u_max = 1.5, .rate_max = 2.0}, 0.25);
  // 0.5, 1, 1.5, (2 clipped) 1.5, 1.0, 0.5.
  expect_sequence(a, {{0.5, 1.0, 1.5, 1.5, 1.0, 0.5}, {true, true, true, true, true, true}});
}

TEST(Actuator, DelayLineHoldsZerosFirst) {
  Actuator a({.delay_samples = 2}, 0.25);
  expect_sequence(a, {{0, 0, 3, 3, 3, 3}, {false, false, false, false, false, false}});
  EXPECT_EQ(a.apply(7.0), -3.0);
  EXPECT_EQ(a.apply(8.0), 0.2);
  EXPECT_EQ(a.apply(9.0), 7.0);
}

TEST(Actuator, DelayThenRateLimitThenSaturation) {
  Actuator a({.u_max = 1.5, .rate_max = 2.0, .delay_samples = 2}, 0.25);
  // Delayed commands 0, 0, 3, 3, 3, 3; limited from rest: 0, 0, 0.5, 1, 1.5, 1.5.
  expect_sequence(a, {{0, 0, 0.5, 1.0, 1.5, 1.5}, {false, false, true, true, true, true}});
}

TEST(Actuator, ResetRestartsFromRestWithAnEmptyLine) {
  Actuator a({.u_max = 1.5, .rate_max = 2.0, .delay_samples = 2}, 0.25);
  for (double u : {5.0, -4.0, 3.0, 1.0, 9.0}) a.apply(u);
  a.reset();
  EXPECT_FALSE(a.limited());
  expect_sequence(a, {{0, 0, 0.5, 1.0, 1.5, 1.5}, {false, false, true, true, true, true}});
}

TEST(Actuator, IdentityReturnsTheCommandBitForBit) {
  ActuatorSpec spec;
  EXPECT_TRUE(spec.identity());
  Actuator a(spec, 5e-3);
  for (double u : {0.0, -0.0, 1e150, -1e-300, 3.14159, -2.5e7}) {
    const double v = a.apply(u);
    EXPECT_EQ(v, u);
    EXPECT_EQ(std::signbit(v), std::signbit(u));
    EXPECT_FALSE(a.limited());
  }
  EXPECT_FALSE(ActuatorSpec{.u_max = 1e150}.identity());
  EXPECT_FALSE(ActuatorSpec{.rate_max = 1e150}.identity());
  EXPECT_FALSE(ActuatorSpec{.delay_samples = 1}.identity());
}

TEST(Actuator, NonFiniteCommandPassesThroughAndLeavesTheState) {
  Actuator a({.u_max = 1.5, .rate_max = 2.0}, 0.25);
  EXPECT_EQ(a.apply(3.0), 0.5);
  EXPECT_TRUE(std::isnan(a.apply(std::nan(""))));
  EXPECT_FALSE(a.limited());
  EXPECT_EQ(a.apply(kInf), kInf);  // not hidden by the clip: the simulator must see it
  EXPECT_EQ(a.apply(3.0), 1.0);    // continues from 0.5
}

TEST(Actuator, RandomCommandsKeepBothBounds) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> cmd(-50.0, 50.0), lim(0.1, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double u_max = lim(rng), rate = lim(rng) * 20.0, h = 1e-3 * lim(rng);
    Actuator a({.u_max = u_max, .rate_max = rate, .delay_samples = trial % 4}, h);
    double prev = 0.0;
    for (int k = 0; k < 500; ++k) {
      const double u = a.apply(cmd(rng));
      EXPECT_LE(std::abs(u), u_max);
      EXPECT_LE(std::abs(u - prev), rate * h * (1 + 1e-14) + 1e-300);
      prev = u;
    }
  }
}

void expect_input_error(const ActuatorSpec& spec, double step, const std::string& text) {
  try {
    Actuator a(spec, step);
    FAIL() << "accepted, expected an error containing " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(Actuator, BadSpecsNameTheKey) {
  expect_input_error({.u_max = -1}, 0.1, "actuator.u_max must be");
  expect_input_error({.u_max = -1}, 0.1, "got -1");
  expect_input_error({.u_max = 0}, 0.1, "actuator.u_max");
  expect_input_error({.u_max = std::nan("")}, 0.1, "actuator.u_max");
  expect_input_error({.u_max = -kInf}, 0.1, "actuator.u_max");
  expect_input_error({.rate_max = 0}, 0.1, "actuator.rate_max");
  expect_input_error({.rate_max = -3}, 0.1, "actuator.rate_max");
  expect_input_error({.delay_samples = -1}, 0.1, "actuator.delay_samples");
  expect_input_error({.delay_samples = kMaxDelaySamples + 1}, 0.1, "actuator.delay_samples");
  expect_input_error({}, 0.0, "simulation.step");
  EXPECT_NO_THROW(
      Actuator({.u_max = kInf, .rate_max = kInf, .delay_samples = kMaxDelaySamples}, 0.1));
}

}  // namespace
}  // namespace dhosmc
