// The reference of interval_test.cpp: Boost.Interval's default rounding (rounded_arith_std, which
// sets the mode by fesetround per operation). This file is built with -frounding-math
// (tests/CMakeLists.txt), GCC's and clang's, so that the compiler keeps each operation between
// its mode switches; it must not include src/design/interval.hpp (the project's policy is
// tested as the library compiles it, in interval_test.cpp).
#include <gtest/gtest.h>

#include <cfenv>
#include <cmath>

#include "interval_ops.hpp"

namespace dhosmc::interval_test {

namespace bi = boost::numeric::interval_lib;
using Default = boost::numeric::interval<
    double, bi::policies<bi::save_state<bi::rounded_arith_std<double>>, bi::checking_base<double>>>;

Bounds boost_default(Op op, Bounds x, Bounds y, int k) {
  return apply<Default>(op, x, y, k);
}

namespace {

// By hand: 0.1 + 0.2 is exactly halfway between the doubles 0.3 and its successor (the two
// neighbours of 0.3000000000000000166533…, each 2.775…e-17 away), and 1/3 lies strictly between
// two doubles: each interval is those two neighbours, and the mode is nearest again afterwards.
TEST(IntervalBoostDefault, HandComputedEnclosuresAndTheModeRestored) {
  volatile double a = 0.1, b = 0.2, one = 1.0, three = 3.0;
  const Bounds s = boost_default(Op::kAdd, {a, a}, {b, b}, 0);
  EXPECT_EQ(s.lo, 0.3);
  EXPECT_EQ(s.hi, std::nextafter(0.3, 1.0));
  const Bounds q = boost_default(Op::kDiv, {one, one}, {three, three}, 0);
  EXPECT_EQ(q.lo, 0x1.5555555555555p-2);  // 1/3 = 0x1.555…p-2: cut after 52 bits, and one up
  EXPECT_EQ(q.hi, 0x1.5555555555556p-2);
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
  volatile double tiny = 0x1p-53;
  EXPECT_EQ(one + tiny, 1.0);  // a tie, to even: nearest, not upward
}

}  // namespace
}  // namespace dhosmc::interval_test
