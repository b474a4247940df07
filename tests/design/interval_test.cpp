// The certificates' intervals (src/design/interval.hpp: on x86-64 a policy that sets only MXCSR's
// rounding, with volatile-asm barriers) against Boost's default rounding (fesetround per
// operation, interval_boost_default_test.cpp) and against exact arithmetic: for thousands of
// random and hard operands (every decade, subnormals, near 0, huge, mixed signs, thin intervals
// whose two bounds differ only by the rounding) each result contains Boost's, and both are the
// exact range rounded outwards, bound by bound. This file is compiled as the library compiles
// numeric_certificate.cpp: GCC with rounding-math, clang with nothing (the barriers alone).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("rounding-math")
#endif

#include "../../src/design/interval.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/multiprecision/cpp_int.hpp>
#include <cfenv>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "interval_ops.hpp"

namespace dhosmc::interval_test {
namespace {

using boost::multiprecision::cpp_int;
using dhosmc::interval::I;
constexpr double kInf = std::numeric_limits<double>::infinity();

// An exact dyadic number m·2^e: doubles, their sums and products (no rounding, no range limit).
struct Dy {
  cpp_int m;
  long e = 0;
};

Dy dy(double d) {  // d finite
  int ex = 0;
  const double f = std::frexp(d, &ex);  // d = f·2^ex, |f| in [0.5, 1): f·2^53 is an integer
  return {cpp_int(static_cast<long long>(std::ldexp(f, 53))), static_cast<long>(ex) - 53};
}
Dy operator-(const Dy& a) {
  return {-a.m, a.e};
}
Dy operator+(const Dy& a, const Dy& b) {
  const long e = std::min(a.e, b.e);
  return {(a.m << static_cast<unsigned>(a.e - e)) + (b.m << static_cast<unsigned>(b.e - e)), e};
}
Dy operator-(const Dy& a, const Dy& b) {
  return a + (-b);
}
Dy operator*(const Dy& a, const Dy& b) {
  return {a.m * b.m, a.e + b.e};
}
int sign(const Dy& a) {
  return a.m.sign();
}
// sign(d − X) for a double d (±inf too) and an exact X.
int cmp(double d, const Dy& X) {
  if (std::isinf(d)) return d > 0 ? 1 : -1;
  return sign(dy(d) - X);
}
Dy power(const Dy& a, int k) {
  Dy r{cpp_int(1), 0};
  for (int i = 0; i < k; ++i) r = r * a;
  return r;
}

// The largest double d with c(d) ≤ 0, c(d) = sign(d − X) for an exact X, from a guess within a
// few ulps (or ±inf: then from ±DBL_MAX): −inf when X < −DBL_MAX, DBL_MAX when X > DBL_MAX.
template <class C>
double round_down(double guess, C c) {
  double d = std::isinf(guess) ? std::copysign(DBL_MAX, guess) : guess;
  while (c(d) > 0) d = std::nextafter(d, -kInf);
  for (;;) {
    const double up = std::nextafter(d, kInf);
    if (std::isinf(up) || c(up) > 0) return d;
    d = up;
  }
}
// The smallest double d with c(d) ≥ 0.
template <class C>
double round_up(double guess, C c) {
  return -round_down(-guess, [&](double d) { return -c(-d); });
}
// A guess near X (its top 62 bits).
double approx(const Dy& X) {
  if (X.m == 0) return 0.0;
  const cpp_int a = abs(X.m);
  const unsigned bits = boost::multiprecision::msb(a) + 1, s = bits > 62 ? bits - 62 : 0;
  const double g = std::ldexp(static_cast<double>(static_cast<unsigned long long>(a >> s)),
                              static_cast<int>(X.e + static_cast<long>(s)));
  return X.m.sign() < 0 ? -g : g;
}
double rd(const Dy& X) {
  return round_down(approx(X), [&](double d) { return cmp(d, X); });
}
double ru(const Dy& X) {
  return round_up(approx(X), [&](double d) { return cmp(d, X); });
}
// sign(d − a/b), b ≠ 0: d − a/b = (d b − a)/b.
int cmp_quotient(double d, double a, double b) {
  if (std::isinf(d)) return d > 0 ? 1 : -1;
  return sign(dy(d) * dy(b) - dy(a)) * (b > 0 ? 1 : -1);
}
double rd_div(double a, double b) {
  return round_down(a / b, [&](double d) { return cmp_quotient(d, a, b); });
}
double ru_div(double a, double b) {
  return round_up(a / b, [&](double d) { return cmp_quotient(d, a, b); });
}
// sign(d − √a), a ≥ 0.
int cmp_sqrt(double d, double a) {
  if (std::isinf(d)) return d > 0 ? 1 : -1;
  if (d < 0) return -1;
  return sign(dy(d) * dy(d) - dy(a));
}
double rd_sqrt(double a) {
  return round_down(std::sqrt(a), [&](double d) { return cmp_sqrt(d, a); });
}
double ru_sqrt(double a) {
  return round_up(std::sqrt(a), [&](double d) { return cmp_sqrt(d, a); });
}

// Operands: random over every binade (subnormals included), near 1, near 0, and hard values.
struct Operands {
  std::mt19937_64 g{20261222};
  std::vector<double> hard;
  Operands() {
    const double dm = std::numeric_limits<double>::denorm_min();
    for (double v : {0.0,
                     dm,
                     2 * dm,
                     3 * dm,
                     DBL_MIN - dm,
                     DBL_MIN,
                     std::nextafter(DBL_MIN, 1.0),
                     0x1p-537,
                     0x1p-538,
                     0x1.fffffffffffffp-1,
                     1.0,
                     std::nextafter(1.0, 2.0),
                     3.0,
                     0.1,
                     1.0 / 3.0,
                     1e-150,
                     1e150,
                     1e-300,
                     1e300,
                     0x1p512,
                     0x1p511,
                     310.4,
                     0.0302,
                     std::sqrt(DBL_MAX),
                     DBL_MAX / 2,
                     std::nextafter(DBL_MAX, 0.0),
                     DBL_MAX})
      hard.push_back(v);
  }
  double any() {
    const double sgn = g() >> 63 ? -1.0 : 1.0;
    switch (g() % 5) {
      case 0: {  // any binade: mantissa in [1, 2), exponent −1074 … 1023
        const double m = 1.0 + static_cast<double>(g() >> 12) * 0x1p-52;
        return sgn * std::ldexp(m, static_cast<int>(g() % 2098) - 1074);
      }
      case 1: {  // 60 decades around 1
        const double m = 1.0 + static_cast<double>(g() >> 12) * 0x1p-52;
        return sgn * std::ldexp(m, static_cast<int>(g() % 200) - 100);
      }
      case 2:  // subnormal: a random bit pattern below 2^-1022
        return sgn * std::ldexp(static_cast<double>(g() >> 12), -1074);
      case 3:  // small integers: exact results
        return sgn * static_cast<double>(g() % 64);
      default:
        return sgn * hard[g() % hard.size()];
    }
  }
  // A thin interval half of the time (one double: the two bounds differ only by rounding), else
  // two operands in order.
  Bounds interval() {
    const double a = any();
    if (g() % 2) return {a, a};
    const double b = g() % 3 ? any() : a * (1.0 - 0x1p-40);  // a narrow one now and then
    return {std::min(a, b), std::max(a, b)};
  }
};

Bounds project(Op op, Bounds x, Bounds y, int k) {
  return apply<I>(op, x, y, k);
}

// The exact range's outward rounding: the tightest enclosure. For ops with a correctly rounded
// bound per endpoint (+, −, ×, ÷ by an interval without 0, √, x², and the scalar forms).
Bounds tight(Op op, Bounds x, Bounds y) {
  const double xs[2] = {x.lo, x.hi}, ys[2] = {y.lo, y.hi};
  Bounds r{kInf, -kInf};
  const auto cover = [&](double lo, double hi) {
    r.lo = std::min(r.lo, lo);
    r.hi = std::max(r.hi, hi);
  };
  switch (op) {
    case Op::kAdd:
      return {rd(dy(x.lo) + dy(y.lo)), ru(dy(x.hi) + dy(y.hi))};
    case Op::kAddScalar:
      return {rd(dy(x.lo) + dy(y.lo)), ru(dy(x.hi) + dy(y.lo))};
    case Op::kSub:
      return {rd(dy(x.lo) - dy(y.hi)), ru(dy(x.hi) - dy(y.lo))};
    case Op::kMul:
    case Op::kMulScalar:
      for (double a : xs)
        for (double b : ys) {
          if (op == Op::kMulScalar) b = y.lo;
          const Dy p = dy(a) * dy(b);
          cover(rd(p), ru(p));
        }
      return r;
    case Op::kDiv:  // 0 ∉ y
      for (double a : xs)
        for (double b : ys) cover(rd_div(a, b), ru_div(a, b));
      return r;
    case Op::kScalarDiv:  // 0 ∉ x
      for (double b : xs) cover(rd_div(y.lo, b), ru_div(y.lo, b));
      return r;
    case Op::kSqrt:  // x.hi ≥ 0; Boost clips a negative lower bound to 0
      return {x.lo > 0 ? rd_sqrt(x.lo) : 0.0, ru_sqrt(x.hi)};
    case Op::kSquare:
      if (x.lo < 0 && x.hi > 0)
        return {0.0, std::max(ru(dy(x.lo) * dy(x.lo)), ru(dy(x.hi) * dy(x.hi)))};
      for (double a : xs) cover(rd(dy(a) * dy(a)), ru(dy(a) * dy(a)));
      return r;
    default:
      return {NAN, NAN};
  }
}

// lo ≤ X ≤ hi exactly.
bool contains(Bounds b, const Dy& X) {
  return cmp(b.lo, X) <= 0 && cmp(b.hi, X) >= 0;
}

std::string show(Op op, Bounds x, Bounds y, Bounds got, Bounds want) {
  char s[400];
  std::snprintf(s, sizeof s, "op %d x [%a, %a] y [%a, %a]: [%a, %a], expected [%a, %a]",
                static_cast<int>(op), x.lo, x.hi, y.lo, y.hi, got.lo, got.hi, want.lo, want.hi);
  return s;
}

// Boost's result inside the project's: the project's interval may be wider, never narrower.
bool encloses(Bounds outer, Bounds inner) {
  return outer.lo <= inner.lo && outer.hi >= inner.hi;
}

TEST(Interval, TheProjectsPolicyIsBoostsDefaultAndTheExactRangeRoundedOutwards) {
  Operands gen;
  long checked = 0, inexact_thin = 0, equal = 0, subnormal = 0, overflow = 0;
  const Op ops[] = {Op::kAdd,    Op::kSub,       Op::kMul,       Op::kDiv,      Op::kSqrt,
                    Op::kSquare, Op::kAddScalar, Op::kMulScalar, Op::kScalarDiv};
  for (int trial = 0; trial < 20000; ++trial) {
    for (Op op : ops) {
      Bounds x = gen.interval(), y = gen.interval();
      if (op == Op::kSqrt) x = {x.lo, std::abs(x.hi)};
      if (op == Op::kDiv && y.lo <= 0 && y.hi >= 0) y = {y.hi + 1.0, y.hi + 2.0};  // 0 ∉ y here
      if (op == Op::kScalarDiv && x.lo <= 0 && x.hi >= 0) x = {x.hi + 1.0, x.hi + 2.0};
      const Bounds p = project(op, x, y, 0), b = boost_default(op, x, y, 0), t = tight(op, x, y);
      ASSERT_TRUE(encloses(p, b)) << show(op, x, y, p, b);
      // Both are the tightest enclosure: each bound the exact one rounded outwards.
      ASSERT_TRUE(p.lo == t.lo && p.hi == t.hi) << "project " << show(op, x, y, p, t);
      ASSERT_TRUE(b.lo == t.lo && b.hi == t.hi) << "default " << show(op, x, y, b, t);
      equal += p.lo == b.lo && p.hi == b.hi;
      ++checked;
      // On thin operands the exact result is one number: an inexact one lies strictly inside
      // (outward rounding), which a compiler merging the two roundings would break.
      if (x.lo == x.hi && y.lo == y.hi && p.lo != p.hi) {
        ++inexact_thin;
        ASSERT_EQ(std::nextafter(p.lo, kInf), p.hi) << show(op, x, y, p, t);
      }
      subnormal +=
          (p.lo != 0 && std::abs(p.lo) < DBL_MIN) || (p.hi != 0 && std::abs(p.hi) < DBL_MIN);
      overflow += std::isinf(p.lo) || std::isinf(p.hi);
    }
  }
  std::printf(
      "%ld results (%ld equal to Boost's), %ld inexact thin ones, %ld with a subnormal "
      "bound, %ld overflowing\n",
      checked, equal, inexact_thin, subnormal, overflow);
  EXPECT_EQ(equal, checked);
  EXPECT_GT(inexact_thin, 20000);  // the operands exercise the rounding, the ranges and the edges
  EXPECT_GT(subnormal, 1000);
  EXPECT_GT(overflow, 1000);
}

// x^k (Boost's repeated directed multiplication: an enclosure, not the tightest) and a compound
// expression: the project's result contains Boost's and the exact values, at the endpoints (x^k
// is monotone on each sign) and at points of the compound's box.
TEST(Interval, PowersAndACompoundExpressionContainTheExactValues) {
  Operands gen;
  long checked = 0, equal = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const Bounds x = gen.interval(), y = gen.interval();
    const int k = 1 + trial % 12;  // Boost's pow(x, 0) is empty at x = 0: pw() handles 0
    const Bounds p = project(Op::kPow, x, y, k), b = boost_default(Op::kPow, x, y, k);
    ASSERT_TRUE(encloses(p, b)) << k << " " << show(Op::kPow, x, y, p, b);
    equal += p.lo == b.lo && p.hi == b.hi;
    for (double a : {x.lo, x.hi})
      ASSERT_TRUE(contains(p, power(dy(a), k))) << k << show(Op::kPow, x, y, p, b);
    if (k % 2 == 0 && x.lo < 0 && x.hi > 0 && k > 0) {
      ASSERT_TRUE(contains(p, dy(0.0)));
    }
    EXPECT_EQ(dhosmc::interval::pw(make<I>(x), 0).lower(), 1.0);
    EXPECT_EQ(dhosmc::interval::pw(make<I>(x), 0).upper(), 1.0);
    // The compound (x y + z)(x − y) + z² − √|z|, z = y + x, with moderate operands (no overflow).
    Bounds cx = x, cy = y;
    for (Bounds* c : {&cx, &cy})
      if (!(std::abs(c->lo) < 1e60 && std::abs(c->hi) < 1e60))
        *c = {c->lo * 0x1p-900, c->hi * 0x1p-900};
    const Bounds pc = project(Op::kCompound, cx, cy, 0),
                 bc = boost_default(Op::kCompound, cx, cy, 0);
    ASSERT_TRUE(encloses(pc, bc)) << show(Op::kCompound, cx, cy, pc, bc);
    equal += pc.lo == bc.lo && pc.hi == bc.hi;
    for (double xv : {cx.lo, cx.hi})
      for (double yv : {cy.lo, cy.hi}) {
        const Dy X = dy(xv), Y = dy(yv), Z = Y + X, az = sign(Z) < 0 ? -Z : Z;
        const Dy A = (X * Y + Z) * (X - Y) + Z * Z;  // the value is A − √|z|
        // lo ≤ A − √|z| ⇔ √|z| ≤ A − lo; hi ≥ A − √|z| ⇔ √|z| ≥ A − hi (squared where ≥ 0).
        const Dy D_lo = A - dy(pc.lo), D_hi = A - dy(pc.hi);
        ASSERT_TRUE(std::isfinite(pc.lo) && std::isfinite(pc.hi))
            << show(Op::kCompound, cx, cy, pc, bc);
        ASSERT_TRUE(sign(D_lo) >= 0 && sign(D_lo * D_lo - az) >= 0)
            << show(Op::kCompound, cx, cy, pc, bc);
        ASSERT_TRUE(sign(D_hi) <= 0 || sign(D_hi * D_hi - az) <= 0)
            << show(Op::kCompound, cx, cy, pc, bc);
      }
    checked += 2;
  }
  EXPECT_EQ(equal, checked);
}

// ÷ by an interval holding 0 and √ of a negative interval: the conventions, the same in both.
TEST(Interval, DivisionByZeroAndSquareRootsOfNegativesAsBoostsDefault) {
  const Bounds one{1.0, 1.0}, around{-1e-300, 3.0}, upper_zero{-2.0, 0.0};
  const Bounds w = project(Op::kDiv, one, around, 0);
  EXPECT_EQ(w.lo, -kInf);  // 1/y for y → 0⁻ and 0⁺
  EXPECT_EQ(w.hi, kInf);
  const Bounds h = project(Op::kDiv, one, upper_zero, 0),
               hb = boost_default(Op::kDiv, one, upper_zero, 0);
  EXPECT_EQ(h.hi, -0.5);  // 1/[−2, 0] = (−inf, −1/2]
  EXPECT_EQ(h.lo, -kInf);
  EXPECT_TRUE(h.lo == hb.lo && h.hi == hb.hi);
  const Bounds s = project(Op::kSqrt, {-4.0, 2.0}, one, 0);
  EXPECT_EQ(s.lo, 0.0);
  EXPECT_EQ(s.hi, ru_sqrt(2.0));
  EXPECT_TRUE(interval::is_empty(boost::numeric::sqrt(I(-4.0, -1.0))));
  EXPECT_TRUE(interval::is_empty(boost::numeric::intersect(I(1.0, 2.0), I(3.0, 4.0))));
  EXPECT_EQ(interval::mag(I(-5.0, 3.0)), 5.0);
}

// The rounding mode is the caller's again after every operation (save_state), MXCSR's other
// control bits untouched, and an operation after a mode-switching one (√, whose lower bound is taken
// downward) rounds upward again: 1 + 2^-60 is the successor of 1 above, 1 below.
TEST(Interval, TheCallersRoundingIsRestoredAndTheModeSwitchesAreInOrder) {
  volatile double v_one = 1.0, v_tiny = 0x1p-60, v_two = 2.0;
  const double one = v_one, tiny = v_tiny, two = v_two;  // not constants to the compiler
#if defined(__x86_64__) && defined(__SSE2_MATH__)
  unsigned before = 0, after = 0;
  asm volatile("stmxcsr %0" : "=m"(before));
#endif
  for (int i = 0; i < 100; ++i) {
    const I r = boost::numeric::sqrt(I(two));
    EXPECT_EQ(r.lower(), rd_sqrt(2.0));
    EXPECT_EQ(r.upper(), ru_sqrt(2.0));
    const I s = I(one) + I(tiny);
    EXPECT_EQ(s.lower(), 1.0);
    EXPECT_EQ(s.upper(), std::nextafter(1.0, 2.0));
    EXPECT_EQ(v_one + v_tiny, 1.0);  // back to nearest
  }
#if defined(__x86_64__) && defined(__SSE2_MATH__)
  asm volatile("stmxcsr %0" : "=m"(after));
  // The control bits (rounding, masks, FTZ, DAZ); the exception flags (bits 0–5) are sticky:
  // the inexact sums above set PE, unless an earlier test in the same process already had.
  EXPECT_EQ(before & ~0x3Fu, after & ~0x3Fu);
#endif
  EXPECT_EQ(std::fegetround(), FE_TONEAREST);
}

}  // namespace
}  // namespace dhosmc::interval_test
