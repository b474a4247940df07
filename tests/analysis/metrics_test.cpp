// The metrics of a run on signals with known answers.
#include "dhosmc/analysis/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace dhosmc {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Feeds x(t) (order 1) and u(t) at t_k = k h, k = 0 … T/h.
RunMetrics feed(double h, double T, const std::function<double(double)>& x,
                const std::function<double(double)>& u, MetricsOptions o = {}) {
  o.step = h;
  MetricsAccumulator acc(1, 0.5 * T, o);
  StateVector xs(1);
  const auto n = std::llround(T / h);
  for (long long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * h;
    xs[0] = x(t);
    acc.add(t, xs, u(t), 0.0);
  }
  return acc.result();
}

auto zero = [](double) { return 0.0; };

TEST(Metrics, SettlingTimeIsTheFirstSampleAfterTheLastExit) {
  MetricsOptions o;
  o.settle_radius = 0.5;
  // 2 e^{-t} leaves the ball for the last time just before ln 4 = 1.386: settles at t = 1.39.
  const auto m = feed(
      0.01, 5, [](double t) { return 2 * std::exp(-t); }, zero, o);
  EXPECT_NEAR(m.settle_time, 1.39, 1e-9);
  // A late excursion at t = 3 (one sample) moves it to the next sample.
  const auto spike = feed(
      0.01, 5, [](double t) { return std::abs(t - 3) < 1e-9 ? 0.6 : 2 * std::exp(-t); }, zero, o);
  EXPECT_NEAR(spike.settle_time, 3.01, 1e-9);
  // Never inside at the end: +∞; always inside: the first sample.
  EXPECT_TRUE(std::isinf(feed(
                             0.01, 5, [](double) { return 0.7; }, zero, o)
                             .settle_time));
  EXPECT_EQ(feed(
                0.01, 5, [](double) { return 0.1; }, zero, o)
                .settle_time,
            0.0);
}

TEST(Metrics, ARunThatOnlyDipsIntoTheBallAtItsEndHasNotSettled) {
  MetricsOptions o;
  o.settle_radius = 0.5;
  o.settle_dwell = 0.5;
  // Outside until t = 4.8, inside for the last 0.2 s: less than the dwell, not settled.
  auto late = [](double t) { return t < 4.8 - 1e-9 ? 0.7 : 0.1; };
  EXPECT_TRUE(std::isinf(feed(0.01, 5, late, zero, o).settle_time));
  // Inside from t = 4.5 on: exactly the dwell, settled at 4.5.
  auto dwell = [](double t) { return t < 4.5 - 1e-9 ? 0.7 : 0.1; };
  EXPECT_NEAR(feed(0.01, 5, dwell, zero, o).settle_time, 4.5, 1e-9);
  // The last sample alone inside (the case the dwell exists for), with no dwell: settled at T.
  o.settle_dwell = 0;
  auto last = [](double t) { return t < 5 - 1e-9 ? 0.7 : 0.1; };
  EXPECT_NEAR(feed(0.01, 5, last, zero, o).settle_time, 5.0, 1e-9);
  o.settle_dwell = 1e-3;
  EXPECT_TRUE(std::isinf(feed(0.01, 5, last, zero, o).settle_time));
}

TEST(Metrics, ControlEffortIsExactForAHeldControl) {
  // u_k = ±2 alternating, held over each sample: ∫|u| = 2T, (∫u²)^½ = 2√T, max |u| = 2.
  const double h = 0.01, T = 4;
  const auto m = feed(h, T, zero, [&](double t) { return std::llround(t / h) % 2 ? -2.0 : 2.0; });
  EXPECT_NEAR(m.u_l1, 2 * T, 1e-9);
  EXPECT_NEAR(m.u_l2, 2 * std::sqrt(T), 1e-9);
  EXPECT_EQ(m.max_abs_u, 2.0);
  // u = t on [0, 1]: left Riemann sums, Σ k h · h = (1 − h)/2.
  const auto ramp = feed(h, 1, zero, [](double t) { return t; });
  EXPECT_NEAR(ramp.u_l1, 0.5 * (1 - h), 1e-9);
}

TEST(Metrics, HighFrequencyShareOfSinusoids) {
  const double h = 1e-3, T = 20, fc = 10;
  MetricsOptions o;
  o.hf_cutoff = fc;
  auto sine = [&](double f) {
    return feed(
               h, T, zero, [f](double t) { return std::sin(2 * kPi * f * t); }, o)
        .hf_share;
  };
  EXPECT_NEAR(sine(fc), 0.5, 0.01);  // |H(f_c)|² = ½
  EXPECT_LT(sine(fc / 10), 2e-4);    // (f/f_c)⁴ = 10⁻⁴ a decade below
  EXPECT_GT(sine(10 * fc), 0.999);   // a decade above
  // Half the energy at f_c/10, half at 10 f_c: the share is ½.
  const auto mix = feed(
      h, T, zero,
      [&](double t) { return std::sin(2 * kPi * fc / 10 * t) + std::sin(2 * kPi * fc * 10 * t); },
      o);
  EXPECT_NEAR(mix.hf_share, 0.5, 0.01);
  EXPECT_LT(feed(
                h, T, zero, [](double) { return 3.0; }, o)
                .hf_share,
            1e-9);  // DC
  EXPECT_EQ(feed(h, T, zero, zero, o).hf_share, 0.0);
  o.hf_cutoff = 600;  // above Nyquist (500 Hz): undefined
  EXPECT_TRUE(std::isnan(feed(h, T, zero, zero, o).hf_share));
}

TEST(Metrics, ExponentialRateAndHyperexponentialSlope) {
  MetricsOptions o;
  o.settle_radius = 1e-6;
  // |x| = 3 e^{−2t}: ln|x| is a line of slope −2.
  const auto e = feed(
      1e-3, 5, [](double t) { return 3 * std::exp(-2 * t); }, zero, o);
  EXPECT_NEAR(e.exp_rate, 2.0, 1e-9);
  EXPECT_NEAR(e.exp_r2, 1.0, 1e-12);
  // |x| = exp(−0.5 e^{1.5t}): ln(−ln|x|) is a line of slope 1.5; ln|x| is convex, not a line.
  const auto hx = feed(
      1e-3, 1.5, [](double t) { return std::exp(-0.5 * std::exp(1.5 * t)); }, zero, o);
  EXPECT_NEAR(hx.hyperexp_rate, 1.5, 1e-9);
  EXPECT_NEAR(hx.hyperexp_r2, 1.0, 1e-12);
  EXPECT_LT(hx.exp_r2, 0.97);
  // And the exponential decay is the worse fit for the hyperexponential law.
  EXPECT_LT(e.hyperexp_r2, e.exp_r2);
  // Samples inside the ball r are not fitted: a floor at 1e-3 after t = 2 leaves the rate intact.
  o.settle_radius = 2e-3;
  const auto floor = feed(
      1e-3, 5, [](double t) { return std::max(1e-3, 3 * std::exp(-2 * t)); }, zero, o);
  EXPECT_NEAR(floor.exp_rate, 2.0, 1e-9);
}

TEST(Metrics, UltimateBoundIsTheLargestNormInTheSecondHalf) {
  MetricsAccumulator acc(2, 1.0, {});
  StateVector x(2);
  x << 3, 4;
  acc.add(0.5, x, 0, 0);  // first half: ignored
  x << 0.3, 0.4;
  acc.add(1.0, x, 0, 0);
  x << -0.6, 0.0;
  acc.add(1.5, x, 0, 0);
  const auto m = acc.result();
  EXPECT_DOUBLE_EQ(m.ultimate_bound, 0.6);
  EXPECT_DOUBLE_EQ(m.ultimate[0], 0.6);
  EXPECT_DOUBLE_EQ(m.ultimate[1], 0.4);
}

TEST(LineFit, RecoversALineAndFlagsTooFewPoints) {
  LineFit f;
  f.add(0, 1);
  f.add(1, 3);
  EXPECT_TRUE(std::isnan(f.slope()));
  f.add(2, 5);
  f.add(3, 7.5);
  EXPECT_NEAR(f.slope(), 2.15, 1e-12);  // least squares of (0,1) (1,3) (2,5) (3,7.5)
  EXPECT_GT(f.r_squared(), 0.99);
  EXPECT_LT(f.r_squared(), 1.0);
}

}  // namespace
}  // namespace dhosmc
