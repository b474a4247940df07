#include "dhosmc/control/classics.hpp"
#include "dhosmc/error.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dhosmc {
namespace {

inline double sign(double v) {
  return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

void positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v))
    raise_error(InputError(std::string(name) + " must be a finite number > 0"));
}

}  // namespace

SuperTwisting::SuperTwisting(const SuperTwistingParams& p) : c_(p.c), h_(p.step) {
  check_order(static_cast<int>(p.c.size()));
  if (!p.c.allFinite()) raise_error(InputError("c has a non-finite entry"));
  if (p.c[p.c.size() - 1] == 0.0)
    raise_error(InputError("c[" + std::to_string(p.c.size() - 1) +
                           "] must be nonzero: σ = cᵀy must have relative degree one"));
  positive(p.L, "L");
  positive(p.step, "step");
  k1_ = p.k1 == 0.0 ? 1.5 * std::sqrt(p.L) : p.k1;  // Levant (2003) defaults
  k2_ = p.k2 == 0.0 ? 1.1 * p.L : p.k2;
  positive(k1_, "k1");
  positive(k2_, "k2");
}

ControlSample SuperTwisting::step(double, const Eigen::Ref<const Vector>& y) {
  const int n = static_cast<int>(c_.size());
  const double sigma = c_.dot(y);
  double known = 0.0;  // Σ_{i<n} c_i x_{i+1}: the part of σ̇ that does not pass through u + d
  for (int i = 0; i + 1 < n; ++i) known += c_[i] * y[i + 1];
  const double s = sign(sigma);
  const double u_st = -k1_ * std::sqrt(std::abs(sigma)) * s + v_;
  v_ -= h_ * k2_ * s;  // v̇ = −k2 sign σ, explicit Euler over the sample
  return ControlSample{(u_st - known) / c_[n - 1]};
}

Twisting::Twisting(const TwistingParams& p) : r1_(p.r1), r2_(p.r2) {
  positive(r1_, "r1");
  positive(r2_, "r2");
  if (!(r1_ > r2_)) raise_error(InputError("r1 must be > r2 (twisting: r1 > r2 > 0)"));
}

ControlSample Twisting::step(double, const Eigen::Ref<const Vector>& y) {
  // sign(NaN) = 0 would hide a lost measurement behind a finite control.
  if (!std::isfinite(y[0]) || !std::isfinite(y[1]))
    return ControlSample{std::numeric_limits<double>::quiet_NaN()};
  return ControlSample{-r1_ * sign(y[0]) - r2_ * sign(y[1])};
}

Vector quasi_continuous_betas(int r) {
  // Levant (2005), IEEE TAC 50(11), Section IV, for r ≤ 4. r = 5: no published set was at hand;
  // (0.5, 1, 2, 5) was chosen by a simulation search (with α = 50 it converges from every tested
  // initial state, tests/control/classics_test.cpp); pass betas to use another.
  switch (r) {
    case 1:
      return Vector(0);
    case 2:
      return (Vector(1) << 1.0).finished();
    case 3:
      return (Vector(2) << 1.0, 2.0).finished();
    case 4:
      return (Vector(3) << 0.5, 1.0, 3.0).finished();
    case 5:
      return (Vector(4) << 0.5, 1.0, 2.0, 5.0).finished();
    default:
      raise_error(
          InputError("the quasi-continuous controller is defined here for r = n in 1..5, got " +
                     std::to_string(r)));
  }
}

QuasiContinuous::QuasiContinuous(const QuasiContinuousParams& p) : r_(p.r), alpha_(p.alpha) {
  const Vector b = p.betas.size() == 0 ? quasi_continuous_betas(r_) : p.betas;
  quasi_continuous_betas(r_);  // range check of r
  if (b.size() != r_ - 1)
    raise_error(InputError("betas has " + std::to_string(b.size()) +
                           " entries, expected r − 1 = " + std::to_string(r_ - 1)));
  if (b.size() > 0 && (!b.allFinite() || !(b.minCoeff() > 0.0)))
    raise_error(InputError("betas entries must be finite numbers > 0"));
  positive(alpha_, "alpha");
  betas_ = b;
}

double QuasiContinuous::psi(const Eigen::Ref<const Vector>& s) const {
  double N = std::abs(s[0]);
  double Psi = sign(s[0]);
  for (int i = 1; i < r_; ++i) {
    const double w =
        N > 0.0 ? betas_[i - 1] * std::pow(N, static_cast<double>(r_ - i) / (r_ - i + 1)) : 0.0;
    const double phi = s[i] + w * Psi;
    N = std::abs(s[i]) + w;
    Psi = N > 0.0 ? phi / N : 0.0;
  }
  return Psi;
}

ControlSample QuasiContinuous::step(double, const Eigen::Ref<const Vector>& y) {
  if (!y.allFinite()) return ControlSample{std::numeric_limits<double>::quiet_NaN()};
  return ControlSample{-alpha_ * psi(y)};
}

}  // namespace dhosmc
