// What construction of a fixed-size object returns instead of throwing, and the bits a step sets.
#pragma once

#include "dhosmc/fixed/kernels.hpp"

namespace dhosmc::fixed {

enum class Status {
  kOk = 0,
  kBadOrder,             ///< n outside 1 … 20
  kNonFiniteParameter,   ///< a NaN or inf in K, P or a scalar parameter
  kNotSymmetric,         ///< P ≠ Pᵀ beyond 1e-12 of its largest entry
  kNotPositiveDefinite,  ///< P is not ≻ 0
  kNotANorm,             ///< P G_r + G_r P is not ≻ 0: V would not be a norm
  kBadChi,               ///< χ ≤ 1
  kBadEta,               ///< η ≤ 0, or not a multiple of the step
  kBadStep,              ///< h ≤ 0 or not finite (0 allowed for the ILF HOSMC's explicit law)
  kWindowTooLong,        ///< η/h + 1 exceeds the window's capacity
  kBadPsiMin,            ///< psi_min < 0
  kBadUMax,              ///< u_max ≤ 0
  kBadVBounds,           ///< v_min < 0, v_max ≤ 0 or v_min > v_max
  kBadDifferentiator,    ///< L ≤ 0, λ ≤ 0 or input_order out of range
  kNotInitialized,       ///< init() has not succeeded
};

// The codes of kernel.h's rules (norm_setup, ilf_params_init) are these statuses.
static_assert(int(Status::kBadOrder) == DHOSMC_CODE_ORDER &&
              int(Status::kNonFiniteParameter) == DHOSMC_CODE_NONFINITE &&
              int(Status::kNotSymmetric) == DHOSMC_CODE_NOT_SYMMETRIC &&
              int(Status::kNotPositiveDefinite) == DHOSMC_CODE_NOT_POSITIVE &&
              int(Status::kNotANorm) == DHOSMC_CODE_NOT_A_NORM &&
              int(Status::kBadChi) == DHOSMC_CODE_CHI && int(Status::kBadEta) == DHOSMC_CODE_ETA &&
              int(Status::kBadStep) == DHOSMC_CODE_STEP &&
              int(Status::kWindowTooLong) == DHOSMC_CODE_WINDOW_TOO_LONG &&
              int(Status::kBadPsiMin) == DHOSMC_CODE_PSI_MIN &&
              int(Status::kBadUMax) == DHOSMC_CODE_U_MAX &&
              int(Status::kBadVBounds) == DHOSMC_CODE_V_BOUNDS);

/// A short reason, naming the parameter.
constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kBadOrder:
      return "order: n must be in 1..20";
    case Status::kNonFiniteParameter:
      return "a parameter (K, P, chi, eta, step, ...) is not finite";
    case Status::kNotSymmetric:
      return "P is not symmetric";
    case Status::kNotPositiveDefinite:
      return "P is not positive definite";
    case Status::kNotANorm:
      return "P G_r + G_r P is not positive definite: V would not be a norm";
    case Status::kBadChi:
      return "chi must be > 1";
    case Status::kBadEta:
      return "eta must be a positive multiple of the step";
    case Status::kBadStep:
      return "step must be > 0";
    case Status::kWindowTooLong:
      return "eta/step + 1 exceeds the window capacity";
    case Status::kBadPsiMin:
      return "psi_min must be >= 0";
    case Status::kBadUMax:
      return "u_max must be > 0";
    case Status::kBadVBounds:
      return "v_min must be >= 0, v_max > 0 and v_min <= v_max";
    case Status::kBadDifferentiator:
      return "differentiator: L and lambda must be > 0, input_order in -1..order+1";
    case Status::kNotInitialized:
      return "not initialized";
  }
  return "unknown status";
}

/// The status of norm_setup (kernel.h) as a Status.
constexpr Status norm_setup_status(int code) {
  switch (code) {
    case 0:
      return Status::kOk;
    case 1:
      return Status::kBadOrder;
    case 2:
      return Status::kNonFiniteParameter;
    case 3:
      return Status::kNotSymmetric;
    case 4:
      return Status::kNotPositiveDefinite;
    default:
      return Status::kNotANorm;
  }
}

/// Bits of a step's status (kernel.h): 0 for a normal sample.
enum StepStatus : unsigned {
  kTimeRejected = DHOSMC_STATUS_TIME_REJECTED,  ///< t not finite or not after the last: u held
  kNonFinite = DHOSMC_STATUS_NONFINITE,         ///< y has a NaN or inf: u held (or zero)
  kEarly = DHOSMC_STATUS_EARLY,                 ///< < h/2 after the last sample: merged by max
  kGap = DHOSMC_STATUS_GAP,                     ///< ≥ 1.5 h after the last: V held over the gap
  kSaturated = DHOSMC_STATUS_SATURATED,         ///< |u| clamped to u_max
  kNormLimit = DHOSMC_STATUS_NORM_LIMIT,        ///< the norm hit its iteration limit
};

/// What to output for a sample with a non-finite y.
enum class OnNonFinite { kHold, kZero };

}  // namespace dhosmc::fixed
