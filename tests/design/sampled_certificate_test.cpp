// The sampled-data certificate: its constants against independent eigen-decompositions, its
// one-step deviation bound against actual Euler steps of the ILF and delayed HOSMC loops, the
// outer search's r*_h against h (→ the continuous r* as h → 0, growing with h), and the delayed
// law's Euler loop simulated from a history in {V ≤ r*_h}.
#include "dhosmc/design/sampled_certificate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "certificate_fixture.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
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

// The n = 2 design's loop with small sups (w̄ = 10⁻³, d̄ = 0.05) for the law `c`.
NumericCertificateOptions small_sups(NumericController c) {
  NumericCertificateOptions o;
  o.controller = c;
  if (c == NumericController::kHosmc) {
    o.v_min = 0.1;
  } else {
    o.chi = 1.1;
    o.eta = 0.1;
  }
  o.w_sup = Vector::Constant(2, 1e-3);
  o.delta_sup = Vector::Zero(2);
  o.d_sup = 0.05;
  o.r_max = 1e9;
  o.rel_tol = 0.05;
  return o;
}

// r*_h at h = 10⁻⁹ and at `h_large` (each an outer bisection of certificates: two suffice): it
// tends to the continuous r* as h → 0 and grows with h.
void tends_and_grows(const HomogeneousDesign& d, const NumericCertificateOptions& o,
                     double h_large) {
  const NumericCertificate base = numeric_certificate(d.K, d.P, o);
  EXPECT_TRUE(base.certified) << base.reason;
  double last = 0;
  for (double h : {1e-9, h_large}) {
    const SampledCertificate s = sampled_certificate(d.K, d.P, o, h);
    EXPECT_TRUE(s.certified) << h << ": " << s.reason;
    if (!s.certified) continue;
    EXPECT_EQ(s.r_continuous, base.r_star);
    EXPECT_GE(s.r_star, base.r_star);
    EXPECT_LT(s.N_upper, 0.0);  // the run that decided r*_h certified sup N < 0 there
    EXPECT_GT(s.boxes, 0);
    if (o.controller == NumericController::kDelayedHosmc) {
      EXPECT_EQ(s.q, std::exp(0.5 * (o.chi - 1.0)));  // the default
      EXPECT_GT(s.floor_bound, 0.0);
      EXPECT_DOUBLE_EQ(s.window, o.eta + h);
    }
    EXPECT_GE(s.r_star, last / 1.1) << h;  // grows with h (up to the two searches' tolerances)
    if (h == 1e-9) EXPECT_LT(s.r_star, base.r_star * 1.1);
    last = s.r_star;
  }
  EXPECT_GT(last, base.r_star * 1.5);
}

TEST(SampledCertificate, TendsToTheContinuousOneAndGrowsWithTheStep) {
  const HomogeneousDesign d = design_homogeneous(2, 1.0);
  const NumericCertificateOptions o = small_sups(NumericController::kHosmc);
  tends_and_grows(d, o, 1e-3);
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, 0.0), InputError);
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, NAN), InputError);
}

// The delayed law with its floor F frozen: u = K D(Ψ⁻¹) y, Ψ = max(V(y), F) (eq. (u)).
double frozen_u(const Vector& K, const HomogeneousNorm& V, const Vector& y, double F) {
  const double psi = std::max(V(y), F);
  return K.dot(dilate(1 / psi, y));
}

DelayedHosmcParams delayed_params(const Gains& g, double chi, double eta, double h) {
  DelayedHosmcParams p;
  p.gains = {g.K, g.P};
  p.chi = chi;
  p.eta = eta;
  p.step = h;
  return p;
}

// A corner of the box |v_i| ≤ bar_i.
Vector corner(const Vector& bar, std::mt19937& gen) {
  Vector v = bar;
  for (int i = 0; i < v.size(); ++i)
    if (gen() & 1u) v[i] = -v[i];
  return v;
}

// Actual Euler steps of the library's delayed HOSMC: a window of η/h samples before t_k at levels
// up to 0.99 q·V(x_k) (the oldest the largest, so a window one sample short would change Ψ), then
// x_k.
// Checks: the controller's Ψ_k is max(V(y_k), e^{1−χ} min(M, M^χ)) over all η/h + 1 samples;
// |u_k − u(τ)| ≤ d̄_h(r) with u(τ) the law at x(τ) + w_k with that floor frozen, r = V(x(τ)); and,
// when the window's states lie in {V ≤ q r}, the floor's F_k/r ≤ e^{1−χ} q ū(qr), the bound of
// the continuous certificate's relaxation. q = 2 makes the floor active at most samples.
TEST(SampledCertificate, DelayedDeviationContainsEulerSteps) {
  const Gains g = paper();
  const SampledConstants k = sampled_constants(g.K, g.P);
  const HomogeneousNorm V(g.P);
  const int n = 3, m = 20;
  const double chi = 1.1, eta = 0.1, h = 5e-3, d_bar = 0.1;
  Vector w_bar(n), delta_bar(n);
  w_bar << 0.01, 0.01, 0.01;
  delta_bar << 0.003, 0.005, 0;
  std::mt19937 gen(17);
  std::uniform_real_distribution<double> U01(0, 1), Upm(-1, 1);
  for (const double q : {std::exp(0.5 * (chi - 1)), 2.0}) {
    int checked = 0, floored = 0, windows = 0;
    double worst_ratio = 0, floor_ratio = 0;
    for (int t = 0; t < 300; ++t) {
      const double level = std::pow(10.0, 1 + 3 * U01(gen));
      const Vector xk = dilate(level, on_ellipsoid(g.P, gen));
      DelayedHosmc c(delayed_params(g, chi, eta, h));
      ASSERT_EQ(c.window_length(), static_cast<std::size_t>(m + 1));
      double M = 0, window_V = V(xk);
      for (int j = 0; j < m; ++j) {
        const double l = level * q * (j == 0 ? 0.99 : 0.3 + 0.6 * U01(gen));
        const Vector xj = dilate(l, on_ellipsoid(g.P, gen));
        const Vector yj = xj + corner(w_bar, gen);
        c.step((j - m) * h, yj);
        M = std::max(M, V(yj));
        window_V = std::max(window_V, V(xj));
      }
      Vector w(n), delta(n);
      for (int i = 0; i < n; ++i) w[i] = w_bar[i] * Upm(gen), delta[i] = delta_bar[i] * Upm(gen);
      const Vector yk = xk + w;
      M = std::max(M, V(yk));
      const ControlSample cs = c.step(0.0, yk);
      const double F = std::exp(1 - chi) * std::min(M, std::pow(M, chi));
      ASSERT_NEAR(cs.psi, std::max(V(yk), F), 1e-12 * cs.psi) << "the window's η/h + 1 samples";
      if (F > V(yk)) ++floored;
      const double d = d_bar * Upm(gen), theta = U01(gen);
      Vector f(n);
      for (int i = 0; i + 1 < n; ++i) f[i] = xk[i + 1] + delta[i];
      f[n - 1] = cs.u + d + delta[n - 1];
      const Vector x = xk + theta * h * f;
      const double r = V(x);
      const SampledDeviation dev = sampled_deviation(g.P, k, w_bar, delta_bar, d_bar, h, r);
      if (!dev.finite) continue;
      ++checked;
      const double e = std::abs(cs.u - frozen_u(g.K, V, x + w, F));
      EXPECT_LE(e, dev.d_extra) << "r = " << r << ", floor " << F;
      worst_ratio = std::max(worst_ratio, e / dev.d_extra);
      for (int i = 0; i < n; ++i) EXPECT_LE(std::abs(f[i]), dev.F[i]) << i;
      for (int i = 0; i + 1 < n; ++i)
        EXPECT_LE(std::abs(theta * h * f[i + 1]), dev.delta_extra[i]) << i;
      if (window_V <= q * r) {  // the Razumikhin condition at τ
        ++windows;
        Vector omega(n);
        for (int i = 0; i < n; ++i) omega[i] = w_bar[i] / std::pow(q * r, n - i);
        const double f_hi = std::exp(1 - chi) * q *
                            numeric_certificate_detail::sum_norm_sup(g.P, omega) * (1 + 1e-12);
        EXPECT_LE(F / r, f_hi) << "r = " << r;
        floor_ratio = std::max(floor_ratio, F / r / f_hi);
      }
    }
    EXPECT_GT(checked, 200) << q;
    EXPECT_GT(windows, 100) << q;
    EXPECT_GT(worst_ratio, 0) << q;
    EXPECT_GT(floor_ratio, 0.9) << q;  // the windows come close to the bound: it is not vacuous
    if (q == 2.0) EXPECT_GT(floored, 200);
  }
}

// r*_h of the delayed law → its continuous r* as h → 0, grows with h; h must divide η.
TEST(SampledCertificate, DelayedTendsToTheContinuousOneAndGrowsWithTheStep) {
  const HomogeneousDesign d = design_homogeneous(2, 1.0);
  const NumericCertificateOptions o = small_sups(NumericController::kDelayedHosmc);
  tends_and_grows(d, o, 1e-2);
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, 0.03), InputError);  // not the simulator's window
  EXPECT_THROW(sampled_certificate(d.K, d.P, o, 0.2), InputError);   // h > η: no window at all
}

// The library's delayed HOSMC in an explicit-Euler loop at h = 5·10⁻³ with perturbations at the
// box's corners (switched at random every 10 steps): from a window of samples in {V ≤ r*_h} (the
// oldest on its boundary) and x_0 on {V = r*_h}, every V(x_k) stays ≤ r*_h; from 4 r*_h (window
// and x_0), the loop ends in {V ≤ r*_h} within 10 s.
TEST(SampledCertificate, DelayedEulerLoopStaysInItsBound) {
  const Gains g = second_order();
  const HomogeneousNorm V(g.P);
  const int n = 2, m = 20;
  const double h = 5e-3, chi = 1.1, eta = 0.1;
  NumericCertificateOptions o;
  o.controller = NumericController::kDelayedHosmc;
  o.chi = chi;
  o.eta = eta;
  o.w_sup = Vector::Constant(n, 1e-3);
  o.delta_sup = Vector::Zero(n);
  o.delta_sup[0] = 1e-3;
  o.d_sup = 0.05;
  o.r_max = 1e9;
  const SampledCertificate s = sampled_certificate(g.K, g.P, o, h);
  ASSERT_TRUE(s.certified) << s.reason;
  const double r = s.r_star;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> U01(0, 1);
  for (int run = 0; run < 8; ++run) {
    // Runs 0–5 start on {V = r*_h}: they stay in it; runs 6, 7 at 4 r*_h: they end in it.
    const double start = run < 6 ? r : 4 * r;
    DelayedHosmc c(delayed_params(g, chi, eta, h));
    for (int j = 0; j < m; ++j)
      c.step((j - m) * h, dilate(start * (j == 0 ? 1.0 : U01(gen)), on_ellipsoid(g.P, gen)) +
                              corner(o.w_sup, gen));
    Vector x = dilate(start, on_ellipsoid(g.P, gen));
    Vector w, delta;
    double d = 0, max_V = 0, late_V = 0;
    for (int kstep = 0; kstep < 4000; ++kstep) {
      if (kstep % 10 == 0) {
        w = corner(o.w_sup, gen), delta = corner(o.delta_sup, gen);
        d = (gen() & 1u) ? o.d_sup : -o.d_sup;
      }
      const double u = c.step(kstep * h, x + w).u;
      Vector f(n);
      f[0] = x[1] + delta[0];
      f[1] = u + d + delta[1];
      x += h * f;
      ASSERT_TRUE(x.allFinite());
      max_V = std::max(max_V, V(x));
      if (kstep >= 2000) late_V = std::max(late_V, V(x));
    }
    if (run < 6) EXPECT_LE(max_V, r) << "run " << run;
    EXPECT_LE(late_V, r) << "run " << run;  // (measured: 0.056, r*_h = 2.12, continuous r* 0.165)
  }
}

}  // namespace
}  // namespace dhosmc
