#include "dhosmc/control/hosmc.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "dhosmc/error.hpp"
#include "ilf_gain.hpp"

namespace dhosmc {

IlfDiscretization parse_ilf_discretization(const std::string& s) {
  if (s == "explicit") return IlfDiscretization::kExplicit;
  if (s == "semi-implicit") return IlfDiscretization::kSemiImplicit;
  if (s == "consistent") return IlfDiscretization::kConsistent;
  raise_error(InputError("discretization = \"" + s +
                         "\" is not one of explicit | semi-implicit | consistent"));
}

namespace detail {

ControlSample control_sample(double u, double V, double lambda, unsigned status) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (status & (DHOSMC_STATUS_TIME_REJECTED | DHOSMC_STATUS_NONFINITE))
    return ControlSample{u, kNaN, kNaN, nullptr, status};
  return ControlSample{u, V, lambda, nullptr, status};
}

}  // namespace detail

Hosmc::Hosmc(const HosmcParams& p)
    : norm_(p.gains.P, p.norm), K_(detail::checked_gain(p.gains.K, norm_.order())) {
  // The rules are kernel.h's (as the fixed core's and the C API's); the messages are ours.
  const bool semi = p.discretization != IlfDiscretization::kExplicit;
  const int code = fixed::kernel::ilf_params_init(
      &p_, static_cast<int>(K_.size()), 0, semi, p.step, p.u_max,
      p.on_nonfinite == fixed::OnNonFinite::kHold, p.v_min, p.v_max, 1.0, 0.0, 0.0, 1.0);
  switch (code) {
    case DHOSMC_CODE_OK:
      break;
    case DHOSMC_CODE_STEP:
      if (!semi) raise_error(InputError("step must be a finite number >= 0"));
      raise_error(InputError(
          std::string("step must be > 0 for the ") +
          (p.discretization == IlfDiscretization::kConsistent ? "consistent" : "semi-implicit") +
          " discretization"));
    case DHOSMC_CODE_U_MAX:
      raise_error(InputError("u_max must be > 0"));
    default:  // DHOSMC_CODE_V_BOUNDS
      if (!(p.v_min >= 0.0)) raise_error(InputError("v_min must be >= 0"));
      if (!(p.v_max > 0.0)) raise_error(InputError("v_max must be > 0"));
      raise_error(InputError("v_min must not exceed v_max"));
  }
  p_.K = K_.data();
  consistent_ = p.discretization == IlfDiscretization::kConsistent;
  reset();
}

void Hosmc::reset() {
  fixed::kernel::ilf_reset(&s_, nullptr, 1);
}

ControlSample Hosmc::step(double t, const Eigen::Ref<const Vector>& y) {
  return step_with_norm(t, y, norm_.evaluate(y, s_.last_V));
}

ControlSample Hosmc::step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) {
  unsigned status = 0;
  double u = 0.0;
  if (fixed::kernel::ilf_admit(&p_, &s_, t, y.data(), &u, &status, 0) < 0)
    return detail::control_sample(u, V, V, status);
  status = consistent_
               ? detail::consistent_hosmc_step(p_, s_, law_, t, y.data(), V, &u, status)
               : fixed::kernel::hosmc_step_with_norm(&p_, &s_, t, y.data(), V, &u, nullptr, status);
  // ControlSample::psi is the delayed law's alone: NaN here (the clamped V is unused)
  return detail::control_sample(u, V, std::numeric_limits<double>::quiet_NaN(), status);
}

}  // namespace dhosmc
