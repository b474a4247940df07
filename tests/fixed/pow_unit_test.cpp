// The float kernel's M^χ of eq. (Psi) (pow_unit, in place of powf) against double's pow on every
// 997th float in (0, 1] and χ from just above 1 to 1e30: within (2 + χ) ulp (the log's rounding
// is multiplied by χ), exact at M = 0, M = 1 and powers of two with an exact result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "dhosmc/fixed/kernels.hpp"

namespace dhosmc::fixed {
namespace {

float from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

TEST(FixedPowUnit, WithinAFewUlpOfDoublePow) {
  const double chis[] = {1.0000001, 1.05, 1.1, 1.5, 2, 3.7, 10, 100, 1000, 1e6, 1e30};
  for (double cd : chis) {
    const float chi = static_cast<float>(cd);
    double worst = 0;
    for (std::uint32_t b = 1; b <= 0x3f800000u; b += 997) {
      const float M = from_bits(b);
      const double ref = std::pow(static_cast<double>(M), static_cast<double>(chi));
      const float r = kernel_float::pow_unit(M, chi);
      // ulp of the result, the least subnormal below the normal range
      const double ulp = ref < 0x1p-126 ? 0x1p-149 : std::ldexp(1.0, std::ilogb(ref) - 23);
      worst = std::max(worst, std::fabs(r - ref) / ulp);
    }
    std::printf("chi = %g: worst %.2f ulp\n", cd, worst);
    EXPECT_LE(worst, 2.0 + cd) << "chi = " << cd;
    if (cd <= 2) EXPECT_LE(worst, 3.0) << "chi = " << cd;
  }
  EXPECT_EQ(kernel_float::pow_unit(1.0f, 1.1f), 1.0f);
  EXPECT_EQ(kernel_float::pow_unit(0.0f, 1.1f), 0.0f);
  EXPECT_EQ(kernel_float::pow_unit(1e-30f, 1e30f), 0.0f);
  // The delayed floor e^{1−χ} min(M, M^χ) uses it below M = 1 and M itself above.
  EXPECT_EQ(kernel_float::delayed_floor(4.0f, 1.5f, 0.5f), 2.0f);
  EXPECT_EQ(kernel_float::delayed_floor(0.25f, 1.5f, 0.5f), 0.0625f);
}

}  // namespace
}  // namespace dhosmc::fixed
