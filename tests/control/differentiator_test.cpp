// Levant's differentiator: published coefficients, exactness on polynomials of degree ≤ k and the
// sampled accuracy |z_i − f^{(i)}| = O(L τ^{k+1−i}) of the Taylor (Livne–Levant) discretization.
#include "dhosmc/control/differentiator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

using test::slope;

TEST(Differentiator, NonRecursiveCoefficientsOfLevant2003) {
  // Published non-recursive sets: k = 2: 2, 2.12, 1.1; k = 3: 3, 4.16, 3.06, 1.1;
  // k = 4: 5, 10.03, 9.30, 4.57, 1.1 (λ̃_k first).
  const Vector t2 = nonrecursive_lambdas(standard_lambdas(2));
  EXPECT_NEAR(t2[2], 2.0, 1e-12);
  EXPECT_NEAR(t2[1], 2.12, 5e-3);
  EXPECT_NEAR(t2[0], 1.1, 1e-12);
  const Vector t3 = nonrecursive_lambdas(standard_lambdas(3));
  EXPECT_NEAR(t3[2], 4.16, 5e-3);
  EXPECT_NEAR(t3[1], 3.06, 5e-3);
  const Vector t4 = nonrecursive_lambdas(standard_lambdas(4));
  EXPECT_NEAR(t4[3], 10.03, 5e-3);
  EXPECT_NEAR(t4[2], 9.30, 5e-3);
  EXPECT_NEAR(t4[1], 4.57, 5e-3);
}

TEST(Differentiator, RejectsOutOfRangeParameters) {
  LevantParams p{.order = 6};  // no published coefficients
  EXPECT_THROW(LevantDifferentiator(p, 1e-3), dhosmc::InputError);
  p.lambda = Vector::Constant(7, 2.0);
  EXPECT_NO_THROW(LevantDifferentiator(p, 1e-3));
  p.lambda = Vector::Constant(3, 2.0);
  EXPECT_THROW(LevantDifferentiator(p, 1e-3), dhosmc::InputError);
  p = LevantParams{};
  p.L = 0;
  EXPECT_THROW(LevantDifferentiator(p, 1e-3), dhosmc::InputError);
  p.L = 1;
  EXPECT_THROW(LevantDifferentiator(p, 0.0), dhosmc::InputError);
}

// Max |z_i(t_j) − f^{(i)}(t_j)| over t_j ∈ [t_from, T] for f given with its derivatives.
std::vector<double> max_errors(int k, double L, double h, double T, double t_from,
                               DifferentiatorDiscretization disc,
                               const std::function<double(double, int)>& f) {
  const LevantParams p{.order = k, .L = L, .discretization = disc};
  LevantDifferentiator D(p, h);
  std::vector<double> err(k + 1, 0.0);
  const auto N = static_cast<long>(std::llround(T / h));
  for (long j = 0; j <= N; ++j) {
    const double t = static_cast<double>(j) * h;
    if (j > 0 && t >= t_from)
      for (int i = 0; i <= k; ++i) err[i] = std::max(err[i], std::abs(D.estimate()[i] - f(t, i)));
    D.update(f(t, 0));
  }
  return err;
}

TEST(Differentiator, ExactOnPolynomialsOfDegreeAtMostTheOrder) {
  // f^{(k+1)} = 0: after the finite-time transient (from z = (f, 0, …, 0)) the error is only the
  // sampling term μ_i L τ^{k+1−i} (Levant 2003, Th. 6; the Taylor prediction is exact for such
  // f), so it vanishes with τ at that rate: exact in the continuous limit.
  for (int k = 1; k <= 5; ++k) {
    // p(t) = Σ_j c_j (t − 75)^j / j!, degree k: moderate values where the error is measured
    // (t ∈ [70, 80]), so that rounding stays far below μ_0 L τ^{k+1}.
    auto f = [k](double t, int i) {
      double v = 0, fact = 1;
      for (int j = i; j <= k; ++j) {
        v += (1.0 - 0.35 * j) * std::pow(t - 75.0, j - i) / fact;
        fact *= (j - i + 1);
      }
      return v;
    };
    const double L = 1.0;
    // k = 5: τ ≥ 0.02 is outside the asymptotic regime (λ̃ up to 38.9).
    const std::vector<double> hs = k < 5 ? std::vector<double>{0.04, 0.02, 0.01, 0.005}
                                         : std::vector<double>{0.01, 0.005, 0.0025};
    std::vector<std::vector<double>> e;
    for (double h : hs)
      e.push_back(max_errors(k, L, h, 80.0, 70.0, DifferentiatorDiscretization::kTaylor, f));
    for (int i = 0; i <= k; ++i) {
      std::vector<double> ei;
      for (const auto& v : e) ei.push_back(v[i]);
      const double rate = slope(hs, ei);
      std::printf("[polynomial] k = %d, i = %d: error %.3g at h = %g, slope %.2f (expected %d)\n",
                  k, i, ei.back(), hs.back(), rate, k + 1 - i);
      EXPECT_LT(ei.back(), 1e4 * L * std::pow(hs.back(), k + 1 - i))
          << "k = " << k << ", i = " << i;
      // k = 5 with f^{(6)} ≡ 0: the error cycle is irregular and the 3-point slope noisy (±0.8);
      // its rate is checked on sin t below.
      if (k < 5) EXPECT_NEAR(rate, k + 1 - i, 0.5) << "k = " << k << ", i = " << i;
    }
  }
}

TEST(Differentiator, TaylorDiscretizationKeepsTheAccuracyOrderKPlusOneMinusI) {
  // f = sin t: |f^{(k+1)}| ≤ 1 = L. Log-log slopes of the errors: k + 1 − i ± 0.3.
  auto f = [](double t, int i) {
    const double s[] = {std::sin(t), std::cos(t), -std::sin(t), -std::cos(t)};
    return s[i % 4];
  };
  for (int k = 1; k <= 5; ++k) {
    std::vector<double> hs;
    for (double h = k <= 2 ? 0.02 : 0.04; hs.size() < 4; h /= 2) hs.push_back(h);
    std::vector<std::vector<double>> e;
    for (double h : hs)
      e.push_back(max_errors(k, 1.0, h, 30.0, 15.0, DifferentiatorDiscretization::kTaylor, f));
    for (int i = 0; i <= k; ++i) {
      std::vector<double> ei;
      for (const auto& v : e) ei.push_back(v[i]);
      const double s = slope(hs, ei);
      std::printf("[taylor] k = %d, i = %d: slope %.3f (expected %d), error at h = %g: %.3g\n", k,
                  i, s, k + 1 - i, hs.back(), ei.back());
      EXPECT_NEAR(s, k + 1 - i, 0.3) << "k = " << k << ", i = " << i;
    }
  }
}

TEST(Differentiator, ExplicitEulerLosesTheAccuracyOfTheLowDerivatives) {
  // Without the Taylor terms each z_i misses τ²/2 z_{i+2}, …: for k ≥ 2 the intermediate
  // derivatives z_1 … z_{k−1} are only first-order accurate (measured; Livne & Levant 2014).
  auto f = [](double t, int i) {
    const double s[] = {std::sin(t), std::cos(t), -std::sin(t), -std::cos(t)};
    return s[i % 4];
  };
  for (int k = 2; k <= 4; ++k) {
    std::vector<double> hs{0.02, 0.01, 0.005, 0.0025};
    std::vector<std::vector<double>> ee, et;
    for (double h : hs) {
      ee.push_back(max_errors(k, 1.0, h, 30.0, 15.0, DifferentiatorDiscretization::kExplicit, f));
      et.push_back(max_errors(k, 1.0, h, 30.0, 15.0, DifferentiatorDiscretization::kTaylor, f));
    }
    for (int i = 0; i <= k; ++i) {
      std::vector<double> a, b;
      for (std::size_t j = 0; j < hs.size(); ++j) a.push_back(ee[j][i]), b.push_back(et[j][i]);
      const double se = slope(hs, a), st = slope(hs, b);
      std::printf("[explicit] k = %d, i = %d: slope %.3f (taylor %.3f), errors %.3g vs %.3g\n", k,
                  i, se, st, a.back(), b.back());
      if (i == 0 || i == k) continue;  // z_0 and z_k keep their orders k + 1 and 1
      EXPECT_LT(se, 1.3) << "k = " << k << ", i = " << i;  // first order only
      EXPECT_GT(a.back(), 10.0 * b.back()) << "k = " << k << ", i = " << i;
    }
  }
}

TEST(Differentiator, KnownInputEntersAtItsDerivativeOrder) {
  // f = x_1 of ẍ = u with u = 1: f = t²/2, f'' = u exactly; with input_order = 2 and k = 1,
  // the unknown part of f'' is 0, so the error is only the O(L τ^{2−i}) term for any L.
  const LevantParams p{.order = 1, .L = 1e-3, .input_order = 2};
  const double h = 1e-2;
  LevantDifferentiator D(p, h);
  D.initialize(0.0);
  double e0 = 0, e1 = 0;
  for (int j = 0; j <= 1000; ++j) {
    const double t = j * h;
    if (t > 5)
      e0 = std::max(e0, std::abs(D.estimate()[0] - 0.5 * t * t)),
      e1 = std::max(e1, std::abs(D.estimate()[1] - t));
    D.update(0.5 * t * t, 1.0);
  }
  EXPECT_LT(e0, 1e-5);
  EXPECT_LT(e1, 1e-3);
}

}  // namespace
}  // namespace dhosmc
