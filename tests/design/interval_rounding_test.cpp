// The interval type of the certificates (src/design/interval.hpp) as they are built on x86-64:
// its SSE rounding policy gives each end of every point operation rounded outward, tightly.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("rounding-math")
#endif

#include "../../src/design/interval.hpp"
#include "interval_rounding_checks.hpp"

namespace dhosmc {
namespace {

TEST(IntervalRounding, CertificatePolicyRoundsEachEndOutward) {
  interval_checks::check_point_operations<interval::I>(1);
}

}  // namespace
}  // namespace dhosmc
