// The numeric certificate on the level sets of an analysis norm W = V_{P_a} ≠ V_P: the pieces'
// enclosures against point values, W's derivative against a finite difference along the true
// vector field, P_a = P reproducing the design path, and the chosen P_a's margin at d̄ = 1 against
// an independent sample.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "certificate_fixture.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

namespace nd = numeric_certificate_detail;

using namespace certificate_fixture;  // paper, analysis_P, on_ellipsoid, h_sym

Vector paper_K() {
  return paper().K;
}

Matrix paper_P() {
  return paper().P;
}

// sup/inf of V_P over W's unit sphere plus a box contain every sampled V_P(z + ω).
TEST(NumericAnalysis, SumNormBoundsContainTheSampledNorms) {
  const Matrix P = paper_P(), Pa = analysis_P();
  const HomogeneousNorm V(P);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  for (double w : {0.0, 1e-4, 1e-2}) {
    const Vector om = Vector::Constant(3, w);
    const double hi = nd::sum_norm_sup(P, Pa, om), lo = nd::sum_norm_inf(P, Pa, om);
    ASSERT_TRUE(std::isfinite(hi));
    if (w <= 1e-4) ASSERT_GT(lo, 0.0);  // 0 ("none found") is valid, and happens at w = 10⁻²
    double smax = 0, smin = 1e300;
    for (int k = 0; k < 4000; ++k) {
      const Vector z = on_ellipsoid(Pa, gen);
      Vector o(3);
      for (int i = 0; i < 3; ++i) o[i] = w * (k % 2 ? ud(gen) : (ud(gen) > 0 ? 1.0 : -1.0));
      const double v = V(z + o);
      smax = std::max(smax, v), smin = std::min(smin, v);
      EXPECT_LE(v, hi * (1 + 1e-9));
      EXPECT_GE(v, lo * (1 - 1e-9));
    }
    // Not far off either: within 5 % of the sampled extremes at w = 0 (the sets' true extent).
    if (w == 0.0) {
      EXPECT_LT(hi, 1.05 * smax);
      EXPECT_GT(lo, 0.95 * smin);
    }
  }
  // P_a = P: the unit spheres coincide, V_P = 1 on it.
  EXPECT_NEAR(nd::sum_norm_sup(P, P, Vector::Zero(3)), 1.0, 1e-3);
  EXPECT_NEAR(nd::sum_norm_inf(P, P, Vector::Zero(3)), 1.0, 1e-3);
}

// dW/dt = N_a / zᵀ(HP_a + P_aH)z on {W = r} against a central difference of W along
// ẋ = Ax + b(K D(Ψ⁻¹)(x + w) + d) + δ with Ψ = σr, constant w, d, δ.
TEST(NumericAnalysis, NumeratorIsTheDerivativeOfW) {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const HomogeneousNorm V(P), W(Pa);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    const double r = std::exp(2.0 * ud(gen));
    const Vector z = on_ellipsoid(Pa, gen);
    Vector x(3), w(3), om(3), delta(3), eps(3);
    for (int i = 0; i < 3; ++i) {
      x[i] = std::pow(r, 3 - i) * z[i];
      w[i] = 1e-3 * ud(gen);
      om[i] = w[i] / std::pow(r, 3 - i);
      delta[i] = i < 2 ? 1e-2 * ud(gen) : 0.0;
    }
    const double d = ud(gen);
    const double floor = k % 3 == 0 ? 2.0 * V(x + w) : 0.0;  // Ψ = max(V_P(y), floor)
    const double Psi = std::max(V(x + w), floor);
    double u = 0;
    for (int i = 0; i < 3; ++i) u += K[i] * (x[i] + w[i]) / std::pow(Psi, 3 - i);
    Vector xd(3);
    xd << x[1] + delta[0], x[2] + delta[1], u + d + delta[2];
    const double h = 1e-6 * r;
    const double fd = (W(x + h * xd) - W(x - h * xd)) / (2 * h);
    // The point formula with the worst d and ε: evaluate with d, ε taken at their signs by
    // passing the exact values through the bounds of a zero-width box is not possible, so
    // compare with d̄ = |d| only when it is the worst sign, else check ≤.
    const double den = z.dot(h_sym(Pa) * z);
    for (int i = 0; i < 3; ++i) eps[i] = std::abs(delta[i]) / std::pow(r, 2 - i);
    const double N_worst = nd::numerator_point_a(K, Pa, z, om, Psi / r, eps, std::abs(d));
    EXPECT_LE(fd, N_worst / den + 1e-5 * (1 + std::abs(fd))) << k;
    // Exact with d = δ = 0.
    double u0 = 0;
    for (int i = 0; i < 3; ++i) u0 += K[i] * (x[i] + w[i]) / std::pow(Psi, 3 - i);
    Vector xd0(3);
    xd0 << x[1], x[2], u0;
    const double fd0 = (W(x + h * xd0) - W(x - h * xd0)) / (2 * h);
    const double N0 = nd::numerator_point_a(K, Pa, z, om, Psi / r, Vector::Zero(3), 0.0);
    EXPECT_NEAR(fd0, N0 / den, 1e-5 * (1 + std::abs(fd0))) << k;
  }
}

// The interval enclosure of N_a over a box of (t, σ) is above N_a at sampled points of the box.
TEST(NumericAnalysis, NumeratorEnclosureContainsThePointValues) {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const Matrix T = nd::coordinates_a(K, P, Pa);
  const HomogeneousNorm V(P);
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const Vector eps = (Vector(3) << 1e-3, 2e-3, 0.0).finished();
  const Vector om = Vector::Constant(3, 1e-3);
  for (int k = 0; k < 200; ++k) {
    const Vector z0 = on_ellipsoid(Pa, gen);
    const Vector t0 = T.lu().solve(z0);
    const double w = std::pow(10.0, -1.0 - 2.0 * ud(gen));
    const Vector lo = t0.array() - w, hi = t0.array() + w;
    // σ ≥ V_P(z + ω) (the branch and bound's contraction guarantees it; |u| ≤ ū uses it).
    const double s_lo = V(z0) * (1.1 + ud(gen)), s_hi = s_lo * (1.0 + w);
    const double up = nd::numerator_upper_a(K, P, Pa, lo, hi, s_lo, s_hi, om, eps, 0.5);
    for (int m = 0; m < 20; ++m) {
      Vector t(3), o(3);
      for (int i = 0; i < 3; ++i) t[i] = lo[i] + (hi[i] - lo[i]) * ud(gen);
      for (int i = 0; i < 3; ++i) o[i] = om[i] * (ud(gen) < 0.5 ? -1.0 : 1.0);
      const double s = s_lo + (s_hi - s_lo) * ud(gen);
      if (s < V(T * t + o)) continue;
      const double N = nd::numerator_point_a(K, Pa, T * t, o, s, eps, 0.5);
      EXPECT_LE(N, up) << k << " " << m;
    }
  }
}

// The centred form over a small box of t (after the contraction) is above N_a at sampled points
// of W's sphere in the box, for ω at the box's corners and σ = max(V_P(z + ω), f), f ∈ [0, f̄].
TEST(NumericAnalysis, CentredEnclosureContainsThePointValues) {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const Matrix T = nd::coordinates_a(K, P, Pa);
  const HomogeneousNorm V(P);
  std::mt19937 gen(13);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const Vector eps = (Vector(3) << 1e-4, 2e-4, 0.0).finished();
  int finite = 0, points = 0;
  for (int k = 0; k < 150; ++k) {
    const Vector z0 = on_ellipsoid(Pa, gen);
    const Vector t0 = T.lu().solve(z0);
    const double w = std::pow(10.0, -2.0 - 2.0 * ud(gen));
    const Vector om = Vector::Constant(3, k % 2 ? 1e-5 : 0.0);
    const double f_hi = k % 3 == 0 ? 1.5 * V(z0) : 0.0;
    const Vector lo = t0.array() - w, hi = t0.array() + w;
    const double up = nd::numerator_upper_a_centred(K, P, Pa, lo, hi, om, eps, 0.7, f_hi);
    ASSERT_GT(up, -1e300) << k;  // t0 is on the sphere
    if (!std::isfinite(up)) continue;
    ++finite;
    for (int m = 0; m < 30; ++m) {
      Vector t(3), o(3);
      for (int i = 0; i < 3; ++i) t[i] = lo[i] + (hi[i] - lo[i]) * ud(gen);
      Vector z = T * t;
      z /= std::sqrt(z.dot(Pa * z));  // onto W's sphere; keep it only if still in the box
      const Vector tz = T.lu().solve(z);
      if (((tz - lo).array() < 0).any() || ((hi - tz).array() < 0).any()) continue;
      for (int i = 0; i < 3; ++i) o[i] = om[i] * (ud(gen) < 0.5 ? -1.0 : 1.0);
      const double s = std::max(V(z + o), f_hi * ud(gen));
      EXPECT_LE(nd::numerator_point_a(K, Pa, z, o, s, eps, 0.7), up) << k << " " << m;
      ++points;
    }
  }
  EXPECT_GT(finite, 100);
  EXPECT_GT(points, 1000);
}

// P_a = P given explicitly takes the design path: the same r* bit for bit.
TEST(NumericAnalysis, GivenPEqualsTheDesignPath) {
  const HomogeneousDesign h = design_homogeneous(2, 1.0);
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.w_sup = Vector::Constant(2, 1e-2);
  o.delta_sup = (Vector(2) << 1e-2, 0.0).finished();
  o.samples = 500;
  o.rel_tol = 0.05;
  const NumericCertificate a = numeric_certificate(h.K, h.P, o);
  o.analysis = AnalysisNorm::kGiven;
  o.P_a = h.P;
  const NumericCertificate b = numeric_certificate(h.K, h.P, o);
  ASSERT_TRUE(a.certified);
  ASSERT_TRUE(b.certified);
  EXPECT_EQ(a.r_star, b.r_star);
  EXPECT_EQ(a.x_norm_max, b.x_norm_max);
  EXPECT_EQ(a.boxes_total, b.boxes_total);
  EXPECT_EQ(b.analysis, "given");
  EXPECT_TRUE(b.P_a == h.P);
}

TEST(NumericAnalysis, RefusesABadAnalysisMatrix) {
  const Vector K = paper_K();
  const Matrix P = paper_P();
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.w_sup = Vector::Constant(3, 1e-2);
  o.delta_sup = Vector::Zero(3);
  o.analysis = AnalysisNorm::kGiven;
  o.P_a = Matrix::Identity(2, 2);
  try {
    numeric_certificate(K, P, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("P_a must be 3x3, got 2x2"), std::string::npos)
        << e.what();
  }
  o.P_a = -Matrix::Identity(3, 3);
  try {
    numeric_certificate(K, P, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("P_a: ", 0), 0u) << e.what();
  }
  o.analysis = AnalysisNorm::kOptimized;
  o.optimize_samples = 5;
  EXPECT_THROW(numeric_certificate(K, P, o), InputError);
}

// The paper's (K, P) at d̄ = 1: V_P's level sets are not dominated (sampled margin > 0, the
// documented +0.26 of N), the proxy's P_a is: its margin at large W, checked here on 20 000 fresh
// points with numerator_point_a, is < 0.
TEST(NumericAnalysis, ChosenAnalysisNormDominatesTheMatchedDisturbance) {
  const Vector K = paper_K();
  const Matrix P = paper_P();
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = Vector::Constant(3, 1e-3);
  o.delta_sup = (Vector(3) << 3e-4, 5e-4, 0.0).finished();
  o.d_sup = 1.0;
  o.analysis = AnalysisNorm::kOptimized;
  o.optimize_samples = 150;
  o.optimize_evaluations = 250;
  o.box_budget = 2000;  // the certificate itself is not the point here
  const NumericCertificate c = numeric_certificate(K, P, o);
  EXPECT_GT(c.margin_design, 0.0);
  EXPECT_LT(c.margin_sampled, 0.0);
  ASSERT_EQ(c.analysis, "optimized");
  const Matrix& Pa = c.P_a;
  const HomogeneousNorm V(P), check(Pa);  // P_a ≻ 0, HP_a + P_aH ≻ 0
  std::mt19937 gen(99);
  double worst = -1e300;
  for (int k = 0; k < 20000; ++k) {
    const Vector z = on_ellipsoid(Pa, gen);
    const double N = nd::numerator_point_a(K, Pa, z, Vector::Zero(3), V(z), Vector::Zero(3), 1.0);
    worst = std::max(worst, N / z.dot(h_sym(Pa) * z));
  }
  // Below 0 on fresh points; the proxy's own value (150 points, optimized over) is optimistic.
  EXPECT_LT(worst, 0.0);
  EXPECT_LE(c.margin_sampled, worst);
}

}  // namespace
}  // namespace dhosmc
