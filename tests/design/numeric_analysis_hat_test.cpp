// The analysis path's default coordinates ("hat": ẑ = T t on V_P's sphere, z = D(v)ẑ − ω on
// W's): its centred enclosure of N_a over boxes against dense samples of admissible points,
// computed here independently (W's root by bisection, numerator_point_a at z), and a check
// that the samples would expose a planted mid-point evaluation.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "certificate_fixture.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

namespace nd = numeric_certificate_detail;

using namespace certificate_fixture;  // paper, analysis_P, point_on_w

Vector paper_K() {
  return paper().K;
}

Matrix paper_P() {
  return paper().P;
}

// The paper's design, the test's analysis matrix, the hat frame T (ẑ = T t on V_P's sphere) and
// V_P.
struct Hat {
  Vector K;
  Matrix P, Pa, T, Ti;
  HomogeneousNorm V;
};

Hat hat_setup() {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const Matrix T = nd::coordinates_a_hat(K, P, Pa);
  return {K, P, Pa, T, T.inverse(), HomogeneousNorm(P)};
}

struct Case {
  double w, om, eps, d, f;  // half-width in t, ω̄, ε̄, d̄, floor f̄
};

// For boxes of t around points of V_P's sphere: every admissible sample (ẑ in the box on the
// sphere, ω in its box, σ = max(V_P(z + ω), f), f ∈ [0, f̄]) has N_a ≤ the enclosure, and the
// box's sampled maximum is above its centre's value often enough that an enclosure evaluated at
// the centre only (not rigorous) would fail this test.
TEST(NumericAnalysisHat, CentredEnclosureContainsDenseSamples) {
  const Hat hat = hat_setup();
  const auto& [K, P, Pa, T, Ti, V] = hat;
  // The frame: TᵀPT ≈ I.
  EXPECT_LT((T.transpose() * P * T - Matrix::Identity(3, 3)).norm(), 1e-10);
  std::mt19937 gen(21);
  std::normal_distribution<double> nd_;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const Case cases[] = {{3e-3, 0.0, 0.0, 1.0, 0.0},
                        {1e-3, 1e-5, 2e-4, 1.0, 0.0},
                        {1e-2, 1e-6, 0.0, 0.7, 0.0},
                        {2e-3, 1e-5, 1e-4, 1.0, 0.5}};
  int finite = 0, points = 0, above_centre = 0, boxes = 0;
  for (const Case& cs : cases) {
    const Vector om = Vector::Constant(3, cs.om);
    const Vector eps = (Vector(3) << cs.eps, 2.0 * cs.eps, 0.0).finished();
    for (int k = 0; k < 60; ++k) {
      Vector s(3);
      for (int i = 0; i < 3; ++i) s[i] = nd_(gen);
      const Vector zh0 = P.llt().matrixU().solve(s.normalized());  // ẑᵀPẑ = 1
      const Vector t0 = Ti * zh0;
      const Vector lo = t0.array() - cs.w, hi = t0.array() + cs.w;
      const double up = nd::numerator_upper_a_hat(K, P, Pa, lo, hi, om, eps, cs.d, cs.f);
      ASSERT_GT(up, -1e300) << k;  // the box holds t0, a point of the sphere
      if (!std::isfinite(up)) continue;
      ++finite, ++boxes;
      const Vector zc = point_on_w(Pa, zh0, Vector::Zero(3));
      const double centre =
          nd::numerator_point_a(K, Pa, zc, Vector::Zero(3), std::max(V(zc), cs.f), eps, cs.d);
      double best = -1e300;
      for (int m = 0; m < 400; ++m) {
        Vector t(3), o(3);
        for (int i = 0; i < 3; ++i) t[i] = lo[i] + (hi[i] - lo[i]) * ud(gen);
        Vector zh = T * t;
        zh /= std::sqrt(zh.dot(P * zh));  // onto V_P's sphere; kept only if still in the box
        const Vector tz = Ti * zh;
        if (((tz - lo).array() < 0).any() || ((hi - tz).array() < 0).any()) continue;
        for (int i = 0; i < 3; ++i) o[i] = om[i] * (2.0 * ud(gen) - 1.0);
        const Vector z = point_on_w(Pa, zh, o);
        ASSERT_NEAR(z.dot(Pa * z), 1.0, 1e-9);
        const double sigma = std::max(V(z + o), cs.f * ud(gen));
        const double N = nd::numerator_point_a(K, Pa, z, o, sigma, eps, cs.d);
        EXPECT_LE(N, up) << k << " " << m << " w " << cs.w;
        best = std::max(best, N);
        ++points;
      }
      if (best > centre + 1e-9) ++above_centre;
    }
  }
  EXPECT_GT(finite, 200);
  EXPECT_GT(points, 20000);
  // A mid-point evaluation (≈ centre) would be exceeded in most boxes.
  EXPECT_GT(above_centre, boxes / 2);
}

// At a small level ω̄ is not small (W = r = 3.8 at noise scale 1: ω̄ = w̄ r^{−(n−i+1)} ≈ (1.8·10⁻³,
// 6.9·10⁻³, 0.026)) and the branch and bound splits ω's box: the enclosure over a sub-box of ω
// (ω a variable of the mean-value form, ∇_ωψ = s P_a z − a) is above every admissible sample
// with ω in that sub-box; the same enclosure without its ∇_ω term (planted) is not.
TEST(NumericAnalysisHat, OmegaSubBoxEnclosureContainsDenseSamples) {
  const Hat hat = hat_setup();
  const auto& [K, P, Pa, T, Ti, V] = hat;
  std::mt19937 gen(37);
  std::normal_distribution<double> nd_;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double r = 3.8;
  Vector om_bar(3), eps(3);
  for (int i = 0; i < 3; ++i) om_bar[i] = 0.1 / std::pow(r, 3 - i);
  eps << 0.03 / (r * r), 0.05 / r, 0.0;
  const double d_bar = 0.1, f_bar = 0.1 / r;
  int finite = 0, points = 0, planted_finite = 0, planted_violations = 0;
  for (int k = 0; k < 90; ++k) {
    const double w = k % 2 ? 1e-3 : 3e-3;
    const double frac = k % 3 == 0 ? 1.0 : k % 3 == 1 ? 0.25 : 1.0 / 16.0;  // of ω's box
    Vector olo(3), ohi(3);
    for (int i = 0; i < 3; ++i) {
      olo[i] = -om_bar[i] + 2.0 * om_bar[i] * (1.0 - frac) * ud(gen);
      ohi[i] = olo[i] + 2.0 * om_bar[i] * frac;
    }
    Vector s(3);
    for (int i = 0; i < 3; ++i) s[i] = nd_(gen);
    const Vector zh0 = P.llt().matrixU().solve(s.normalized());  // ẑᵀPẑ = 1
    const Vector t0 = Ti * zh0;
    const Vector lo = t0.array() - w, hi = t0.array() + w;
    const double up =
        nd::numerator_upper_a_hat(K, P, Pa, lo, hi, olo, ohi, om_bar, eps, d_bar, f_bar);
    const double planted =
        nd::numerator_upper_a_hat(K, P, Pa, lo, hi, olo, ohi, om_bar, eps, d_bar, f_bar, true);
    ASSERT_GT(up, -1e300) << k;  // the box holds t0, a point of the sphere
    if (std::isfinite(up)) ++finite;
    if (std::isfinite(planted)) ++planted_finite;
    bool violated = false;
    for (int m = 0; m < 250; ++m) {
      Vector t(3), o(3);
      for (int i = 0; i < 3; ++i) t[i] = lo[i] + (hi[i] - lo[i]) * ud(gen);
      Vector zh = T * t;
      zh /= std::sqrt(zh.dot(P * zh));  // onto V_P's sphere; kept only if still in the box
      const Vector tz = Ti * zh;
      if (((tz - lo).array() < 0).any() || ((hi - tz).array() < 0).any()) continue;
      for (int i = 0; i < 3; ++i)  // every fourth at a corner of ω's sub-box
        o[i] =
            m % 4 == 0 ? (ud(gen) < 0.5 ? olo[i] : ohi[i]) : olo[i] + (ohi[i] - olo[i]) * ud(gen);
      const Vector z = point_on_w(Pa, zh, o);
      ASSERT_NEAR(z.dot(Pa * z), 1.0, 1e-9);
      const double sigma = std::max(V(z + o), f_bar * ud(gen));
      const double N = nd::numerator_point_a(K, Pa, z, o, sigma, eps, d_bar);
      if (std::isfinite(up)) {
        EXPECT_LE(N, up) << k << " " << m << " w " << w << " frac " << frac;
        ++points;
      }
      if (N > planted) violated = true;
    }
    if (violated && std::isfinite(planted)) ++planted_violations;
  }
  EXPECT_GT(finite, 60);
  EXPECT_GT(points, 10000);
  // The planted form (ψ at ω's centre, no ∇_ω term) is exceeded by samples in many boxes
  // (measured: 16 of 90).
  EXPECT_GT(planted_finite, 60);
  EXPECT_GT(planted_violations, planted_finite / 10)
      << planted_violations << " of " << planted_finite;
}

// The enclosure tightens like the square of the box width (a centred form): at the centre of
// small boxes the overestimation over the sampled maximum shrinks by well over the width ratio.
TEST(NumericAnalysisHat, OverestimationShrinksFasterThanTheWidth) {
  const Hat hat = hat_setup();
  const auto& [K, P, Pa, T, Ti, V] = hat;
  std::mt19937 gen(4);
  std::normal_distribution<double> nd_;
  const Vector zero = Vector::Zero(3);
  double gap[2] = {0, 0};
  const double widths[2] = {4e-3, 1e-3};
  for (int k = 0; k < 60; ++k) {
    Vector s(3);
    for (int i = 0; i < 3; ++i) s[i] = nd_(gen);
    const Vector zh0 = P.llt().matrixU().solve(s.normalized());
    const Vector t0 = Ti * zh0;
    const Vector z = point_on_w(Pa, zh0, zero);
    const double N0 = nd::numerator_point_a(K, Pa, z, zero, V(z), zero, 1.0);
    for (int j = 0; j < 2; ++j) {
      const Vector lo = t0.array() - widths[j], hi = t0.array() + widths[j];
      const double up = nd::numerator_upper_a_hat(K, P, Pa, lo, hi, zero, zero, 1.0, 0.0);
      ASSERT_TRUE(std::isfinite(up)) << k;
      ASSERT_GE(up, N0) << k;
      gap[j] += up - N0;
    }
  }
  // Width ratio 4: a first-order form would shrink the gap by ≈ 4, a centred one by ≈ 16.
  EXPECT_LT(gap[1], gap[0] / 8.0) << gap[0] << " " << gap[1];
}

}  // namespace
}  // namespace dhosmc
