#include "dhosmc/design/homogeneous_design.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

// Smallest eigenvalue of S M S with S = diag(M_ii^{-1/2}): same inertia as M (congruence), and
// accurate for the graded matrices of this design (entries spanning ~30 orders of magnitude).
double min_eig_scaled(const Matrix& M) {
  const Vector s = M.diagonal().cwiseAbs().cwiseSqrt().cwiseInverse();
  const Matrix S = s.asDiagonal() * (0.5 * (M + M.transpose())) * s.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Matrix>(S, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

void expect_gains(int n, double rho, std::initializer_list<double> expected, double tol) {
  const HomogeneousDesign d = design_homogeneous(n, rho);
  ASSERT_EQ(d.K.size(), n);
  int i = 0;
  for (double k : expected) {
    EXPECT_NEAR(d.K(i), k, tol * std::abs(k)) << "n=" << n << " rho=" << rho << " i=" << i;
    ++i;
  }
}

// Reference gains of docs/paper-facts.md §1 and Section 6 of the paper (printed to 4 digits).
TEST(DesignHomogeneous, ReferenceGains) {
  expect_gains(2, 1.0, {-5.5, -3.0}, 1e-12);
  expect_gains(2, 2.0, {-19.0, -6.0}, 1e-12);
  expect_gains(3, 1.0, {-43.681818, -24.560606, -6.0}, 1e-7);
  expect_gains(3, 2.0, {-310.4, -91.7333, -12.0}, 1e-6);
  expect_gains(4, 2.0, {-7680.4849, -2161.9679, -274.42628, -20.0}, 1e-7);
}

TEST(DesignHomogeneous, PaperPrintedP) {
  const HomogeneousDesign d = design_homogeneous(3, 2.0);
  Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(d.P(i, j), P(i, j), 0.5e-4) << i << "," << j;
}

// The designs that cannot be written: the exact design's P, rounded to double (correctly: the
// binary128 construction rounds each entry once), has PG + GP indefinite — confirmed in 80-digit
// arithmetic with an exact rational LDLᵀ of the rounded P (issue 13).
bool known_unrepresentable(int n, double rho) {
  return (n == 9 && rho == 2.0) || (n == 10 && (rho == 1.0 || rho == 2.0)) ||
         (n == 11 && (rho == 1.0 || rho == 2.0)) || (n == 12 && rho >= 0.5);
}

// (A + bK + ρG)X + X(A + bK + ρG)ᵀ = 0: the identity behind dV/dt = −ρ.
TEST(DesignHomogeneous, ClosedLoopIdentityHolds) {
  for (double rho : {0.5, 1.0, 2.0}) {
    for (int n = 1; n <= 12; ++n) {
      HomogeneousDesign d;
      try {
        d = design_homogeneous(n, rho);
      } catch (const NumericalError& e) {
        EXPECT_TRUE(known_unrepresentable(n, rho)) << "n=" << n << " rho=" << rho << e.what();
        continue;
      }
      EXPECT_FALSE(known_unrepresentable(n, rho)) << "n=" << n << " rho=" << rho;
      const Matrix F =
          shift_matrix(n) + input_vector(n) * d.K.transpose() + rho * dilation_generator(n);
      const Matrix R = F * d.X + d.X * F.transpose();
      const double scale = 2.0 * (F.cwiseAbs() * d.X.cwiseAbs()).norm();
      if (n > 1) EXPECT_LE(R.norm(), 1e-9 * scale) << "n=" << n << " rho=" << rho;
      if (n == 1) EXPECT_EQ(R.norm(), 0.0);  // F = 0 for n = 1
      // trace identity: trace(F) = 0 ⇔ K_n = −ρ n(n+1)/2 (since FX + XFᵀ = 0 ⇒ tr(F) = 0).
      EXPECT_NEAR(d.K(n - 1), -rho * n * (n + 1) / 2.0, 1e-9 * rho * n * n);
    }
  }
}

// Every order either yields a design whose P the homogeneous norm accepts (what every scenario
// using it needs) or reports NumericalError naming the reason; with ρ = 2, n ≤ 8 must succeed
// and n = 9, 10, 11 must be refused (their rounded P are not admissible, see above). Rounded to
// double, X and P are certifiably positive definite up to n = 6 by plain (scaled) eigenvalues.
TEST(DesignHomogeneous, WrittenDesignsAreAdmissibleOrRefused) {
  for (int n = 1; n <= kMaxOrder; ++n) {
    HomogeneousDesign d;
    try {
      d = design_homogeneous(n, 2.0);
    } catch (const NumericalError& e) {
      EXPECT_GT(n, 8) << "design failed at n = " << n;
      const std::string what = e.what();
      EXPECT_TRUE(what.find("cannot be written") != std::string::npos ||
                  what.find("exceeds the working precision") != std::string::npos)
          << what;
      continue;
    }
    EXPECT_LE(n, 8) << n;
    const Matrix G = dilation_generator(n);
    if (n <= 6) {
      EXPECT_GT(min_eig_scaled(d.X), 0.0) << n;
      EXPECT_GT(min_eig_scaled(d.P), 0.0) << n;
      EXPECT_GT(min_eig_scaled(d.P * G + G * d.P), 0.0) << n;
      EXPECT_GT(min_eig_scaled(d.X * G + G * d.X), 0.0) << n;
      EXPECT_LE((d.P * d.X - Matrix::Identity(n, n)).norm(), 1e-6) << n;
    }
    EXPECT_EQ(d.P, d.P.transpose()) << n;
    EXPECT_NO_THROW(HomogeneousNorm{d.P}) << n;
  }
  try {
    design_homogeneous(10, 1.0);
    ADD_FAILURE() << "n = 10, rho = 1 written";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("P G_r + G_r P"), std::string::npos) << e.what();
  }
}

TEST(DesignHomogeneous, NormValuesOfNotes) {
  const HomogeneousDesign d = design_homogeneous(3, 2.0);
  HomogeneousNorm V(d.P);
  EXPECT_NEAR(V(Vector::Unit(3, 0)), 1.97971947408, 1e-10);
  EXPECT_NEAR(V(Vector::Unit(3, 2)), 0.17385827634, 1e-10);
}

TEST(DesignHomogeneous, RejectsBadInput) {
  EXPECT_THROW(design_homogeneous(0, 1.0), InputError);
  EXPECT_THROW(design_homogeneous(kMaxOrder + 1, 1.0), InputError);
  EXPECT_THROW(design_homogeneous(3, 0.0), InputError);
  EXPECT_THROW(design_homogeneous(3, -1.0), InputError);
  EXPECT_THROW(design_homogeneous(3, std::nan("")), InputError);
}

}  // namespace
}  // namespace dhosmc
