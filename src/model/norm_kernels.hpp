// Internal: the kernels of the homogeneous norm's solver, shared by HomogeneousNorm's one-at-a-time
// evaluation (homogeneous_norm.cpp) and its four-lane batch (homogeneous_norm_batch.cpp). Written
// once for T = double and for T = v4d (four doubles, GCC vector extensions), so that a lane of
// the batch performs exactly the IEEE operations of a scalar solve: the same bits.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "dhosmc/model/chain.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // v4d is only passed between inlined functions

namespace dhosmc::norm_detail {

// Whether evaluate_batch runs its vectors as AVX2 (an x86 CPU that has it) or as two 128-bit
// halves (SSE2, NEON); the bits are the same either way (tests switch it).
extern bool g_vector_avx2;

typedef double v4d __attribute__((vector_size(32)));
typedef std::int64_t v4i __attribute__((vector_size(32)));
template <class T>
using IntOf = std::conditional_t<std::is_same_v<T, double>, std::int64_t, v4i>;

// Lane-wise helpers, scalar and vector: comparisons give bool or a v4i mask (all ones / zero).
inline std::int64_t to_bits(double x) {
  return std::bit_cast<std::int64_t>(x);
}
inline v4i to_bits(v4d x) {
  return (v4i)x;
}
template <class T>
inline T from_bits(IntOf<T> b) {
  if constexpr (std::is_same_v<T, double>)
    return std::bit_cast<double>(b);
  else
    return (v4d)b;
}
inline double select(bool m, double a, double b) {
  return m ? a : b;
}
inline std::int64_t select(bool m, std::int64_t a, std::int64_t b) {
  return m ? a : b;
}
inline v4d select(v4i m, v4d a, v4d b) {
  return m ? a : b;
}
inline v4i select(v4i m, v4i a, v4i b) {
  return m ? a : b;
}
// Both conditions, without a branch (a lane mask in the batch).
inline bool both(bool a, bool b) {
  return static_cast<bool>(static_cast<int>(a) & static_cast<int>(b));
}
inline v4i both(v4i a, v4i b) {
  return a & b;
}
inline double abs_of(double x) {
  return std::abs(x);
}
inline v4d abs_of(v4d x) {
  return (v4d)((v4i)x & 0x7FFFFFFFFFFFFFFFll);
}
// double(i), exact for |i| < 2^51 (the vector form adds to 1.5·2^52 in the integer domain).
inline double exact_double(std::int64_t i) {
  return static_cast<double>(i);
}
inline v4d exact_double(v4i i) {
  return (v4d)(i + 0x4338000000000000ll) - 6755399441055744.0;
}
// Nearest integer, ties to even, as k and as a double, for |a| < 2^51 (default rounding mode).
inline double round_nearest(double a, std::int64_t& k) {
  k = std::lrint(a);
  return static_cast<double>(k);
}
inline v4d round_nearest(v4d a, v4i& k) {
  const v4d t = a + 6755399441055744.0;  // 1.5·2^52: the sum's last bits are the integer
  k = (v4i)t - 0x4338000000000000ll;
  return t - 6755399441055744.0;
}

constexpr double kLn2 = 0.69314718055994530942;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// No root is returned unverified (only V = 0 or +inf out of range). Where the evaluated residual
// gives a tiny Newton step, the step's endpoint comes with series_step's error bound (returned if
// ≤ kVerifyWidth). Else a step below kStepTol proposes a root V*; it is returned only if q changes
// sign across V*·(1 ± kVerifyWidth) (two evaluations of q, interleaved), which bounds its error by
// kVerifyWidth whatever the step was (far from the root the series' terms can cancel to a tiny step
// while ln q is −4). Else the solve goes on from V*.
constexpr double kStepTol = 1e-3;
constexpr double kVerifyWidth = 0x1p-44;  // 5.7e-14
// The residual an evaluated iterate may have in the rare path below (with κ₁ = S_1/q =
// −d ln q/d ln V, |ln V − ln V*| ≈ |ln q|/κ₁ ≈ |q − 1|/S_1 ≤ kResidualTol).
constexpr double kResidualTol = 0x1p-50;  // 8.9e-16
// Where the residual test keeps failing although the step is below this, q's rounding error may
// exceed kResidualTol·S_1 (P ill-conditioned): the rare path bounds that error and accepts the
// iterate when its residual is within it (NewtonLane::rounding_bound).
constexpr double kNoiseStep = 0x1p-36;  // 1.5e-11
// Where q's rounding bound over S_1 = dq/d ln x exceeds this at a root verified in double, that
// verification may be off by more than 1e-12: accept_root redoes it in extra precision.
constexpr double kRoundingRatio = 0x1p-42;  // 2.3e-13
// V = 2^k/x for a root x verified in double (g: S_1 at the last iterate, near x); where
// apriori.check_rounding, only after the
// rounding check above (and the extra-precision verification if it fails). Out of line: one
// definition for the scalar and the batch solver, the same bits.
double accept_root(const double* P, int n, const double* ys, double x, int k, double g);
// accept_root's first, O(n) test, inline for the common case: q's rounding bound at x over S_1
// below kRoundingRatio by Σ|P_ij z_i z_j| ≤ n Σ P_ii z_i² (g within e^{±0.05} of S_1 at x).
template <int N>
[[gnu::always_inline]] inline bool rounding_within(const double* P, int n_runtime, const double* ys,
                                                   double x, double g) {
  const int n = N > 0 ? N : n_runtime;
  double p = x, diag = 0.0;
  for (int i = n - 1; i >= 0; --i, p *= x) diag += P[i + i * n] * (ys[i] * p) * (ys[i] * p);
  return (2 * n + 16) * std::numeric_limits<double>::epsilon() * n * diag <=
         0.5 * kRoundingRatio * g;
}
constexpr int kSums = 5;  // power sums S_0 … S_4 of the dilation polynomial per iteration
constexpr int kMaxIterations = 200;  // never reached: expansion plus bisection need < 140 steps

// Exact binary scaling without libm calls: y·2^e is correctly rounded by one multiplication
// whenever 2^e is a normal double, exactly as ldexp would round it.
inline double scale2(double y, int e) {
  if (e >= -1022 && e <= 1023) return y * std::bit_cast<double>(std::uint64_t(e + 1023) << 52);
  return std::ldexp(y, e);
}
// V for a root x verified in double: the rounding check where P needs it (check_rounding), then
// accept_root's extra precision if that fails. One definition for the scalar and batch solvers.
template <int N>
[[gnu::always_inline]] inline double verified_root(const double* P, int n, const double* ys,
                                                   double x, int k, double g, bool check_rounding) {
  if (check_rounding && !rounding_within<N>(P, n, ys, x, g)) [[unlikely]]
    return accept_root(P, n, ys, x, k, g);
  return scale2(1.0 / x, k);
}
// ⌊log2 |y|⌋ for finite y ≠ 0.
inline int binary_exponent(double y) {
  const int biased = static_cast<int>((std::bit_cast<std::uint64_t>(y) >> 52) & 0x7ff);
  return biased != 0 ? biased - 1023 : std::ilogb(y);  // subnormal: rare path
}

// ln q and e^{−s} for the iteration (series_step), without libm on the usual path. An inexact
// value only moves the next iterate (q is re-evaluated there), so far from the root short
// approximations do (relative error < 1e-6); near it (|q − 1|, |s| ≤ 1/8) the Taylor series are
// used, exact to rounding once |q − 1|, |s| < 1e-2, so the steps near the root are exact. (What
// is returned never depends on them: it is accepted on its evaluated residual.)
// Latency matters more than throughput here (each iterate depends on the last): Estrin's scheme,
// and both branches computed and selected (which one applies is data-dependent, a guess misses).
template <class T>
[[gnu::always_inline]] inline T log_q_core(T q) {  // q a normal double (> 0)
  const T e = q - 1.0;
  // |e| ≤ 1/8: ln(1 + e) to e⁷ (truncation e⁸/8 < 6e-8|e|; < 1e-17|e| once |e| < 1e-2).
  const T e2 = e * e, e4 = e2 * e2;
  const T near = (e - 0.5 * e2) + e2 * e * (1.0 / 3.0 - 0.25 * e) +
                 e4 * e * ((0.2 - e * (1.0 / 6.0)) + e2 * (1.0 / 7.0));
  // Else q = m 2^ex with m ∈ [√½, √2): ln m = 2 atanh u, u = (m − 1)/(m + 1), |u| ≤ 0.172.
  using I = IntOf<T>;
  const I bits = to_bits(q);
  T m = from_bits<T>((bits & 0x000FFFFFFFFFFFFFll) | 0x3FF0000000000000ll);
  I ex = (bits >> 52) - 1023;
  const auto high = m > 1.4142135623730951;
  m = select(high, 0.5 * m, m);
  ex = select(high, ex + 1, ex);
  const T u = (m - 1.0) / (m + 1.0), u2 = u * u;
  const T far = exact_double(ex) * kLn2 +
                2.0 * u * ((1.0 + u2 * (1.0 / 3.0)) + u2 * u2 * (0.2 + u2 * (1.0 / 7.0)));
  return select(abs_of(e) <= 0.125, near, far);
}
[[gnu::always_inline]] inline double log_q(double q) {
  if (!(q >= std::numeric_limits<double>::min() && q <= std::numeric_limits<double>::max()))
    return std::log(q);  // rare: 0, subnormal, inf, NaN
  return log_q_core(q);
}
template <class T>
[[gnu::always_inline]] inline T exp_minus_core(T s) {  // |s| < 700
  // |s| ≤ 1/8: e^{−s} to s⁶ (truncation s⁷/5040 < 5e-11; < 1e-17 once |s| < 1e-2).
  const T s2 = s * s, s4 = s2 * s2;
  const T near = (1.0 - s) + s2 * (0.5 - s * (1.0 / 6.0)) +
                 s4 * ((1.0 / 24.0 - s * (1.0 / 120.0)) + s2 * (1.0 / 720.0));
  // Else e^{−s} = 2^k e^x, k = round(−s log₂e), |x| ≤ ½ln2 (truncation x⁷/5040 < 1e-6).
  const T a = -s * 1.4426950408889634;
  IntOf<T> k;
  const T kd = round_nearest(a, k);  // |a| < 1011
  const T x = (a - kd) * kLn2, x2 = x * x, x4 = x2 * x2;
  const T p = (1.0 + x) + x2 * (0.5 + x * (1.0 / 6.0)) +
              x4 * ((1.0 / 24.0 + x * (1.0 / 120.0)) + x2 * (1.0 / 720.0));
  const T far = p * from_bits<T>((k + 1023) << 52);  // |k| ≤ 1010
  return select(abs_of(s) <= 0.125, near, far);
}
[[gnu::always_inline]] inline double exp_minus(double s) {
  if (!(std::abs(s) < 700.0)) return std::exp(-s);  // rare: huge or NaN
  return exp_minus_core(s);
}

// The step δ of t = ln(V/V0) (inv ← inv·e^{−δ}) towards φ(t) = ln q = 0, from the power sums
// S_j = Σ_m m^j C_m inv^m, j = 0 … 4 (S_0 = q > 0, S_1 > 0) and lq = ln q. The derivatives of φ are
// the cumulants of the weights C_m inv^m / q over m, φ^(j) = (−1)^j κ_j; the inverse series of
// φ(t + δ) = 0 to fourth power gives δ = N − AN² + (2A² − B)N³ + (5AB − 5A³ − C)N⁴ + O(N⁵) with
// the Newton step N = ln q/κ₁, A = −κ₂/(2κ₁), B = κ₃/(6κ₁), C = −κ₄/(24κ₁): fifth order, one
// division. Where |AN| ≥ ¼ or the correction δ − N exceeds |N|/2 the series is not trusted (far
// from the root its terms can cancel: δ = 1.6e-4 for N = 0.38) and δ = N.
// Where series_step is defined: q, S_1 > 0 with q·S_1 a normal double (its inverse is the one
// division), so that nothing in it overflows or underflows; else the step is safeguarded.
[[gnu::always_inline]] inline bool step_defined(double q, double g) {
  const double qg = q * g;
  return g > 0.0 && qg >= std::numeric_limits<double>::min() && qg < kInf;
}
[[gnu::always_inline]] inline v4i step_defined(v4d q, v4d g) {
  const v4d qg = q * g;
  return (g > 0.0) & (qg >= std::numeric_limits<double>::min()) & (qg < kInf);
}
template <class T>
[[gnu::always_inline]] inline T series_step(const T* S, T lq, T& newton_bound) {
  // κ_j/κ₁ over powers of 1/(q S_1), so that the one division runs alongside the numerators:
  // κ₂/κ₁ = K₂ iqg, κ₃/κ₁ = K₃ S_1 iqg², κ₄/κ₁ = K₄ S_1² iqg³ and 1/κ₁ = q² iqg.
  const T q = S[0], s1 = S[1], s2 = S[2], s3 = S[3], s4 = S[4];
  const T iqg = 1.0 / (q * s1);
  const T qq = q * q, s11 = s1 * s1;
  const T K2 = s2 * q - s11;
  const T K3 = (s3 * qq - 3.0 * s1 * s2 * q) + 2.0 * s11 * s1;
  const T K4 =
      ((s4 * qq - 4.0 * s1 * s3 * q) * q - 3.0 * s2 * s2 * qq) + s11 * (12.0 * s2 * q - 6.0 * s11);
  const T i2 = iqg * iqg;
  const T A = -0.5 * K2 * iqg, B = (1.0 / 6.0) * (K3 * s1) * i2;
  const T C = (-1.0 / 24.0) * (K4 * s11) * (i2 * iqg);
  const T c3 = 2.0 * A * A - B, c4 = A * (5.0 * B - 5.0 * A * A) - C;
  const T N = lq * (qq * iqg);
  const T N2 = N * N;
  const T d = (N + N2 * (c3 * N - A)) + (N2 * N2) * c4;
  // A bound on the error of t + δ where the Newton step is tiny (|N| ≤ 2^-30): the root is within
  // |A|N²(1 + O(N)) of t + N (Kantorovich, with φ'' and φ' at t: over 2N they cannot change),
  // and |δ − N| ≤ |A|N² + O(N³).
  newton_bound = select(abs_of(N) <= 0x1p-30, 4.0 * (abs_of(A) + 1.0) * N2, N2 + kInf);
  // Far from the root, or where a numerator left the double range: the Newton step.
  return select(both(abs_of(A * N) < 0.25, abs_of(d - N) < 0.5 * abs_of(N)), d, N);
}

// q = zᵀPz for z_i = ys_i·inv^{r_i}: the direct evaluation of eq. (Q).
// N > 0 fixes the order at compile time (unrolled loops for small n); N = 0 reads it from n.
// P is column-major with leading dimension n (symmetric: column i = row i).
template <int N>
inline double quadratic_form(const double* P, int n_runtime, const double* ys, double inv) {
  const int n = N > 0 ? N : n_runtime;
  double z[N > 0 ? N : kMaxOrder];
  double p = inv;  // inv^{r} for r = 1 (last component) upward
  for (int i = n - 1; i >= 0; --i) {
    z[i] = ys[i] * p;
    p *= inv;
  }
  double q = 0.0;
  for (int i = 0; i < n; ++i) {
    double pz = 0.0;
    for (int j = 0; j < n; ++j) pz += P[j + i * n] * z[j];
    q += z[i] * pz;
  }
  return q;
}

// q as a polynomial in inv: z_i = ys_i inv^{r_i} gives zᵀPz = Σ_{m=2}^{2n} C_m inv^m with
// C_m = Σ_{r_i + r_j = m} P_ij ys_i ys_j — formed once per evaluation (n(n+1)/2 products), after
// which each iteration costs O(n) instead of a matrix–vector product.
template <int N, class T = double, class Entry>
inline void dilation_polynomial(Entry P, int n_runtime, const T* ys, T* C) {
  const int n = N > 0 ? N : n_runtime;
  for (int m = 0; m <= 2 * n; ++m) C[m] = T{} + 0.0;
  for (int i = 0; i < n; ++i) {
    const int ri = n - i;
    C[2 * ri] += P(i, i) * ys[i] * ys[i];
    for (int j = i + 1; j < n; ++j) C[ri + n - j] += 2.0 * P(j, i) * ys[i] * ys[j];
  }
}
// P(i, j) of a column-major n×n matrix.
struct Entries {
  const double* P;
  int n;
  double operator()(int i, int j) const { return P[i + j * n]; }
};
// The same entry of four lanes' matrices (one broadcast when the lanes share P).
struct LaneEntries {
  const double* P[4];
  int n;
  bool shared;
  [[gnu::always_inline]] v4d operator()(int i, int j) const {
    const int at = i + j * n;
    if (shared) return v4d{} + P[0][at];
    return v4d{P[0][at], P[1][at], P[2][at], P[3][at]};
  }
};

// S_j = Σ m^j C_m x^m, j = 0 … kSums − 1 (S_0 = q, S_j = (−d/dt)^j q for x = e^{−t}) by Horner.
template <int N>
inline void polynomial_forms(const double* C, int n_runtime, double x, double* S) {
  const int n = N > 0 ? N : n_runtime;
  double a[kSums] = {};
  for (int m = 2 * n; m >= 2; --m) {
    double c = C[m];
    for (int j = 0; j < kSums; ++j, c *= m) a[j] = a[j] * x + c;
  }
  const double x2 = x * x;
  for (int j = 0; j < kSums; ++j) S[j] = a[j] * x2;
}
// S_0 = q alone at two points, interleaved (the verification of a root), by Estrin's scheme:
// Horner's chain of 2n − 1 dependent steps would cost half an iteration's latency again.
template <int N>
inline void polynomial_q_pair(const double* C, int n_runtime, double x, double y, double& qx,
                              double& qy) {
  const int n = N > 0 ? N : n_runtime, terms = 2 * n - 1;  // m = 2 … 2n
  double a[2 * kMaxOrder], b[2 * kMaxOrder];
  for (int i = 0; i < terms; ++i) a[i] = b[i] = C[i + 2];
  double p = x, r = y;
  for (int len = terms; len > 1; len = (len + 1) / 2, p *= p, r *= r) {
    const int half = len / 2;
    for (int i = 0; i < half; ++i) {
      a[i] = a[2 * i] + a[2 * i + 1] * p;
      b[i] = b[2 * i] + b[2 * i + 1] * r;
    }
    if (len % 2) a[half] = a[len - 1], b[half] = b[len - 1];
  }
  qx = a[0] * (x * x);
  qy = b[0] * (y * y);
}

// Small fixed orders: the same sums by Estrin's scheme (pairs combined with x, x², x⁴, …),
// whose dependency chain is log₂ of Horner's; coefficients m^j C_m (m = 2 … 2N).
template <int N, class T = double>
struct EstrinForms {
  static constexpr int kTerms = 2 * N - 1;  // m = 2 … 2N
  T c[kSums][kTerms];
  EstrinForms() = default;
  explicit EstrinForms(const T* C) {
    for (int i = 0; i < kTerms; ++i) {
      T c_ = C[i + 2];
      for (int j = 0; j < kSums; ++j, c_ *= i + 2) c[j][i] = c_;
    }
  }
  [[gnu::always_inline]] void operator()(T x, T* S) const {
    T a[kSums][kTerms];
    for (int j = 0; j < kSums; ++j)
      for (int i = 0; i < kTerms; ++i) a[j][i] = c[j][i];
    T p = x;
    for (int len = kTerms; len > 1; len = (len + 1) / 2, p *= p)
      for (int i = 0; i < (len + 1) / 2; ++i)
        for (int j = 0; j < kSums; ++j)
          a[j][i] = 2 * i + 1 < len ? a[j][2 * i] + a[j][2 * i + 1] * p : a[j][2 * i];
    const T x2 = x * x;
    for (int j = 0; j < kSums; ++j) S[j] = a[j][0] * x2;
  }
  // S_0 = q alone at two points, interleaved (the verification of a root).
  [[gnu::always_inline]] void q_pair(T x, T y, T& qx, T& qy) const {
    T a[kTerms], b[kTerms];
    for (int i = 0; i < kTerms; ++i) a[i] = b[i] = c[0][i];
    T p = x, r = y;
    for (int len = kTerms; len > 1; len = (len + 1) / 2, p *= p, r *= r)
      for (int i = 0; i < (len + 1) / 2; ++i) {
        a[i] = 2 * i + 1 < len ? a[2 * i] + a[2 * i + 1] * p : a[2 * i];
        b[i] = 2 * i + 1 < len ? b[2 * i] + b[2 * i + 1] * r : b[2 * i];
      }
    qx = a[0] * (x * x);
    qy = b[0] * (y * y);
  }
};

// Calls f.template operator()<N>() with N = n for the orders worth unrolling (≤ 10), else N = 0.
template <class F>
inline auto dispatch_order(int n, F&& f) {
  switch (n) {
    case 1:
      return f.template operator()<1>();
    case 2:
      return f.template operator()<2>();
    case 3:
      return f.template operator()<3>();
    case 4:
      return f.template operator()<4>();
    case 5:
      return f.template operator()<5>();
    case 6:
      return f.template operator()<6>();
    case 7:
      return f.template operator()<7>();
    case 8:
      return f.template operator()<8>();
    case 9:
      return f.template operator()<9>();
    case 10:
      return f.template operator()<10>();
    default:
      return f.template operator()<0>();
  }
}

// The a-priori bracket of s = ln(V/V0) from the eigenvalues of P, for ys = D_r(V0⁻¹) y: with
// z = D_r(V⁻¹)y, λmin|z|² ≤ 1 ≤ n λmax max z_i², so s ∈ [max_i (ln|ys_i| + ½ln λmin)/r_i,
// max_i (ln|ys_i| + ½ln(n λmax))/r_i], ln|ys_i| bounded by binary exponents. Needed only to
// safeguard a step (and by the bisection), so it is not computed up front.
inline void apriori_bracket(const double* ys, int n, const detail::AprioriData& a, double& s_lo,
                            double& s_hi) {
  s_lo = s_hi = -kInf;
  for (int i = 0; i < n; ++i) {
    if (ys[i] == 0.0) continue;
    const double e = binary_exponent(ys[i]) * kLn2;
    s_lo = std::max(s_lo, (e + a.half_log_lmin) * a.inv_weight[i]);
    s_hi = std::max(s_hi, (e + kLn2 + a.half_log_nlmax) * a.inv_weight[i]);
  }
}

// One safeguarded fifth-order (series_step) solve of q(inv) = 1, one iteration per iterate()
// call, so that a vector lane can hand over to it mid-solve (evaluate_batch).
// q(inv) is increasing in inv = V0/V. [lo, hi] brackets the root, first from the samples only;
// the a-priori bracket [s_lo, s_hi] of ln(V/V0) is brought in only when a step must be safeguarded.
template <int N>
struct NewtonLane {
  static constexpr bool kEstrin = N > 0 && N < 8;  // small fixed orders; else Horner
  int n, k;
  const double* P;
  const double* ys;
  detail::AprioriData apriori_data;
  double C[2 * kMaxOrder + 1];
  std::conditional_t<kEstrin, EstrinForms<kEstrin ? N : 1>, char> forms;
  double inv, lo = 0.0, hi = kInf, last_step = kInf, a_lo = 0.0, a_hi = kInf, expand = 4.0;
  bool apriori = false, done = false;
  int it = 0, bisections = 0;
  double result = 0.0;

  NewtonLane(const double* P_, int n_runtime, const double* ys_, const detail::AprioriData& a,
             double inv0, int k_)
      : n(n_runtime), k(k_), P(P_), ys(ys_), apriori_data(a), forms(make_forms()), inv(inv0) {}

  auto make_forms() {
    dilation_polynomial<N>(Entries{P, n}, n, ys, C);  // O(n²) once, O(n) per iteration after
    if constexpr (kEstrin)
      return EstrinForms<N>(C);
    else
      return char{};
  }
  void finish(double V, int iterations) {
    result = V;
    it = iterations;
    done = true;
  }
  void finish_root(double x, int iterations, double g) {  // x verified in double
    finish(verified_root<N>(P, n, ys, x, k, g, apriori_data.check_rounding), iterations);
  }
  // A bound on the rounding error of q at inv (|C_m| and Estrin's or Horner's ~2n + 16 roundings
  // of terms bounded by Σ|P_ij z_i z_j|): how far from 1 the computed q may be at the root.
  [[gnu::noinline, gnu::cold]] double rounding_bound(double x) const {
    double z[kMaxOrder];
    double p = x;
    for (int i = n - 1; i >= 0; --i, p *= x) z[i] = std::abs(ys[i]) * p;
    double a = 0.0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a += std::abs(P[i + j * n]) * z[i] * z[j];
    return (2 * n + 16) * std::numeric_limits<double>::epsilon() * a;
  }
  // q at x·(1 ∓ kVerifyWidth): a root at x is verified when they are below and above 1.
  [[gnu::always_inline]] inline void verify_points(double x, double& q_lo, double& q_hi) const {
    const double lo_x = x * (1.0 - kVerifyWidth), hi_x = x * (1.0 + kVerifyWidth);
    if constexpr (kEstrin) {
      forms.q_pair(lo_x, hi_x, q_lo, q_hi);
    } else {
      polynomial_q_pair<N>(C, n, lo_x, hi_x, q_lo, q_hi);
    }
  }
  [[gnu::always_inline]] inline void iterate() {
    if (++it > kMaxIterations) {  // (unreachable) the middle of the bracket if there is one
      const bool bracket = lo > 0.0 && hi < kInf;
      return finish(scale2(1.0 / (bracket ? std::sqrt(lo) * std::sqrt(hi) : inv), k), it - 1);
    }
    double S[kSums];
    if constexpr (kEstrin) {
      forms(inv, S);
    } else {
      polynomial_forms<N>(C, n, inv, S);
    }
    const double q = S[0], g = S[1];
    // q > 1: inv too large. An overflowed q (±inf: Estrin's partial sums can overflow with
    // either sign) or NaN (0·inf) also means inv is far too large.
    bool above = q > 1.0 || !(q > -kInf);
    double step = kNaN, newton_bound = kInf;
    if (q < 0.0 && q > -kInf) [[unlikely]] {
      // The polynomial lost a coefficient's term to underflow (a component tiny at the scale V0
      // whose cross terms survive): far from the root that can outweigh the rest. The direct
      // form zᵀPz decides the side, and the step is safeguarded; NaN there (inf − inf: z
      // overflowed) means inv is far too large, like an overflowed q.
      above = !(quadratic_form<N>(P, n, ys, inv) <= 1.0);
    } else if (step_defined(q, g)) {
      step = series_step(S, log_q(q), newton_bound);
    }
    hi = above ? inv : hi;  // selects, not branches: the side is random
    lo = above ? lo : inv;
    double next = inv * exp_minus(step);
    if (newton_bound <= kVerifyWidth) return finish_root(next, it, g);
    if (std::abs(step) <= kStepTol) {
      double q_lo, q_hi;
      verify_points(next, q_lo, q_hi);
      if (q_lo < 1.0 && q_hi > 1.0) return finish_root(next, it, g);
      // At the root to within kNoiseStep after a step of that size already, but not within
      // kResidualTol: accepted if the residual is within q's rounding error (ill-conditioned P),
      // the best any evaluation of q can verify. (The bound is pessimistic: the first tiny step is
      // taken, it is as good as q's actual rounding allows.)
      if (std::abs(step) <= kNoiseStep && last_step <= kNoiseStep) [[unlikely]] {
        if (std::abs(q - 1.0) <= kResidualTol * g + rounding_bound(inv))
          return finish_root(inv, it, g);
      }
    }
    // Safeguard (as rtsafe): bisect when the step leaves the bracket or stops shrinking fast.
    // The bracket [lo, hi] holds only evaluated points, so it is right even when the a-priori
    // bounds from λ(P) are not (P with entries spanning 1e±150 has inexact eigenvalues): while a
    // side is missing, try the a-priori end once, then expand geometrically (doubly exponential).
    if (!(next > lo && next < hi) || (it > 3 && !(std::abs(step) < 0.5 * last_step))) {
      ++bisections;
      if (lo > 0.0 && hi < kInf) {
        next = std::sqrt(lo) * std::sqrt(hi);  // bisection of ln inv
        if (hi <= lo * (1.0 + 4 * std::numeric_limits<double>::epsilon()))
          return finish_root(next, it, g);
      } else {
        if (!apriori) {  // inv ∈ [e^{−s_hi}, e^{−s_lo}] if λmin, λmax are accurate
          double s_lo, s_hi;
          apriori_bracket(ys, n, apriori_data, s_lo, s_hi);
          a_lo = std::exp(-s_hi);
          a_hi = std::exp(-s_lo);
          apriori = true;
        }
        constexpr double kMax = std::numeric_limits<double>::max();
        constexpr double kTiny = std::numeric_limits<double>::denorm_min();
        // Out of the double range, V is 0 or +inf after scaling, as IEEE would round.
        if (hi == kInf) {  // q < 1 everywhere seen: inv must grow
          if (lo == kMax) return finish(scale2(1.0 / inv, k), kMaxIterations);  // V ≪ tiny
          next = a_hi > lo ? a_hi : std::min(lo * expand, kMax);
          a_hi = 0.0;
        } else {  // q > 1 everywhere seen: inv must shrink
          if (hi == kTiny) return finish(scale2(1.0 / inv, k), kMaxIterations);  // V ≫ huge
          next = a_lo < hi ? a_lo : std::max(hi / expand, kTiny);
          a_lo = kInf;
        }
        expand = std::min(expand * expand, 1e150);
      }
    }
    last_step = std::abs(step);
    inv = next;
  }
};

}  // namespace dhosmc::norm_detail

#pragma GCC diagnostic pop
