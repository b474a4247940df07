#include "dhosmc/control/consistent_discretization.hpp"

#include <cmath>
#include <limits>

#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// z = (I − τ A_K)⁻¹ w in O(n), A_K = shift + e_n K. Rows i < n read z_i − τ z_{i+1} = w_i, the
// last z_n − τ K·z = w_n. For τ ≤ 1 back-substitution z_i = a_i + τ^{n−i} z_n, for τ > 1 forward
// z_{i+1} = (z_i − w_i)/τ from z_1: each divides only by a sum of terms of one sign (K < 0), so
// neither cancels as τ = h/s grows near the origin. False if a value is not finite.
bool resolvent(int n, const double* K, double tau, const double* w, double* z) {
  if (tau <= 1.0) {
    double a = 0.0, c = 1.0, Ka = 0.0, Kc = K[n - 1];
    double as[kMaxOrder], cs[kMaxOrder];
    as[n - 1] = 0.0;
    cs[n - 1] = 1.0;
    for (int i = n - 2; i >= 0; --i) {
      a = w[i] + tau * a;
      c *= tau;
      as[i] = a;
      cs[i] = c;
      Ka += K[i] * a;
      Kc += K[i] * c;
    }
    const double zn = (w[n - 1] + tau * Ka) / (1.0 - tau * Kc);
    for (int i = 0; i < n; ++i) z[i] = as[i] + cs[i] * zn;
  } else {
    const double inv = 1.0 / tau;
    double al = 0.0, be = 1.0, Kal = 0.0, Kbe = 0.0;
    double als[kMaxOrder], bes[kMaxOrder];
    for (int i = 0; i < n; ++i) {  // z_i = α_i + β_i z_1
      als[i] = al;
      bes[i] = be;
      Kal += K[i] * al;
      Kbe += K[i] * be;
      if (i + 1 < n) {
        al = (al - w[i]) * inv;
        be *= inv;
      }
    }
    const double z1 = (w[n - 1] - als[n - 1] + tau * Kal) / (bes[n - 1] - tau * Kbe);
    for (int i = 0; i < n; ++i) z[i] = als[i] + bes[i] * z1;
  }
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(z[i])) return false;
  return true;
}

// z(s) of (C): D_r(s⁻¹) y exactly scaled, then the resolvent at τ = h/s.
bool z_of(const StateVector& K, double h, const double* y, double s, double* z) {
  const int n = static_cast<int>(K.size());
  StateVector w;
  inverse_dilate(s, Eigen::Map<const Vector>(y, n), w);
  const double tau = h / s;
  if (!std::isfinite(tau)) return false;
  return resolvent(n, K.data(), tau, w.data(), z);
}

double quadratic(const StateMatrix& P, const double* z) {
  const int n = static_cast<int>(P.rows());
  double q = 0.0;
  for (int i = 0; i < n; ++i) {
    double r = 0.0;
    for (int j = 0; j < n; ++j) r += P(i, j) * z[j];
    q += z[i] * r;
  }
  return q;
}

}  // namespace

double ConsistentLaw::residual(const double* y, double s) const {
  double z[kMaxOrder];
  if (!(s > 0.0) || !z_of(K_, h_, y, s, z)) return kInf;
  const double q = quadratic(P_, z);
  return std::isfinite(q) ? q - 1.0 : kInf;
}

double ConsistentLaw::feedback(const double* y, double lambda) const {
  if (lambda == 0.0) return 0.0;
  double z[kMaxOrder];
  if (!z_of(K_, h_, y, lambda, z)) return std::numeric_limits<double>::quiet_NaN();
  double u = 0.0;
  for (int i = 0; i < static_cast<int>(K_.size()); ++i) u += K_[i] * z[i];
  return u;
}

ConsistentSolve ConsistentLaw::solve(const double* y, double V_y) const {
  ConsistentSolve r;
  if (!(V_y > 0.0)) return r;  // y = 0: x̂ = 0
  // f(t) = ln ‖z(eᵗ)‖²_P, decreasing in t = ln s; the root is s. +inf: z overflowed (s too small).
  auto f = [&](double t) {
    ++r.evaluations;
    const double q = residual(y, std::exp(t));
    return q == kInf ? kInf : std::log1p(q);
  };
  const double ln2 = std::log(2.0);
  double hi = std::log(V_y), f_hi = f(hi);
  // s < V_y when I − τA_K contracts the P-norm; search upwards otherwise.
  for (int k = 0; k < 200 && f_hi > 0.0; ++k) {
    hi += ln2;
    f_hi = f(hi);
  }
  double lo = hi - ln2, f_lo = f(lo);
  for (int k = 0; k < 200 && f_lo <= 0.0; ++k) {
    hi = lo;
    f_hi = f_lo;
    lo -= ln2;
    f_lo = f(lo);
  }
  if (f_hi <= 0.0 && f_lo <= 0.0) {
    // No root above V_y 2⁻²⁰⁰: V(x̂) is below it, x̂ = 0 to that precision (y along b, the step
    // that reaches the origin, u → −y_n/h). The lowest s tried gives that limit of K z(s).
    r.V = std::exp(lo);
    r.residual = 0.0;
    return r;
  }
  const bool bracketed = f_hi <= 0.0 && f_lo > 0.0;
  double t = hi;
  if (bracketed && f_hi < 0.0) {
    // Illinois regula falsi in t, bisection while an end is +inf; stops at a one-ulp bracket.
    int side = 0;
    for (int it = 0; it < 200; ++it) {
      t = std::isfinite(f_lo) ? (lo * f_hi - hi * f_lo) / (f_hi - f_lo) : 0.5 * (lo + hi);
      if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
      if (!(t > lo && t < hi)) break;
      const double ft = f(t);
      if (ft == 0.0) break;
      if (ft > 0.0) {
        lo = t;
        f_lo = ft;
        if (side == -1) f_hi *= 0.5;
        side = -1;
      } else {
        hi = t;
        f_hi = ft;
        if (side == 1) f_lo *= 0.5;
        side = 1;
      }
      if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)))
        break;
    }
  }
  r.V = std::exp(t);
  // The check of what is returned, at the s returned: the equation itself.
  r.residual = std::abs(residual(y, r.V));
  r.ok = bracketed && r.residual <= kConsistentTolerance;
  if (!r.ok) r.V = V_y;
  return r;
}

namespace detail {

namespace k = fixed::kernel;

namespace {

// u of the law at λ: K z(λ), saturated; the kernel's semi-implicit law (with its overflow rule)
// where z overflows.
double law_u(const fixed::kernel_double::ilf_params& p, const ConsistentLaw& law, double lambda,
             const double* y, unsigned* status) {
  const double u = law.feedback(y, lambda);
  if (!std::isfinite(u)) return k::ilf_law(&p, lambda, y, status);
  return k::saturate(u, p.u_max, status);
}

double solved_norm(const ConsistentLaw& law, const double* y, double V, unsigned* status) {
  const ConsistentSolve r = law.solve(y, V);
  if (!r.ok) *status |= DHOSMC_STATUS_NORM_LIMIT;
  return r.V;
}

}  // namespace

unsigned consistent_hosmc_step(const fixed::kernel_double::ilf_params& p,
                               fixed::kernel_double::ilf_state& s, const ConsistentLaw& law,
                               double t, const double* y, double V, double* u, unsigned status) {
  if (!std::isfinite(V)) return k::overflowed_norm(&p, &s, u, nullptr, status);
  if (V > 0.0) s.last_V = V;
  double lambda = 0.0;
  if (V != 0.0) {
    lambda = solved_norm(law, y, V, &status);
    if (lambda < p.v_min) lambda = p.v_min;
    if (lambda > p.v_max) lambda = p.v_max;
  }
  *u = law_u(p, law, lambda, y, &status);
  return k::finish_step(&s, t, *u, V, lambda, nullptr, status);
}

unsigned consistent_delayed_step(const fixed::kernel_double::ilf_params& p,
                                 fixed::kernel_double::ilf_state& s, const ConsistentLaw& law,
                                 double t, const double* y, double V, int bins, double* u,
                                 fixed::kernel_double::step_info* info, unsigned status) {
  if (!std::isfinite(V)) return k::overflowed_norm(&p, &s, u, info, status);
  if (V > 0.0) s.last_V = V;
  const double M = k::window_add(&s.win, bins, V);
  if (!(M == s.last_M)) {
    s.last_M = M;
    s.last_floor = k::delayed_floor(M, p.chi, p.e1chi);
  }
  const double v = V != 0.0 ? solved_norm(law, y, V, &status) : 0.0;
  double psi = v > s.last_floor ? v : s.last_floor;
  if (p.psi_min > psi) psi = p.psi_min;
  *u = law_u(p, law, psi, y, &status);
  return k::finish_step(&s, t, *u, V, psi, info, status);
}

}  // namespace detail

}  // namespace dhosmc
