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

DelayedHosmc::DelayedHosmc(const DelayedHosmcParams& p)
    : norm_(p.gains.P, p.norm), K_(detail::checked_gain(p.gains.K, norm_.order())), eta_(p.eta) {
  // The rules are kernel.h's (as the fixed core's and the C API's); the messages are ours.
  const int code = fixed::kernel::ilf_params_init(
      &p_, static_cast<int>(K_.size()), 1, p.discretization != IlfDiscretization::kExplicit, p.step,
      p.u_max, p.on_nonfinite == fixed::OnNonFinite::kHold, 0.0, 0.0, p.chi, p.eta, p.psi_min,
      1e8 + 1.0);
  switch (code) {
    case DHOSMC_CODE_OK:
      break;
    case DHOSMC_CODE_STEP:
      raise_error(InputError("step must be > 0"));
    case DHOSMC_CODE_U_MAX:
      raise_error(InputError("u_max must be > 0"));
    case DHOSMC_CODE_CHI:
      raise_error(InputError("chi must be > 1"));
    case DHOSMC_CODE_PSI_MIN:
      raise_error(InputError("psi_min must be a finite number >= 0"));
    case DHOSMC_CODE_ETA:
      if (!(p.eta > 0.0) || !std::isfinite(p.eta)) raise_error(InputError("eta must be > 0"));
      raise_error(InputError("eta = " + std::to_string(p.eta) + " is not a multiple of the step " +
                             std::to_string(p.step)));
    default:  // DHOSMC_CODE_WINDOW_TOO_LONG
      raise_error(InputError("eta/step exceeds 1e8 samples"));
  }
  p_.K = K_.data();
  ring_.resize(static_cast<std::size_t>(p_.window_length));  // samples t−η, …, t inclusive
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
