#include "dhosmc/model/homogeneous_norm.hpp"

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
  const NormJob jobs[2] = {{&a, ya.data(), guess_a, &Va}, {&b, yb.data(), guess_b, &Vb}};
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
