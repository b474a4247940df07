// The homogeneous norm of eq. (Q) for a compile-time order N and scalar T (float or double):
// header-only, no heap, no exceptions; init() validates P and returns a Status.
#pragma once

#include <array>

#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/fixed/status.hpp"

namespace dhosmc::fixed {

/// Worst case of the norm's evaluations of q per call, measured by the adversarial search of
/// tests/fixed/norm_search.cpp (`ctest -C fixed_search -L fixed_search`), run on this solver
/// with 100000 hard y per P: 96.6 million double and 86.1 million float evaluations over
/// n = 1 … 12 and 20; the closed-form designs for ρ = 0.5, 1, 2, 5, the paper's P, random and
/// Lyapunov-built ill-conditioned P; y over 10^±30 per component, zeros, single components at
/// T's extremes, P's extreme eigendirections; cold, and warm from 1e-3, e^±3, 2^±4, 10^±12,
/// 10^±(1…30) away and from the previous sample. Median 3; the limit flag never set. The value
/// is the worst found, as measured: double 18 (n = 6, the ρ = 5 design, warm from the previous
/// sample; more than 15 in 8 cases), float 15 (n = 2, a P of condition 1e10, cold; 8 cases),
/// also for float's accurate last step and q from its polynomial (n ≤ 12; at n = 20 that took 26).
/// tests/fixed/norm_iterations_test.cpp enforces it on a subset.
template <class T>
inline constexpr int kNormWorstIterations = Kernel<T>::kFloat ? 15 : 18;

template <class T, int N>
class HomogeneousNorm {
  static_assert(N >= 1 && N <= DHOSMC_KERNEL_MAX_ORDER, "order N must be in 1..20");

 public:
  using Vec = std::array<T, N>;
  using Mat = std::array<T, N * N>;  ///< row-major (P is symmetric)

  /// Validates P: symmetric, P ≻ 0, P G_r + G_r P ≻ 0.
  Status init(const Mat& P) {
    ok_ = false;
    const Status s = norm_setup_status(kernel::norm_setup(N, P.data(), half_log2_diag_.data()));
    if (s != Status::kOk) return s;
    P_ = P;
    ok_ = true;
    return s;
  }
  bool ok() const { return ok_; }
  const Mat& P() const { return P_; }
  const Vec& half_log2_diag() const { return half_log2_diag_; }

  /// V(y) (0 at y = 0; y must be finite), warm-started from guess > 0 if given.
  T operator()(const T* y, T guess = T(0), int* iterations = nullptr) const {
    unsigned status = 0;
    return kernel::norm(N, P_.data(), half_log2_diag_.data(), y, guess, iterations, &status);
  }
  T operator()(const Vec& y, T guess = T(0), int* iterations = nullptr) const {
    return (*this)(y.data(), guess, iterations);
  }

 private:
  Mat P_{};
  Vec half_log2_diag_{};
  bool ok_ = false;
};

}  // namespace dhosmc::fixed
