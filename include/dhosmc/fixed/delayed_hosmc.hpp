// The ILF HOSMC of Theorem 1 and the delayed HOSMC of Theorem 2 for a compile-time order N,
// scalar T and window capacity W (samples): header-only, no heap, no exceptions, no RTTI. The
// arithmetic is kernel.h's, the same as the dynamic classes' and the generated C's.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include "dhosmc/fixed/homogeneous_norm.hpp"
#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/fixed/status.hpp"

namespace dhosmc::fixed {

/// A design and the safeguards of an ILF law (Hosmc and DelayedHosmc).
template <class T, int N>
struct IlfConfig {
  std::array<T, N> K{};      ///< K = Y X⁻¹
  std::array<T, N * N> P{};  ///< P = X⁻¹, row-major
  T step = T(0);             ///< sampling step h > 0
  bool semi_implicit = false;
  T u_max = std::numeric_limits<T>::infinity();  ///< saturation (inf: none)
  OnNonFinite on_nonfinite = OnNonFinite::kHold;
};

template <class T>
struct Sample {
  T u = T(0);
  T V = T(0);           ///< V_y(y_k); 0 where the sample was not used
  T psi = T(0);         ///< λ of the feedback: Ψ (delayed) or the clamped V (ILF)
  unsigned status = 0;  ///< StepStatus bits
  int iterations = 0;   ///< of the norm
};

namespace detail {
template <class T, int N>
Status init_ilf(const IlfConfig<T, N>& c, HomogeneousNorm<T, N>& norm,
                typename Kernel<T>::IlfParams& p) {
  for (T k : c.K)
    if (!kernel::finite(k)) return Status::kNonFiniteParameter;
  if (const Status s = norm.init(c.P); s != Status::kOk) return s;
  if (!(c.step > T(0)) || !kernel::finite(c.step)) return Status::kBadStep;
  if (!(c.u_max > T(0))) return Status::kBadUMax;
  p = {};
  p.n = N;
  p.K = c.K.data();
  p.P = norm.P().data();
  p.half_log2_diag = norm.half_log2_diag().data();
  p.semi_implicit = c.semi_implicit;
  p.step = c.step;
  p.inv_step = static_cast<T>(1.0 / static_cast<double>(c.step));
  p.u_max = c.u_max;
  p.hold_on_nonfinite = c.on_nonfinite == OnNonFinite::kHold;
  p.v_min = T(0);
  p.v_max = std::numeric_limits<T>::infinity();
  p.chi = T(1);
  p.e1chi = T(1);
  p.psi_min = T(0);
  p.window_length = 1;
  return Status::kOk;
}
template <class T>
Sample<T> sample(T u, unsigned status, const typename Kernel<T>::StepInfo& info) {
  return {u, info.V, info.psi, status, info.iterations};
}
}  // namespace detail

/// ILF HOSMC, eq. (HOSM_ctrl): u = K D_r(V_c⁻¹) y, V_c = clamp(V_y, v_min, v_max).
template <class T, int N>
class Hosmc {
 public:
  struct Config : IlfConfig<T, N> {
    T v_min = T(0);
    T v_max = std::numeric_limits<T>::infinity();
  };
  Status init(const Config& c) {
    ok_ = false;
    config_ = c;  // p_ points into config_ and norm_
    if (const Status s = detail::init_ilf<T, N>(config_, norm_, p_); s != Status::kOk) return s;
    if (!(c.v_min >= T(0)) || !(c.v_max > T(0)) || c.v_min > c.v_max) return Status::kBadVBounds;
    p_.K = config_.K.data();
    p_.v_min = c.v_min;
    p_.v_max = c.v_max;
    ok_ = true;
    reset();
    return Status::kOk;
  }
  Hosmc() = default;
  Hosmc(const Hosmc&) = delete;  // p_ points into this object
  Hosmc& operator=(const Hosmc&) = delete;
  bool ok() const { return ok_; }
  void reset() { kernel::ilf_reset(&s_, ring_, 1); }
  Sample<T> step(double t, const T* y) {
    typename Kernel<T>::StepInfo info{};
    T u = T(0);
    const unsigned st = kernel::hosmc_step(&p_, &s_, t, y, &u, &info);
    return detail::sample(u, st, info);
  }
  const HomogeneousNorm<T, N>& norm() const { return norm_; }
  const std::array<T, N>& K() const { return config_.K; }

 private:
  Config config_{};
  HomogeneousNorm<T, N> norm_;
  typename Kernel<T>::IlfParams p_{};
  typename Kernel<T>::IlfState s_{};
  T ring_[1] = {};
  bool ok_ = false;
};

/// Delayed HOSMC, eqs. (u), (Psi): u = K D_r(Ψ⁻¹) y, Ψ = max[V_y, e^{1−χ} min(M, M^χ)], M the
/// maximum of V_y over the last η seconds (the window rules of kernel.h), with W ≥ η/h + 1.
template <class T, int N, int W>
class DelayedHosmc {
  static_assert(W >= 1, "window capacity W must be >= 1");

 public:
  struct Config : IlfConfig<T, N> {
    T chi = T(1.1);
    T eta = T(0.1);
    T psi_min = T(0);
  };
  Status init(const Config& c) {
    ok_ = false;
    config_ = c;
    if (const Status s = detail::init_ilf<T, N>(config_, norm_, p_); s != Status::kOk) return s;
    if (!(c.chi > T(1)) || !kernel::finite(c.chi)) return Status::kBadChi;
    if (!(c.psi_min >= T(0)) || !kernel::finite(c.psi_min)) return Status::kBadPsiMin;
    if (!(c.eta > T(0)) || !kernel::finite(c.eta)) return Status::kBadEta;
    const double ratio = static_cast<double>(c.eta) / static_cast<double>(c.step);
    const double rounded = std::round(ratio);
    const double tol = Kernel<T>::kFloat ? 1e-5 : 1e-9;
    if (rounded < 1.0 || std::abs(ratio - rounded) > tol * ratio) return Status::kBadEta;
    if (rounded + 1.0 > W) return Status::kWindowTooLong;
    p_.K = config_.K.data();
    p_.chi = c.chi;
    p_.e1chi = static_cast<T>(std::exp(1.0 - static_cast<double>(c.chi)));
    p_.psi_min = c.psi_min;
    p_.window_length = static_cast<int>(rounded) + 1;
    ok_ = true;
    reset();
    return Status::kOk;
  }
  DelayedHosmc() = default;
  DelayedHosmc(const DelayedHosmc&) = delete;  // p_ points into this object
  DelayedHosmc& operator=(const DelayedHosmc&) = delete;
  bool ok() const { return ok_; }
  void reset() { kernel::ilf_reset(&s_, ring_.data(), p_.window_length); }
  Sample<T> step(double t, const T* y) {
    typename Kernel<T>::StepInfo info{};
    T u = T(0);
    const unsigned st = kernel::delayed_step(&p_, &s_, t, y, &u, &info);
    return detail::sample(u, st, info);
  }
  const HomogeneousNorm<T, N>& norm() const { return norm_; }
  const std::array<T, N>& K() const { return config_.K; }
  T chi() const { return config_.chi; }
  T eta() const { return config_.eta; }
  int window_length() const { return p_.window_length; }

 private:
  Config config_{};
  HomogeneousNorm<T, N> norm_;
  typename Kernel<T>::IlfParams p_{};
  typename Kernel<T>::IlfState s_{};
  std::array<T, W> ring_{};
  bool ok_ = false;
};

}  // namespace dhosmc::fixed
