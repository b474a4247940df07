#include "dhosmc/analysis/metrics.hpp"

#include <cmath>

namespace dhosmc {

MetricsAccumulator::MetricsAccumulator(int n, double t_half) : n_(n), t_half_(t_half) {
  check_order(n);
  ultimate_.setZero(n);
  last_x_.setZero(n);
}

void MetricsAccumulator::add(double t, const StateVector& x, double u, double d) {
  ++m_.samples;
  m_.max_abs_u = std::max(m_.max_abs_u, std::abs(u));
  last_x_ = x;
  if (t >= t_half_) {
    if (n2_ == 0) {
      first_t2_ = t;
    } else {
      tv_ += std::abs(u - last_u_);
    }
    last_t2_ = t;
    sum_sq_ += (u + d) * (u + d);
    ultimate_ = ultimate_.cwiseMax(x.cwiseAbs());
    ++n2_;
  }
  last_u_ = u;
}

RunMetrics MetricsAccumulator::result() const {
  RunMetrics r = m_;
  r.final_norm = last_x_.norm();
  const double span = last_t2_ - first_t2_;
  r.chattering = span > 0 ? tv_ / span : 0.0;
  r.rms_u_plus_d = n2_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(n2_)) : 0.0;
  r.ultimate = ultimate_;
  return r;
}

}  // namespace dhosmc
