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

// DHOSMC_INTERVAL_PORTABLE forces the other targets' policy (for its test on x86-64).
#if defined(__x86_64__) && defined(__SSE2_MATH__) && !defined(DHOSMC_INTERVAL_PORTABLE)
// Boost's default control on x86-64 is C99's fesetround, which also rewrites the x87 control
// word: measured 82 % of the certificate's time (perf, the paper's n = 3 loop). Doubles are
// computed in SSE here, so the mode that matters is MXCSR's RC field. This policy works as
// Boost's rounded_arith_opp: the mode is upward for the object's life (one ldmxcsr, from the
// MXCSR read once at construction), a lower bound is −((−x) op y) rounded up, which is x op y
// rounded down exactly (IEEE rounding is symmetric), and only sqrt_down, int_down and median
// switch. The empty volatile asms pin each operation after its mode switch and before the next
// one (volatile asms keep their order; the operands come out of one, the result goes through
// the next), so the compiler cannot hoist, merge or sink it.
class SseRoundedArith {
 public:
  using rounding_mode = unsigned int;
  SseRoundedArith() { get_rounding_mode(csr_); }
  static void set_rounding_mode(rounding_mode m) { asm volatile("ldmxcsr %0" : : "m"(m)); }
  static void get_rounding_mode(rounding_mode& m) { asm volatile("stmxcsr %0" : "=m"(m)); }
  void init() { upward(); }
  void downward() { set_rc(0x2000u); }
  void upward() { set_rc(0x4000u); }
  void to_nearest() { set_rc(0x0000u); }
  void toward_zero() { set_rc(0x6000u); }
  template <class U>
  double conv_down(const U& v) {
    return pass(static_cast<double>(v));  // double → double: exact
  }
  template <class U>
  double conv_up(const U& v) {
    return pass(static_cast<double>(v));
  }
  double add_down(double x, double y) {
    return -up2(-x, -y, [](double a, double b) { return a + b; });
  }
  double sub_down(double x, double y) {
    return -up2(-x, y, [](double a, double b) { return a + b; });
  }
  double mul_down(double x, double y) {
    return -up2(-x, y, [](double a, double b) { return a * b; });
  }
  double div_down(double x, double y) {
    return -up2(-x, y, [](double a, double b) { return a / b; });
  }
  double add_up(double x, double y) {
    return up2(x, y, [](double a, double b) { return a + b; });
  }
  double sub_up(double x, double y) {
    return up2(x, y, [](double a, double b) { return a - b; });
  }
  double mul_up(double x, double y) {
    return up2(x, y, [](double a, double b) { return a * b; });
  }
  double div_up(double x, double y) {
    return up2(x, y, [](double a, double b) { return a / b; });
  }
  double median(double x, double y) {
    return switched(0x0000u, x, y, [](double a, double b) { return (a + b) / 2; });
  }
  double sqrt_down(double x) {
    return switched(0x2000u, x, 0.0, [](double a, double) { return std::sqrt(a); });
  }
  double sqrt_up(double x) {
    return up2(x, 0.0, [](double a, double) { return std::sqrt(a); });
  }
  double int_down(double x) {
    return switched(0x2000u, x, 0.0, [](double a, double) { return std::rint(a); });
  }
  double int_up(double x) {
    return up2(x, 0.0, [](double a, double) { return std::rint(a); });
  }

 private:
  rounding_mode csr_;
  void set_rc(unsigned int rc) { set_rounding_mode((csr_ & ~0x6000u) | rc); }
  static double pass(double x) {
    asm volatile("" : "+x"(x));
    return x;
  }
  // f in the object's upward mode.
  template <class F>
  static double up2(double x, double y, F f) {
    asm volatile("" : "+x"(x), "+x"(y));
    double r = f(x, y);
    asm volatile("" : "+x"(r));
    return r;
  }
  // f in mode rc, then upward again.
  template <class F>
  double switched(unsigned int rc, double x, double y, F f) {
    set_rc(rc);
    const double r = up2(x, y, f);
    upward();
    return r;
  }
};
using Rounding = bi::save_state<SseRoundedArith>;
#else
// Boost's rounded_arith_std switches the mode (fesetround) and then computes x op y, but GCC does
// not treat arithmetic as reading the mode, -frounding-math notwithstanding: the two ends of a
// point interval's product, the same x * y, were merged into one multiplication done upward
// (measured with this branch forced on x86-64: I(a) * I(b) = [RU(ab), RU(ab)], a lower bound too
// high, so a divisor's lower end too high and a quotient's upper end too low). Each operand is
// read from a volatile after the switch, so each end is its own operation in its own mode.
class LaunderedRoundedArith : public bi::rounded_arith_std<double> {
 public:
  double add_down(double x, double y) { return down(), done(fresh(x) + fresh(y)); }
  double sub_down(double x, double y) { return down(), done(fresh(x) - fresh(y)); }
  double mul_down(double x, double y) { return down(), done(fresh(x) * fresh(y)); }
  double div_down(double x, double y) { return down(), done(fresh(x) / fresh(y)); }
  double add_up(double x, double y) { return up(), done(fresh(x) + fresh(y)); }
  double sub_up(double x, double y) { return up(), done(fresh(x) - fresh(y)); }
  double mul_up(double x, double y) { return up(), done(fresh(x) * fresh(y)); }
  double div_up(double x, double y) { return up(), done(fresh(x) / fresh(y)); }
  double median(double x, double y) { return this->to_nearest(), done((fresh(x) + fresh(y)) / 2); }
  double sqrt_down(double x) { return down(), done(std::sqrt(fresh(x))); }
  double sqrt_up(double x) { return up(), done(std::sqrt(fresh(x))); }
  double int_down(double x) { return down(), this->to_int(fresh(x)); }
  double int_up(double x) { return up(), this->to_int(fresh(x)); }

 private:
  // The comma operator sequences the switch before the operands' volatile reads.
  void down() { this->downward(); }
  void up() { this->upward(); }
  double done(double r) { return this->force_rounding(r); }
  static double fresh(double x) {
    volatile double v = x;
    return v;
  }
};
using Rounding = bi::save_state<LaunderedRoundedArith>;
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
