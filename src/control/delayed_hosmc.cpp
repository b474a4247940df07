#include "dhosmc/control/delayed_hosmc.hpp"

#include <cmath>
#include <string>

#include "dhosmc/error.hpp"
#include "ilf_gain.hpp"

namespace dhosmc {

double delayed_psi(double V, double M, double chi) {
  const double floor = fixed::kernel::delayed_floor(M, chi, std::exp(1.0 - chi));
  return V > floor ? V : floor;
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
    : norm_(p.gains.P, p.norm), K_(detail::checked_gain(p.gains.K, norm_.order())), eta_(p.eta) {
  detail::checked_u_max(p.u_max);
  ring_.resize(window_samples(p.eta, p.step));
  if (!(p.chi > 1.0) || !std::isfinite(p.chi)) raise_error(InputError("chi must be > 1"));
  if (!(p.psi_min >= 0.0) || !std::isfinite(p.psi_min))
    raise_error(InputError("psi_min must be a finite number >= 0"));
  p_ = detail::ilf_kernel_params(K_, p.discretization, p.step, p.u_max);
  p_.chi = p.chi;
  p_.e1chi = std::exp(1.0 - p.chi);
  p_.psi_min = p.psi_min;
  p_.window_length = static_cast<int>(ring_.size());
  consistent_ = p.discretization == IlfDiscretization::kConsistent;
  reset();
}

void DelayedHosmc::reset() {
  fixed::kernel::ilf_reset(&s_, ring_.data(), p_.window_length);
}

ControlSample DelayedHosmc::step(double t, const Eigen::Ref<const Vector>& y) {
  return step_with_norm(t, y, norm_.evaluate(y, s_.last_V));
}

ControlSample DelayedHosmc::step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) {
  unsigned status = 0;
  double u = 0.0;
  const int bins = fixed::kernel::ilf_admit(&p_, &s_, t, y.data(), &u, &status, 1);
  if (bins < 0) return detail::control_sample(u, V, V, status);
  fixed::kernel_double::step_info info{};
  status = consistent_ ? detail::consistent_delayed_step(p_, s_, law_, t, y.data(), V, bins, &u,
                                                         &info, status)
                       : fixed::kernel::delayed_step_with_norm(&p_, &s_, t, y.data(), V, bins, &u,
                                                               &info, status);
  return detail::control_sample(u, V, info.psi, status);
}

}  // namespace dhosmc
