#include "dhosmc/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace dhosmc {

void LineFit::moments(double& ctt, double& cty, double& cyy) const {
  const double inv_n = 1.0 / static_cast<double>(n_);
  ctt = stt_ - st_ * st_ * inv_n;
  cty = sty_ - st_ * sy_ * inv_n;
  cyy = syy_ - sy_ * sy_ * inv_n;
}

double LineFit::slope() const {
  double ctt, cty, cyy;
  if (n_ < 3) return RunMetrics::kNaN;
  moments(ctt, cty, cyy);
  if (!(ctt > 0)) return RunMetrics::kNaN;
  return cty / ctt;
}

double LineFit::r_squared() const {
  double ctt, cty, cyy;
  if (n_ < 3) return RunMetrics::kNaN;
  moments(ctt, cty, cyy);
  if (!(ctt > 0)) return RunMetrics::kNaN;
  if (!(cyy > 1e-14 * syy_)) return 1.0;  // y constant (to rounding): slope 0 fits exactly
  return std::min(1.0, cty * cty / (ctt * cyy));
}

MetricsAccumulator::MetricsAccumulator(int n, double t_half, const MetricsOptions& options)
    : n_(n), t_half_(t_half), opt_(options) {
  check_order(n);
  ultimate_.setZero(n);
  const double h = opt_.step, fc = opt_.hf_cutoff;
  if (h > 0 && fc > 0 && fc * h < 0.5) {
    const double k = std::tan(3.14159265358979323846 * fc * h), s2 = std::sqrt(2.0);
    const double norm = 1.0 / (1.0 + s2 * k + k * k);
    b0_ = norm;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - s2 * k + k * k) * norm;
    hp_ok_ = true;
  }
}

void MetricsAccumulator::add(double t, const StateVector& x, double u, double d) {
  if (m_.samples > 0) {  // u_{k−1} was held over [t_{k−1}, t_k)
    const double dt = t - last_t_;
    l1_ += std::abs(last_u_) * dt;
    l2sq_ += last_u_ * last_u_ * dt;
  }
  ++m_.samples;
  m_.max_abs_u = std::max(m_.max_abs_u, std::abs(u));
  const double r = x.norm();
  last_r_ = r;
  if (r > opt_.settle_radius) {
    m_.settle_time = std::numeric_limits<double>::infinity();
    const double log_r = std::log(r);
    if (r > 0) exp_fit_.add(t, log_r);
    if (r < 1) hyper_fit_.add(t, std::log(-log_r));
  } else if (std::isinf(m_.settle_time)) {
    m_.settle_time = t;
  }
  const double y = b0_ * (u - 2.0 * x1_ + x2_) - a1_ * y1_ - a2_ * y2_;
  x2_ = x1_, x1_ = u, y2_ = y1_, y1_ = y;
  if (t >= t_half_) {
    if (n2_ == 0) {
      first_t2_ = t;
    } else {
      tv_ += std::abs(u - last_u_);
    }
    last_t2_ = t;
    sum_sq_ += (u + d) * (u + d);
    for (int i = 0; i < n_; ++i) ultimate_[i] = std::max(ultimate_[i], std::abs(x[i]));
    m_.ultimate_bound = std::max(m_.ultimate_bound, r);
    hf_num_ += y * y;
    hf_den_ += u * u;
    ++n2_;
  }
  last_u_ = u;
  last_t_ = t;
}

RunMetrics MetricsAccumulator::result() const {
  RunMetrics r = m_;
  r.final_norm = last_r_;
  const double span = last_t2_ - first_t2_;
  r.chattering = span > 0 ? tv_ / span : 0.0;
  r.rms_u_plus_d = n2_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(n2_)) : 0.0;
  r.ultimate = ultimate_;
  if (!(last_t_ - r.settle_time >= opt_.settle_dwell))
    r.settle_time = std::numeric_limits<double>::infinity();
  r.u_l1 = l1_;
  r.u_l2 = std::sqrt(l2sq_);
  if (hp_ok_ && n2_ > 0) r.hf_share = hf_den_ > 0 ? hf_num_ / hf_den_ : 0.0;
  r.exp_rate = -exp_fit_.slope();
  r.exp_r2 = exp_fit_.r_squared();
  r.hyperexp_rate = hyper_fit_.slope();
  r.hyperexp_r2 = hyper_fit_.r_squared();
  if (opt_.actuator && m_.samples > 0)
    r.saturation_share = static_cast<double>(limited_) / static_cast<double>(m_.samples);
  return r;
}

}  // namespace dhosmc
