// The interval operations interval_test.cpp checks, for any Boost.Interval type: the project's
// (src/design/interval.hpp, the SSE policy on x86-64) in interval_test.cpp, Boost's default
// rounding (rounded_arith_std, fesetround) in interval_boost_default_test.cpp, which is built
// with -frounding-math (tests/CMakeLists.txt) so that no compiler moves its operations across
// the mode switches. Each translation unit instantiates apply() with its own type.
#pragma once

#include <boost/numeric/interval.hpp>

namespace dhosmc::interval_test {

struct Bounds {
  double lo, hi;
};

enum class Op {
  kAdd,        // x + y
  kSub,        // x − y
  kMul,        // x × y
  kDiv,        // x ÷ y (y may contain 0)
  kSqrt,       // √x
  kSquare,     // x²
  kPow,        // x^k
  kAddScalar,  // x + y.lo
  kMulScalar,  // y.lo × x
  kScalarDiv,  // y.lo ÷ x
  kCompound,   // (x y + z)(x − y) + z² − √|z| with z = [y.lo, y.hi] + x (one expression)
};

// A thin interval is built from one double (as the library's point values are), so that both
// bounds of an operation come from the same operands and only the rounding tells them apart.
template <class I>
I make(Bounds b) {
  return b.lo == b.hi ? I(b.lo) : I(b.lo, b.hi);
}

template <class I>
Bounds bounds(const I& r) {
  return {r.lower(), r.upper()};
}

template <class I>
Bounds apply(Op op, Bounds xb, Bounds yb, int k) {
  namespace bn = boost::numeric;
  const I x = make<I>(xb), y = make<I>(yb);
  switch (op) {
    case Op::kAdd:
      return bounds(x + y);
    case Op::kSub:
      return bounds(x - y);
    case Op::kMul:
      return bounds(x * y);
    case Op::kDiv:
      return bounds(x / y);
    case Op::kSqrt:
      return bounds(bn::sqrt(x));
    case Op::kSquare:
      return bounds(bn::square(x));
    case Op::kPow:
      return bounds(bn::pow(x, k));
    case Op::kAddScalar:
      return bounds(x + yb.lo);
    case Op::kMulScalar:
      return bounds(yb.lo * x);
    case Op::kScalarDiv:
      return bounds(yb.lo / x);
    case Op::kCompound: {
      const I z = y + x;
      return bounds((x * y + z) * (x - y) + bn::square(z) - bn::sqrt(bn::abs(z)));
    }
  }
  return {0, 0};
}

/// Boost's default rounding policy (save_state<rounded_arith_std<double>>), same checking.
Bounds boost_default(Op op, Bounds x, Bounds y, int k);

}  // namespace dhosmc::interval_test
