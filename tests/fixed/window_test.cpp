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
