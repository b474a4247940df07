#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dhosmc {
namespace {

StateVector checked_gain(const Vector& K, int n) {
  if (K.size() != n)
    raise_error(InputError("K has " + std::to_string(K.size()) + " entries, expected " +
                           std::to_string(n) + " (the order of P)"));
  if (!K.allFinite()) raise_error(InputError("K has a non-finite entry"));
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

namespace {

// u = K_h y in the chosen discretization, K_h = K D_r(λ⁻¹) (λ = V_c or Ψ).
double feedback(const StateVector& K, double lambda, IlfDiscretization disc, double h,
                const Eigen::Ref<const Vector>& y) {
  return disc == IlfDiscretization::kSemiImplicit ? semi_implicit_feedback(K, lambda, h, y)
                                                  : ilf_feedback(K, lambda, y);
}

}  // namespace

IlfDiscretization parse_ilf_discretization(const std::string& s) {
  if (s == "explicit") return IlfDiscretization::kExplicit;
  if (s == "semi-implicit") return IlfDiscretization::kSemiImplicit;
  raise_error(InputError("discretization = \"" + s + "\" is not one of explicit | semi-implicit"));
}

Hosmc::Hosmc(const HosmcParams& p)
    : norm_(p.gains.P, p.norm),
      K_(checked_gain(p.gains.K, norm_.order())),
      v_min_(p.v_min),
      v_max_(p.v_max),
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
  return ControlSample{feedback(K_, Vc, disc_, h_, y), V, std::numeric_limits<double>::quiet_NaN()};
}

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
      K_(checked_gain(p.gains.K, norm_.order())),
      chi_(p.chi),
      eta_(p.eta),
      disc_(p.discretization),
      h_(p.step),
      window_(window_samples(p.eta, p.step)) {
  if (!(chi_ > 1.0) || !std::isfinite(chi_)) raise_error(InputError("chi must be > 1"));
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
  const double psi = std::max(V, last_floor_);  // = delayed_psi(V, M, χ)
  return ControlSample{feedback(K_, psi, disc_, h_, y), V, psi};
}

}  // namespace dhosmc
