// The interval type of the numeric certificates (numeric_certificate.cpp, sampled_certificate.cpp):
// Boost.Interval with outward rounding (rounded_arith_std switches the FPU mode per operation).
// Private to src/design. Include it after `#pragma GCC optimize("rounding-math")`, as both
// files do, so that the compiler does not fold or move operations across those switches.
#pragma once

#include <algorithm>
#include <boost/numeric/interval.hpp>
#include <cmath>

namespace dhosmc::interval {

namespace bi = boost::numeric::interval_lib;

#if defined(__x86_64__) && defined(__SSE2_MATH__)
// Boost's default control on x86-64 is C99's fesetround, which also rewrites the x87 control
// word: measured 82 % of the certificate's time (perf, the paper's n = 3 loop). Doubles are
// computed in SSE here, so the mode that matters is MXCSR's RC field: this policy sets it with
// one ldmxcsr and otherwise does what rounded_arith_std does, operation by operation. The empty
// volatile asms pin each operation between its mode switch and the next one (the compiler may
// not hoist it, reuse x·y across modes, or sink it): volatile asms keep their order, and the
// operands come out of one, the result goes through the next.
struct SseRoundedArith {
  using rounding_mode = unsigned int;
  static void set_rounding_mode(rounding_mode m) { asm volatile("ldmxcsr %0" : : "m"(m)); }
  static void get_rounding_mode(rounding_mode& m) { asm volatile("stmxcsr %0" : "=m"(m)); }
  static void downward() { set_rc(0x2000u); }
  static void upward() { set_rc(0x4000u); }
  static void to_nearest() { set_rc(0x0000u); }
  static void toward_zero() { set_rc(0x6000u); }
  void init() {}
  template <class U>
  double conv_down(const U& v) {
    return in(
        0x2000u, [](double a) { return a; }, static_cast<double>(v));
  }
  template <class U>
  double conv_up(const U& v) {
    return in(
        0x4000u, [](double a) { return a; }, static_cast<double>(v));
  }
  double add_down(double x, double y) {
    return in2(0x2000u, x, y, [](double a, double b) { return a + b; });
  }
  double sub_down(double x, double y) {
    return in2(0x2000u, x, y, [](double a, double b) { return a - b; });
  }
  double mul_down(double x, double y) {
    return in2(0x2000u, x, y, [](double a, double b) { return a * b; });
  }
  double div_down(double x, double y) {
    return in2(0x2000u, x, y, [](double a, double b) { return a / b; });
  }
  double add_up(double x, double y) {
    return in2(0x4000u, x, y, [](double a, double b) { return a + b; });
  }
  double sub_up(double x, double y) {
    return in2(0x4000u, x, y, [](double a, double b) { return a - b; });
  }
  double mul_up(double x, double y) {
    return in2(0x4000u, x, y, [](double a, double b) { return a * b; });
  }
  double div_up(double x, double y) {
    return in2(0x4000u, x, y, [](double a, double b) { return a / b; });
  }
  double median(double x, double y) {
    return in2(0x0000u, x, y, [](double a, double b) { return (a + b) / 2; });
  }
  double sqrt_down(double x) {
    return in(
        0x2000u, [](double a) { return std::sqrt(a); }, x);
  }
  double sqrt_up(double x) {
    return in(
        0x4000u, [](double a) { return std::sqrt(a); }, x);
  }
  double int_down(double x) {
    return in(
        0x2000u, [](double a) { return std::rint(a); }, x);
  }
  double int_up(double x) {
    return in(
        0x4000u, [](double a) { return std::rint(a); }, x);
  }

 private:
  static void set_rc(unsigned int rc) {
    rounding_mode m;
    get_rounding_mode(m);
    set_rounding_mode((m & ~0x6000u) | rc);
  }
  template <class F>
  static double in(unsigned int rc, F f, double x) {
    set_rc(rc);
    asm volatile("" : "+x"(x));
    double r = f(x);
    asm volatile("" : "+x"(r));
    return r;
  }
  template <class F>
  static double in2(unsigned int rc, double x, double y, F f) {
    set_rc(rc);
    asm volatile("" : "+x"(x), "+x"(y));
    double r = f(x, y);
    asm volatile("" : "+x"(r));
    return r;
  }
};
using Rounding = bi::save_state<SseRoundedArith>;
#else
using Rounding = bi::save_state<bi::rounded_arith_std<double>>;
#endif

using I = boost::numeric::interval<double, bi::policies<Rounding, bi::checking_base<double>>>;

inline double up(const I& x) {
  return x.upper();
}
inline double down(const I& x) {
  return x.lower();
}
// x^k with x^0 = 1.
inline I pw(const I& x, int k) {
  return k == 0 ? I(1.0) : boost::numeric::pow(x, k);
}
// max |x| over the interval.
inline double mag(const I& x) {
  return std::max(std::abs(x.lower()), std::abs(x.upper()));
}
inline bool is_empty(const I& x) {
  return !(x.lower() <= x.upper());
}

}  // namespace dhosmc::interval
