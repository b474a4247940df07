// The numeric ISS certificate: its interval enclosures against point values, the search's r*
// against its monotonicity, the dilation's exact scaling and a simulation of the loop.
#include "dhosmc/design/numeric_certificate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "certificate_fixture.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

namespace nd = numeric_certificate_detail;
using namespace certificate_fixture;  // Gains, paper, second_order, on_ellipsoid

NumericCertificateOptions ilf_options(int n, double w, double delta, double d, double v_min) {
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.v_min = v_min;
  o.w_sup = Vector::Constant(n, w);
  o.delta_sup = Vector::Constant(n, delta);
  o.delta_sup[n - 1] = 0.0;
  o.d_sup = d;
  o.samples = 1000;
  o.rel_tol = 0.05;
  return o;
}

TEST(NumericCertificate, NormEnclosureContainsThePointValues) {
  const Gains g = paper();
  const HomogeneousNorm V(g.P);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double scale = std::exp(std::uniform_real_distribution<double>(-2.0, 2.0)(gen));
    Vector c = on_ellipsoid(g.P, gen) * scale, half(3);
    for (int i = 0; i < 3; ++i) half[i] = 0.05 * u01(gen) * std::abs(c[i]) + 1e-6;
    const nd::Range r = nd::enclose_norm(g.P, c - half, c + half);
    ASSERT_LE(r.lo, r.hi);
    for (int k = 0; k < 50; ++k) {
      Vector y(3);
      for (int i = 0; i < 3; ++i) y[i] = c[i] + (2.0 * u01(gen) - 1.0) * half[i];
      const double v = V(y);
      EXPECT_LE(r.lo, v) << trial;
      EXPECT_GE(r.hi, v) << trial;
    }
    // A box around one point: the enclosure is tight.
    const nd::Range p = nd::enclose_norm(g.P, c, c);
    EXPECT_NEAR(p.hi / V(c), 1.0, 1e-9);
    EXPECT_NEAR(p.lo / V(c), 1.0, 1e-9);
  }
}

TEST(NumericCertificate, SumNormSupBoundsEveryPerturbedNorm) {
  const Gains g = paper();
  const HomogeneousNorm V(g.P);
  std::mt19937 gen(3);
  for (double w : {1e-4, 1e-3, 1e-2}) {
    Vector omega(3);
    omega << w * w * w, w * w, w;  // a level's box D(r⁻¹)w̄
    const double ub = nd::sum_norm_sup(g.P, omega);
    double worst = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vector z = on_ellipsoid(g.P, gen);
      for (int c = 0; c < 8; ++c) {
        Vector y = z;
        for (int i = 0; i < 3; ++i) y[i] += (c >> i & 1 ? 1 : -1) * omega[i];
        worst = std::max(worst, V(y));
      }
    }
    EXPECT_GE(ub, worst) << w;
    EXPECT_GT(worst, 1.0);
    EXPECT_LT(ub - 1.0, 30.0 * (worst - 1.0)) << "the bound is not absurdly loose";
  }
  EXPECT_EQ(nd::sum_norm_sup(g.P, Vector::Zero(3)), 1.0);
}

TEST(NumericCertificate, NumeratorEnclosureContainsThePointValues) {
  const Gains g = paper();
  const Matrix T = nd::coordinates(g.K, g.P);
  // T is the congruence of the closed loop's form: TᵀPT = I within rounding.
  EXPECT_LT((T.transpose() * g.P * T - Matrix::Identity(3, 3)).norm(), 1e-10);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Vector eps(3);
  eps << 0.01, 0.02, 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector t0 = T.inverse() * on_ellipsoid(g.P, gen);
    Vector tl(3), th(3), Dl(3), Dh(3);
    for (int i = 0; i < 3; ++i) {
      const double w = 0.1 * u01(gen);
      tl[i] = t0[i] - w, th[i] = t0[i] + w;
      const double d0 = 0.01 * (2 * u01(gen) - 1), dw = 0.01 * u01(gen);
      Dl[i] = d0 - dw, Dh[i] = d0 + dw;
    }
    const double rl = u01(gen), rh = rl + (1 - rl) * u01(gen);
    const double up = nd::numerator_upper(g.K, g.P, tl, th, Dl, Dh, rl, rh, eps, 0.3);
    for (int k = 0; k < 30; ++k) {
      Vector t(3), D(3);
      for (int i = 0; i < 3; ++i)
        t[i] = tl[i] + u01(gen) * (th[i] - tl[i]), D[i] = Dl[i] + u01(gen) * (Dh[i] - Dl[i]);
      const Vector z = T * t, zh = z + D;
      const double rho = rl + u01(gen) * (rh - rl);
      EXPECT_LE(nd::numerator_point(g.K, g.P, z, zh, rho, eps, 0.3), up) << trial;
    }
  }
}

// dV/dt on {V = r} from the formula N / zᵀ(HP + PH)z against a central difference of V along
// ẋ = Ax + b(u + d) + δ (the implicit differentiation of eq. (Q) the certificate rests on).
TEST(NumericCertificate, NumeratorIsTheDerivativeOfV) {
  const Gains g = paper();
  const HomogeneousNorm V(g.P);
  std::mt19937 gen(5);
  for (int k = 0; k < 50; ++k) {
    const double r = std::exp(std::uniform_real_distribution<double>(-1.0, 2.0)(gen));
    const Vector z = on_ellipsoid(g.P, gen), zh = on_ellipsoid(g.P, gen);
    const double rho = 0.7;
    Vector x(3), Dz(3);
    for (int i = 0; i < 3; ++i) x[i] = std::pow(r, 3 - i) * z[i];
    // u = K D(ρ) ẑ, d = 0, δ = 0: ẋ = Ax + b u.
    double u = 0;
    for (int i = 0; i < 3; ++i) u += g.K[i] * std::pow(rho, 3 - i) * zh[i];
    Vector xd(3);
    xd << x[1], x[2], u;
    const double h = 1e-6 * r;
    const double fd = (V(x + h * xd) - V(x - h * xd)) / (2 * h);
    Matrix H = Matrix::Zero(3, 3);
    H.diagonal() << 3, 2, 1;
    const double den = z.dot((H * g.P + g.P * H) * z);
    const double N = nd::numerator_point(g.K, g.P, z, zh, rho, Vector::Zero(3), 0.0);
    EXPECT_NEAR(fd, N / den, 1e-5 * (1 + std::abs(N / den))) << k;
  }
}

TEST(NumericCertificate, RefusesBadInput) {
  const Gains g = paper();
  NumericCertificateOptions o = ilf_options(3, 0.1, 0.01, 0.05, 0.1);
  o.controller = NumericController::kDelayedHosmc;
  o.chi = 1.0, o.eta = 0.1;
  EXPECT_THROW(numeric_certificate(g.K, g.P, o), InputError);
  o.chi = 1.1, o.eta = 0.0;
  EXPECT_THROW(numeric_certificate(g.K, g.P, o), InputError);
  o = ilf_options(3, 0.1, 0.01, 0.05, 0.1);
  o.w_sup = Vector::Constant(2, 0.1);
  EXPECT_THROW(numeric_certificate(g.K, g.P, o), InputError);
  o = ilf_options(3, -0.1, 0.01, 0.05, 0.1);
  EXPECT_THROW(numeric_certificate(g.K, g.P, o), InputError);
  o = ilf_options(3, 0.1, 0.01, 0.05, 0.1);
  o.box_budget = -1;
  EXPECT_THROW(numeric_certificate(g.K, g.P, o), InputError);
  Matrix bad = g.P;
  bad(0, 0) = -1;
  EXPECT_THROW(numeric_certificate(g.K, bad, ilf_options(3, 0.1, 0.01, 0.05, 0.1)), InputError);
}

// The paper's (K, P): at large V only d remains, 2zᵀP(A + bK)z + 2|(Pz)_n| d̄ < 0 on zᵀPz = 1
// fails for d̄ = 1 (sampled: the largest dominated d̄ is about 0.128): refused.
TEST(NumericCertificate, MatchedBoundNotDominatedIsNotCertified) {
  const Gains g = paper();
  NumericCertificateOptions o = ilf_options(3, 0.1, 0.0, 1.0, 0.1);
  const NumericCertificate c = numeric_certificate(g.K, g.P, o);
  EXPECT_FALSE(c.certified);
  EXPECT_NE(c.reason.find("not ISS-certified at that size"), std::string::npos);
}

TEST(NumericCertificate, RStarGrowsWithTheSupsAndBoundsTheSampledLevel) {
  const Gains g = second_order();
  double last = 0;
  for (double w : {1e-3, 1e-2, 1e-1}) {
    const NumericCertificate c = numeric_certificate(g.K, g.P, ilf_options(2, w, w, 0.05, 0.0));
    ASSERT_TRUE(c.certified) << c.reason;
    EXPECT_GT(c.r_star, last) << w;
    EXPECT_LE(c.r_lower, c.r_star);
    EXPECT_LT(c.N_upper, 0.0);
    EXPECT_LE(c.N_sampled, c.N_upper);
    // the extents of {V ≤ r*}: r*^{n−i+1}√(P⁻¹)_ii
    const Matrix X = g.P.inverse();
    EXPECT_NEAR(c.x_max[0], c.r_star * c.r_star * std::sqrt(X(0, 0)), 1e-9 * c.x_max[0]);
    EXPECT_NEAR(c.x_max[1], c.r_star * std::sqrt(X(1, 1)), 1e-9 * c.x_max[1]);
    EXPECT_GE(c.x_norm_max, c.x_max.maxCoeff() * (1 - 1e-12));
    last = c.r_star;
  }
}

// As the sups → 0 (V_min = 0, d̄ = 0) the certified level → 0 with them.
TEST(NumericCertificate, RStarVanishesWithTheSups) {
  const Gains g = second_order();
  const NumericCertificate a = numeric_certificate(g.K, g.P, ilf_options(2, 1e-2, 1e-2, 0.0, 0.0));
  const NumericCertificate b = numeric_certificate(g.K, g.P, ilf_options(2, 1e-6, 1e-6, 0.0, 0.0));
  ASSERT_TRUE(a.certified && b.certified);
  EXPECT_LT(b.r_star, 0.01 * a.r_star);
}

// The dilation: (w̄_i, δ̄_i, V_min) → (λ^{n−i+1} w̄_i, λ^{n−i} δ̄_i, λ V_min) maps every level
// bound of r onto those of λr, so r* → λ r* (up to the bisection's tolerance).
TEST(NumericCertificate, HomogeneityScalesRStar) {
  const Gains g = second_order();
  NumericCertificateOptions a = ilf_options(2, 0.02, 0.03, 0.05, 0.01);
  NumericCertificateOptions b = a;
  const double lambda = 4.0;
  b.w_sup << a.w_sup[0] * lambda * lambda, a.w_sup[1] * lambda;
  b.delta_sup << a.delta_sup[0] * lambda, a.delta_sup[1];
  b.v_min = a.v_min * lambda;
  const NumericCertificate ca = numeric_certificate(g.K, g.P, a);
  const NumericCertificate cb = numeric_certificate(g.K, g.P, b);
  ASSERT_TRUE(ca.certified && cb.certified);
  EXPECT_NEAR(cb.r_star / (lambda * ca.r_star), 1.0, 2.5 * a.rel_tol);
}

// The continuous loop (RK4, h small) from points of {V = 1.5 r*} with perturbations switching
// among the box's corners: V never exceeds 1.5 r* and ends below r* (to the integration error).
TEST(NumericCertificate, SimulatedLoopStaysInAndEntersTheCertifiedSet) {
  const Gains g = second_order();
  NumericCertificateOptions o = ilf_options(2, 0.05, 0.05, 0.05, 0.02);
  o.delta_sup[1] = 0.0;
  const NumericCertificate c = numeric_certificate(g.K, g.P, o);
  ASSERT_TRUE(c.certified) << c.reason;
  const HomogeneousNorm V(g.P);
  std::mt19937 gen(2);
  std::uniform_int_distribution<int> coin(0, 1);
  for (int run = 0; run < 20; ++run) {
    Vector z = on_ellipsoid(g.P, gen), x(2);
    const double r0 = 1.5 * c.r_star;
    x << r0 * r0 * z[0], r0 * z[1];
    double vmax = 0;
    const double h = 1e-4;
    Vector w(2), delta(2);
    double d = 0;
    auto f = [&](const Vector& s) {
      const Vector y = s + w;
      const double vy = V(y);
      const double psi = std::max(vy, o.v_min);
      const double u = psi > 0 ? g.K[0] * y[0] / (psi * psi) + g.K[1] * y[1] / psi : 0.0;
      Vector r(2);
      r << s[1] + delta[0], u + d;
      return r;
    };
    for (int k = 0; k < 100000; ++k) {
      if (k % 200 == 0) {  // a new corner of the perturbation box every 0.02 s
        for (int i = 0; i < 2; ++i) w[i] = (coin(gen) ? 1 : -1) * o.w_sup[i];
        delta << (coin(gen) ? 1 : -1) * o.delta_sup[0], 0.0;
        d = (coin(gen) ? 1 : -1) * o.d_sup;
      }
      const Vector k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                   k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      vmax = std::max(vmax, V(x));
    }
    EXPECT_LE(vmax, r0 * (1 + 1e-6)) << run;
    EXPECT_LE(V(x), c.r_star * (1 + 1e-3)) << run;
  }
}

// The delayed law (χ = 1.1, η = 0.1) at the default Razumikhin factor q = e^{(χ−1)/2}: the floor
// e^{1−χ}qū of Ψ/r stays below v at every certified level, so ρ = 1 and r* is the ILF law's with
// V_min = 0 (to the bisection's tolerance), while q = e^{χ−1} lets the floor reach v and costs
// more than 10×. The delayed loop (RK4, h = 10⁻⁴, M the largest V(y) of the last η of samples),
// started from a constant history on {V = 1.2 r*} with the box's corners switched every 0.02 s,
// never leaves {V ≤ 1.2 r*} and ends inside {V ≤ r*}.
TEST(NumericCertificate, DelayedLawAtTheDefaultFactorHasTheIlfBound) {
  const Gains g = paper();  // Section 6's sizes at noise scale 0.01, d̄ = 0.1
  NumericCertificateOptions ilf = ilf_options(3, 1e-3, 0.0, 0.1, 0.0);
  ilf.delta_sup << 3e-4, 5e-4, 0.0;
  NumericCertificateOptions o = ilf;
  o.controller = NumericController::kDelayedHosmc;
  o.chi = 1.1;
  o.eta = 0.1;
  const NumericCertificate ci = numeric_certificate(g.K, g.P, ilf);
  const NumericCertificate c = numeric_certificate(g.K, g.P, o);
  ASSERT_TRUE(ci.certified && c.certified) << ci.reason << c.reason;
  EXPECT_DOUBLE_EQ(c.q, std::exp(0.05));
  EXPECT_LT(c.floor_bound, 1.0);
  EXPECT_NEAR(c.r_star / ci.r_star, 1.0, 2.5 * o.rel_tol);
  NumericCertificateOptions wide = o;
  wide.q = std::exp(0.1);
  const NumericCertificate cw = numeric_certificate(g.K, g.P, wide);
  EXPECT_TRUE(!cw.certified || cw.r_star > 10.0 * c.r_star) << cw.r_star << " vs " << c.r_star;

  const HomogeneousNorm V(g.P);
  std::mt19937 gen(5);
  std::uniform_int_distribution<int> coin(0, 1);
  const double h = 1e-4;
  const int window = static_cast<int>(std::lround(o.eta / h));
  for (int run = 0; run < 4; ++run) {
    const double r0 = 1.2 * c.r_star;
    Vector x = dilate(r0, on_ellipsoid(g.P, gen));
    Vector w = Vector::Zero(3), delta = Vector::Zero(3);
    double d = 0;
    std::vector<double> vy_hist(window, V(x));  // V(y) of the last η: a constant history
    double m_prev = 0;                          // max over the stored samples
    auto f = [&](const Vector& s) {
      const Vector y = s + w;
      const double vy = V(y);
      const double m = std::max(m_prev, vy);
      const double psi = std::max(vy, std::exp(1.0 - o.chi) * std::min(m, std::pow(m, o.chi)));
      Vector r(3);
      r << s[1] + delta[0], s[2] + delta[1], g.K.dot(dilate(1.0 / psi, y)) + d;
      return r;
    };
    double vmax = 0;
    for (int k = 0; k < 80000; ++k) {
      if (k % 200 == 0) {
        for (int i = 0; i < 3; ++i) {
          w[i] = (coin(gen) ? 1 : -1) * o.w_sup[i];
          delta[i] = (coin(gen) ? 1 : -1) * o.delta_sup[i];
        }
        d = (coin(gen) ? 1 : -1) * o.d_sup;
      }
      m_prev = *std::max_element(vy_hist.begin(), vy_hist.end());
      const Vector k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                   k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      vy_hist[k % window] = V(x + w);
      vmax = std::max(vmax, V(x));
    }
    EXPECT_LE(vmax, r0 * (1 + 1e-6)) << run;
    EXPECT_LE(V(x), c.r_star * (1 + 1e-3)) << run;
  }
}

// Hard inputs: n = 4 (the homogeneous design, ρ = 1) and n = 5 (the LMI design). Small sups are
// certified; the loop (RK4, h = 10⁻⁴ for 8 s, the box's corners switched every 0.02 s, or a
// sinusoidal d at its bound) started on {V = 1.2 r*} never leaves {V ≤ 1.2 r*} and ends inside {V ≤
// r*}; a matched disturbance far above what the gains dominate has no r* (not ISS-certified at that
// size).
void check_order(const Gains& hd, double sup, double d_bar, double d_refused) {
  const int n = static_cast<int>(hd.K.size());
  NumericCertificateOptions o = ilf_options(n, sup, sup, d_bar, 0.1);
  o.samples = 500;
  const NumericCertificate c = numeric_certificate(hd.K, hd.P, o);
  ASSERT_TRUE(c.certified) << "n = " << n << ": " << c.reason;
  EXPECT_LT(c.N_upper, 0.0);
  EXPECT_LE(c.r_lower, c.r_star);
  const HomogeneousNorm V(hd.P);
  std::mt19937 gen(3 + n);
  std::uniform_int_distribution<int> coin(0, 1);
  for (int run = 0; run < 6; ++run) {
    const double r0 = 1.2 * c.r_star;
    Vector x = dilate(r0, on_ellipsoid(hd.P, gen));
    Vector w = Vector::Zero(n), delta = Vector::Zero(n);
    double d = 0;
    const bool sinusoid = run % 2 == 1;
    auto f = [&](const Vector& s, double t) {
      const Vector y = s + w;
      const double psi = std::max(V(y), o.v_min);
      const double u = hd.K.dot(dilate(1.0 / psi, y));
      Vector r(n);
      for (int i = 0; i + 1 < n; ++i) r[i] = s[i + 1] + delta[i];
      r[n - 1] = u + (sinusoid ? o.d_sup * std::sin(10.0 * t) : d) + delta[n - 1];
      return r;
    };
    const double h = 1e-4;
    double vmax = 0;
    for (int k = 0; k < 80000; ++k) {
      if (k % 200 == 0) {  // a new corner of the perturbation box every 0.02 s
        for (int i = 0; i < n; ++i) {
          w[i] = (coin(gen) ? 1 : -1) * o.w_sup[i];
          delta[i] = (coin(gen) ? 1 : -1) * o.delta_sup[i];
        }
        d = (coin(gen) ? 1 : -1) * o.d_sup;
      }
      const double t = k * h;
      const Vector k1 = f(x, t), k2 = f(x + 0.5 * h * k1, t + 0.5 * h),
                   k3 = f(x + 0.5 * h * k2, t + 0.5 * h), k4 = f(x + h * k3, t + h);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      vmax = std::max(vmax, V(x));
    }
    EXPECT_LE(vmax, r0 * (1 + 1e-6)) << "n = " << n << ", run " << run;
    EXPECT_LE(V(x), c.r_star * (1 + 1e-3)) << "n = " << n << ", run " << run;
  }
  o.d_sup = d_refused;
  const NumericCertificate big = numeric_certificate(hd.K, hd.P, o);
  EXPECT_FALSE(big.certified) << "n = " << n;
  EXPECT_NE(big.reason.find("not ISS-certified at that size"), std::string::npos) << big.reason;
}

TEST(NumericCertificate, HardInputsOrderFour) {
  const HomogeneousDesign h = design_homogeneous(4, 1.0);
  check_order({h.K, h.P}, 1e-4, 0.01, 10.0);
}

// n = 5: the homogeneous design's margin is λmax(P A_cl + A_clᵀP, P) = −0.0019 (cond P ≈ 10⁸)
// and 50 000 boxes do not prove it even at d̄ = 0; Theorem 1's LMI design has −1.31.
TEST(NumericCertificate, HardInputsOrderFive) {
  const LmiDesign l = design_lmi(5, 1.0, 0.5, 1.0);
  check_order({l.K, l.P}, 1e-4, 0.01, 10.0);
}

}  // namespace
}  // namespace dhosmc
