#include "dhosmc/model/homogeneous_norm.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dhosmc {
namespace {

constexpr double kLn2 = 0.69314718055994530942;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// Newton stops once a step is below this (the error after it is ~C·step², far below 1e-15).
constexpr double kNewtonStepTol = 1e-9;
constexpr int kMaxIterations = 200;  // never reached: the bracket alone converges in < 70 steps

// ln(q) and e^{-d}: short series near the fixed point, libm elsewhere (the warm path is cheap).
inline double log_near_one(double q) {
  const double e = q - 1.0;
  if (std::abs(e) < 1e-3) return e * (1.0 - e * (0.5 - e * (1.0 / 3.0 - e * 0.25)));
  return std::log(q);
}
inline double exp_minus(double d) {
  if (std::abs(d) < 1e-3) return 1.0 - d * (1.0 - d * (0.5 - d * (1.0 / 6.0 - d * (1.0 / 24.0))));
  return std::exp(-d);
}

// q = zᵀPz and g = 2 Σ r_i z_i (Pz)_i for z_i = ys_i·inv^{r_i} (so dq/dt = −g for inv = e^{−t}).
inline void quadratic_forms(const StateMatrix& P, int n, const double* ys, double inv, double& q,
                            double& g) {
  double z[kMaxOrder];
  double p = inv;  // inv^{r} for r = 1 (last component) upward
  for (int i = n - 1; i >= 0; --i) {
    z[i] = ys[i] * p;
    p *= inv;
  }
  q = 0.0;
  g = 0.0;
  for (int i = 0; i < n; ++i) {
    double pz = 0.0;
    for (int j = 0; j < n; ++j) pz += P(i, j) * z[j];
    q += z[i] * pz;
    g += static_cast<double>(n - i) * z[i] * pz;
  }
  g *= 2.0;
}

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
  if (!(lambda_min_ > 0.0))
    throw std::invalid_argument("P is not positive definite (smallest eigenvalue " +
                                std::to_string(lambda_min_) + ")");
  const Matrix G = dilation_generator(n_);
  Eigen::SelfAdjointEigenSolver<Matrix> eg(Matrix(P_ * G + G * P_), Eigen::EigenvaluesOnly);
  if (!(eg.eigenvalues().minCoeff() > 0.0))
    throw std::invalid_argument(
        "P G_r + G_r P is not positive definite (smallest eigenvalue " +
        std::to_string(eg.eigenvalues().minCoeff()) + "): V would not be a norm");
  if (options_.method == NormMethod::kBisection &&
      (!(options_.bisection_tolerance >= 0.0) || options_.bisection_max_steps < 0))
    throw std::invalid_argument("bisection tolerance and step count must be non-negative");
  half_log_lmin_ = 0.5 * std::log(lambda_min_);
  half_log_nlmax_ = 0.5 * std::log(n_ * lambda_max_);
  half_log_diag_.resize(n_);
  for (int i = 0; i < n_; ++i) half_log_diag_(i) = 0.5 * std::log(P_(i, i));
}

double HomogeneousNorm::Q(double V, const Eigen::Ref<const Vector>& y) const {
  double q, g;
  quadratic_forms(P_, n_, y.data(), 1.0 / V, q, g);
  return q - 1.0;
}

double HomogeneousNorm::evaluate(const Eigen::Ref<const Vector>& y, double guess,
                                 NormStats* stats) const {
  if (stats) *stats = NormStats{};
  // Bracket s = ln V from the eigenvalues of P: with z = D_r(V⁻¹)y, λmin|z|² ≤ 1 ≤ n λmax max z_i²,
  // so s ∈ [max_i (ln|y_i| + ½ln λmin)/r_i, max_i (ln|y_i| + ½ln(n λmax))/r_i]. ln|y_i| is bounded
  // by its binary exponent e_i: e_i ln2 ≤ ln|y_i| < (e_i + 1) ln2 (no logarithm needed).
  double s_lo = -kInf, s_hi = -kInf, s_diag = -kInf;
  for (int i = 0; i < n_; ++i) {
    const double yi = y[i];
    if (yi == 0.0) continue;
    if (std::isnan(yi)) return kNaN;
    if (std::isinf(yi)) return kInf;
    const double r = weight(n_, i);
    const double e = std::ilogb(yi);
    s_lo = std::max(s_lo, (e * kLn2 + half_log_lmin_) / r);
    s_hi = std::max(s_hi, ((e + 1.0) * kLn2 + half_log_nlmax_) / r);
    s_diag = std::max(s_diag, ((e + 0.5) * kLn2 + half_log_diag_[i]) / r);
  }
  if (s_lo == -kInf) {
    for (int i = 0; i < n_; ++i)
      if (std::isnan(y[i])) return kNaN;
    return 0.0;  // y = 0
  }
  // Work relative to V0 = 2^k (exact scaling of y), on t = s − k ln2.
  const int k = static_cast<int>(std::lround(s_diag / kLn2));
  double ys[kMaxOrder];
  for (int i = 0; i < n_; ++i) ys[i] = std::ldexp(y[i], -weight(n_, i) * k);
  const double t_lo = s_lo - k * kLn2, t_hi = s_hi - k * kLn2;
  if (options_.method == NormMethod::kBisection) return bisection(ys, t_lo, t_hi, k, stats);
  double t0 = s_diag - k * kLn2;
  if (guess > 0.0 && std::isfinite(guess)) t0 = std::log(guess) - k * kLn2;
  t0 = std::clamp(t0, t_lo, t_hi);
  return newton(ys, t_lo, t_hi, t0, k, stats);
}

double HomogeneousNorm::newton(const double* ys, double t_lo, double t_hi, double t, int k,
                               NormStats* stats) const {
  double inv = std::exp(-t);  // e^{−t} = V0 / V
  for (int it = 1; it <= kMaxIterations; ++it) {
    double q, g;
    quadratic_forms(P_, n_, ys, inv, q, g);
    double phi;  // ln q: positive while V is too small
    if (!(q <= std::numeric_limits<double>::max())) {
      phi = kInf;
    } else if (q == 0.0) {
      phi = -kInf;
    } else {
      phi = log_near_one(q);
    }
    if (phi == 0.0) {
      if (stats) stats->iterations = it;
      return std::ldexp(1.0 / inv, k);
    }
    (phi > 0.0 ? t_lo : t_hi) = t;
    // Newton on ln q(t): d ln q/dt = −g/q.
    const double step = std::isfinite(phi) && g > 0.0 ? phi * q / g : kNaN;
    const double t_new = t + step;
    if (t_new > t_lo && t_new < t_hi) {
      inv *= exp_minus(step);
      t = t_new;
      if (std::abs(step) <= kNewtonStepTol) {
        if (stats) stats->iterations = it;
        return std::ldexp(1.0 / inv, k);
      }
    } else {  // safeguard: bisect the bracket
      t = 0.5 * (t_lo + t_hi);
      inv = std::exp(-t);
      if (stats) ++stats->bisections;
      if (t_hi - t_lo <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))) {
        if (stats) stats->iterations = it;
        return std::ldexp(1.0 / inv, k);
      }
    }
  }
  if (stats) stats->iterations = kMaxIterations;
  return std::ldexp(1.0 / inv, k);
}

double HomogeneousNorm::bisection(const double* ys, double t_lo, double t_hi, int k,
                                  NormStats* stats) const {
  const int max_steps = options_.bisection_max_steps > 0 ? options_.bisection_max_steps : 2000;
  double t = 0.5 * (t_lo + t_hi);
  int steps = 0;
  while (steps < max_steps) {
    t = 0.5 * (t_lo + t_hi);
    ++steps;
    double q, g;
    quadratic_forms(P_, n_, ys, std::exp(-t), q, g);
    if (std::abs(q - 1.0) <= options_.bisection_tolerance) break;
    (q > 1.0 ? t_lo : t_hi) = t;
    if (t_hi - t_lo <= std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))) break;
  }
  if (stats) stats->iterations = steps;
  return std::ldexp(std::exp(t), k);
}

void inverse_dilate(double V, const Eigen::Ref<const Vector>& y, StateVector& z) {
  const int n = static_cast<int>(y.size());
  z.resize(n);
  int e;
  const double m = std::frexp(V, &e);  // V = m·2^e, m ∈ [½, 1)
  const double minv = 1.0 / m;
  double p = minv;
  for (int i = n - 1; i >= 0; --i) {  // r = n − i: z_i = y_i m^{−r} 2^{−e r}
    z[i] = std::ldexp(y[i] * p, -e * (n - i));
    p *= minv;
  }
}

}  // namespace dhosmc
