#include "dhosmc/control/delayed_hosmc.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dhosmc/error.hpp"
#include "ilf_gain.hpp"

namespace dhosmc {
namespace {

// The delayed term of eq. (Psi): e^{1−χ} min(M, M^χ) — M^χ ≤ M exactly when M ≤ 1.
double delayed_floor(double M, double chi) {
  return std::exp(1.0 - chi) * (M <= 1.0 ? std::pow(M, chi) : M);
}

}  // namespace

double delayed_psi(double V, double M, double chi) {
  return std::max(V, delayed_floor(M, chi));
}

namespace {

std::size_t window_samples(double eta, double step) {
  if (!(step > 0.0) || !std::isfinite(step)) raise_error(InputError("step must be > 0"));
  if (!(eta > 0.0) || !std::isfinite(eta)) raise_error(InputError("eta must be > 0"));
  const double ratio = eta / step;
  const double rounded = std::round(ratio);
  if (rounded < 1.0 || std::abs(ratio - rounded) > 1e-9 * ratio)
    raise_error(InputError("eta = " + std::to_string(eta) + " is not a multiple of the step " +
                           std::to_string(step)));
  if (rounded > 1e8) raise_error(InputError("eta/step exceeds 1e8 samples"));
  return static_cast<std::size_t>(rounded) + 1;  // samples t−η, …, t inclusive
}

}  // namespace

DelayedHosmc::DelayedHosmc(const DelayedHosmcParams& p)
    : norm_(p.gains.P, p.norm),
      K_(detail::checked_gain(p.gains.K, norm_.order())),
      chi_(p.chi),
      eta_(p.eta),
      psi_min_(p.psi_min),
      u_max_(detail::checked_u_max(p.u_max)),
      disc_(p.discretization),
      h_(p.step),
      window_(window_samples(p.eta, p.step)) {
  if (!(chi_ > 1.0) || !std::isfinite(chi_)) raise_error(InputError("chi must be > 1"));
  if (!(psi_min_ >= 0.0) || !std::isfinite(psi_min_))
    raise_error(InputError("psi_min must be a finite number >= 0"));
}

void DelayedHosmc::reset() {
  window_.reset();
  last_V_ = 0.0;
  last_M_ = -1.0;
}

ControlSample DelayedHosmc::step(double t, const Eigen::Ref<const Vector>& y) {
  return step_with_norm(t, y, norm_.evaluate(y, last_V_));
}

ControlSample DelayedHosmc::step_with_norm(double, const Eigen::Ref<const Vector>& y, double V) {
  if (V > 0.0 && std::isfinite(V)) last_V_ = V;
  // Before t = 0 the window holds V_y(y(0)): the first sample itself, so nothing to pre-fill.
  const double M = window_.push(V);
  if (!(M == last_M_)) {  // the window's maximum changes only when a sample enters or leaves it
    last_M_ = M;
    last_floor_ = delayed_floor(M, chi_);
  }
  // = delayed_psi(V, M, χ), floored by psi_min (NaN stays NaN: max keeps its first argument)
  const double psi = std::max(std::max(V, last_floor_), psi_min_);
  return ControlSample{detail::saturate(detail::feedback(K_, psi, disc_, h_, y), u_max_), V, psi};
}

}  // namespace dhosmc
