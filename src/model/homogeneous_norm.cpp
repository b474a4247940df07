#include "dhosmc/model/homogeneous_norm.hpp"

#include "../detail/binary128.hpp"
#include "dhosmc/error.hpp"
#include "norm_kernels.hpp"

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
using namespace norm_detail;

HomogeneousNorm::HomogeneousNorm(const Eigen::Ref<const Matrix>& P, NormOptions options)
    : n_(static_cast<int>(P.rows())), options_(options) {
  if (P.rows() != P.cols())
    raise_error(InputError("P must be square, got " + std::to_string(P.rows()) + "x" +
                           std::to_string(P.cols())));
  check_order(n_);
  if (!P.allFinite()) raise_error(InputError("P has a non-finite entry"));
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    raise_error(InputError("P is not symmetric"));
  P_ = 0.5 * (P + P.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix> eig(Matrix(P_), Eigen::EigenvaluesOnly);
  lambda_min_ = eig.eigenvalues().minCoeff();
  lambda_max_ = eig.eigenvalues().maxCoeff();
  // Definiteness by Cholesky as well: with entries of very different magnitudes the computed
  // eigenvalues can be off by far more than the smallest one, a factorization is not.
  if (!(lambda_min_ > 0.0) || Eigen::LLT<Matrix>(Matrix(P_)).info() != Eigen::Success)
    raise_error(InputError("P is not positive definite (smallest eigenvalue " +
                           std::to_string(lambda_min_) + ")"));
  const Matrix G = dilation_generator(n_);
  const Matrix PG = P_ * G + G * P_;
  Eigen::SelfAdjointEigenSolver<Matrix> eg(PG, Eigen::EigenvaluesOnly);
  if (!(eg.eigenvalues().minCoeff() > 0.0) || Eigen::LLT<Matrix>(PG).info() != Eigen::Success)
    raise_error(InputError("P G_r + G_r P is not positive definite (smallest eigenvalue " +
                           std::to_string(eg.eigenvalues().minCoeff()) +
                           "): V would not be a norm"));
  // q's rounding bound over its slope, (2n + 16)ε Σ|P_ij z_i z_j| / zᵀ(GP + PG)z, is at most
  // (2n + 16)ε c for every z, c = max over signs s of dₛᵀ(GP + PG)⁻¹dₛ, dₛ = s∘√diag(P)
  // (|P_ij| ≤ √(P_ii P_jj), so Σ|P_ij z_i z_j| ≤ (Σ√P_ii |z_i|)² = max_s (dₛᵀz)²): below
  // kRoundingRatio (1 % spare for the computed inverse) no root verified in double can be off by
  // 1e-12, and the per-root check (accept_root) is skipped.
  // (Sign patterns up to n = 12; above, the per-root check always runs.) Where that fails for
  // n ≤ 8, the sharper c = max over signs σ of λmax(|P|, Σ(GP + PG)Σ), Σ = diag(σ), may not.
  const Matrix Minv = Eigen::LLT<Matrix>(PG).solve(Matrix::Identity(n_, n_));
  double c = n_ <= 12 ? 0.0 : kInf;
  Vector d(n_);
  for (long s = 0; n_ <= 12 && s < (1l << (n_ - 1)); ++s) {
    for (int i = 0; i < n_; ++i)
      d[i] = (i > 0 && (s >> (i - 1)) & 1 ? -1.0 : 1.0) * std::sqrt(P_(i, i));
    c = std::max(c, d.dot(Minv * d));
  }
  const double ratio = 1.01 * (2 * n_ + 16) * std::numeric_limits<double>::epsilon();
  if (!(ratio * c <= kRoundingRatio) && n_ <= 8) {
    const Matrix absP = P_.cwiseAbs();
    double c2 = 0.0;
    for (long s = 0; s < (1l << (n_ - 1)); ++s) {
      for (int i = 0; i < n_; ++i) d[i] = i > 0 && (s >> (i - 1)) & 1 ? -1.0 : 1.0;
      const Matrix Ms = PG.cwiseProduct(d * d.transpose());
      Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> ge(absP, Ms, Eigen::EigenvaluesOnly);
      c2 = std::max(c2, ge.eigenvalues().maxCoeff());
    }
    c = std::min(c, c2);
  }
  check_rounding_ = !(ratio * c <= kRoundingRatio);
  if (options_.method == NormMethod::kBisection &&
      (!(options_.bisection_tolerance >= 0.0) || options_.bisection_max_steps < 0))
    raise_error(InputError("bisection tolerance and step count must be non-negative"));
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
  st.apriori = {half_log_lmin_, half_log_nlmax_, inv_weight_.data(), check_rounding_};
  if (options_.method == NormMethod::kBisection) {
    double s_lo, s_hi;
    apriori_bracket(st.ys, n_, st.apriori, s_lo, s_hi);
    st.answer = bisection(st.ys, s_lo, s_hi, k, stats);
    return;
  }
  st.inv0 = 1.0;
  if (guess > 0.0 && std::isfinite(guess)) {
    st.inv0 = scale2(1.0 / guess, k);
    // A guess 2^64 or more away from V0 starts cold: the root is within the a-priori bracket,
    // a few powers of two from V0 unless P is extremely ill-conditioned, and far from it the
    // polynomial form's coefficients can have lost terms to underflow.
    if (!(st.inv0 > 0x1p-64 && st.inv0 < 0x1p64)) st.inv0 = 1.0;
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
  const detail::NormJob jobs[2] = {{&a, ya.data(), guess_a, &Va}, {&b, yb.data(), guess_b, &Vb}};
  evaluate_batch(jobs, 2);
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

namespace norm_detail {
namespace {
// q, S_1 = dq/d ln x and Σ|P_ij z_i z_j| at x in R (long double or binary128), directly.
template <class R>
void forms_in(const double* P, int n, const double* ys, R x, R& q, R& s1, R& a) {
  R z[kMaxOrder], p = x;
  for (int i = n - 1; i >= 0; --i, p *= x) z[i] = R(ys[i]) * p;
  q = s1 = a = R(0);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const R t = R(i == j ? P[i + j * n] : 2.0 * P[i + j * n]) * z[i] * z[j];
      q += t;
      s1 += R(2 * n - i - j) * t;
      a += t < R(0) ? -t : t;
    }
}
// The root to within kVerifyWidth from x in precision R (epsilon eps): Newton steps in ln x, each
// checked by a sign change of q across x(1 ± kVerifyWidth) beyond q's rounding bound in R (so the
// check cannot pass on the wrong side). False if R does not get there.
template <class R>
bool refine_in(const double* P, int n, const double* ys, R eps, R& x) {
  const R bound = R((n + 2) * (n + 2)) * eps;  // a sum of n(n+1)/2 terms of ~2n + 3 roundings
  for (int it = 0; it < 6; ++it) {
    R q, s1, a;
    forms_in<R>(P, n, ys, x, q, s1, a);
    if (!(s1 > R(0))) return false;
    x *= R(1) + (R(1) - q) / s1;  // q(x e^δ) ≈ q + S_1 δ; δ ~ 1e-11, so δ²/2 is far below
    R lo_q, hi_q, lo_s, hi_s, lo_a, hi_a;
    forms_in<R>(P, n, ys, x * R(1.0 - kVerifyWidth), lo_q, lo_s, lo_a);
    forms_in<R>(P, n, ys, x * R(1.0 + kVerifyWidth), hi_q, hi_s, hi_a);
    if (lo_q + bound * lo_a < R(1) && hi_q - bound * hi_a > R(1)) return true;
  }
  return false;
}
}  // namespace

double accept_root(const double* P, int n, const double* ys, double x, int k, double g) {
  // In double: the root's error is at most kVerifyWidth (or the Newton bound) plus q's rounding
  // bound over S_1 (twice it for the rounding-bound acceptance): < 1e-12 while that ratio is
  // below kRoundingRatio. First with Σ|P_ij z_i z_j| ≤ n Σ P_ii z_i² and g, S_1 at the last
  // iterate (within e^{±0.05} of S_1 at x: half the ratio), O(n); then exactly, O(n²). Else
  // redo the verification in long double, then in binary128 (aarch64: long double is binary128).
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  if (rounding_within<0>(P, n, ys, x, g)) return scale2(1.0 / x, k);
  double z[kMaxOrder], p = x;
  for (int i = n - 1; i >= 0; --i, p *= x) z[i] = ys[i] * p;
  double a = 0.0, s1 = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double t = P[i + j * n] * z[i] * z[j];
      a += std::abs(t);
      s1 += (2 * n - i - j) * t;
    }
  if ((2 * n + 16) * kEps * a <= kRoundingRatio * s1) return scale2(1.0 / x, k);
  long double xl = x;
  if (refine_in<long double>(P, n, ys, std::numeric_limits<long double>::epsilon(), xl))
    return scale2(static_cast<double>(1.0L / xl), k);
  if constexpr (std::numeric_limits<long double>::digits < 113) {  // (x86: 64 bits)
    detail::Binary128 xq = x;
    if (refine_in<detail::Binary128>(P, n, ys, detail::kBinary128Epsilon, xq))
      return scale2(static_cast<double>(detail::Binary128(1) / xq), k);
  }
  return scale2(1.0 / x, k);  // (not seen) the double verification's root
}
}  // namespace norm_detail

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
