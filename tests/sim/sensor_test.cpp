// Quantization against hand computations (q = 0.25: every level exact in binary).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "../test_util.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/sensor.hpp"

namespace dhosmc {
namespace {

using test::vec;

SensorSpec spec(std::initializer_list<double> q) {
  SensorSpec s;
  s.quantization.resize(static_cast<int>(q.size()));
  int i = 0;
  for (double e : q) s.quantization[i++] = e;
  return s;
}

TEST(Sensor, RoundsToTheNearestLevel) {
  StateVector y = vec({0.3, 0.1, -0.3, -0.1, 0.2, 1.0});
  const SensorSpec s = spec({0.25, 0.25, 0.25, 0.25, 0.25, 0.25});
  quantize(s, y);
  // 0.3/0.25 = 1.2 → 1; 0.1/0.25 = 0.4 → 0; 0.2/0.25 = 0.8 → 1; 1.0 is a level.
  EXPECT_EQ(y, vec({0.25, 0.0, -0.25, -0.0, 0.25, 1.0}));
}

TEST(Sensor, TiesGoAwayFromZero) {
  StateVector y = vec({0.125, -0.125, 0.375, -0.375, 0.625});
  quantize(spec({0.25, 0.25, 0.25, 0.25, 0.25}), y);
  EXPECT_EQ(y, vec({0.25, -0.25, 0.5, -0.5, 0.75}));
}

TEST(Sensor, ZeroStepAndEmptySpecAreExact) {
  const StateVector y0 = vec({0.123456789, -0.0, -7.25e-12});
  StateVector y = y0;
  quantize(spec({0.0, 0.0, 0.0}), y);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(y[i], y0[i]);
    EXPECT_EQ(std::signbit(y[i]), std::signbit(y0[i]));
  }
  quantize(SensorSpec{}, y);
  EXPECT_EQ(y, y0);
  EXPECT_TRUE(SensorSpec{}.identity());
  EXPECT_TRUE(spec({0, 0, 0}).identity());
  EXPECT_FALSE(spec({0, 1e-9, 0}).identity());
}

TEST(Sensor, MixedComponentsAndAnEncoderResolution) {
  const double q = 2 * 3.14159265358979323846 / 4096;  // a 12-bit encoder
  StateVector y = vec({1.0, 1.0, 1.0});
  quantize(spec({q, 0.0, 0.5}), y);
  EXPECT_EQ(y[0], q * 652.0);  // 1/q = 651.9 → 652
  EXPECT_NEAR(y[0], 1.0, q / 2);
  EXPECT_EQ(y[1], 1.0);
  EXPECT_EQ(y[2], 1.0);
}

TEST(Sensor, HugeAndNonFiniteValues) {
  const double inf = std::numeric_limits<double>::infinity();
  StateVector y = vec({1e300, -1e300, inf, std::nan(""), 1e20, 1e-300});
  quantize(spec({1e-3, 1e-3, 0.5, 0.5, 1e150, 1e150}), y);
  EXPECT_EQ(y[0], 1e300);  // 1e303 levels: the doubles near y are coarser than the grid
  EXPECT_EQ(y[1], -1e300);
  EXPECT_EQ(y[2], inf);
  EXPECT_TRUE(std::isnan(y[3]));
  EXPECT_EQ(y[4], 0.0);  // 1e20/1e150 rounds to level 0
  EXPECT_EQ(y[5], 0.0);
  // Just below 2^52 levels the quantizer still acts: (2^51 + 0.5)·q → (2^51 + 1)·q.
  StateVector z = vec({(0x1.0p51 + 0.5) * 0.25});
  quantize(spec({0.25}), z);
  EXPECT_EQ(z[0], (0x1.0p51 + 1.0) * 0.25);
}

TEST(Sensor, ErrorIsAtMostHalfAStep) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-100, 100), lq(-6, 1);
  for (int k = 0; k < 10000; ++k) {
    const double q = std::pow(10.0, lq(rng)), y0 = u(rng);
    StateVector y = vec({y0});
    quantize(spec({q}), y);
    EXPECT_LE(std::abs(y[0] - y0), 0.5 * q * (1 + 1e-9));
    const double level = y[0] / q;
    EXPECT_NEAR(level, std::round(level), 1e-6);
  }
}

void expect_input_error(const SensorSpec& s, int n, const std::string& text) {
  try {
    validate(s, n);
    FAIL() << "accepted, expected an error containing " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(Sensor, BadSpecsNameTheKey) {
  expect_input_error(spec({0.1, 0.1}), 3, "sensor.quantization has 2 entries, expected 3");
  expect_input_error(spec({0.1, -0.1, 0}), 3, "sensor.quantization[1] must be");
  expect_input_error(spec({0.1, -0.1, 0}), 3, "got -0.1");
  expect_input_error(spec({std::nan(""), 0, 0}), 3, "sensor.quantization[0]");
  expect_input_error(spec({0, 0, std::numeric_limits<double>::infinity()}), 3,
                     "sensor.quantization[2]");
  EXPECT_NO_THROW(validate(spec({0, 1e-3, 1e150}), 3));
  EXPECT_NO_THROW(validate(SensorSpec{}, 3));
}

}  // namespace
}  // namespace dhosmc
