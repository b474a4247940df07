// The other targets' rounding policy of src/design/interval.hpp (Boost's fesetround control with
// its operands laundered), forced here on x86-64: the same outward rounding, bit for bit, as the
// SSE policy. Boost's plain rounded_arith_std fails it under GCC (the two ends of a point product
// merged into one multiplication, docs/certificate.md "Speed").
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("rounding-math")
#endif
#define DHOSMC_INTERVAL_PORTABLE 1

#include "../../src/design/interval.hpp"
#include "interval_rounding_checks.hpp"

namespace dhosmc {
namespace {

TEST(IntervalRounding, PortablePolicyRoundsEachEndOutward) {
  interval_checks::check_point_operations<interval::I>(1);
}

}  // namespace
}  // namespace dhosmc
