// The linear baseline done right: continuous-time LQR for a single-input plant ẋ = A x + b u,
//   min ∫ xᵀQx + R u² dt,  u = −K x,  K = R⁻¹ bᵀ X,
//   AᵀX + XA − X b R⁻¹ bᵀ X + Q = 0  (the CARE), X the stabilizing solution,
// solved by SLICOT's SB02OD (deflating subspaces of the extended Hamiltonian pencil).
#pragma once

#include <string>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// Largest accepted relative residual of the CARE, ‖AᵀX + XA − XbR⁻¹bᵀX + Q‖_F /
/// (2‖A‖_F‖X‖_F + ‖X b‖²/R + ‖Q‖_F).
inline constexpr double kMaxLqrResidual = 1e-10;

struct LqrGain {
  Vector K;                 ///< u = −K x
  Matrix X;                 ///< the stabilizing solution of the CARE (symmetric, ⪰ 0)
  double residual = 0;      ///< the CARE's relative residual (above), ≤ kMaxLqrResidual
  double max_real_eig = 0;  ///< the largest real part of the eigenvalues of A − bK, < 0
};

/// Continuous-time LQR for (A, b), Q ⪰ 0 (n×n, symmetric), R > 0. InputError naming plant.A /
/// plant.b for a bad pair (shape, non-finite, not stabilizable: an uncontrollable eigenvalue with
/// Re λ ≥ 0, found by SLICOT's AB01MD staircase), naming key_prefix + "Q" / "R" for a bad weight
/// (shape, non-finite, not symmetric, not positive semidefinite, R ≤ 0; an unobservable mode of
/// (Q, A) on the imaginary axis, which leaves no stabilizing solution). NumericalError when
/// SB02OD fails or its solution fails the checks (residual, X ⪰ 0, Re λ(A − bK) < 0).
LqrGain lqr_gain(const Matrix& A, const Vector& b, const Matrix& Q, double R,
                 const std::string& key_prefix = "controller.");

}  // namespace dhosmc
