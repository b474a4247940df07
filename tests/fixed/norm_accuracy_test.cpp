// Accuracy of the kernel's homogeneous norm, eq. (Q), in double and in float against the
// long-double bisection of fixed_test_util.hpp on the same (T-rounded) P and y, and its
// identities: Q(V, y) = 0 up to the rounding of q, and V(D_r(λ) y) = λ V(y).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "dhosmc/fixed/homogeneous_norm.hpp"
#include "fixed_test_util.hpp"

namespace dhosmc::fixed {
namespace {

using test::fixed::hard_P;
using test::fixed::hard_y;
using test::fixed::KernelNorm;
using test::fixed::NamedP;
using test::fixed::ReferenceNorm;

struct Accuracy {
  long long cases = 0;
  double max_rel = 0;       // |V − V_ref| / V_ref
  double max_rel_well = 0;  // the same over the cases with κ ≤ 16
  double max_kappa = 0;     // κ = Σ|z_i||P_ij||z_j| / S_1 at the root: V's condition number
  double max_unit = 0;      // max of rel / (u (1 + κ)), u the unit roundoff of T
  // |Q(V, y)| / (u (Σ|z_i||P_ij||z_j| + S_1)) in long double at the V found: q's rounding in T
  // plus V's own (S_1 = −dQ/d ln V).
  double max_q_ratio = 0;
  long long out_of_range = 0;      // V_ref beyond T's normal range (not in `cases`)
  long long overflow_not_inf = 0;  // V_ref > max of T but V finite
  std::string worst;
};

// Cold and warm (guess e^±3 away) evaluations of `samples` hard y for P, against the reference.
template <class T, class Norm = KernelNorm<T>>
void measure(int n, const NamedP& np, long long samples, std::uint64_t seed, Accuracy& a) {
  const Norm norm(np.P);
  if (norm.setup != 0) return;  // valid in double, not once rounded to T
  const ReferenceNorm ref(n, norm.P.data());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  const long double u = std::numeric_limits<T>::epsilon() / 2;
  const Matrix ev = test::fixed::eigenvectors_of(np.P);
  T y[DHOSMC_KERNEL_MAX_ORDER];
  for (long long s = 0; s < samples; ++s) {
    hard_y<T>(n, static_cast<int>(s % 6), ev, rng, y);
    bool nonzero = false;
    for (int i = 0; i < n; ++i) nonzero = nonzero || y[i] != T(0);
    if (!nonzero) continue;
    const long double Vref = ref.solve(y);
    const long double top = std::numeric_limits<T>::max();
    if (Vref > top * (1 + 8 * u)) {  // not representable: V must overflow to inf
      ++a.out_of_range;
      a.overflow_not_inf += !(norm(y) == std::numeric_limits<T>::infinity());
      continue;
    }
    if (Vref < std::numeric_limits<T>::min() || Vref > std::numeric_limits<T>::max() / 2) {
      ++a.out_of_range;  // subnormal V: fewer digits than T has
      continue;
    }
    const long double sr = std::log(Vref), h = 1e-7L;
    long double abs_q;
    ref.q(sr, y, &abs_q);
    const long double S1 = (ref.q(sr - h, y) - ref.q(sr + h, y)) / (2 * h);  // −dq/d ln V
    const double kappa = static_cast<double>(abs_q / S1);
    a.max_kappa = std::max(a.max_kappa, kappa);
    const T cold = norm(y);
    const T warm = norm(y, static_cast<T>(static_cast<double>(cold) * std::exp(U(rng))));
    for (T V : {cold, warm}) {
      ++a.cases;
      const double rel = static_cast<double>(std::fabs(V - Vref) / Vref);
      long double abs_at_V;
      const long double q = ref.q(std::log(static_cast<long double>(V)), y, &abs_at_V);
      a.max_q_ratio =
          std::max(a.max_q_ratio, static_cast<double>(std::fabs(q - 1) / (u * (abs_at_V + S1))));
      a.max_unit = std::max(a.max_unit, rel / static_cast<double>(u * (1 + kappa)));
      if (kappa <= 16) a.max_rel_well = std::max(a.max_rel_well, rel);
      if (!(rel <= a.max_rel)) {
        a.max_rel = rel;
        char buf[200];
        std::snprintf(buf, sizeof buf, "n=%d P=%s kind=%lld kappa=%.3g V=%.9g ref=%.12Lg", n,
                      np.name.c_str(), s % 6, kappa, static_cast<double>(V), Vref);
        a.worst = buf;
      }
    }
  }
}

template <class T, class Norm = KernelNorm<T>>
Accuracy run_accuracy(const char* label) {
  Accuracy a;
  for (int n = 1; n <= 12; ++n)
    for (const NamedP& np : hard_P(n, 2, 2, 5))
      measure<T, Norm>(n, np, n <= 4 ? 150 : 60, 17 + n, a);
  for (const NamedP& np : hard_P(20, 2, 1, 5)) measure<T, Norm>(20, np, 40, 99, a);
  std::printf(
      "[%s] %lld cases (%lld out of range): max rel err %.3g (%s); with kappa <= 16: %.3g; "
      "max rel/(u(1+kappa)) %.3g; max |Q|/(u(|q|+S1)) %.3g; max kappa %.3g\n",
      label, a.cases, a.out_of_range, a.max_rel, a.worst.c_str(), a.max_rel_well, a.max_unit,
      a.max_q_ratio, a.max_kappa);
  EXPECT_GT(a.cases, 12000);
  EXPECT_EQ(a.overflow_not_inf, 0);
  return a;
}

// The bounds: V to a few units of T's rounding times (1 + κ) (q is evaluated in T with n-term
// sums; κ turns its error into V's), Q at V down to the rounding of q. A solver stopping early,
// at the wrong root or on the far side of a bracket fails these by orders of magnitude.
TEST(FixedNormAccuracy, DoubleAgainstLongDoubleBisection) {
  const Accuracy a = run_accuracy<double>("double");
  EXPECT_LE(a.max_unit, 4.0) << a.worst;
  EXPECT_LE(a.max_q_ratio, 4.0);
  EXPECT_LE(a.max_rel_well, 2e-15);
  EXPECT_LE(a.max_rel, 2e-14) << a.worst;
}

// Issue 16's 2e-6 over the whole hard set, ill-conditioned roots included: the float norm's
// last step is taken from q − 1 in twice float's precision, so its error is a few u, not u κ
// (5.2e-6 at κ ≈ 258 with q − 1 in float).
TEST(FixedNormAccuracy, FloatAgainstLongDoubleBisectionOnTheFloatValues) {
  const Accuracy a = run_accuracy<float>("float");
  EXPECT_LE(a.max_unit, 4.0) << a.worst;
  EXPECT_LE(a.max_q_ratio, 4.0);
  EXPECT_LE(a.max_rel, 2e-6) << a.worst;
  EXPECT_LE(a.max_rel, 16 * std::numeric_limits<float>::epsilon() / 2) << a.worst;
  EXPECT_LE(a.max_rel_well, 1e-6);
}

// V(D_r(λ) y) = λ V(y): bit for bit for λ = 2^m (D_r(2^m) y is exact and so is the kernel's
// scaling by 2^k), to the accuracy above for other λ, over 10^±(30/n) for every order.
template <class T>
void check_homogeneity(double tol) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int pow2 = 0, other = 0;
  for (int n = 1; n <= 12; ++n)
    for (const NamedP& np : hard_P(n, 1, 0, 9)) {
      const KernelNorm<T> norm(np.P);
      if (norm.setup != 0) continue;
      T y[DHOSMC_KERNEL_MAX_ORDER], yl[DHOSMC_KERNEL_MAX_ORDER];
      for (int s = 0; s < 20; ++s) {
        test::fixed::hard_y<T>(n, 5, Matrix(), rng, y);
        const T V = norm(y);
        const int m = static_cast<int>(std::lround(12.0 / n * U(rng)));
        for (int i = 0; i < n; ++i) yl[i] = std::ldexp(y[i], m * (n - i));
        ASSERT_EQ(norm(yl), std::ldexp(V, m)) << "n=" << n << " m=" << m << " " << np.name;
        ++pow2;
        const double lambda = std::pow(10.0, 30.0 / n * U(rng));
        for (int i = 0; i < n; ++i)
          yl[i] = static_cast<T>(static_cast<double>(y[i]) * std::pow(lambda, n - i));
        // Rounding yl to T moves V by up to u·max r_i/r_i-ish: compare with the reference.
        const ReferenceNorm ref(n, norm.P.data());
        const long double Vl = ref.solve(yl);
        const double rel =
            static_cast<double>(std::fabs(static_cast<long double>(norm(yl)) - Vl) / Vl);
        const double rel_scaled = static_cast<double>(std::fabs(V * lambda - Vl) / Vl);
        EXPECT_LE(rel, tol) << "n=" << n << " lambda=" << lambda;
        EXPECT_LE(rel_scaled, 2 * tol + 2 * std::numeric_limits<T>::epsilon() * n)
            << "n=" << n << " lambda=" << lambda;
        ++other;
      }
    }
  EXPECT_GT(pow2 + other, 500);
}

// Two inputs the adversarial search found against earlier versions of the norm: a warm start
// whose far step overflowed S_1 (d = 0 was taken for convergence: V 2^56 times too small), and
// Newton cycling between the near and the far branch (the iteration limit, 60, reached).
TEST(FixedNormAccuracy, RegressionsOfTheSearch) {
  struct Case {
    int n;
    double rho;
    std::vector<double> y;
    double guess;
  };
  const Case cases[] = {
      {9,
       1.0,
       {0x1.aea65072b08b3p-59, 0x1.c8df19eb280e6p-54, 0x1.825f9bb48ed6ep-49, 0x1.0a05053e2916cp-44,
        -0x1.26eb9fe222d65p-41, 0x1.43a7370dc7018p-29, -0x1.949da80a61db9p-21,
        0x1.4eb6a691c1dabp-13, -0x1.6a7f1de53bc5ap-6},
       0x1.293bc7948a15ep-2},
      {10,
       0.5,
       {-0x1.a7930ef060499p+57, 0x1.d4fae88c473bbp+50, 0x1.6030a0842ff7dp+43, 0x1.189010ffaf923p+35,
        -0x1.ec7927ae9f6b9p+32, 0x1.ef5c16e188e07p+27, -0x1.6d1401e3ce1d2p+22,
        0x1.2fe93c66d1affp+15, 0x1.69850044d07d9p+11, -0x1.baa7bf6398b0ap+6},
       0x1.41b2971a3b386p+7},
  };
  for (const Case& c : cases) {
    const KernelNorm<double> norm(test::fixed::design_P(c.n, c.rho));
    ASSERT_EQ(norm.setup, 0);
    const long double ref = ReferenceNorm(c.n, norm.P.data()).solve(c.y.data());
    int it = 0;
    unsigned st = 0;
    const double V = norm(c.y.data(), c.guess, &it, &st);
    EXPECT_LE(std::fabs(V - ref) / ref, 1e-13) << "n=" << c.n;
    EXPECT_LE(it, kNormWorstIterations<double>);
    EXPECT_EQ(st, 0u);
  }
}

TEST(FixedNormAccuracy, DoubleIsHomogeneous) {
  check_homogeneity<double>(2e-14);
}
TEST(FixedNormAccuracy, FloatIsHomogeneous) {
  check_homogeneity<float>(1e-5);
}

}  // namespace
}  // namespace dhosmc::fixed
