// The sliding-mode controllers users compare against, on the chain of integrators (LS):
//   super-twisting (Levant 1993) on σ = cᵀy of relative degree one,
//   twisting (Levant 1993) for n = 2, σ = y_1,
//   quasi-continuous r-sliding controllers (Levant 2005, IEEE TAC 50(11)) for σ = y_1, r = n ≤ 5.
// Sampled at step h: an r-sliding controller keeps |σ^{(i)}| = O(h^{r−i}) (Levant 1993, 2005).
#pragma once

#include "dhosmc/control/controller.hpp"

namespace dhosmc {

struct SuperTwistingParams {
  Vector c;           ///< σ = cᵀy, c_n ≠ 0 (relative degree one)
  double L = 1.0;     ///< |d/dt (c_n d + cᵀδ)| ≤ L
  double k1 = 0.0;    ///< 0: the default 1.5 √L
  double k2 = 0.0;    ///< 0: the default 1.1 L
  double step = 0.0;  ///< sampling step h > 0 (explicit Euler for the integral term)
};

/// u = (−k1 |σ|^{1/2} sign σ + v − Σ_{i<n} c_i y_{i+1}) / c_n,  v̇ = −k2 sign σ:
/// the known part Σ c_i x_{i+1} of σ̇ is cancelled, so σ̇ = −k1|σ|^{1/2} sign σ + v + c_n d + cᵀδ.
class SuperTwisting final : public Controller {
 public:
  /// Throws InputError naming the parameter (c, L, k1, k2, step).
  explicit SuperTwisting(const SuperTwistingParams& params);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override { v_ = 0.0; }
  int order() const override { return static_cast<int>(c_.size()); }
  std::string_view kind() const override { return "super-twisting"; }
  double k1() const { return k1_; }
  double k2() const { return k2_; }

 private:
  StateVector c_;
  double k1_, k2_, h_;
  double v_ = 0.0;
};

struct TwistingParams {
  double r1 = 5.0;  ///< r1 > r2 > 0; with |d| ≤ C: r1 − r2 > C and r2 > C (defaults: C < 2)
  double r2 = 3.0;
};

/// u = −r1 sign(y_1) − r2 sign(y_2) for n = 2.
class Twisting final : public Controller {
 public:
  explicit Twisting(const TwistingParams& params);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override {}
  int order() const override { return 2; }
  std::string_view kind() const override { return "twisting"; }

 private:
  double r1_, r2_;
};

/// Levant's (2005) published β_1 … β_{r−1} for r ≤ 4; r = 5: (0.5, 1, 2, 5), chosen by simulation
/// (not published). Throws outside 1..5.
Vector quasi_continuous_betas(int r);

struct QuasiContinuousParams {
  int r = 3;           ///< relative degree of σ = y_1: the plant order n, 1..5
  double alpha = 1.0;  ///< amplitude α > 0
  Vector betas;        ///< β_1 … β_{r−1} > 0; empty: quasi_continuous_betas(r)
};

/// u = −α Ψ_{r−1,r}(σ, …, σ^{(r−1)}) with φ_0 = σ, N_0 = |σ|, Ψ_0 = sign σ and
///   φ_i = σ^{(i)} + β_i N_{i−1}^{(r−i)/(r−i+1)} Ψ_{i−1},  N_i = |σ^{(i)}| + β_i
///   N_{i−1}^{(r−i)/(r−i+1)}, Ψ_i = φ_i / N_i  (0 where N_i = 0).
class QuasiContinuous final : public Controller {
 public:
  explicit QuasiContinuous(const QuasiContinuousParams& params);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override {}
  int order() const override { return r_; }
  std::string_view kind() const override { return "quasi-continuous"; }
  /// Ψ_{r−1,r}(s) for s = (σ, …, σ^{(r−1)}): u = −α Ψ.
  double psi(const Eigen::Ref<const Vector>& s) const;

 private:
  int r_;
  double alpha_;
  StateVector betas_;
};

}  // namespace dhosmc
