#include "dhosmc/design/plant_transform.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

using LMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

std::string input_error(const Matrix& A, const Vector& b, double limit = kMaxChainFormCondition) {
  try {
    chain_form(A, b, limit);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A random controllable pair: dense A, b, optionally badly scaled by a diagonal similarity
// D = diag(10^{s_i}), s_i ∈ [−scale, scale] (controllability and cond-invariant quantities kept).
void random_pair(int n, double scale, std::mt19937_64& rng, Matrix& A, Vector& b) {
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(-scale, scale);
  A.resize(n, n);
  b.resize(n);
  for (int i = 0; i < n; ++i) {
    b(i) = N(rng);
    for (int j = 0; j < n; ++j) A(i, j) = N(rng);
  }
  Vector d(n);
  for (int i = 0; i < n; ++i) d(i) = std::pow(10.0, U(rng));
  A = d.asDiagonal() * A * d.cwiseInverse().asDiagonal();
  b = d.asDiagonal() * b;
}

// Ackermann-style, in long double: t₁ = e_nᵀ 𝒞⁻¹ with 𝒞 = [b, Ab, …, A^{n−1}b], rows t₁A^k.
// Then T_ack b = e_n, so the Brunovsky T with T b = β e_n is β T_ack (the form is unique up to
// that scale).
LMatrix ackermann_T(const Matrix& A, const Vector& b) {
  const int n = static_cast<int>(A.rows());
  const LMatrix Al = A.cast<long double>();
  LMatrix C(n, n);
  C.col(0) = b.cast<long double>();
  for (int k = 1; k < n; ++k) C.col(k) = Al * C.col(k - 1);
  Eigen::Matrix<long double, Eigen::Dynamic, 1> en =
      Eigen::Matrix<long double, Eigen::Dynamic, 1>::Zero(n);
  en(n - 1) = 1;
  LMatrix T(n, n);
  T.row(0) = C.transpose().fullPivLu().solve(en).transpose();
  for (int k = 1; k < n; ++k) T.row(k) = T.row(k - 1) * Al;
  return T;
}

std::vector<std::complex<double>> sorted_eigenvalues(const Matrix& M) {
  Eigen::EigenSolver<Matrix> es(M, false);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(),
                                       es.eigenvalues().data() + es.eigenvalues().size());
  std::sort(ev.begin(), ev.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return ev;
}

// θ̈ = −θ̇/τ + (k/τ)u with x = (θ, θ̇) is the Brunovsky form itself: T = I, a = (0, −1/τ),
// β = k/τ, bit for bit. Written the other way round, x = (θ̇, θ), it goes through SLICOT; by hand
// z = (θ, θ̇) (z₁ the flat output θ, scaled so that β = ‖b‖ = k/τ): T = [[0, 1], [1, 0]].
TEST(PlantTransform, DcMotorByHand) {
  const double tau = 0.05, k = 2.5;
  Matrix A(2, 2);
  A << 0, 1, 0, -1 / tau;
  Vector b(2);
  b << 0, k / tau;
  const ChainForm f = chain_form(A, b);
  EXPECT_TRUE(f.T == Matrix::Identity(2, 2));
  EXPECT_TRUE(f.T_inv == Matrix::Identity(2, 2));
  EXPECT_EQ(f.a(0), 0.0);
  EXPECT_EQ(f.a(1), -1 / tau);
  EXPECT_EQ(f.beta, k / tau);
  EXPECT_EQ(f.cond_T, 1.0);

  Matrix As(2, 2);
  As << -1 / tau, 0, 1, 0;
  Vector bs(2);
  bs << k / tau, 0;
  const ChainForm g = chain_form(As, bs);
  Matrix Tbh(2, 2);
  Tbh << 0, 1, 1, 0;
  EXPECT_LT((g.T - Tbh).norm(), 1e-15);
  EXPECT_LT((g.T_inv - Tbh).norm(), 1e-15);
  EXPECT_NEAR(g.a(0), 0.0, 1e-13);
  EXPECT_NEAR(g.a(1), -1 / tau, 1e-13);
  EXPECT_NEAR(g.beta, k / tau, 1e-13);
  EXPECT_NEAR(g.cond_T, 1.0, 1e-14);
}

// A plant already in Brunovsky form (any a, β of either sign) is returned exactly.
TEST(PlantTransform, BrunovskyExactlyReturnsIdentity) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N;
  for (int n = 1; n <= 8; ++n) {
    Matrix A = shift_matrix(n);
    for (int j = 0; j < n; ++j) A(n - 1, j) = N(rng);
    Vector b = Vector::Zero(n);
    b(n - 1) = (n % 2 ? -1.0 : 1.0) * std::exp(N(rng));
    const ChainForm f = chain_form(A, b);
    EXPECT_TRUE(f.T == Matrix::Identity(n, n)) << n;
    EXPECT_TRUE(f.T_inv == Matrix::Identity(n, n)) << n;
    EXPECT_TRUE(f.a == A.row(n - 1).transpose()) << n;
    EXPECT_EQ(f.beta, b(n - 1));
  }
}

// Random controllable pairs, n = 2…6, well and badly scaled: the verification residual, the
// closed loop under a fixed chain feedback v = −kᵀz mapped back to x (its eigenvalues are the
// roots −1, …, −n of the chain polynomial), and T against the Ackermann construction.
TEST(PlantTransform, RandomPairsClosedLoopAndAckermann) {
  std::mt19937_64 rng(2026);
  int checked = 0, ackermann = 0;
  double worst_residual = 0, worst_eig = 0, worst_ack = 0;
  for (int n = 2; n <= 6; ++n) {
    // k: coefficients of ∏(s + i) = sⁿ + k_n s^{n−1} + … + k_1, so A_chain − e_n kᵀ has roots −i.
    Eigen::VectorXd poly = Eigen::VectorXd::Zero(n + 1);  // poly(j): coefficient of s^j
    poly(0) = 1;
    for (int i = 1; i <= n; ++i) {
      for (int j = i; j >= 1; --j) poly(j) = poly(j - 1) + i * poly(j);
      poly(0) *= i;
    }
    Vector k = poly.head(n);
    for (double scale : {0.0, 1.0, 3.0}) {
      for (int trial = 0; trial < 20; ++trial) {
        Matrix A;
        Vector b;
        random_pair(n, scale, rng, A, b);
        ChainForm f;
        try {
          f = chain_form(A, b);
        } catch (const InputError& e) {
          // Only an ill-conditioned draw may be refused, and it must say so.
          EXPECT_NE(std::string(e.what()).find("cond(T)"), std::string::npos) << e.what();
          continue;
        }
        ++checked;
        const double r = chain_form_residual(f, A, b);
        worst_residual = std::max(worst_residual, r);
        EXPECT_LE(r, kMaxChainFormResidual);
        EXPECT_NEAR(f.beta, b.norm(), 1e-14 * b.norm());
        // u = (v − aᵀz)/β with v = −kᵀz, z = T x.
        const Eigen::RowVectorXd F = -(k.transpose() + f.a.transpose()) * f.T / f.beta;
        const auto ev = sorted_eigenvalues(A + b * F);
        const double tol = 1e-9 * f.cond_T * poly.cwiseAbs().maxCoeff();
        for (int i = 0; i < n; ++i) {
          const double err = std::abs(ev[i] - std::complex<double>(-(n - i), 0));
          worst_eig = std::max(worst_eig, err / f.cond_T);
          EXPECT_LE(err, tol) << "n=" << n << " scale=" << scale << " i=" << i;
        }
        if (f.cond_T < 1e4) {
          ++ackermann;
          const LMatrix Ta = ackermann_T(A, b) * static_cast<long double>(f.beta);
          const double e = static_cast<double>((f.T.cast<long double>() - Ta).norm() / Ta.norm());
          worst_ack = std::max(worst_ack, e);
          EXPECT_LE(e, 1e-12 * f.cond_T) << "n=" << n << " scale=" << scale;
        }
      }
    }
  }
  EXPECT_GE(checked, 250);
  EXPECT_GE(ackermann, 100);
  RecordProperty("worst_residual", std::to_string(worst_residual));
  RecordProperty("worst_eig_over_cond", std::to_string(worst_eig));
  RecordProperty("worst_ackermann", std::to_string(worst_ack));
  std::printf("checked %d (Ackermann %d): residual %.3g, |eig err|/cond %.3g, Ackermann %.3g\n",
              checked, ackermann, worst_residual, worst_eig, worst_ack);
}

TEST(PlantTransform, UncontrollableRefusedWithDimension) {
  Matrix A(2, 2);
  A << 1, 0, 0, 2;
  Vector b(2);
  b << 1, 0;
  std::string m = input_error(A, b);
  EXPECT_NE(m.find("not controllable"), std::string::npos) << m;
  EXPECT_NE(m.find("dimension 1 < n = 2"), std::string::npos) << m;
  EXPECT_NE(m.find("plant.A"), std::string::npos) << m;
  // A hidden uncontrollable mode behind a rotation: still found.
  Matrix A3 = Matrix::Zero(3, 3);
  A3 << 0, 1, 0, 0, 0, 0, 0, 0, -1;  // x3 decoupled
  Vector b3(3);
  b3 << 0, 1, 0;
  const Matrix Q = Eigen::HouseholderQR<Matrix>(Matrix::Random(3, 3)).householderQ();
  m = input_error(Q * A3 * Q.transpose(), Q * b3);
  EXPECT_NE(m.find("dimension 2 < n = 3"), std::string::npos) << m;
  m = input_error(A, Vector::Zero(2));
  EXPECT_NE(m.find("dimension 0 < n = 2"), std::string::npos) << m;
}

// Nearly uncontrollable: the chain x1 ← ε x2 has cond(T) = 1/ε by hand (T = diag(1/ε, 1) up to
// the scale β); refused above the limit, with the value and the limit.
TEST(PlantTransform, BadlyConditionedRefusedWithValue) {
  Matrix A(2, 2);
  A << 0, 1e-9, 0, 0;
  Vector b(2);
  b << 0, 1;
  std::string m = input_error(A, b);
  EXPECT_NE(m.find("cond(T) = 1e09"), std::string::npos) << m;
  EXPECT_NE(m.find("limit 1e08"), std::string::npos) << m;
  A(0, 1) = 1e-6;
  const ChainForm f = chain_form(A, b);
  EXPECT_NEAR(f.cond_T, 1e6, 1e-6);
  m = input_error(A, b, 1e5);
  EXPECT_NE(m.find("exceeds the limit 1e05"), std::string::npos) << m;
}

TEST(PlantTransform, BadShapesNamed) {
  EXPECT_NE(
      input_error(Matrix::Zero(2, 3), Vector::Zero(2)).find("plant.A must be square, got 2x3"),
      std::string::npos);
  EXPECT_NE(
      input_error(Matrix::Identity(3, 3), Vector::Ones(2)).find("plant.b must have 3 entries"),
      std::string::npos);
  Matrix A = Matrix::Identity(2, 2);
  A(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(input_error(A, Vector::Ones(2)).find("plant.A has a non-finite entry nan at (2, 1)"),
            std::string::npos)
      << input_error(A, Vector::Ones(2));
  Vector b = Vector::Ones(2);
  b(0) = INFINITY;
  EXPECT_NE(input_error(Matrix::Identity(2, 2), b).find("plant.b has a non-finite"),
            std::string::npos);
  EXPECT_NE(input_error(Matrix::Identity(21, 21), Vector::Ones(21)).find("plant.A has order 21"),
            std::string::npos);
  EXPECT_NE(input_error(Matrix::Zero(0, 0), Vector::Zero(0)).find("plant.A has order 0"),
            std::string::npos);
}

// δ_x = c·b is purely matched (m = βc); T⁻¹(e_n m + δ_chain) recovers δ_x.
TEST(PlantTransform, SplitDisturbance) {
  std::mt19937_64 rng(11);
  Matrix A;
  Vector b;
  random_pair(4, 0.5, rng, A, b);
  const ChainForm f = chain_form(A, b);
  const DisturbanceSplit s = split_disturbance(f, 0.7 * b);
  EXPECT_NEAR(s.matched, 0.7 * f.beta, 1e-12 * f.beta);
  EXPECT_LT(s.mismatched.norm(), 1e-12 * f.cond_T * b.norm());
  const Vector dx = Vector::Random(4);
  const DisturbanceSplit t = split_disturbance(f, dx);
  EXPECT_EQ(t.mismatched(3), 0.0);
  Vector z = t.mismatched;
  z(3) = t.matched;
  EXPECT_LT((f.T_inv * z - dx).norm(), 1e-12 * f.cond_T * dx.norm());
  try {
    split_disturbance(f, Vector::Zero(3));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("order 4"), std::string::npos);
  }
}

}  // namespace
}  // namespace dhosmc
