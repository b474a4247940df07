// Levant's arbitrary-order robust exact differentiator (the non-recursive form of
// control/differentiator.hpp) for a compile-time order K and scalar T (float or double):
// header-only, no heap, no exceptions; init() validates and returns a Status. The update is
// kernel.h's levant_update; in double it is bit for bit the dynamic dhosmc::LevantDifferentiator.
#pragma once

#include <array>
#include <cmath>

#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/fixed/status.hpp"

namespace dhosmc::fixed {

template <class T, int K>
class LevantDifferentiator {
  static_assert(K >= 1 && K <= DHOSMC_KERNEL_MAX_ORDER, "order K must be in 1..20");

 public:
  struct Config {
    T L = T(1);     ///< Lipschitz constant of f^{(K)}: |f^{(K+1)} − known input terms| ≤ L
    T step = T(0);  ///< sampling step τ > 0
    /// Recursive-form λ_0 … λ_K (λ_j acts at stage K − j); all zero: Levant's 1.1, 1.5, 2, 3,
    /// 5, 8 (K ≤ 5 only).
    std::array<T, K + 1> lambda{};
    bool taylor = true;    ///< Livne & Levant's discrete form; false: explicit Euler
    int input_order = -1;  ///< derivative order where a known input enters (0 … K + 1), −1: none
  };

  Status init(const Config& c) {
    ok_ = false;
    if (!kernel::finite(c.L) || !kernel::finite(c.step)) return Status::kNonFiniteParameter;
    if (!(c.step > T(0))) return Status::kBadStep;
    if (!(c.L > T(0)) || c.input_order < -1 || c.input_order > K + 1)
      return Status::kBadDifferentiator;
    // The coefficients in double whatever T, with the dynamic class's operations.
    double lambda[K + 1];
    bool given = false;
    for (int j = 0; j <= K; ++j) given = given || c.lambda[j] != T(0);
    if (given) {
      for (int j = 0; j <= K; ++j) {
        if (!kernel::finite(c.lambda[j])) return Status::kNonFiniteParameter;
        if (!(c.lambda[j] > T(0))) return Status::kBadDifferentiator;
        lambda[j] = static_cast<double>(c.lambda[j]);
      }
    } else {
      if (K > 5) return Status::kBadDifferentiator;                   // no published coefficients
      constexpr double kStandard[] = {1.1, 1.5, 2.0, 3.0, 5.0, 8.0};  // Levant (2003)
      for (int j = 0; j <= K; ++j) lambda[j] = kStandard[j];
    }
    double t[K + 1];  // non-recursive λ̃: λ̃_K = λ_K, λ̃_j = λ_j λ̃_{j+1}^{j/(j+1)}
    t[K] = lambda[K];
    for (int j = K - 1; j >= 0; --j)
      t[j] = lambda[j] * std::pow(t[j + 1], static_cast<double>(j) / (j + 1));
    const double L = static_cast<double>(c.L), tau = static_cast<double>(c.step);
    for (int i = 0; i <= K; ++i)
      gain_[i] = static_cast<T>(t[K - i] * std::pow(L, static_cast<double>(i + 1) / (K + 1)));
    double tc = 1.0;  // τ^m / m!
    taylor_[0] = T(1);
    for (int m = 1; m <= K + 1; ++m) taylor_[m] = static_cast<T>(tc = tc * tau / m);
    p_ = {};
    p_.k = K;
    p_.tau = c.step;
    p_.taylor = c.taylor;
    p_.input_order = c.input_order;
    p_.inv_k1 = static_cast<T>(1.0 / (K + 1));
    p_.gain = gain_.data();
    p_.taylor_coefficients = taylor_.data();
    ok_ = true;
    reset();
    return Status::kOk;
  }

  LevantDifferentiator() = default;
  LevantDifferentiator(const LevantDifferentiator&) = delete;  // p_ points into this object
  LevantDifferentiator& operator=(const LevantDifferentiator&) = delete;

  bool ok() const { return ok_; }
  /// Advances z(t_j) → z(t_{j+1}) with the sample f(t_j) and the known input held over the step;
  /// the first call sets z = (f, 0, …, 0) first. kNotInitialized (nothing done) before init().
  Status update(T f, T input = T(0)) {
    if (!ok_) return Status::kNotInitialized;
    kernel::levant_update(&p_, z_.data(), &initialized_, f, input);
    return Status::kOk;
  }
  /// Back to the state before the first sample.
  void reset() {
    z_.fill(T(0));
    initialized_ = 0;
  }
  /// z_0 … z_K: estimates of f, ḟ, …, f^{(K)} at the current sample time.
  const std::array<T, K + 1>& estimate() const { return z_; }
  bool initialized() const { return initialized_ != 0; }
  const std::array<T, K + 1>& coefficients() const { return gain_; }  ///< λ̃_{K−i} L^{(i+1)/(K+1)}

 private:
  typename Kernel<T>::LevantParams p_{};
  std::array<T, K + 1> gain_{}, z_{};
  std::array<T, K + 2> taylor_{};
  int initialized_ = 0;
  bool ok_ = false;
};

}  // namespace dhosmc::fixed
