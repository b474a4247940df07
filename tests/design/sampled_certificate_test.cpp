// The sampled-data certificate: its constants against independent eigen-decompositions, its
// one-step deviation bound against actual Euler steps of the ILF HOSMC loop, and the outer
// search's r*_h against h (→ the continuous r* as h → 0, growing with h).
#include "dhosmc/design/sampled_certificate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "certificate_fixture.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

using namespace certificate_fixture;  // Gains, paper, dilate

// The ILF law u = K D(Ψ⁻¹) y, Ψ = max(V(y), V_min) (control/hosmc.hpp without v_max).
double ilf_u(const Vector& K, const HomogeneousNorm& V, const Vector& y, double v_min) {
  const double psi = std::max(V(y), v_min);
  return K.dot(dilate(1 / psi, y));
}

TEST(SampledCertificate, ConstantsAgainstEigenDecompositions) {
  const Gains g = paper();
  const SampledConstants k = sampled_constants(g.K, g.P);
  const int n = 3;
  const Matrix X = g.P.inverse();
  Matrix HP(n, n);
  Vector v(n);
  for (int i = 0; i < n; ++i) {
    v[i] = (n - i) * g.K[i];
    for (int j = 0; j < n; ++j) HP(i, j) = (2 * n - i - j) * g.P(i, j);
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> ge(HP, g.P);
  const double lambda = ge.eigenvalues().minCoeff();
  EXPECT_LE(k.lambda, lambda);
  EXPECT_GT(k.lambda, lambda * (1 - 1e-6));
  EXPECT_NEAR(k.lambda, 0.040, 0.001);  // docs/certificate.md: min zᵀ(HP+PH)z = 0.040
  const double kappa = std::sqrt(v.dot(X * v));
  EXPECT_GE(k.kappa, kappa);
  EXPECT_LT(k.kappa, kappa * (1 + 1e-6));
  double U = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(k.c[i], std::sqrt(X(i, i)));
    EXPECT_LT(k.c[i], std::sqrt(X(i, i)) * (1 + 1e-9));
    U += std::abs(g.K[i]) * std::sqrt(X(i, i));
  }
  EXPECT_GE(k.U, U);
  // U bounds the ILF law everywhere: sampled points of every size, with and without the floor.
  const HomogeneousNorm V(g.P);
  std::mt19937 gen(3);
  std::normal_distribution<double> N01;
  for (int t = 0; t < 2000; ++t) {
    Vector y(n);
    for (int i = 0; i < n; ++i) y[i] = N01(gen) * std::pow(10.0, t % 7 - 3);
    EXPECT_LE(std::abs(ilf_u(g.K, V, y, 0.1)), k.U);
  }
  EXPECT_THROW(sampled_constants(g.K, -g.P), InputError);
  EXPECT_THROW(sampled_constants(Vector::Ones(2), g.P), InputError);
}

// Actual Euler steps: x_k near a level, w, δ, d in their boxes, τ = t_k + θh; the deviation at
// the level r = V(x(τ)) bounds |u(x_k + w) − u(x(τ) + w)| and |θh (A f_k)_i|.
TEST(SampledCertificate, DeviationContainsEulerSteps) {
  const Gains g = paper();
  const SampledConstants k = sampled_constants(g.K, g.P);
  const HomogeneousNorm V(g.P);
  const int n = 3;
  const double v_min = 0.1, h = 5e-3, d_bar = 0.1;
  Vector w_bar(n), delta_bar(n);
  w_bar << 0.01, 0.01, 0.01;
  delta_bar << 0.003, 0.005, 0;
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> U01(0, 1), Upm(-1, 1);
  std::normal_distribution<double> N01;
  int checked = 0;
  double worst_ratio = 0;
  for (int t = 0; t < 800; ++t) {
    Vector z(n);
    for (int i = 0; i < n; ++i) z[i] = N01(gen);
    z /= std::sqrt(z.dot(g.P * z));
    const double level = std::pow(10.0, 1 + 4 * U01(gen));
    const Vector xk = dilate(level, z);
    Vector w(n), delta(n);
    for (int i = 0; i < n; ++i) w[i] = w_bar[i] * Upm(gen), delta[i] = delta_bar[i] * Upm(gen);
    const double d = d_bar * Upm(gen), theta = U01(gen);
    const double uk = ilf_u(g.K, V, xk + w, v_min);
    Vector f(n);
    for (int i = 0; i + 1 < n; ++i) f[i] = xk[i + 1] + delta[i];
    f[n - 1] = uk + d + delta[n - 1];
    const Vector x = xk + theta * h * f;
    const double r = V(x);
    const SampledDeviation dev = sampled_deviation(g.P, k, w_bar, delta_bar, d_bar, h, r);
    if (!dev.finite) continue;
    ++checked;
    const double e = std::abs(uk - ilf_u(g.K, V, x + w, v_min));
    EXPECT_LE(e, dev.d_extra) << "r = " << r;
    worst_ratio = std::max(worst_ratio, e / dev.d_extra);
    for (int i = 0; i < n; ++i) EXPECT_LE(std::abs(f[i]), dev.F[i]) << i;
    for (int i = 0; i + 1 < n; ++i)
      EXPECT_LE(std::abs(theta * h * f[i + 1]), dev.delta_extra[i]) << i;
    EXPECT_EQ(dev.delta_extra[n - 1], 0.0);
    EXPECT_GT(V(x + w), r * dev.v_lo);
  }
  EXPECT_GT(checked, 300);
  EXPECT_GT(worst_ratio, 0);  // the deviation is not identically zero
  // The bound falls like 1/r at large levels (homogeneity of degree 0).
  const SampledDeviation a = sampled_deviation(g.P, k, w_bar, delta_bar, d_bar, h, 1e4);
  const SampledDeviation b = sampled_deviation(g.P, k, w_bar, delta_bar, d_bar, h, 1e5);
  ASSERT_TRUE(a.finite && b.finite);
  EXPECT_LT(b.d_extra, a.d_extra / 5);
  for (int i = 0; i + 1 < n; ++i)  // scaled: r^{i−n} δ̄_h,i decreases too
    EXPECT_LT(b.delta_extra[i] * std::pow(1e5, i + 1 - n),
              a.delta_extra[i] * std::pow(1e4, i + 1 - n));
}

TEST(SampledCertificate, TendsToTheContinuousOneAndGrowsWithTheStep) {
  const HomogeneousDesign d = design_homogeneous(2, 1.0);
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = Vector::Constant(2, 1e-3);
  o.delta_sup = Vector::Zero(2);
  o.d_sup = 0.05;
  o.r_max = 1e9;
  o.rel_tol = 0.05;
  const NumericCertificate base = numeric_certificate(d.K, d.P, o);
  ASSERT_TRUE(base.certified) << base.reason;
  double last = 0;
  for (double h : {1e-9, 1e-3}) {  // each an outer bisection of certificates: two suffice
    const SampledCertificate s = sampled_certificate(d.K, d.P, o, h);
    ASSERT_TRUE(s.certified) << h << ": " << s.reason;
    EXPECT_EQ(s.r_continuous, base.r_star);
    EXPECT_GE(s.r_star, base.r_star);
    EXPECT_LT(s.N_upper, 0.0);  // the run that decided r*_h certified sup N < 0 there
    EXPECT_GT(s.boxes, 0);
    EXPECT_GE(s.r_star, last / 1.1) << h;  // grows with h (up to the two searches' tolerances)
    if (h == 1e-9) EXPECT_LT(s.r_star, base.r_star * 1.1);
    last = s.r_star;
  }
  EXPECT_GT(last, base.r_star * 1.5);
  o.controller = NumericController::kDelayedHosmc;
  o.chi = 1.1;
  o.eta = 0.1;
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, 1e-3), InputError);
  o.controller = NumericController::kHosmc;
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, 0.0), InputError);
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, NAN), InputError);
}

}  // namespace
}  // namespace dhosmc
