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
/// The law's parameter rules (kernel.h's ilf_params_init, the one text the C API, codegen and
/// the dynamic classes call too) after validating K and P. K, P and half_log2_diag
/// (norm_setup's) must outlive p. delayed: χ, η, psi_min and the window capacity are used;
/// else v_min, v_max.
template <class T, int N>
Status init_ilf(const IlfConfig<T, N>& c, HomogeneousNorm<T, N>& norm, bool delayed, T v_min,
                T v_max, T chi, T eta, T psi_min, double capacity,
                typename Kernel<T>::IlfParams& p) {
  if (!kernel::all_finite(N, c.K.data())) return Status::kNonFiniteParameter;
  if (const Status s = norm.init(c.P); s != Status::kOk) return s;
  p = {};
  const Status s = static_cast<Status>(kernel::ilf_params_init(
      &p, N, delayed, c.semi_implicit, c.step, c.u_max, c.on_nonfinite == OnNonFinite::kHold, v_min,
      v_max, chi, eta, psi_min, capacity));
  p.K = c.K.data();
  p.P = norm.P().data();
  p.half_log2_diag = norm.half_log2_diag().data();
  return s;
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
    if (const Status s = detail::init_ilf<T, N>(config_, norm_, false, c.v_min, c.v_max, T(1), T(0),
                                                T(0), 1.0, p_);
        s != Status::kOk)
      return s;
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
    if (const Status s = detail::init_ilf<T, N>(config_, norm_, true, T(0), T(0), c.chi, c.eta,
                                                c.psi_min, W, p_);
        s != Status::kOk)
      return s;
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
