// What both interval rounding policies of src/design/interval.hpp must give (the SSE policy of
// x86-64 and the portable one of other targets, tested on x86-64 through DHOSMC_INTERVAL_PORTABLE):
// for point operands, each end of a + b, a − b, a·b, a/b, √a is the exact result rounded down
// and up, decided independently by error-free transformations in round-to-nearest (TwoSum and
// fma residuals). A policy whose compiler merged the two ends into one operation (one rounding
// for both) fails here. Include after the rounding-math pragma and interval.hpp.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dhosmc::interval_checks {

// [RD(v), RU(v)] of the exact v = p + (sign of the error) from the nearest p.
inline void expect_tight(double lo, double hi, double p, double err_sign, const char* what,
                         double a, double b) {
  const double want_lo = err_sign < 0 ? std::nextafter(p, -INFINITY) : p;
  const double want_hi = err_sign > 0 ? std::nextafter(p, INFINITY) : p;
  EXPECT_EQ(lo, want_lo) << what << " " << std::hexfloat << a << " " << b;
  EXPECT_EQ(hi, want_hi) << what << " " << std::hexfloat << a << " " << b;
}

template <class Ival>
void check_point_operations(unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> mant(-1, 1), expo(-30, 30);
  int inexact = 0;
  for (int t = 0; t < 4000; ++t) {
    const double a = mant(gen) * std::exp2(std::round(expo(gen)));
    const double b = mant(gen) * std::exp2(std::round(expo(gen)));
    if (a == 0 || b == 0) continue;
    {
      const Ival r = Ival(a) + Ival(b);
      const double p = a + b, bb = p - a, e = (a - (p - bb)) + (b - bb);  // TwoSum
      expect_tight(r.lower(), r.upper(), p, e, "+", a, b);
      inexact += e != 0;
    }
    {
      const Ival r = Ival(a) - Ival(b);
      const double p = a - b, bb = p - a, e = (a - (p - bb)) + (-b - bb);
      expect_tight(r.lower(), r.upper(), p, e, "-", a, b);
    }
    {
      const Ival r = Ival(a) * Ival(b);
      const double p = a * b;
      expect_tight(r.lower(), r.upper(), p, std::fma(a, b, -p), "*", a, b);
    }
    {
      const Ival r = Ival(a) / Ival(b);
      const double q = a / b;
      const double rem = std::fma(-q, b, a);  // a − q b, exact: sign(a/b − q) = sign(rem)·sign(b)
      expect_tight(r.lower(), r.upper(), q, b > 0 ? rem : -rem, "/", a, b);
    }
    {
      const double x = std::abs(a);
      const Ival r = boost::numeric::sqrt(Ival(x));
      const double s = std::sqrt(x);
      expect_tight(r.lower(), r.upper(), s, std::fma(-s, s, x), "sqrt", x, 0);
    }
  }
  EXPECT_GT(inexact, 1000);  // most sums round: the test distinguishes the ends
}

}  // namespace dhosmc::interval_checks
