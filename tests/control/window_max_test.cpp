#include "dhosmc/control/window_max.hpp"
#include "dhosmc/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace dhosmc {
namespace {

TEST(SlidingWindowMax, EqualsBruteForceOnRandomSequences) {
  std::mt19937_64 rng(1);
  for (std::size_t L : {1, 2, 3, 7, 21, 64}) {
    for (int pattern = 0; pattern < 4; ++pattern) {
      SlidingWindowMax w(L);
      std::vector<double> seq;
      for (int k = 0; k < 2000; ++k) {
        double v = std::uniform_real_distribution<>(0, 1)(rng);
        if (pattern == 1) v = -k + v;             // decreasing: every value kept
        if (pattern == 2) v = k + v;              // increasing: only the last
        if (pattern == 3) v = std::floor(4 * v);  // many ties
        seq.push_back(v);
        const double got = w.push(v);
        const std::size_t lo = seq.size() > L ? seq.size() - L : 0;
        const double want = *std::max_element(seq.begin() + lo, seq.end());
        ASSERT_EQ(got, want) << "L=" << L << " k=" << k;
        ASSERT_EQ(w.max(), want);
      }
    }
  }
}

TEST(SlidingWindowMax, ResetForgetsThePast) {
  SlidingWindowMax w(5);
  w.push(10);
  w.push(3);
  w.reset();
  EXPECT_EQ(w.push(1), 1);
}

TEST(SlidingWindowMax, RejectsEmptyWindow) {
  EXPECT_THROW(SlidingWindowMax{0}, dhosmc::InputError);
}

}  // namespace
}  // namespace dhosmc
