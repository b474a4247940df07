#include "dhosmc/control/hosmc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dhosmc/error.hpp"
#include "ilf_gain.hpp"

namespace dhosmc {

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

double semi_implicit_feedback(const StateVector& K, double lambda, double h,
                              const Eigen::Ref<const Vector>& y) {
  if (lambda == 0.0) return 0.0;
  const int n = static_cast<int>(K.size());
  double Kh[kMaxOrder] = {};
  const double inv = 1.0 / lambda;
  double p = inv;
  for (int i = n - 1; i >= 0; --i, p *= inv) Kh[i] = K[i] * p;  // K D_r(λ⁻¹), weight n − i
  // z_i = a_i + b_i z_{n−1} with a_{n−1} = 0, b_{n−1} = 1, a_i = y_i + h a_{i+1}, b_i = h b_{i+1}.
  // Last row: z_{n−1} − h Kh·z = y_{n−1}  ⇒  z_{n−1} (1 − h Kh·b) = y_{n−1} + h Kh·a.
  double a = 0.0, b = 1.0, Ka = 0.0, Kb = Kh[n - 1];
  for (int i = n - 2; i >= 0; --i) {
    a = y[i] + h * a;
    b *= h;
    Ka += Kh[i] * a;
    Kb += Kh[i] * b;
  }
  const double den = 1.0 - h * Kb;
  if (!(den > 0.0) || !std::isfinite(Ka) || !std::isfinite(Kb)) return ilf_feedback(K, lambda, y);
  const double z_last = (y[n - 1] + h * Ka) / den;
  return Ka + Kb * z_last;  // u = Kh·z = Kh·a + (Kh·b) z_{n−1}
}

IlfDiscretization parse_ilf_discretization(const std::string& s) {
  if (s == "explicit") return IlfDiscretization::kExplicit;
  if (s == "semi-implicit") return IlfDiscretization::kSemiImplicit;
  raise_error(InputError("discretization = \"" + s + "\" is not one of explicit | semi-implicit"));
}

Hosmc::Hosmc(const HosmcParams& p)
    : norm_(p.gains.P, p.norm),
      K_(detail::checked_gain(p.gains.K, norm_.order())),
      v_min_(p.v_min),
      v_max_(p.v_max),
      u_max_(detail::checked_u_max(p.u_max)),
      disc_(p.discretization),
      h_(p.step) {
  if (disc_ == IlfDiscretization::kSemiImplicit && (!(h_ > 0.0) || !std::isfinite(h_)))
    raise_error(InputError("step must be > 0 for the semi-implicit discretization"));
  if (!(v_min_ >= 0.0)) raise_error(InputError("v_min must be >= 0"));
  if (!(v_max_ > 0.0)) raise_error(InputError("v_max must be > 0"));
  if (v_min_ > v_max_) raise_error(InputError("v_min must not exceed v_max"));
}

ControlSample Hosmc::step(double t, const Eigen::Ref<const Vector>& y) {
  return step_with_norm(t, y, norm_.evaluate(y, last_V_));
}

ControlSample Hosmc::step_with_norm(double, const Eigen::Ref<const Vector>& y, double V) {
  if (V > 0.0 && std::isfinite(V)) last_V_ = V;
  const double Vc = V == 0.0 ? 0.0 : std::clamp(V, v_min_, v_max_);  // u = 0 at y = 0
  return ControlSample{detail::saturate(detail::feedback(K_, Vc, disc_, h_, y), u_max_), V,
                       std::numeric_limits<double>::quiet_NaN()};
}

}  // namespace dhosmc
