// The analysis path's default coordinates ("hat": ẑ = T t on V_P's sphere, z = D(v)ẑ − ω on
// W's): its centred enclosure of N_a over boxes against dense samples of admissible points,
// computed here independently (W's root by bisection, numerator_point_a at z), and a check
// that the samples would expose a planted mid-point evaluation.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

namespace nd = numeric_certificate_detail;

Vector paper_K() {
  Vector K(3);
  K << -310.4, -91.7333, -12.0;
  return K;
}

Matrix paper_P() {
  Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  return P;
}

// The proxy's analysis matrix for the paper's design at d̄ = 1 (sampled margin −0.73).
Matrix analysis_P() {
  Matrix Pa(3, 3);
  Pa << 201.73639425469511, 29.874544735541484, 0.98832472679057515, 29.874544735541487,
      6.792288727422414, 0.34103378560576203, 0.98832472679057504, 0.34103378560576203,
      0.047470177752362556;
  return 0.5 * (Pa + Pa.transpose());
}

// The v > 0 with (D(v)ẑ − ω)ᵀP_a(D(v)ẑ − ω) = 1 (bisection; the function is increasing there for
// the small ω used here), and z = D(v)ẑ − ω.
Vector point_on_w(const Matrix& Pa, const Vector& zh, const Vector& om) {
  const int n = static_cast<int>(zh.size());
  auto z_of = [&](double v) {
    Vector z(n);
    for (int i = 0; i < n; ++i) z[i] = std::pow(v, n - i) * zh[i] - om[i];
    return z;
  };
  auto F = [&](double v) {
    const Vector z = z_of(v);
    return z.dot(Pa * z);
  };
  double lo = 0.0, hi = 1.0;
  while (F(hi) < 1.0) lo = hi, hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (F(m) < 1.0 ? lo : hi) = m;
  }
  return z_of(0.5 * (lo + hi));
}

struct Case {
  double w, om, eps, d, f;  // half-width in t, ω̄, ε̄, d̄, floor f̄
};

// For boxes of t around points of V_P's sphere: every admissible sample (ẑ in the box on the
// sphere, ω in its box, σ = max(V_P(z + ω), f), f ∈ [0, f̄]) has N_a ≤ the enclosure, and the
// box's sampled maximum is above its centre's value often enough that an enclosure evaluated at
// the centre only (not rigorous) would fail this test.
TEST(NumericAnalysisHat, CentredEnclosureContainsDenseSamples) {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const Matrix T = nd::coordinates_a_hat(K, P, Pa);
  const Matrix Ti = T.inverse();
  // The frame: TᵀPT ≈ I.
  EXPECT_LT((T.transpose() * P * T - Matrix::Identity(3, 3)).norm(), 1e-10);
  const HomogeneousNorm V(P);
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

// The enclosure tightens like the square of the box width (a centred form): at the centre of
// small boxes the overestimation over the sampled maximum shrinks by well over the width ratio.
TEST(NumericAnalysisHat, OverestimationShrinksFasterThanTheWidth) {
  const Vector K = paper_K();
  const Matrix P = paper_P(), Pa = analysis_P();
  const Matrix T = nd::coordinates_a_hat(K, P, Pa);
  const Matrix Ti = T.inverse();
  const HomogeneousNorm V(P);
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
