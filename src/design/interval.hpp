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
using I = boost::numeric::interval<
    double, bi::policies<bi::save_state<bi::rounded_arith_std<double>>, bi::checking_base<double>>>;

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
