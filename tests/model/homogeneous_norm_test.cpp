#include "dhosmc/model/homogeneous_norm.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "../../src/model/norm_kernels.hpp"  // g_vector_avx2
#include "../test_util.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "norm_reference.hpp"

namespace dhosmc {
namespace {

// V by bisection on Q in long double: an independent, slow, brute-force reference.
long double reference_norm(const Matrix& P, const Vector& y) {
  const int n = static_cast<int>(y.size());
  auto q = [&](long double V) {
    long double s = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        s += static_cast<long double>(P(i, j)) * y[i] * y[j] / std::pow(V, (n - i) + (n - j));
    return s;
  };
  long double lo = 1, hi = 1;
  while (q(lo) < 1) lo /= 2;
  while (q(hi) > 1) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const long double mid = std::sqrt(lo * hi);
    (q(mid) > 1 ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

TEST(HomogeneousNorm, PaperPrintedPValueFromNotes) {
  // docs/paper-facts.md §7: V(1,0,0) = 1.97971932913 with the printed 4-digit P.
  HomogeneousNorm V(test::paper_P());
  EXPECT_NEAR(V(Vector::Unit(3, 0)), 1.97971932913, 1e-11);
}

TEST(HomogeneousNorm, ZeroNanInf) {
  HomogeneousNorm V(test::paper_P());
  EXPECT_EQ(V(Vector::Zero(3)), 0.0);
  Vector y(3);
  y << 1, NAN, 0;
  EXPECT_TRUE(std::isnan(V(y)));
  y << 1, INFINITY, 0;
  EXPECT_EQ(V(y), INFINITY);
  y << -INFINITY, NAN, 0;  // fuzz finding: NaN wins whatever its position
  EXPECT_TRUE(std::isnan(V(y)));
  EXPECT_TRUE(std::isnan(V.evaluate(y, 1.0)));
}

TEST(HomogeneousNorm, SolvesQEqualsZeroOnRandomInputs) {
  std::mt19937_64 rng(7);
  for (int n = 1; n <= kMaxOrder; ++n) {
    const Matrix P = test::random_admissible_P(n, rng);
    HomogeneousNorm V(P);
    for (int k = 0; k < 200; ++k) {
      const Vector y =
          test::random_direction(n, rng) * std::exp(std::uniform_real_distribution<>(-3, 3)(rng));
      const double v = V(y);
      ASSERT_GT(v, 0.0);
      ASSERT_LE(std::abs(V.Q(v, y)), 1e-13 * 4 * n) << "n=" << n << " y=" << y.transpose();
    }
  }
}

TEST(HomogeneousNorm, MatchesLongDoubleBisectionTo1e13) {
  std::mt19937_64 rng(11);
  for (int n : {1, 2, 3, 5, 8, 13, 20}) {
    const Matrix P = n == 3 ? test::paper_P() : test::random_admissible_P(n, rng);
    HomogeneousNorm V(P);
    for (int k = 0; k < 50; ++k) {
      const Vector y =
          test::random_direction(n, rng) * std::exp(std::uniform_real_distribution<>(-5, 5)(rng));
      const long double ref = reference_norm(P, y);
      EXPECT_LE(std::abs(V(y) - ref) / ref, 1e-13) << "n=" << n;
    }
  }
}

TEST(HomogeneousNorm, HomogeneousOverExtremeMagnitudes) {
  // V(D_r(λ) y) = λ V(y); λ = 2^e scales y exactly, so only the solver's error is measured.
  std::mt19937_64 rng(3);
  for (int n : {1, 2, 3, 6, 10, 20}) {
    const Matrix P = n == 3 ? test::paper_P() : test::random_admissible_P(n, rng);
    HomogeneousNorm V(P);
    for (int k = 0; k < 100; ++k) {
      Vector y = test::random_direction(n, rng);
      if (k % 4 == 0) y = Vector::Unit(n, k % n);  // axis directions, other components exactly 0
      const double v1 = V(y);
      // |D_r(λ)y| spans 1e-150 … 1e150 for the chosen λ range.
      const int emax = static_cast<int>(498 / n);
      const int e = std::uniform_int_distribution<>(-emax, emax)(rng);
      Vector ys(n);
      for (int i = 0; i < n; ++i) ys[i] = std::ldexp(y[i], weight(n, i) * e);
      const double v2 = V(ys);
      EXPECT_LE(std::abs(std::ldexp(v2, -e) - v1) / v1, 1e-13) << "n=" << n << " e=" << e;
    }
  }
}

TEST(HomogeneousNorm, SpansOneE150ToOneE150InEveryDirectionWithoutOverflow) {
  std::mt19937_64 rng(5);
  for (int n : {3, 10, 20}) {
    const Matrix P = n == 3 ? test::paper_P() : test::random_admissible_P(n, rng);
    HomogeneousNorm V(P);
    for (double mag : {1e-150, 1e-100, 1e-10, 1.0, 1e10, 1e100, 1e150}) {
      for (int k = 0; k < 30; ++k) {
        const Vector y = test::random_direction(n, rng) * mag;
        NormStats st;
        const double v = V.evaluate(y, 0.0, &st);
        ASSERT_TRUE(std::isfinite(v) && v > 0) << "n=" << n << " |y|=" << mag;
        EXPECT_LE(st.iterations, 60);
        // Homogeneity with a non-power-of-two λ: V(D_r(λ)y) = λ V(y) (rounding of D_r(λ)y only).
        const double lam = 1.7;
        Vector ys(n);
        for (int i = 0; i < n; ++i) ys[i] = y[i] * std::pow(lam, weight(n, i));
        EXPECT_LE(std::abs(V(ys) / (lam * v) - 1.0), 1e-13);
      }
    }
  }
}

TEST(HomogeneousNorm, WarmStartAgreesAndIsCheaper) {
  std::mt19937_64 rng(9);
  HomogeneousNorm V(test::paper_P());
  int cold_it = 0, warm_it = 0;
  Vector y = test::random_direction(3, rng);
  double prev = V(y);
  for (int k = 0; k < 500; ++k) {
    y += 1e-3 * test::random_direction(3, rng);
    NormStats cold, warm;
    const double vc = V.evaluate(y, 0.0, &cold);
    const double vw = V.evaluate(y, prev, &warm);
    EXPECT_LE(std::abs(vc - vw) / vc, 1e-14);
    cold_it += cold.iterations;
    warm_it += warm.iterations;
    prev = vw;
  }
  EXPECT_LT(warm_it, cold_it);
}

// evaluate_pair is two evaluate() calls, bit for bit: same or different norms, with and without
// guesses, and the inputs answered without iterating (0, NaN, inf), for orders with and without
// compile-time kernels.
TEST(HomogeneousNorm, PairIsBitIdenticalToTwoEvaluations) {
  std::mt19937_64 rng(17);
  for (int n : {1, 2, 3, 6, 9, 13}) {
    const HomogeneousNorm A(n == 3 ? test::paper_P() : test::random_admissible_P(n, rng));
    const HomogeneousNorm B(test::random_admissible_P(n, rng));
    for (int k = 0; k < 400; ++k) {
      Vector ya = test::random_direction(n, rng) * std::pow(10.0, (k % 13) - 6);
      Vector yb = test::random_direction(n, rng) * std::pow(10.0, (k % 7) - 3);
      if (k % 50 == 1) ya.setZero();
      if (k % 50 == 2) yb[0] = std::numeric_limits<double>::quiet_NaN();
      if (k % 50 == 3) ya[n - 1] = std::numeric_limits<double>::infinity();
      const double ga = k % 3 ? 0.0 : 0.5 * (k % 11), gb = k % 2 ? 1.3 : 0.0;
      const HomogeneousNorm& second = k % 2 ? A : B;
      double va, vb;
      HomogeneousNorm::evaluate_pair(A, ya, ga, va, second, yb, gb, vb);
      const double ra = A.evaluate(ya, ga), rb = second.evaluate(yb, gb);
      ASSERT_TRUE(std::bit_cast<std::uint64_t>(va) == std::bit_cast<std::uint64_t>(ra))
          << "n=" << n << " k=" << k << ": " << va << " vs " << ra;
      ASSERT_TRUE(std::bit_cast<std::uint64_t>(vb) == std::bit_cast<std::uint64_t>(rb))
          << "n=" << n << " k=" << k << ": " << vb << " vs " << rb;
    }
  }
}

// evaluate_batch is evaluate() per job, bit for bit: four-lane vectors (n ≤ 7), pairs and single
// solves; norms shared or not; guesses good, poor and absent; inputs answered without iterating;
// inputs that leave the vector for the scalar solver (safeguarding: tiny and huge scales, guesses
// 1e±100 away); batch sizes 1 … 9 so that every split occurs.
TEST(HomogeneousNorm, BatchIsBitIdenticalToEvaluations) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<> unit(0.0, 1.0);
  int left_the_vector = 0;
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 11}) {
    const HomogeneousNorm A(n == 3 ? test::paper_P() : test::random_admissible_P(n, rng));
    const HomogeneousNorm B(test::random_admissible_P(n, rng));
    for (int k = 0; k < 300; ++k) {
      const int count = 1 + k % 9;
      std::vector<Vector> ys;
      std::vector<double> guesses, got(count), want(count);
      std::vector<detail::NormJob> jobs;
      for (int j = 0; j < count; ++j) {
        Vector y = test::random_direction(n, rng) * std::pow(10.0, 12.0 * unit(rng) - 6.0);
        const int kind = static_cast<int>(unit(rng) * 40);
        if (kind == 0) y.setZero();
        if (kind == 1) y[0] = std::numeric_limits<double>::quiet_NaN();
        if (kind == 2) y[n - 1] = -std::numeric_limits<double>::infinity();
        if (kind == 3) y *= 1e-150;
        if (kind == 4) y *= 1e150;
        ys.push_back(y);
        double g = 0.0;  // cold
        const double r = unit(rng);
        if (r < 0.4)
          g = A(y) * std::exp(0.6 * (unit(rng) - 0.5));  // as a controller's guess
        else if (r < 0.5)
          g = std::pow(10.0, unit(rng) < 0.5 ? -100.0 : 100.0);
        else if (r < 0.7)
          g = 1.3;
        guesses.push_back(g);
      }
      for (int j = 0; j < count; ++j) {
        const HomogeneousNorm& V = (j + k) % 3 ? A : B;
        jobs.push_back(detail::NormJob{&V, ys[j].data(), guesses[j], &got[j]});
        NormStats st;
        want[j] = V.evaluate(ys[j], guesses[j], &st);
        left_the_vector += st.bisections > 0;
      }
      HomogeneousNorm::evaluate_batch(jobs.data(), count);
      for (int j = 0; j < count; ++j)
        ASSERT_TRUE(std::bit_cast<std::uint64_t>(got[j]) == std::bit_cast<std::uint64_t>(want[j]))
            << "n=" << n << " k=" << k << " job " << j << " of " << count << ": " << got[j]
            << " vs " << want[j];
    }
  }
  EXPECT_GT(left_the_vector, 15);  // the scalar hand-over was exercised (21 solves)
}

// evaluate_rows (the bindings' vectorized norm): each row is evaluate(row, guess), bit for bit,
// for counts that leave 1, 2 and 3 rows after the groups of four.
TEST(HomogeneousNorm, RowsAreEvaluationsBitForBit) {
  std::mt19937_64 rng(31);
  for (int n : {2, 3, 9}) {
    const HomogeneousNorm V(n == 3 ? test::paper_P() : test::random_admissible_P(n, rng));
    for (std::size_t count : {1u, 5u, 10u, 15u, 40u}) {
      std::vector<double> rows(count * n), out(count);
      for (double& v : rows) v = std::normal_distribution<>(0.0, 1.0)(rng);
      rows[0] = 0.0;
      for (double guess : {0.0, 0.8}) {
        V.evaluate_rows(rows.data(), count, out.data(), guess);
        for (std::size_t i = 0; i < count; ++i) {
          const double want = V.evaluate(Eigen::Map<const Vector>(rows.data() + i * n, n), guess);
          ASSERT_EQ(std::bit_cast<std::uint64_t>(out[i]), std::bit_cast<std::uint64_t>(want))
              << "n=" << n << " count=" << count << " row " << i;
        }
      }
    }
  }
}

// The batch's vectors as AVX2 and as SSE2 halves: the same bits (both are evaluate(), lane-wise).
TEST(HomogeneousNorm, BatchGivesTheSameBitsWithAndWithoutAvx2) {
  std::mt19937_64 rng(29);
  const HomogeneousNorm V(test::paper_P());
  std::vector<Vector> ys;
  std::vector<double> a(400), b(400);
  std::vector<detail::NormJob> ja, jb;
  for (int k = 0; k < 400; ++k)
    ys.push_back(test::random_direction(3, rng) * std::pow(10.0, (k % 9) - 4));
  for (int k = 0; k < 400; ++k) {
    const double guess = k % 3 ? 0.0 : 0.7 * (k % 5);
    ja.push_back(detail::NormJob{&V, ys[k].data(), guess, &a[k]});
    jb.push_back(detail::NormJob{&V, ys[k].data(), guess, &b[k]});
  }
  const bool had = norm_detail::g_vector_avx2;
  norm_detail::g_vector_avx2 = false;
  HomogeneousNorm::evaluate_batch(ja.data(), 400);
#if defined(__x86_64__) || defined(__i386__)
  norm_detail::g_vector_avx2 = __builtin_cpu_supports("avx2");
#endif
  HomogeneousNorm::evaluate_batch(jb.data(), 400);
  norm_detail::g_vector_avx2 = had;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(std::bit_cast<std::uint64_t>(a[k]) == std::bit_cast<std::uint64_t>(b[k])) << k;
    ASSERT_TRUE(std::bit_cast<std::uint64_t>(a[k]) ==
                std::bit_cast<std::uint64_t>(V.evaluate(ys[k], ja[k].guess)))
        << k;
  }
}

TEST(HomogeneousNorm, MonotoneAlongRays) {
  std::mt19937_64 rng(13);
  HomogeneousNorm V(test::paper_P());
  for (int k = 0; k < 100; ++k) {
    const Vector y = test::random_direction(3, rng);
    EXPECT_LT(V(0.5 * y), V(y));
    EXPECT_LT(V(y), V(2.0 * y));
  }
}

TEST(HomogeneousNorm, BisectionOptionReachesItsTolerance) {
  NormOptions toolbox;
  toolbox.method = NormMethod::kBisection;
  toolbox.bisection_max_steps = 0;  // until |Q| ≤ 1e-6
  HomogeneousNorm Vb(test::paper_P(), toolbox);
  HomogeneousNorm Vn(test::paper_P());
  std::mt19937_64 rng(17);
  for (int k = 0; k < 100; ++k) {
    const Vector y =
        test::random_direction(3, rng) * std::exp(std::uniform_real_distribution<>(-4, 4)(rng));
    const double vb = Vb(y);
    EXPECT_LE(std::abs(Vb.Q(vb, y)), 1e-6);
    EXPECT_LE(std::abs(vb / Vn(y) - 1.0), 1e-5);  // |Q| ≤ 1e-6 ⇒ a few 1e-7 relative in V
  }
  // Toolbox defaults: 20 steps at most.
  HomogeneousNorm V20(test::paper_P(), NormOptions{NormMethod::kBisection, 1e-6, 20});
  NormStats st;
  V20.evaluate(Vector::Unit(3, 0), 0.0, &st);
  EXPECT_LE(st.iterations, 20);
}

TEST(HomogeneousNorm, RefusesInadmissibleP) {
  Matrix P(2, 2);
  P << 1, 0.5, 0.4, 1;  // not symmetric
  EXPECT_THROW(HomogeneousNorm{P}, dhosmc::InputError);
  P << 1, 2, 2, 1;  // indefinite
  EXPECT_THROW(HomogeneousNorm{P}, dhosmc::InputError);
  P << 1, 1, 1, 1.05;  // P ≻ 0 but P G + G P = [[4, 3], [3, 2.1]] is not
  EXPECT_THROW(HomogeneousNorm{P}, dhosmc::InputError);
  EXPECT_THROW(HomogeneousNorm{Matrix::Identity(2, 3)}, dhosmc::InputError);
  EXPECT_THROW(HomogeneousNorm{Matrix::Identity(kMaxOrder + 1, kMaxOrder + 1)}, dhosmc::InputError);
  P << 1, 0, 0, NAN;
  EXPECT_THROW(HomogeneousNorm{P}, dhosmc::InputError);
}

TEST(InverseDilate, MatchesDefinitionAndSurvivesExtremes) {
  Vector y(3);
  y << 1.5, -2.0, 0.25;
  StateVector z;
  inverse_dilate(2.0, y, z);
  EXPECT_DOUBLE_EQ(z[0], 1.5 / 8);
  EXPECT_DOUBLE_EQ(z[1], -2.0 / 4);
  EXPECT_DOUBLE_EQ(z[2], 0.25 / 2);
  y << 1e-300, 1e-200, 1e-100;
  inverse_dilate(1e-100, y, z);  // (1e-100)^-3 overflows on its own
  EXPECT_NEAR(z[0], 1.0, 1e-12);
  EXPECT_NEAR(z[1], 1.0, 1e-12);
  EXPECT_NEAR(z[2], 1.0, 1e-12);
}

}  // namespace
}  // namespace dhosmc

namespace dhosmc {
namespace {

// Fuzzing findings (tests/fuzz/corpus/norm/regression-*).
TEST(HomogeneousNormRegression, IndefinitePWithExtremeEntriesIsRefused) {
  // Its computed eigenvalues were all positive (λmin "5.38" next to λmax 4e148), the Cholesky
  // factorization is not: P is indefinite ([4e148, 0.58; 0.58, 6e-253] has a negative determinant)
  // and with it the solver converged to a bracket end (Q = −1).
  Matrix P(3, 3);
  P << 4.171934731428375e+148, 2.8454192647803345e-306, 1.1570425964355469, 14.0373,
      801.4533113252639, 0.3023, -4.950796891312165e-293, 1.132486186956466e-216,
      1.1171971227303897e-252;
  P = (0.5 * (P + P.transpose())).eval();
  EXPECT_THROW(HomogeneousNorm{P}, dhosmc::InputError);
}

// Fuzzer finding: from a guess 10¹²⁵ too small, Estrin's partial sums overflowed to −inf, which
// read as "q < 1" and walked the bracket to V = 1e-63. Overflow of either sign means inv is too
// large.
TEST(HomogeneousNormRegression, NegativeOverflowOfTheFormsIsNotBelowTheRoot) {
  Matrix P(4, 4);
  P << 1.97799e+39, 1.00175, 7.04088e-09, 7.04153e-09,     //
      1.00175, 7.04153e-09, 7.04153e-09, 4.40096e-09,      //
      7.04088e-09, 7.04153e-09, 3.05175e-05, 7.04153e-09,  //
      7.04153e-09, 4.40096e-09, 7.04153e-09, 7.04153e-09;
  const HomogeneousNorm V(P);
  Vector y(4);
  y << 6.55841e+145, 1.97799e+39, -3.43586e+184, 1.06847e-196;
  const double cold = V(y);
  for (double guess : {1.33729e-34, 1e-300, 1e-100, 1.0, 1e100, 1e300}) {
    const double warm = V.evaluate(y, guess);
    EXPECT_LE(std::abs(warm / cold - 1.0), 1e-13) << guess;
    EXPECT_LE(std::abs(V.Q(warm, y)), 1e-12) << guess;
  }
}

TEST(HomogeneousNormRegression, ExtremeButDefinitePWithFarWarmStarts) {
  // P = D P0 D with D = diag(1e60, 1, 1e-60): definite, entries from 1e118 to 3e-122, eigenvalues
  // inexact; the bracket is built from evaluated points, so every start reaches Q = 0.
  Matrix D = Matrix::Zero(3, 3);
  D.diagonal() << 1e60, 1.0, 1e-60;
  const Matrix P = D * test::paper_P() * D;
  const HomogeneousNorm V(P);
  std::mt19937_64 rng(21);
  for (int k = 0; k < 50; ++k) {
    const Vector y =
        test::random_direction(3, rng) * std::exp(std::uniform_real_distribution<>(-50, 50)(rng));
    for (double guess : {0.0, 1.0, 1e-300, 1e300, 1e-60, 1e60}) {
      const double v = V.evaluate(y, guess);
      ASSERT_GT(v, 0.0);
      EXPECT_LE(std::abs(V.Q(v, y)), 1e-12) << guess;
    }
  }
}

TEST(HomogeneousNormRegression, UnderflowedCoefficientDoesNotMisleadTheBracket) {
  // Fuzz finding (n = 4): at the scale V0 the component y₁ is so small that P₁₁ys₁² underflows
  // while its cross term with y₄ survives, so far from the root (a guess 2^±200 off) the
  // polynomial form came out negative and was read as "inv too small": warm starts returned
  // V = 1.4e-42 (Q = 7e241) instead of 1.66e35. Every guess must reach the cold start's root.
  Matrix P(4, 4);
  P << 0x1.7404b1a0c49bap+130, 0x1.0072c140a6e42p+0, 0x1.e3d878731f69p-28, -0x1.23e3e3e3e3e3ep+28,
      0x1.0072c140a6e42p+0, 0x1.e3e3e3e3e3e3ep-28, 0x1.e3e3e3e3e3ebep-28, 0x1.2e6e6e6e725a8p-28,
      0x1.e3d878731f69p-28, 0x1.e3e3e3e3e3ebep-28, 0x1.9fffc073e5b3ep-15, 0x1.e3e3e3e3e3e3ep-28,
      -0x1.23e3e3e3e3e3ep+28, 0x1.2e6e6e6e725a8p-28, 0x1.e3e3e3e3e3e3ep-28, 0x1.e3e3e00000014p-28;
  Vector y(4);
  y << 0x1.5023e3e7e3e3ep-220, 0x1.04e1a0d49ba5ep-651, -0x1.6402c13183dfcp-273,
      0x1.73ff29e83e425p+130;
  const HomogeneousNorm V(P);
  const double cold = V(y);
  EXPECT_NEAR(cold / 1.6597094240866672e+35, 1.0, 1e-12);
  for (int j = -260; j <= 260; j += 3) {
    const double warm = V.evaluate(y, std::ldexp(cold, j));
    ASSERT_LE(std::abs(warm / cold - 1.0), 1e-12) << "guess 2^" << j << " V";
  }
  EXPECT_EQ(V.evaluate(y, 0x1.8e6393818fc5p-124), cold);  // the fuzzer's own guess
}

TEST(HomogeneousNormRegression, UnderflowingNormIsZeroNotNaN) {
  // n = 1, P = 5e-312, y = 4e-317: the true V = |y|√P ≈ 9e-473 is below the double range.
  Matrix P(1, 1);
  P << 5.26257026397e-312;
  const HomogeneousNorm V(P);
  Vector y(1);
  y << 4.112144e-317;
  EXPECT_EQ(V(y), 0.0);
  EXPECT_EQ(V.evaluate(y, 1.39067118226938e-309), 0.0);
  y << 1e-100;  // representable: V = 1e-100·√P ≈ 2e-256
  EXPECT_NEAR(V(y) / (1e-100 * std::sqrt(5.26257026397e-312)), 1.0, 1e-13);
}

}  // namespace
}  // namespace dhosmc

namespace dhosmc {
namespace {

// Issue 13: far from the root the fifth-order series' terms cancelled to a step below the
// stopping threshold, which was accepted unchecked: V0 = 2^k or the guess came back (Q ≈ −1).
struct Reproduction {
  int n;
  double rho;
  std::vector<double> y;
  double guess, V;  // V: the long-double root
};
const Reproduction kIssue13[] = {
    {3,
     2,
     {-0.0072753359059941512, 0.54988204921017514, 0.30173837214387933},
     508.49054441642892,
     1.0062027266719829},
    {6,
     1,
     {30.589625003560478, 0.0085703520344527096, -83.631853991946159, -0.00015747053960308462,
      94.393847336313002, -0.004035303814889383},
     0.0,
     5.3434913156642184},
    {6,
     1,
     {100141636.12929548, 4906216.0149486782, -471058.79441450135, -4331.9791660422252,
      -152.78598281239988, -3.3461219752951705},
     0.0,
     49.465435448450751},
    {10,
     0.5,
     {0.9440240544077183, 0.00015045269160699672, 0.07045297586146948, 0.027511036836682237,
      -160.11586956535652, 0.0019205377760710299, -49.395357945410936, 2005.4698422506742,
      -38.504451873021509, -0.0086036383822998934},
     0.0,
     4.5037215345186416},
};

TEST(HomogeneousNormRegression, CancelledSeriesStepIsNotTakenForTheRoot) {
  for (const Reproduction& c : kIssue13) {
    const HomogeneousNorm V(design_homogeneous(c.n, c.rho).P);
    const test::LongDoubleNorm oracle(V.P());
    const Eigen::Map<const Vector> y(c.y.data(), c.n);
    ASSERT_NEAR(oracle.solve(c.y.data()) / c.V, 1.0, 1e-15) << "n=" << c.n;  // the table is right
    // The reported start, cold, and guesses near and far: one root, with Q = 0 there.
    for (double guess : {c.guess, 0.0, c.V, 1.01 * c.V, 1e-6 * c.V, 1e6 * c.V}) {
      const double v = V.evaluate(y, guess);
      EXPECT_NEAR(v / c.V, 1.0, 1e-13) << "n=" << c.n << " guess " << guess;
      EXPECT_TRUE(oracle.brackets(v, 1e-13L, c.y.data())) << "n=" << c.n << " guess " << guess;
      EXPECT_LE(std::abs(V.Q(v, y)), 1e-14) << "n=" << c.n << " guess " << guess;
      // The batch: four lanes of one vector (n ≤ 7) or one at a time, bit for bit.
      double out[4];
      detail::NormJob jobs[4];
      for (int l = 0; l < 4; ++l)
        jobs[l] = detail::NormJob{&V, c.y.data(), l % 2 ? guess : 0.0, &out[l]};
      HomogeneousNorm::evaluate_batch(jobs, 4);
      for (int l = 0; l < 4; ++l)
        EXPECT_EQ(std::bit_cast<std::uint64_t>(out[l]),
                  std::bit_cast<std::uint64_t>(V.evaluate(y, jobs[l].guess)))
            << "n=" << c.n << " lane " << l;
      EXPECT_NEAR(out[1] / c.V, 1.0, 1e-13);
    }
    // Homogeneity V(D_r(λ)y) = λV(y), λ = 2^e (exact scaling of y).
    for (int e : {-9, -1, 1, 9}) {
      Vector ys(c.n);
      for (int i = 0; i < c.n; ++i) ys[i] = std::ldexp(c.y[i], weight(c.n, i) * e);
      EXPECT_NEAR(std::ldexp(V(ys), -e) / c.V, 1.0, 1e-13) << "n=" << c.n << " e=" << e;
    }
  }
}

// The full-size randomized run's finding: from a guess 10¹⁶ too large the first Newton step
// overshot by 10⁴² and the polynomial form came out negative; the direct form zᵀPz, asked to
// decide the side, overflowed to NaN, read as "below the root", and the bisection converged to
// V = 1e-6 where q is +inf.
TEST(HomogeneousNormRegression, OverflowedDirectFormIsAboveTheRoot) {
  const double y10[] = {3.7020039491073363e-18,   -2.9665394828512681e-105,
                        -4.3985528851281266e+123, -1.8469117426697636e-124,
                        -3.172672187537819e+66,   -1.2237559381148798e-123,
                        3.2467935478585805e+35,   7.8450090345349357e+116,
                        7.4642218635634021e-91,   -1182439855790.4832};
  const double y8[] = {-8.991821467833084e-81,  9.6510824754761178e+92, -1.064944520111393e+93,
                       3.3523144695914475e-106, 1.15222585928397e+81,   -6.8524967258389022e+112,
                       -196.07256032141703,     1.2393557887828678e+40};
  struct Case {
    int n;
    double rho;
    const double* y;
    double guess, V;
  } cases[] = {{10, 0.5, y10, 1.7310349482192233e+54, 4.7095092717494045e+38},
               {8, 1.0, y8, 9.3013258727795174e+37, 2.2665450114389996e+37}};
  for (const Case& c : cases) {
    const HomogeneousNorm V(design_homogeneous(c.n, c.rho).P);
    const Eigen::Map<const Vector> y(c.y, c.n);
    EXPECT_NEAR(V.evaluate(y, c.guess) / c.V, 1.0, 1e-12) << "n=" << c.n;
    EXPECT_NEAR(V(y) / c.V, 1.0, 1e-12) << "n=" << c.n;
    double out;
    const detail::NormJob job{&V, c.y, c.guess, &out};
    HomogeneousNorm::evaluate_batch(&job, 1);
    EXPECT_NEAR(out / c.V, 1.0, 1e-12) << "n=" << c.n;
  }
}

// The full-size randomized run's finding with the closed-form design's P at n = 7 … 11
// (condition numbers 1e7 … 1e19): roots verified in double (sign change, Newton bound or rounding
// bound) were off by 1.6e-12 … 6.3e-12, q's rounding there exceeding the verification width.
TEST(HomogeneousNormRegression, IllConditionedRootIsVerifiedBeyondRounding) {
  struct Case {
    int n;
    double rho, guess;
    double y[11];
  } cases[] = {
      {7,
       1.0,
       0.0,
       {-0x1.157941aa1b97p-107, 0x1.0e3e67e435bfap-90, -0x1.48a536b3ed826p-74, 0x1.1d5d67134c2ap-59,
        -0x1.03d420046bdf1p-46, -0x1.822280e337434p-31, -0x1.34e01dc9601b1p-16}},
      {7,
       1.0,
       0x1.2d11089b15203p-69,
       {0x1.e31d62367ac8bp-496, -0x1.1ed11baea9227p-423, 0x1.82f9e83b71ec1p-352,
        -0x1.685c88923f7b1p-283, 0x1.913bb8d2c9403p-215, -0x1.958ab177dabfdp-144,
        -0x1.07bd48a77760ap-74}},
      {8,
       1.0,
       0.0,
       {0x1.793071a4bd45p-86, -0x1.5697747bf32e5p-74, 0x1.4f29d98f0424dp-63, -0x1.15073b81a745p-55,
        -0x1.a99ebf4e1d209p-44, 0x1.500d147d44238p-33, -0x1.b98612416ba04p-24,
        0x1.0a686562b541fp-12}},
      {9,
       0.5,
       0x1.7ae684e042c12p-51,
       {-0x1.d9d6df81dd87p-459, 0x1.58e09031010f2p-407, -0x1.206e2abf8244dp-356,
        0x1.f69c84bacf021p-308, -0x1.ddbcf878ece11p-257, 0x1.5bc80da3b2706p-207,
        0x1.fa61dc297cdap-156, -0x1.ed981da6a6d74p-104, -0x1.0641eb9b2f6cdp-53}},
      {9,
       1.0,
       0x1.3c333ff39a931p+18,
       {0x1.402f18b2403f3p+157, -0x1.dc513629e3b1dp+140, 0x1.ae2f839af7be1p+123,
        -0x1.cb3648e0c04f5p+105, 0x1.adf14668387dcp+88, -0x1.2a3ed20b0c386p+71,
        0x1.a785bbd8b2b4cp+51, 0x1.446a9d6918521p+32, -0x1.3722fc4e86024p+13}},
      {10,
       0.5,
       0x1.58c33674f34c8p+14,
       {-0x1.ffef541aafcabp+137, 0x1.7f969543c252ep+124, -0x1.f472dabaf7e32p+109,
        -0x1.34f9b6af906d9p+95, 0x1.e77c0bfd43083p+80, -0x1.962da28c94fedp+68,
        -0x1.66179a7511c95p+52, 0x1.8b7503ebcde64p+40, 0x1.3396d728077e7p+26,
        0x1.a09a6366bf52dp+10}},
      {11,
       0.5,
       0x1.fc9693204e70bp-20,
       {0x1.e581376358296p-19, -0x1.b950410596331p-17, 0x1.849b4287fd06dp-17, 0x1.ff3d671d3a084p-14,
        -0x1.2a066049ead42p-12, -0x1.34901bc442895p-12, -0x1.820f15fa57e1ep-12,
        -0x1.61ec6ef1cd103p-8, -0x1.c4f2e92e3aa7ap-6, -0x1.2853a30f3ce3dp-5, 0x1.39a3065cc417cp-3}},
      {11,
       0.5,
       0.0,
       {0x1.49082243e65acp-265, -0x1.23df3a7a7df9bp-240, 0x1.fc6f972eb658ap-216,
        -0x1.a8e9b18fe68p-191, 0x1.926716fd295cbp-167, 0x1.62428af065ee8p-144,
        0x1.c22d8bbd94292p-120, 0x1.8df3196a9aa1dp-97, -0x1.5bb3aef78534dp-75,
        0x1.c61d516fab5d9p-49, 0x1.af3739cec9b1dp-29}},
  };
  for (const Case& c : cases) {
    const HomogeneousNorm V(design_homogeneous(c.n, c.rho).P);
    const test::LongDoubleNorm ref(V.P());
    const Eigen::Map<const Vector> y(c.y, c.n);
    for (double g : {0.0, c.guess}) {
      const double v = V.evaluate(y, g);
      EXPECT_TRUE(ref.brackets(v, 1e-12, c.y)) << "n=" << c.n << " guess " << g;
      // Four lanes of one vector where n ≤ 7, one scalar solve else: the same bits.
      double out[4];
      detail::NormJob jobs[4];
      for (int l = 0; l < 4; ++l) jobs[l] = detail::NormJob{&V, c.y, g, &out[l]};
      HomogeneousNorm::evaluate_batch(jobs, 4);
      for (double o : out)
        EXPECT_EQ(std::bit_cast<std::uint64_t>(o), std::bit_cast<std::uint64_t>(v)) << c.n;
    }
  }
}

// 20 000 points of a smooth path at n = 6 (a rotating direction, magnitude swept over 1e±4 by
// dilation), cold and warm from the previous point: every V has q's sign change across
// V(1 ± 1e-12) in long double.
TEST(HomogeneousNorm, SmoothPathCheckedPointByPoint) {
  for (double rho : {1.0, 2.0}) {
    const int n = 6;
    const HomogeneousNorm V(design_homogeneous(n, rho).P);
    const test::LongDoubleNorm oracle(V.P());
    std::mt19937_64 rng(41);
    Vector a = test::random_direction(n, rng), b = test::random_direction(n, rng);
    double prev = 0.0;
    int wrong = 0;
    for (int k = 0; k < 20000; ++k) {
      const double t = 1e-3 * k;
      const Vector u = std::cos(3 * t) * a + std::sin(3 * t) * b;
      const Vector y = dilation(n, std::exp(4 * std::log(10.0) * std::sin(0.5 * t))) * u;
      const double cold = V(y), warm = V.evaluate(y, prev);
      wrong += !oracle.brackets(cold, 1e-12L, y.data()) + !oracle.brackets(warm, 1e-12L, y.data());
      prev = warm;
    }
    EXPECT_EQ(wrong, 0) << "rho=" << rho;
  }
}

// The randomized accuracy test at CI size (scripts/norm_accuracy.sh runs 10⁷ per order): for
// n = 1 … 12, 2·10⁴ inputs (components ±10^U(−4, 4), ±10^U(−150, 150), dilated directions), the
// closed-form design's P and random admissible ones, cold and warm (near, e-folds and 10^±30
// off): no answer off by more than 1e-12 against the long-double solver, batch = scalar bits.
TEST(HomogeneousNorm, RandomizedAccuracyAgainstLongDouble) {
  for (int n = 1; n <= 12; ++n) {
    const test::AccuracyResult r = test::accuracy_run(n, 20000, 2);
    EXPECT_EQ(r.evaluations, 40000);
    EXPECT_EQ(r.wrong, 0) << "n=" << n << ": worst " << r.worst << " at V " << r.worst_V
                          << " (reference " << static_cast<double>(r.worst_ref) << ", guess "
                          << r.worst_guess << ")";
    EXPECT_EQ(r.batch_mismatches, 0) << "n=" << n;
    EXPECT_LE(r.max_iterations, 40) << "n=" << n;
  }
}

}  // namespace
}  // namespace dhosmc
