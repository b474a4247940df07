// The sampled-data certificate (sampled_certificate.hpp; the argument: docs/certificate.md,
// "Sampled data"). Every bound it relies on is computed in Boost.Interval with outward rounding;
// rounding-math keeps the compiler from folding or moving operations across the mode switches.
// (GCC only: clang has no such pragma; there the SSE policy's asm barriers pin each operation.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("rounding-math")
#endif

#include "dhosmc/design/sampled_certificate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "interval.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::interval;  // I, pw, mag
using IMatrix = std::vector<std::vector<I>>;

IMatrix to_interval(const Matrix& M) {
  IMatrix r(M.rows(), std::vector<I>(M.cols()));
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j) r[i][j] = I(M(i, j));
  return r;
}

// Cholesky in interval arithmetic: true only if every pivot is certainly > 0, so that every
// symmetric matrix in the enclosure is positive definite.
bool certainly_positive_definite(IMatrix a) {
  const std::size_t n = a.size();
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t j = 0; j < k; ++j) a[k][k] -= boost::numeric::square(a[k][j]);
    if (!(a[k][k].lower() > 0)) return false;
    a[k][k] = boost::numeric::sqrt(a[k][k]);
    for (std::size_t i = k + 1; i < n; ++i) {
      for (std::size_t j = 0; j < k; ++j) a[i][k] -= a[i][j] * a[k][j];
      a[i][k] /= a[k][k];
    }
  }
  return true;
}

// A certified μ ≤ λmin(M, P) (the generalized eigenvalue: M − μP ≻ 0), from the double eigenvalue
// lowered until the interval Cholesky accepts it; −inf if none (M not ≻ 0 relative to P).
double certified_lambda_min(const IMatrix& M, const IMatrix& P, double guess) {
  const std::size_t n = M.size();
  double mu = guess > 0 ? guess * (1 - 1e-9) : 0.0;
  for (int attempt = 0; attempt < 60; ++attempt) {
    IMatrix a = M;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) a[i][j] -= I(mu) * P[i][j];
    if (certainly_positive_definite(a)) return mu;
    if (mu <= 0) return -std::numeric_limits<double>::infinity();
    mu = attempt < 40 ? mu * (1 - std::ldexp(1.0, attempt - 40)) : mu * 0.5;
  }
  return -std::numeric_limits<double>::infinity();
}

double generalized_lambda_min(const Matrix& M, const Matrix& P) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> ge(M, P, Eigen::EigenvaluesOnly);
  return ge.info() == Eigen::Success ? ge.eigenvalues().minCoeff() : 0.0;
}

// D(s⁻¹) P D(s⁻¹) in intervals, (D(λ))_ii = λ^{n−i} (0-based).
IMatrix scaled(const Matrix& P, double s) {
  const int n = static_cast<int>(P.rows());
  const I inv = I(1.0) / I(s);
  IMatrix r = to_interval(P);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) r[i][j] *= pw(inv, n - i) * pw(inv, n - j);
  return r;
}

// ‖ω‖_s over the box |ω_i| ≤ omega_i: the largest vertex value (a convex function), upward.
double box_norm_upper(const IMatrix& Ps, const Vector& omega) {
  const int n = static_cast<int>(omega.size());
  double best = 0;
  for (int m = 0; m < (1 << n); ++m) {
    I q(0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        q += Ps[i][j] * I(((m >> i) & 1) ? omega[i] : -omega[i]) *
             I(((m >> j) & 1) ? omega[j] : -omega[j]);
    best = std::max(best, boost::numeric::sqrt(I(0.0, std::max(0.0, q.upper()))).upper());
  }
  return best;
}

// A certified v_lo ∈ (0, 1) with V(z + ω) ≥ v_lo for every zᵀPz = 1 and |ω_i| ≤ omega_i, or 0.
// V(y) ≥ s ⟺ ‖y‖_s ≥ 1 (‖y‖_s² = yᵀD(s⁻¹)PD(s⁻¹)y decreases in s), and
// ‖z + ω‖_s ≥ √λmin(P_s, P) − max_box ‖ω‖_s: the largest s of a geometric scan where that is ≥ 1.
double norm_lower(const Matrix& P, const Vector& omega) {
  const int n = static_cast<int>(P.rows());
  const IMatrix Pi = to_interval(P);
  for (int j = 1; j <= 400; ++j) {
    const double s = std::pow(0.97, j);
    Matrix Ps(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) Ps(a, b) = P(a, b) * std::pow(s, -(2 * n - a - b));
    const double guess = generalized_lambda_min(Ps, P);
    if (!(guess > 1)) continue;
    const IMatrix PsI = scaled(P, s);
    const double bnorm = box_norm_upper(PsI, omega);
    if (std::sqrt(guess) - bnorm < 1) continue;  // double screen, then the certified check
    const double mu = certified_lambda_min(PsI, Pi, guess);
    if (!(mu > 0)) continue;
    if ((boost::numeric::sqrt(I(mu)) - I(bnorm)).lower() >= 1) return s;
  }
  return 0.0;
}

}  // namespace

SampledConstants sampled_constants(const Vector& K, const Matrix& P) {
  const int n = static_cast<int>(P.rows());
  if (n < 1 || P.cols() != n) throw InputError("P must be square");
  if (K.size() != n)
    throw InputError("K has " + std::to_string(K.size()) + " entries, P is " + std::to_string(n) +
                     "x" + std::to_string(n));
  SampledConstants k;
  k.n = n;
  const IMatrix Pi = to_interval(P);
  // P⁻¹ = X (I − R)⁻¹ with R = I − P X: |P⁻¹ − X| ≤ ‖X‖∞ β/(1 − β) entrywise, β = ‖R‖∞.
  const Matrix X = P.inverse();
  I beta(0.0), xnorm(0.0);
  for (int i = 0; i < n; ++i) {
    I row(0.0), xrow(0.0);
    for (int j = 0; j < n; ++j) {
      I r(i == j ? 1.0 : 0.0);
      for (int l = 0; l < n; ++l) r -= Pi[i][l] * I(X(l, j));
      row += I(mag(r));
      xrow += I(std::abs(X(i, j)));
    }
    beta = I(std::max(beta.upper(), row.upper()));
    xnorm = I(std::max(xnorm.upper(), xrow.upper()));
  }
  if (!(beta.upper() < 0.5) || !X.allFinite() || !certainly_positive_definite(Pi))
    throw InputError("P must be positive definite (and well conditioned)");
  const I E = xnorm * beta / (I(1.0) - beta);
  k.c.resize(n);
  for (int i = 0; i < n; ++i) k.c[i] = boost::numeric::sqrt(I(X(i, i)) + E).upper();
  // κ² = vᵀP⁻¹v ≤ vᵀXv + ‖v‖₁‖v‖∞ E, v = H Kᵀ.
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = (n - i) * K[i];  // exact: small integers times K_i
  I q(0.0), v1(0.0);
  double vinf = 0;
  for (int i = 0; i < n; ++i) {
    v1 += I(std::abs(v[i]));
    vinf = std::max(vinf, std::abs(v[i]));
    for (int j = 0; j < n; ++j) q += I(v[i]) * I(X(i, j)) * I(v[j]);
  }
  const I kappa2 = q + v1 * I(vinf) * E;
  k.kappa = boost::numeric::sqrt(I(0.0, std::max(0.0, kappa2.upper()))).upper();
  // λ = min ζᵀ(HP + PH)ζ on ζᵀPζ = 1, certified from below.
  Matrix HP = P;
  IMatrix HPI = Pi;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      HP(i, j) = (2 * n - i - j) * P(i, j);
      HPI[i][j] = I(2.0 * n - i - j) * Pi[i][j];
    }
  k.lambda = certified_lambda_min(HPI, Pi, generalized_lambda_min(HP, P));
  if (!(k.lambda > 0)) throw InputError("P: HP + PH must be positive definite");
  k.G.resize(n);
  I U(0.0);
  for (int i = 0; i < n; ++i) {
    k.G[i] =
        (I(std::abs(K[i])) + I(2.0) * I(k.kappa) * boost::numeric::sqrt(Pi[i][i]) / I(k.lambda))
            .upper();
    U += I(std::abs(K[i])) * I(k.c[i]);
  }
  k.U = U.upper();
  return k;
}

SampledDeviation sampled_deviation(const Matrix& P, const SampledConstants& k, const Vector& w_sup,
                                   const Vector& delta_sup, double d_sup, double h, double r) {
  const int n = k.n;
  SampledDeviation s;
  s.F.resize(n);
  s.delta_extra = Vector::Zero(n);
  const I R(r), H(h);
  std::vector<I> F(n);
  F[n - 1] = I(k.U) + I(d_sup) + I(delta_sup[n - 1]);
  for (int j = n - 2; j >= 0; --j)
    F[j] = pw(R, n - j - 1) * I(k.c[j + 1]) + H * F[j + 1] + I(delta_sup[j]);
  Vector omega(n);
  for (int j = 0; j < n; ++j) {
    s.F[j] = F[j].upper();
    if (j < n - 1) s.delta_extra[j] = (H * F[j + 1]).upper();
    omega[j] = ((I(w_sup[j]) + H * F[j]) / pw(R, n - j)).upper();
  }
  s.v_lo = norm_lower(P, omega);
  if (!(s.v_lo > 0)) return s;
  const I slo = R * I(s.v_lo);
  I e(0.0);
  for (int j = 0; j < n; ++j) e += I(k.G[j]) * H * F[j] / pw(slo, n - j);
  s.d_extra = e.upper();
  s.finite = std::isfinite(s.d_extra);
  return s;
}

SampledCertificate sampled_certificate(const Vector& K, const Matrix& P,
                                       const NumericCertificateOptions& options, double h,
                                       double rel_tol) {
  const auto start = std::chrono::steady_clock::now();
  checked_number(h, "step", NumberRange::positive());
  checked_number(rel_tol, "rel_tol", NumberRange::positive());
  const bool delayed = options.controller == NumericController::kDelayedHosmc;
  if (delayed) {
    // The simulator's window rule (fixed/kernel.h, ilf_params_init): η/h + 1 samples, η a
    // multiple of h; the Razumikhin bound then holds with the window η + h.
    checked_number(options.eta, "eta", NumberRange::positive());
    const double ratio = options.eta / h, rounded = std::round(ratio);
    if (!(rounded >= 1.0) || !(std::abs(ratio - rounded) <= 1e-9 * ratio))
      throw InputError("step h = " + shortest_number(h) +
                       " must divide eta = " + shortest_number(options.eta) +
                       " (the delayed law's window is eta/h + 1 samples)");
  }
  const SampledConstants k = sampled_constants(K, P);
  SampledCertificate c;
  c.h = h;
  c.controller = options.controller;
  if (delayed) c.window = options.eta + h;
  const NumericCertificate base = numeric_certificate(K, P, options);  // validates the options
  if (!base.certified) {
    c.reason = "the continuous loop is not certified: " + base.reason;
    return c;
  }
  c.r_continuous = base.r_star;
  // p(r): the continuous certificate with the sampling perturbation of level r proves every
  // level ≥ r decreasing (its r* ≤ r).
  auto attempt = [&](double r, NumericCertificate* out, SampledDeviation* dev) {
    const SampledDeviation d =
        sampled_deviation(P, k, options.w_sup, options.delta_sup, options.d_sup, h, r);
    ++c.outer_runs;
    if (!d.finite) return false;
    NumericCertificateOptions o = options;
    o.r_max = r;  // one branch and bound, at r itself, decides: r* ≤ r or not certified
    o.level_only = true;
    o.d_sup = (I(options.d_sup) + I(d.d_extra)).upper();
    for (int i = 0; i < k.n; ++i)
      o.delta_sup[i] = (I(options.delta_sup[i]) + I(d.delta_extra[i])).upper();
    const NumericCertificate nc = numeric_certificate(K, P, o);
    if (!nc.certified) return false;
    *out = nc;
    *dev = d;
    return true;
  };
  double lo = base.r_star, hi = lo;
  NumericCertificate best;
  SampledDeviation best_dev;
  bool found = attempt(hi, &best, &best_dev);
  while (!found) {
    lo = hi;
    hi *= 4;
    if (hi > options.r_max) break;
    found = attempt(hi, &best, &best_dev);
  }
  if (!found) {
    c.reason =
        "not ISS-certified at that size: no level r <= r_max = " + shortest_number(options.r_max) +
        " with the sampling perturbation of step h = " + shortest_number(h);
    return c;
  }
  while (hi > lo * (1 + rel_tol)) {
    const double mid = std::sqrt(lo * hi);
    NumericCertificate nc;
    SampledDeviation d;
    if (attempt(mid, &nc, &d)) {
      hi = mid, best = nc, best_dev = d;
    } else {
      lo = mid;
    }
  }
  c.certified = true;
  c.r_star = hi;
  c.boxes = best.boxes;
  c.N_upper = best.N_upper;
  c.deviation = best_dev;
  if (delayed) {
    c.q = best.q;
    c.floor_bound = best.floor_bound;
    c.u_bar = best.u_bar;
  }
  c.x_max.resize(k.n);
  I sum(0.0);
  for (int i = 0; i < k.n; ++i) {
    const I x = pw(I(hi), k.n - i) * I(k.c[i]);
    c.x_max[i] = x.upper();
    sum += boost::numeric::square(x);
  }
  c.x_norm_max = boost::numeric::sqrt(sum).upper();
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

std::string sampled_certificate_summary(const SampledCertificate& c) {
  std::ostringstream s;
  s.precision(6);
  s << "sampled-data certificate (explicit Euler, u held"
    << (c.controller == NumericController::kDelayedHosmc ? ", delayed HOSMC" : "")
    << "), h = " << c.h << "\n";
  if (!c.certified) {
    s << "  not certified: " << c.reason << "\n";
    return s.str();
  }
  s << "  limsup V(x_k) <= r*_h = " << c.r_star << " (continuous loop: r* = " << c.r_continuous
    << ")\n  max |x| on {V <= r*_h} <= " << c.x_norm_max << "\n  sampling perturbation at r*_h: "
    << "d_h = " << c.deviation.d_extra << ", delta_h = (";
  for (int i = 0; i < c.deviation.delta_extra.size(); ++i)
    s << (i ? ", " : "") << c.deviation.delta_extra[i];
  s << "), V(y)/r >= " << c.deviation.v_lo << "\n";
  if (c.controller == NumericController::kDelayedHosmc)
    s << "  Razumikhin: q = " << c.q << " over the window eta + h = " << c.window
      << ", floor/r <= " << c.floor_bound << "\n";
  s << "  " << c.outer_runs << " continuous certificates in " << c.seconds << " s\n";
  return s.str();
}

}  // namespace dhosmc
