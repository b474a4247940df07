#include "dhosmc/control/hosmc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dhosmc {
namespace {

StateVector checked_gain(const Vector& K, int n) {
  if (K.size() != n)
    throw std::invalid_argument("K has " + std::to_string(K.size()) + " entries, expected " +
                                std::to_string(n) + " (the order of P)");
  if (!K.allFinite()) throw std::invalid_argument("K has a non-finite entry");
  return K;
}

}  // namespace

double ilf_feedback(const StateVector& K, double lambda, const Eigen::Ref<const Vector>& y) {
  if (lambda == 0.0) return 0.0;
  const int n = static_cast<int>(K.size());
  double u = 0.0;
  if (lambda > 1e-12 && lambda < 1e12) {  // λ^{±r} cannot overflow for r ≤ kMaxOrder
    const double inv = 1.0 / lambda;
    double p = inv;
    for (int i = n - 1; i >= 0; --i) {
      u += K[i] * (y[i] * p);
      p *= inv;
    }
    return u;
  }
  StateVector z;
  inverse_dilate(lambda, y, z);
  return K.dot(z);
}

Hosmc::Hosmc(const HosmcParams& p)
    : norm_(p.gains.P, p.norm),
      K_(checked_gain(p.gains.K, norm_.order())),
      v_min_(p.v_min),
      v_max_(p.v_max) {
  if (!(v_min_ >= 0.0)) throw std::invalid_argument("v_min must be >= 0");
  if (!(v_max_ > 0.0)) throw std::invalid_argument("v_max must be > 0");
  if (v_min_ > v_max_) throw std::invalid_argument("v_min must not exceed v_max");
}

ControlSample Hosmc::step(double, const Eigen::Ref<const Vector>& y) {
  const double V = norm_.evaluate(y, last_V_);
  if (V > 0.0 && std::isfinite(V)) last_V_ = V;
  const double Vc = V == 0.0 ? 0.0 : std::clamp(V, v_min_, v_max_);  // u = 0 at y = 0
  return ControlSample{ilf_feedback(K_, Vc, y), V, std::numeric_limits<double>::quiet_NaN()};
}

double delayed_psi(double V, double M, double chi) {
  // eq. (Psi): e^{1−χ} min(M, M^χ) — M^χ ≤ M exactly when M ≤ 1.
  const double m = M <= 1.0 ? std::pow(M, chi) : M;
  return std::max(V, std::exp(1.0 - chi) * m);
}

namespace {

std::size_t window_samples(double eta, double step) {
  if (!(step > 0.0) || !std::isfinite(step)) throw std::invalid_argument("step must be > 0");
  if (!(eta > 0.0) || !std::isfinite(eta)) throw std::invalid_argument("eta must be > 0");
  const double ratio = eta / step;
  const double rounded = std::round(ratio);
  if (rounded < 1.0 || std::abs(ratio - rounded) > 1e-9 * ratio)
    throw std::invalid_argument("eta = " + std::to_string(eta) +
                                " is not a multiple of the step " + std::to_string(step));
  if (rounded > 1e8) throw std::invalid_argument("eta/step exceeds 1e8 samples");
  return static_cast<std::size_t>(rounded) + 1;  // samples t−η, …, t inclusive
}

}  // namespace

DelayedHosmc::DelayedHosmc(const DelayedHosmcParams& p)
    : norm_(p.gains.P, p.norm),
      K_(checked_gain(p.gains.K, norm_.order())),
      chi_(p.chi),
      eta_(p.eta),
      window_(window_samples(p.eta, p.step)) {
  if (!(chi_ > 1.0) || !std::isfinite(chi_)) throw std::invalid_argument("chi must be > 1");
}

void DelayedHosmc::reset() {
  window_.reset();
  last_V_ = 0.0;
}

ControlSample DelayedHosmc::step(double, const Eigen::Ref<const Vector>& y) {
  const double V = norm_.evaluate(y, last_V_);
  if (V > 0.0 && std::isfinite(V)) last_V_ = V;
  // Before t = 0 the window holds V_y(y(0)): the first sample itself, so nothing to pre-fill.
  const double M = window_.push(V);
  const double psi = delayed_psi(V, M, chi_);
  return ControlSample{ilf_feedback(K_, psi, y), V, psi};
}

}  // namespace dhosmc
