#include "dhosmc/design/lqr.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <string>

#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

template <class E>
std::string error_of(const Matrix& A, const Vector& b, const Matrix& Q, double R,
                     const std::string& prefix = "controller.") {
  try {
    lqr_gain(A, b, Q, R, prefix);
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

// Solves M X + X Mᵀ = C by the Kronecker form (I⊗M + M⊗I) vec X = vec C (small n only).
Matrix lyapunov(const Matrix& M, const Matrix& C) {
  const int n = static_cast<int>(M.rows());
  Matrix L = Matrix::Zero(n * n, n * n);
  const Matrix I = Matrix::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      L.block(i * n, j * n, n, n) += I(i, j) * M;
      L.block(i * n, j * n, n, n) += M(i, j) * I;
    }
  const Vector x = L.fullPivLu().solve(Eigen::Map<const Vector>(C.data(), n * n));
  Matrix X = Eigen::Map<const Matrix>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

// Kleinman's Newton iteration, independent of SLICOT: from a stabilizing K₀ (Bass: with
// α > max Re λ(A), Y solving (A + αI)Y + Y(A + αI)ᵀ = 2bbᵀ, K₀ = bᵀY⁻¹), repeat
// (A − bK)ᵀX + X(A − bK) = −(Q + R KᵀK), K = bᵀX/R.
Matrix kleinman(const Matrix& A, const Vector& b, const Matrix& Q, double R) {
  const int n = static_cast<int>(A.rows());
  const double alpha =
      std::max(0.0, Eigen::EigenSolver<Matrix>(A, false).eigenvalues().real().maxCoeff()) + 1.0;
  const Matrix Ma = A + alpha * Matrix::Identity(n, n);
  const Matrix Y = lyapunov(Ma, 2 * b * b.transpose());
  Eigen::RowVectorXd K = b.transpose() * Y.inverse();
  Matrix X;
  for (int it = 0; it < 60; ++it) {
    const Matrix Ak = A - b * K;
    X = lyapunov(Ak.transpose(), -(Q + R * K.transpose() * K));
    const Eigen::RowVectorXd Kn = b.transpose() * X / R;
    const bool done = (Kn - K).norm() <= 1e-15 * Kn.norm();
    K = Kn;
    if (done) break;
  }
  return X;
}

// The double integrator with Q = I, R = 1, by hand: X = [[√3, 1], [1, √3]], K = [1, √3].
TEST(Lqr, DoubleIntegratorByHand) {
  Matrix A(2, 2);
  A << 0, 1, 0, 0;
  Vector b(2);
  b << 0, 1;
  const LqrGain g = lqr_gain(A, b, Matrix::Identity(2, 2), 1.0);
  EXPECT_NEAR(g.K(0), 1.0, 1e-13);
  EXPECT_NEAR(g.K(1), std::sqrt(3.0), 1e-13);
  EXPECT_NEAR(g.X(0, 0), std::sqrt(3.0), 1e-13);
  EXPECT_NEAR(g.X(0, 1), 1.0, 1e-13);
  EXPECT_NEAR(g.X(1, 1), std::sqrt(3.0), 1e-13);
  EXPECT_LE(g.residual, 1e-14);
  // Closed loop s² + √3 s + 1: Re λ = −√3/2.
  EXPECT_NEAR(g.max_real_eig, -std::sqrt(3.0) / 2, 1e-12);
}

// Stabilizable, not controllable: A = diag(−1, a), b = e₂, Q = I, R = 1 decouples into
// −2X₁₁ + 1 = 0 and 2aX₂₂ − X₂₂² + 1 = 0: X = diag(1/2, a + √(a²+1)), K = [0, X₂₂].
TEST(Lqr, StabilizableUncontrollableByHand) {
  const double a = 2.0;
  Matrix A(2, 2);
  A << -1, 0, 0, a;
  Vector b(2);
  b << 0, 1;
  const LqrGain g = lqr_gain(A, b, Matrix::Identity(2, 2), 1.0);
  const double x22 = a + std::sqrt(a * a + 1);
  EXPECT_NEAR(g.X(0, 0), 0.5, 1e-13);
  EXPECT_NEAR(g.X(1, 1), x22, 1e-12);
  EXPECT_NEAR(g.X(0, 1), 0.0, 1e-13);
  EXPECT_NEAR(g.K(0), 0.0, 1e-13);
  EXPECT_NEAR(g.K(1), x22, 1e-12);
}

// Random pairs n = 2…6, Q = CᵀC + εI or rank-one CᵀC (detectable for a random C), R ∈ [0.1, 10]:
// SB02OD's X against Kleinman's.
TEST(Lqr, RandomAgainstKleinman) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(-1, 1);
  double worst = 0, worst_res = 0;
  int cases = 0;
  for (int n = 2; n <= 6; ++n)
    for (int trial = 0; trial < 12; ++trial) {
      Matrix A(n, n), C(trial % 2 ? 1 : n, n);
      Vector b(n);
      for (int i = 0; i < n; ++i) {
        b(i) = N(rng);
        for (int j = 0; j < n; ++j) A(i, j) = N(rng);
      }
      for (int i = 0; i < C.rows(); ++i)
        for (int j = 0; j < n; ++j) C(i, j) = N(rng);
      const Matrix Q = C.transpose() * C;
      const double R = std::pow(10.0, U(rng));
      const LqrGain g = lqr_gain(A, b, Q, R);
      const Matrix Xk = kleinman(A, b, Q, R);
      const double e = (g.X - Xk).norm() / Xk.norm();
      const Matrix rk = A.transpose() * Xk + Xk * A - Xk * b * b.transpose() * Xk / R + Q;
      if (e > 1e-10)
        std::printf("n=%d trial=%d: |dX|/|X| %.3g, SB02OD residual %.3g, Kleinman residual %.3g\n",
                    n, trial, e, g.residual,
                    rk.norm() / (2 * A.norm() * Xk.norm() + (Xk * b).squaredNorm() / R + Q.norm()));
      worst = std::max(worst, e);
      worst_res = std::max(worst_res, g.residual);
      EXPECT_LE(e, 1e-8) << "n=" << n << " trial=" << trial;
      EXPECT_LE(g.residual, kMaxLqrResidual);
      EXPECT_LT(g.max_real_eig, 0);
      const Vector Kk = b.transpose() * Xk / R;
      EXPECT_LE((g.K - Kk).norm(), 1e-8 * Kk.norm());
      ++cases;
    }
  std::printf("%d cases: |X - X_kleinman|/|X| <= %.3g, CARE residual <= %.3g\n", cases, worst,
              worst_res);
}

TEST(Lqr, BadWeightsNamed) {
  Matrix A(2, 2);
  A << 0, 1, 0, 0;
  Vector b(2);
  b << 0, 1;
  Matrix Q = Matrix::Identity(2, 2);
  Q(0, 1) = 0.5;
  std::string m = error_of<InputError>(A, b, Q, 1.0);
  EXPECT_NE(m.find("controller.Q must be symmetric"), std::string::npos) << m;
  Q << 1, 2, 2, 1;  // eigenvalues 3, −1
  m = error_of<InputError>(A, b, Q, 1.0, "controller[2].");
  EXPECT_NE(m.find("controller[2].Q must be positive semidefinite, its smallest eigenvalue is -1"),
            std::string::npos)
      << m;
  m = error_of<InputError>(A, b, Matrix::Identity(3, 3), 1.0);
  EXPECT_NE(m.find("controller.Q must be 2x2"), std::string::npos) << m;
  for (double R : {0.0, -1.0, double(NAN), double(INFINITY)}) {
    m = error_of<InputError>(A, b, Matrix::Identity(2, 2), R);
    EXPECT_NE(m.find("controller.R must be a finite number > 0"), std::string::npos) << m;
  }
  Q = Matrix::Identity(2, 2);
  Q(1, 1) = NAN;
  m = error_of<InputError>(A, b, Q, 1.0);
  EXPECT_NE(m.find("controller.Q has a non-finite entry at (2, 2)"), std::string::npos) << m;
}

TEST(Lqr, NoStabilizingSolutionRefused) {
  // An unstable mode the input cannot reach.
  Matrix A(2, 2);
  A << 1, 0, 0, -1;
  Vector b(2);
  b << 0, 1;
  std::string m = error_of<InputError>(A, b, Matrix::Identity(2, 2), 1.0);
  EXPECT_NE(m.find("not stabilizable: the mode 1 is not controllable"), std::string::npos) << m;
  // The double integrator with Q = 0: the modes at 0 are not seen by Q.
  A << 0, 1, 0, 0;
  m = error_of<InputError>(A, b, Matrix::Zero(2, 2), 1.0);
  EXPECT_NE(m.find("controller.Q: the mode 0 of plant.A lies on the imaginary axis"),
            std::string::npos)
      << m;
  // Q = e₁e₁ᵀ is singular but sees the mode through x₁; by hand X = [[√2, 1], [1, √2]],
  // K = [1, √2] (closed loop s² + √2 s + 1).
  Matrix Q = Matrix::Zero(2, 2);
  Q(0, 0) = 1;
  const LqrGain g = lqr_gain(A, b, Q, 1.0);
  EXPECT_NEAR(g.max_real_eig, -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(g.X(0, 0), std::sqrt(2.0), 1e-13);
  EXPECT_NEAR(g.K(0), 1.0, 1e-13);
  EXPECT_NEAR(g.K(1), std::sqrt(2.0), 1e-13);
}

}  // namespace
}  // namespace dhosmc
