// The consistent discretization's step (the implicit solve of s, then u) allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"

namespace dhosmc {
namespace {

TEST(NoAllocation, ConsistentControllerSteps) {
  DelayedHosmc d(DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                    .chi = 1.1,
                                    .eta = 0.1,
                                    .discretization = IlfDiscretization::kConsistent,
                                    .step = 5e-3});
  Hosmc h(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                      .v_min = 0.1,
                      .discretization = IlfDiscretization::kConsistent,
                      .step = 5e-3});
  std::mt19937_64 rng(2);
  std::vector<Vector> ys;
  for (int k = 0; k < 200; ++k) ys.push_back(test::random_direction(3, rng) * std::exp(-0.05 * k));
  double acc = 0;
  {
    test::CountingScope scope;
    for (std::size_t k = 0; k < ys.size(); ++k)
      acc += d.step(k * 5e-3, ys[k]).u + h.step(k * 5e-3, ys[k]).u;
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace dhosmc
