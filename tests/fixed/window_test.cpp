// The delay window's rules of kernel.h (window_add, bins_since) and what the fixed DelayedHosmc
// makes of rejected, early, late and non-finite samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/control/window_max.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"

namespace dhosmc::fixed {
namespace {

constexpr double kH = 5e-3;

struct Window {  // kernel.h's window on its own storage
  std::vector<double> ring;
  kernel_double::window w{};
  explicit Window(int length) : ring(length) {
    w.ring = ring.data();
    w.length = length;
    kernel::window_reset(&w);
  }
  double add(int bins, double v) { return kernel::window_add(&w, bins, v); }
};

// The window of the last `length` bins, brute force.
double brute_max(const std::deque<double>& bins, int length) {
  const auto from =
      bins.size() > static_cast<std::size_t>(length) ? bins.end() - length : bins.begin();
  return *std::max_element(from, bins.end());
}

TEST(FixedWindow, UniformGridIsBitIdenticalToSlidingWindowMax) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int length : {1, 2, 3, 7, 21, 64}) {
    for (int pattern = 0; pattern < 4; ++pattern) {
      Window w(length);
      SlidingWindowMax ref(length);
      unsigned status = 0;
      double t_last = 0;
      for (int k = 0; k < 3000; ++k) {
        double v = U(rng);
        if (pattern == 1) v = 1e3 - k + v;        // decreasing: the max leaves every bin
        if (pattern == 2) v = k + v;              // increasing
        if (pattern == 3) v = std::floor(4 * v);  // ties
        const double t = k * kH;                  // k·h rounded: bins_since must still say 1
        const int bins =
            k == 0 ? 1 : kernel_double::bins_since(t, t_last, 1.0 / kH, length, &status);
        t_last = t;
        ASSERT_EQ(bins, 1);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(w.add(bins, v)),
                  std::bit_cast<std::uint64_t>(ref.push(v)))
            << "length " << length << " k " << k;
      }
      EXPECT_EQ(status, 0u);
    }
  }
}

TEST(FixedWindow, EarlySamplesMergeByMaxAndGapsHoldTheLastValue) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int length : {1, 4, 21}) {
    Window w(length);
    std::deque<double> bins;  // the intended contents, one value per bin
    for (int k = 0; k < 4000; ++k) {
      const double v = U(rng), r = U(rng);
      int b = 1;
      if (k > 0 && r < 0.1) b = 0;                                  // early
      if (k > 0 && r > 0.9) b = 2 + static_cast<int>(30 * U(rng));  // a gap, some > length
      if (bins.empty()) {
        bins.push_back(v);
      } else if (b == 0) {
        bins.back() = std::max(bins.back(), v);
      } else {
        for (int g = 1; g < b; ++g) bins.push_back(bins.back());
        bins.push_back(v);
      }
      while (bins.size() > static_cast<std::size_t>(length) + 40) bins.pop_front();
      ASSERT_EQ(w.add(b, v), brute_max(bins, length)) << "length " << length << " k " << k;
    }
  }
}

TEST(FixedWindow, BinsSinceRoundsLateSamplesAndFlagsTheRules) {
  unsigned st = 0;
  EXPECT_EQ(kernel_double::bins_since(1.0 + 0.4 * kH, 1.0, 1 / kH, 21, &st), 0);
  EXPECT_EQ(st, unsigned{kEarly});
  st = 0;
  EXPECT_EQ(kernel_double::bins_since(1.0 + 1.49 * kH, 1.0, 1 / kH, 21, &st), 1);
  EXPECT_EQ(st, 0u);
  EXPECT_EQ(kernel_double::bins_since(1.0 + 3.4 * kH, 1.0, 1 / kH, 21, &st), 3);
  EXPECT_EQ(st, unsigned{kGap});
  st = 0;
  EXPECT_EQ(kernel_double::bins_since(1.0 + 1e6 * kH, 1.0, 1 / kH, 21, &st),
            22);  // capped: all held
  for (double t : {1.0, 0.5, double(NAN), double(INFINITY)}) {
    st = 0;
    EXPECT_EQ(kernel_double::bins_since(t, 1.0, 1 / kH, 21, &st), -1) << t;
    EXPECT_EQ(st, unsigned{kTimeRejected});
  }
}

// The float window's rescan compares V's bits as unsigned integers: the same maximum as the
// brute force where the maximum leaves every bin (decreasing V), with ties, zeros and V spanning
// float's whole range, normal and subnormal.
TEST(FixedWindow, FloatRescanByBitsIsTheMaximum) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int length : {1, 2, 5, 21, 64}) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      std::vector<float> ring(length);
      kernel_float::window w{};
      w.ring = ring.data();
      w.length = length;
      kernel::window_reset(&w);
      std::deque<double> bins;
      int rescans = 0;
      for (int k = 0; k < 3000; ++k) {
        float v = static_cast<float>(std::ldexp(U(rng), static_cast<int>(270 * U(rng)) - 170));
        if (pattern == 1) v = static_cast<float>(3000 - k + 0.5 * U(rng));  // decreasing
        if (pattern == 2) v = k % 7 == 0 ? 0.0f : std::floor(4 * static_cast<float>(U(rng)));
        const bool leaves = w.filled == length && ring[(w.head + 1) % length] == w.max;
        rescans += leaves && v < w.max;
        bins.push_back(v);
        ASSERT_EQ(kernel::window_add(&w, 1, v), static_cast<float>(brute_max(bins, length)))
            << "length " << length << " pattern " << pattern << " k " << k;
      }
      if (length > 1) EXPECT_GT(rescans, pattern == 1 ? 2000 : 10) << length << " " << pattern;
    }
  }
}

// The float kernel's time_difference(t, t_last) is (float)(t − t_last) bit for bit wherever that
// is > 0 (and ≤ 0 where it is), without soft double: stamps of a clock of step h at any time,
// a few ulp apart, across binades, at the edges of its integer path (t_last = 2^-74, D near
// 2^32, 2^38, 2^44, 2^50, 2^53, exponents 10 and 11 apart), negative, zero, subnormal, inf, NaN.
TEST(FixedWindow, FloatTimeDifferenceIsTheDoubleDifferenceRounded) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  long long cases = 0, bad = 0;
  auto check = [&](double t, double tl) {
    const float got = kernel_float::time_difference(t, tl);
    const float want = static_cast<float>(t - tl);
    ++cases;
    const bool ok = want > 0
                        ? std::bit_cast<std::uint32_t>(got) == std::bit_cast<std::uint32_t>(want)
                        : !(got > 0);
    if (!ok && ++bad <= 5)
      ADD_FAILURE() << std::hexfloat << "t " << t << " t_last " << tl << ": " << got << ", want "
                    << want;
  };
  for (int k = 0; k < 2000000; ++k) {
    const double mag = std::ldexp(1.0, static_cast<int>(U(rng) * 240) - 120);
    const double tl = mag * U(rng);
    double t = tl;
    switch (k % 6) {
      case 0:
        t = tl + mag * std::ldexp(U(rng), -static_cast<int>(U(rng) * 60));
        break;
      case 1:
        t = tl + kH * (0.3 + 1.5 * U(rng));
        break;  // a clock of step h
      case 2:
        t = std::nextafter(tl, 2 * tl + 1);
        break;  // one ulp
      case 3:
        t = tl * (1 + 3000 * U(rng));
        break;  // binades apart
      case 4:
        t = std::ldexp(1.0, static_cast<int>(U(rng) * 60) - 30) * (1 + 0x1p-52 * k);
        break;
      default:
        t = std::bit_cast<double>(rng());
        break;  // anything, NaN and inf
    }
    check(t, tl);
    check(tl, t);
  }
  const double edges[] = {0x1p-74, 0x1.fffffffffffffp-75, 1.0, 0x1p10, 0x1p11, 0x1.8p40};
  for (double tl : edges)
    for (int e : {32, 38, 44, 50, 53})
      for (double f : {-1.0, 0.0, 1.0, 2.0}) {
        const double ulp = std::ldexp(1.0, std::ilogb(tl) - 52);
        check(tl + (std::ldexp(1.0, e) + f) * ulp, tl);
        check(tl + (std::ldexp(1.0, e) + f) * ulp + 0.5 * tl, tl);
        check(std::ldexp(tl, 10) * (1 + f * 0x1p-40), tl);
        check(std::ldexp(tl, 11), tl);
      }
  for (double t : {0.0, -0.0, -1.0, 0x1p-1074, double(INFINITY), -double(INFINITY), double(NAN)})
    for (double tl : {0.0, 1.0, -1.0, 0x1p-1074, double(INFINITY), double(NAN)}) check(t, tl);
  EXPECT_EQ(bad, 0) << cases << " cases";
}

using Delayed = DelayedHosmc<double, 3, 64>;

void init_paper(Delayed& c, OnNonFinite on = OnNonFinite::kHold) {
  Delayed::Config cfg;
  const Matrix P = test::paper_P();
  const Vector K = test::paper_K();
  for (int i = 0; i < 3; ++i) {
    cfg.K[i] = K[i];
    for (int j = 0; j < 3; ++j) cfg.P[i * 3 + j] = P(i, j);
  }
  cfg.step = kH;
  cfg.chi = 1.1;
  cfg.eta = 20 * kH;
  cfg.on_nonfinite = on;
  ASSERT_EQ(c.init(cfg), Status::kOk);
}

// y_k of a contracting spiral: V falls, so the window's maximum matters.
std::array<double, 3> y_at(int k) {
  const double t = k * kH, a = std::exp(-t);
  return {a * a * a * std::cos(5 * t), a * a * std::sin(3 * t), a * (1 + 0.5 * std::cos(7 * t))};
}

TEST(FixedWindow, WindowSpansEtaSecondsAcrossAGap) {
  // A large V at t = 0, then small ones with a gap: M must drop exactly when t − 0 > η.
  Delayed c;
  init_paper(c);
  const std::array<double, 3> big = {1.0, 1.0, 1.0}, small = {1e-3, 1e-3, 1e-3};
  const double Vbig = c.step(0.0, big.data()).V;
  c.step(kH, small.data());
  const Sample<double> after_gap = c.step(11 * kH, small.data());  // 9 bins missed
  EXPECT_EQ(after_gap.status, unsigned{kGap});
  // Ψ ≥ e^{1−χ} min(M, M^χ) with M = V(big) while t ≤ η = 20h; the held V is V(small) after.
  const double floor_big = std::exp(1 - 1.1) * (Vbig <= 1 ? std::pow(Vbig, 1.1) : Vbig);
  EXPECT_EQ(after_gap.psi, floor_big);
  EXPECT_EQ(c.step(20 * kH, small.data()).psi, floor_big);
  EXPECT_LT(c.step(21 * kH, small.data()).psi, floor_big / 10);
}

TEST(FixedWindow, RejectedTimesHoldUAndChangeNothing) {
  Delayed a, b;
  init_paper(a);
  init_paper(b);
  const std::array<double, 3> wild = {5.0, -7.0, 9.0};
  for (int k = 0; k < 400; ++k) {
    const std::array<double, 3> y = y_at(k);
    const Sample<double> sa = a.step(k * kH, y.data()), sb = b.step(k * kH, y.data());
    ASSERT_EQ(sa.u, sb.u) << k;
    ASSERT_EQ(sa.psi, sb.psi) << k;
    if (k % 7 == 3) {  // b sees a repeated, an older and a NaN time stamp with a wild y
      for (double t : {k * kH, (k - 2.5) * kH, double(NAN)}) {
        const Sample<double> r = b.step(t, wild.data());
        ASSERT_EQ(r.status, unsigned{kTimeRejected});
        ASSERT_EQ(r.u, sb.u);
      }
    }
  }
}

TEST(FixedWindow, NonFiniteSamplesAreFlaggedHeldAndNotFed) {
  for (OnNonFinite on : {OnNonFinite::kHold, OnNonFinite::kZero}) {
    Delayed lossy, missing;
    init_paper(lossy, on);
    init_paper(missing, on);
    double last_u = 0;
    for (int k = 0; k < 400; ++k) {
      std::array<double, 3> y = y_at(k);
      if (k % 11 == 5) {
        y[k % 3] = k % 2 ? NAN : -INFINITY;
        const Sample<double> s = lossy.step(k * kH, y.data());
        EXPECT_EQ(s.status, unsigned{kNonFinite});
        EXPECT_EQ(s.u, on == OnNonFinite::kHold ? last_u : 0.0);
        EXPECT_EQ(s.V, 0.0);
        continue;  // `missing` never sees this sample
      }
      const Sample<double> a = lossy.step(k * kH, y.data()), b = missing.step(k * kH, y.data());
      ASSERT_EQ(a.u, b.u) << k;
      ASSERT_EQ(a.psi, b.psi) << k;
      ASSERT_EQ(a.status, b.status) << k;
      if (k % 11 == 6) EXPECT_EQ(a.status, unsigned{kGap});
      last_u = a.u;
    }
  }
}

}  // namespace
}  // namespace dhosmc::fixed
