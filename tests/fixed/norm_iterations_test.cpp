// The norm's documented worst case, kNormWorstIterations<T>: a cheap deterministic subset of the
// adversarial search of fixed_test_util.hpp (the full search: norm_search.cpp, `ctest -C
// fixed_search -L fixed_search`). The kernel's limit flag DHOSMC_STATUS_NORM_LIMIT must never be
// set.
#include <gtest/gtest.h>

#include <cstdio>

#include "dhosmc/fixed/homogeneous_norm.hpp"
#include "fixed_test_util.hpp"

namespace dhosmc::fixed {
namespace {

using test::fixed::SearchResult;

template <class T>
void check_subset(const char* label) {
  SearchResult r;
  for (int n : {1, 2, 3, 4, 6, 8, 12, 20})
    test::fixed::iteration_search<T>(n, n <= 3 ? 60 : 24, 1, 2, 3, r);
  std::printf("[%s] %lld cases: max %d iterations (%s), bound %d\n", label, r.cases,
              r.max_iterations, r.worst.c_str(), kNormWorstIterations<T>);
  EXPECT_GT(r.cases, 5000);
  EXPECT_EQ(r.limit_hits, 0);
  EXPECT_EQ(r.bad, 0);
  EXPECT_LE(r.max_iterations, kNormWorstIterations<T>) << r.worst;
}

TEST(FixedNormIterations, DoubleWithinTheDocumentedWorstCase) {
  check_subset<double>("double");
}

TEST(FixedNormIterations, FloatWithinTheDocumentedWorstCase) {
  check_subset<float>("float");
}

// The closed loop's case: a warm start from the previous sample takes a few iterations.
TEST(FixedNormIterations, WarmStartsAlongASmoothPathAreCheap) {
  HomogeneousNorm<float, 3> V;
  std::array<float, 9> P;
  const Matrix Pd = test::paper_P();
  for (int i = 0; i < 9; ++i) P[i] = static_cast<float>(Pd(i / 3, i % 3));
  ASSERT_EQ(V.init(P), Status::kOk);
  float guess = 0;
  int worst = 0, smooth = 0;
  for (int k = 1; k < 2000; ++k) {  // y = D_r(e^{−t/2}) w(t), w turning
    const double t = 5e-3 * k, a = std::exp(-0.5 * t);
    const std::array<float, 3> y = {static_cast<float>(a * a * a * std::cos(t)),
                                    static_cast<float>(a * a * std::sin(2 * t)),
                                    static_cast<float>(a * (1 + 0.5 * std::cos(3 * t)))};
    int it = 0;
    const float v = V(y, guess, &it);
    // V changing by ≤ 2% from the guess: Newton's steps d ~ 2e-2, 1e-3, 2e-6 (< 2^-14: stop).
    if (k > 1 && std::abs(v / guess - 1) <= 0.02f) {
      worst = std::max(worst, it);
      ++smooth;
    }
    guess = v;
  }
  EXPECT_GT(smooth, 1000);
  EXPECT_LE(worst, 3);
}

}  // namespace
}  // namespace dhosmc::fixed
