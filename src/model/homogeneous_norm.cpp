#include "dhosmc/model/homogeneous_norm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace dhosmc {
namespace {

constexpr double kLn2 = 0.69314718055994530942;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// The cubic iteration stops once a step is below this (the error after it is ~C·step³ < 1e-16).
constexpr double kStepTol = 1e-6;
constexpr int kMaxIterations = 200;  // never reached: expansion plus bisection need < 80 steps

// Exact binary scaling without libm calls: y·2^e is correctly rounded by one multiplication
// whenever 2^e is a normal double, exactly as ldexp would round it.
inline double scale2(double y, int e) {
  if (e >= -1022 && e <= 1023) return y * std::bit_cast<double>(std::uint64_t(e + 1023) << 52);
  return std::ldexp(y, e);
}
// ⌊log2 |y|⌋ for finite y ≠ 0.
inline int binary_exponent(double y) {
  const int biased = static_cast<int>((std::bit_cast<std::uint64_t>(y) >> 52) & 0x7ff);
  return biased != 0 ? biased - 1023 : std::ilogb(y);  // subnormal: rare path
}

// ln q and e^{−s} for the Newton/Chebyshev update, without libm on the usual path. An inexact
// value only moves the next iterate (q is re-evaluated there), so far from the root short
// approximations do (relative error < 1e-6); near it (|q − 1|, |s| ≤ 1/8) the Taylor series are
// used, exact to rounding once |q − 1|, |s| < 1e-2, so the last step (|s| ≤ kStepTol) is exact.
// Latency matters more than throughput here (each iterate depends on the last): Estrin's scheme,
// and both branches computed and selected (which one applies is data-dependent, a guess misses).
[[gnu::always_inline]] inline double log_q(double q) {
  if (!(q >= std::numeric_limits<double>::min() && q <= std::numeric_limits<double>::max()))
    return std::log(q);  // rare: 0, subnormal, inf, NaN
  const double e = q - 1.0;
  // |e| ≤ 1/8: ln(1 + e) to e⁷ (truncation e⁸/8 < 6e-8|e|; < 1e-17|e| once |e| < 1e-2).
  const double e2 = e * e, e4 = e2 * e2;
  const double near = (e - 0.5 * e2) + e2 * e * (1.0 / 3.0 - 0.25 * e) +
                      e4 * e * ((0.2 - e * (1.0 / 6.0)) + e2 * (1.0 / 7.0));
  // Else q = m 2^ex with m ∈ [√½, √2): ln m = 2 atanh u, u = (m − 1)/(m + 1), |u| ≤ 0.172.
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(q);
  double m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
  int ex = static_cast<int>(bits >> 52) - 1023;
  const bool high = m > 1.4142135623730951;
  m = high ? 0.5 * m : m;
  ex += high;
  const double u = (m - 1.0) / (m + 1.0), u2 = u * u;
  const double far =
      ex * kLn2 + 2.0 * u * ((1.0 + u2 * (1.0 / 3.0)) + u2 * u2 * (0.2 + u2 * (1.0 / 7.0)));
  return std::abs(e) <= 0.125 ? near : far;
}
[[gnu::always_inline]] inline double exp_minus(double s) {
  if (!(std::abs(s) < 700.0)) return std::exp(-s);  // rare: huge or NaN
  // |s| ≤ 1/8: e^{−s} to s⁶ (truncation s⁷/5040 < 5e-11; < 1e-17 once |s| < 1e-2).
  const double s2 = s * s, s4 = s2 * s2;
  const double near = (1.0 - s) + s2 * (0.5 - s * (1.0 / 6.0)) +
                      s4 * ((1.0 / 24.0 - s * (1.0 / 120.0)) + s2 * (1.0 / 720.0));
  // Else e^{−s} = 2^k e^x, k = round(−s log₂e), |x| ≤ ½ln2 (truncation x⁷/5040 < 1e-6).
  const double a = -s * 1.4426950408889634;
  const int k = static_cast<int>(std::lrint(a));  // nearest (|a| < 1011), no branch
  const double x = (a - k) * kLn2, x2 = x * x, x4 = x2 * x2;
  const double p = (1.0 + x) + x2 * (0.5 + x * (1.0 / 6.0)) +
                   x4 * ((1.0 / 24.0 + x * (1.0 / 120.0)) + x2 * (1.0 / 720.0));
  const double far = p * std::bit_cast<double>(std::uint64_t(k + 1023) << 52);  // |k| ≤ 1010
  return std::abs(s) <= 0.125 ? near : far;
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
template <int N>
inline void dilation_polynomial(const double* P, int n_runtime, const double* ys, double* C) {
  const int n = N > 0 ? N : n_runtime;
  for (int m = 0; m <= 2 * n; ++m) C[m] = 0.0;
  for (int i = 0; i < n; ++i) {
    const int ri = n - i;
    C[2 * ri] += P[i + i * n] * ys[i] * ys[i];
    for (int j = i + 1; j < n; ++j) C[ri + n - j] += 2.0 * P[j + i * n] * ys[i] * ys[j];
  }
}

// q = Σ C_m x^m, g = Σ m C_m x^m (= −dq/dt) and h = Σ m² C_m x^m (= d²q/dt²) by Horner.
template <int N>
inline void polynomial_forms(const double* C, int n_runtime, double x, double& q, double& g,
                             double& h) {
  const int n = N > 0 ? N : n_runtime;
  double a = 0.0, b = 0.0, c = 0.0;
  for (int m = 2 * n; m >= 2; --m) {
    a = a * x + C[m];
    b = b * x + m * C[m];
    c = c * x + (m * m) * C[m];
  }
  const double x2 = x * x;
  q = a * x2;
  g = b * x2;
  h = c * x2;
}

// Small fixed orders: the same three sums by Estrin's scheme (pairs combined with x, x², x⁴, …),
// whose dependency chain is log₂ of Horner's; coefficients c = C_m, m C_m, m² C_m (m = 2 … 2N).
template <int N>
struct EstrinForms {
  static constexpr int kTerms = 2 * N - 1;  // m = 2 … 2N
  double c[3][kTerms];
  explicit EstrinForms(const double* C) {
    for (int i = 0; i < kTerms; ++i) {
      const double m = i + 2;
      c[0][i] = C[i + 2];
      c[1][i] = m * C[i + 2];
      c[2][i] = (m * m) * C[i + 2];
    }
  }
  void operator()(double x, double& q, double& g, double& h) const {
    double a[3][kTerms];
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < kTerms; ++i) a[k][i] = c[k][i];
    double p = x;
    for (int len = kTerms; len > 1; len = (len + 1) / 2, p *= p)
      for (int i = 0; i < (len + 1) / 2; ++i)
        for (int k = 0; k < 3; ++k)
          a[k][i] = 2 * i + 1 < len ? a[k][2 * i] + a[k][2 * i + 1] * p : a[k][2 * i];
    const double x2 = x * x;
    q = a[0][0] * x2;
    g = a[1][0] * x2;
    h = a[2][0] * x2;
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
inline void apriori_bracket(const double* ys, int n, const AprioriData& a, double& s_lo,
                            double& s_hi) {
  s_lo = s_hi = -kInf;
  for (int i = 0; i < n; ++i) {
    if (ys[i] == 0.0) continue;
    const double e = binary_exponent(ys[i]) * kLn2;
    s_lo = std::max(s_lo, (e + a.half_log_lmin) * a.inv_weight[i]);
    s_hi = std::max(s_hi, (e + kLn2 + a.half_log_nlmax) * a.inv_weight[i]);
  }
}

// One safeguarded Newton/Chebyshev solve of q(inv) = 1, one iteration per iterate() call, so that
// two solves can be interleaved (evaluate_pair) and give exactly what each gives alone.
// q(inv) is increasing in inv = V0/V. [lo, hi] brackets the root, first from the samples only;
// the a-priori bracket [s_lo, s_hi] of ln(V/V0) is brought in only when a step must be safeguarded.
template <int N>
struct NewtonLane {
  static constexpr bool kEstrin = N > 0 && N < 8;  // small fixed orders; else Horner
  int n, k;
  const double* ys;
  AprioriData apriori_data;
  double C[2 * kMaxOrder + 1];
  std::conditional_t<kEstrin, EstrinForms<kEstrin ? N : 1>, char> forms;
  double inv, lo = 0.0, hi = kInf, last_step = kInf, a_lo = 0.0, a_hi = kInf, expand = 4.0;
  bool apriori = false, done = false;
  int it = 0, bisections = 0;
  double result = 0.0;

  NewtonLane(const double* P, int n_runtime, const double* ys_, const AprioriData& a, double inv0,
             int k_)
      : n(n_runtime), k(k_), ys(ys_), apriori_data(a), forms(make_forms(P)), inv(inv0) {}

  auto make_forms(const double* P) {
    dilation_polynomial<N>(P, n, ys, C);  // O(n²) once, O(n) per iteration after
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
  // Out of line for the interleaved pair (two inlined copies spill registers), inlined alone.
  [[gnu::noinline]] void iterate_out_of_line() { iterate(); }
  [[gnu::always_inline]] inline void iterate() {
    if (++it > kMaxIterations) return finish(scale2(1.0 / inv, k), kMaxIterations);
    double q, g, h;
    if constexpr (kEstrin) {
      forms(inv, q, g, h);
    } else {
      polynomial_forms<N>(C, n, inv, q, g, h);
    }
    if (q == 1.0) return finish(scale2(1.0 / inv, k), it);
    // q > 1: inv too large. An overflowed q (±inf: Estrin's partial sums can overflow with
    // either sign) or NaN (0·inf) also means inv is far too large. (A finite q < 0 can only be
    // rounding where q ≈ 0, i.e. inv too small.)
    const bool above = q > 1.0 || !(q > -kInf);  // selects, not branches: the side is random
    hi = above ? inv : hi;
    lo = above ? lo : inv;
    // Newton on ln q(t), t = −ln inv: d ln q/dt = −g/q, so t ← t + ln(q)·q/g.
    // Newton step s = ln(q)·q/g, with Chebyshev's cubic correction s(1 − ½s·φ''/φ'), where
    // φ''/φ' = g/q − h/g for φ = ln q; one division for both.
    double step = kNaN;
    if (q > 0.0 && q < kInf && g > 0.0) {
      const double iqg = 1.0 / (q * g);
      step = log_q(q) * q * q * iqg;
      const double x = 0.5 * step * (g * g - h * q) * iqg;
      if (std::abs(x) < 0.25) step *= 1.0 - x;
    }
    if (std::abs(step) <= kStepTol) return finish(scale2(1.0 / (inv * exp_minus(step)), k), it);
    double next = inv * exp_minus(step);
    // Safeguard (as rtsafe): bisect when the step leaves the bracket or stops shrinking fast.
    // The bracket [lo, hi] holds only evaluated points, so it is right even when the a-priori
    // bounds from λ(P) are not (P with entries spanning 1e±150 has inexact eigenvalues): while a
    // side is missing, try the a-priori end once, then expand geometrically (doubly exponential).
    if (!(next > lo && next < hi) || (it > 3 && !(std::abs(step) < 0.5 * last_step))) {
      ++bisections;
      if (lo > 0.0 && hi < kInf) {
        next = std::sqrt(lo) * std::sqrt(hi);  // bisection of ln inv
        if (hi <= lo * (1.0 + 4 * std::numeric_limits<double>::epsilon()))
          return finish(scale2(1.0 / next, k), it);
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

}  // namespace

HomogeneousNorm::HomogeneousNorm(const Eigen::Ref<const Matrix>& P, NormOptions options)
    : n_(static_cast<int>(P.rows())), options_(options) {
  if (P.rows() != P.cols())
    throw std::invalid_argument("P must be square, got " + std::to_string(P.rows()) + "x" +
                                std::to_string(P.cols()));
  check_order(n_);
  if (!P.allFinite()) throw std::invalid_argument("P has a non-finite entry");
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    throw std::invalid_argument("P is not symmetric");
  P_ = 0.5 * (P + P.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix> eig(Matrix(P_), Eigen::EigenvaluesOnly);
  lambda_min_ = eig.eigenvalues().minCoeff();
  lambda_max_ = eig.eigenvalues().maxCoeff();
  // Definiteness by Cholesky as well: with entries of very different magnitudes the computed
  // eigenvalues can be off by far more than the smallest one, a factorization is not.
  if (!(lambda_min_ > 0.0) || Eigen::LLT<Matrix>(Matrix(P_)).info() != Eigen::Success)
    throw std::invalid_argument("P is not positive definite (smallest eigenvalue " +
                                std::to_string(lambda_min_) + ")");
  const Matrix G = dilation_generator(n_);
  const Matrix PG = P_ * G + G * P_;
  Eigen::SelfAdjointEigenSolver<Matrix> eg(PG, Eigen::EigenvaluesOnly);
  if (!(eg.eigenvalues().minCoeff() > 0.0) || Eigen::LLT<Matrix>(PG).info() != Eigen::Success)
    throw std::invalid_argument("P G_r + G_r P is not positive definite (smallest eigenvalue " +
                                std::to_string(eg.eigenvalues().minCoeff()) +
                                "): V would not be a norm");
  if (options_.method == NormMethod::kBisection &&
      (!(options_.bisection_tolerance >= 0.0) || options_.bisection_max_steps < 0))
    throw std::invalid_argument("bisection tolerance and step count must be non-negative");
  half_log_lmin_ = 0.5 * std::log(lambda_min_);
  half_log_nlmax_ = 0.5 * std::log(n_ * lambda_max_);
  half_log_diag_.resize(n_);
  inv_weight_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    half_log_diag_(i) = 0.5 * std::log(P_(i, i));
    inv_weight_(i) = 1.0 / weight(n_, i);
  }
}

double HomogeneousNorm::Q(double V, const Eigen::Ref<const Vector>& y) const {
  return dispatch_order(
      n_, [&]<int N>() { return quadratic_form<N>(P_.data(), n_, y.data(), 1.0 / V) - 1.0; });
}

void HomogeneousNorm::prepare(const Eigen::Ref<const Vector>& y, double guess, Start& st,
                              NormStats* stats) const {
  if (stats) *stats = NormStats{};
  st.answered = true;
  // The single-component estimate s = ln V ≈ max_i ln(|y_i| √P_ii)/r_i, with ln|y_i| from its
  // binary exponent e_i: e_i ln2 ≤ ln|y_i| < (e_i + 1) ln2 (no logarithm needed).
  double s_diag = -kInf;
  for (int i = 0; i < n_; ++i) {
    const double yi = y[i];
    if (yi == 0.0) continue;
    if (!std::isfinite(yi)) {  // NaN anywhere wins over ±inf
      st.answer = kInf;
      for (int j = 0; j < n_; ++j)
        if (std::isnan(y[j])) st.answer = kNaN;
      return;
    }
    const double e = binary_exponent(yi) * kLn2;
    s_diag = std::max(s_diag, (e + 0.5 * kLn2 + half_log_diag_[i]) * inv_weight_[i]);
  }
  if (s_diag == -kInf) {
    st.answer = 0.0;  // y = 0
    for (int i = 0; i < n_; ++i)
      if (std::isnan(y[i])) st.answer = kNaN;
    return;
  }
  // Work relative to V0 = 2^k, the single-component estimate: ys = D_r(V0⁻¹) y exactly (ldexp),
  // and solve for inv = V0/V, starting from inv = 1 or from the guess.
  const double kd = s_diag * (1.0 / kLn2);
  const int k = static_cast<int>(std::lrint(kd));  // nearest integer (|kd| < 1100), no branch
  st.k = k;
  for (int i = 0; i < n_; ++i) st.ys[i] = scale2(y[i], -weight(n_, i) * k);
  st.apriori = {half_log_lmin_, half_log_nlmax_, inv_weight_.data()};
  if (options_.method == NormMethod::kBisection) {
    double s_lo, s_hi;
    apriori_bracket(st.ys, n_, st.apriori, s_lo, s_hi);
    st.answer = bisection(st.ys, s_lo, s_hi, k, stats);
    return;
  }
  st.inv0 = 1.0;
  if (guess > 0.0 && std::isfinite(guess)) {
    st.inv0 = scale2(1.0 / guess, k);
    if (!(st.inv0 > 0.0 && st.inv0 < kInf)) st.inv0 = 1.0;
  }
  st.answered = false;
}

template <int N>
double HomogeneousNorm::newton(const Start& s, NormStats* stats) const {
  NewtonLane<N> lane(P_.data(), n_, s.ys, s.apriori, s.inv0, s.k);
  while (!lane.done) lane.iterate();
  if (stats) *stats = NormStats{lane.it, lane.bisections};
  return lane.result;
}

double HomogeneousNorm::evaluate(const Eigen::Ref<const Vector>& y, double guess,
                                 NormStats* stats) const {
  Start s;
  prepare(y, guess, s, stats);
  if (s.answered) return s.answer;
  return dispatch_order(n_, [&]<int N>() { return newton<N>(s, stats); });
}

void HomogeneousNorm::evaluate_pair(const HomogeneousNorm& a, const Eigen::Ref<const Vector>& ya,
                                    double guess_a, double& Va, const HomogeneousNorm& b,
                                    const Eigen::Ref<const Vector>& yb, double guess_b,
                                    double& Vb) {
  Start sa, sb;
  a.prepare(ya, guess_a, sa, nullptr);
  b.prepare(yb, guess_b, sb, nullptr);
  if (sa.answered || sb.answered || a.n_ != b.n_) {
    Va = sa.answered ? sa.answer : a.evaluate(ya, guess_a);
    Vb = sb.answered ? sb.answer : b.evaluate(yb, guess_b);
    return;
  }
  dispatch_order(a.n_, [&]<int N>() {
    NewtonLane<N> la(a.P_.data(), a.n_, sa.ys, sa.apriori, sa.inv0, sa.k);
    NewtonLane<N> lb(b.P_.data(), b.n_, sb.ys, sb.apriori, sb.inv0, sb.k);
    while (!la.done && !lb.done) {  // both chains in flight
      la.iterate_out_of_line();
      lb.iterate_out_of_line();
    }
    while (!la.done) la.iterate();
    while (!lb.done) lb.iterate();
    Va = la.result;
    Vb = lb.result;
    return 0;
  });
}

double HomogeneousNorm::bisection(const double* ys, double t_lo, double t_hi, int k,
                                  NormStats* stats) const {
  const int max_steps = options_.bisection_max_steps > 0 ? options_.bisection_max_steps : 2000;
  double t = 0.5 * (t_lo + t_hi);
  int steps = 0;
  while (steps < max_steps) {
    t = 0.5 * (t_lo + t_hi);
    ++steps;
    const double q = quadratic_form<0>(P_.data(), n_, ys, std::exp(-t));
    if (std::abs(q - 1.0) <= options_.bisection_tolerance) break;
    (q > 1.0 ? t_lo : t_hi) = t;
    if (t_hi - t_lo <= std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))) break;
  }
  if (stats) stats->iterations = steps;
  return scale2(std::exp(t), k);
}

void inverse_dilate(double V, const Eigen::Ref<const Vector>& y, StateVector& z) {
  const int n = static_cast<int>(y.size());
  z.resize(n);
  int e;
  const double m = std::frexp(V, &e);  // V = m·2^e, m ∈ [½, 1)
  const double minv = 1.0 / m;
  double p = minv;
  for (int i = n - 1; i >= 0; --i) {  // r = n − i: z_i = y_i m^{−r} 2^{−e r}
    z[i] = scale2(y[i] * p, -e * (n - i));
    p *= minv;
  }
}

}  // namespace dhosmc
