// The numeric ISS certificate (numeric_certificate.hpp; the argument: docs/certificate.md).
// Rounding: every bound that the certificate relies on is computed in Boost.Interval with
// outward rounding (rounded_arith_std switches the FPU mode per operation); -frounding-math keeps
// the compiler from folding or moving operations across those switches.
// (GCC only: clang has no such pragma; there the SSE policy's asm barriers pin each operation.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("rounding-math")
#endif

#include "dhosmc/design/numeric_certificate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <random>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "interval.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::interval;  // I, up, down, pw, mag, is_empty

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxCertOrder = 5;
constexpr int kMaxDim = 2 * kMaxCertOrder + 2;

// xᵀPx over an interval vector, the diagonal by square() (no dependency there).
template <class V>
I quad(const Matrix& P, const V& x, int n) {
  I s(0.0);
  for (int i = 0; i < n; ++i) {
    s += P(i, i) * boost::numeric::square(x[i]);
    for (int j = i + 1; j < n; ++j) s += 2.0 * P(i, j) * (x[i] * x[j]);
  }
  return s;
}

using IMat = std::array<std::array<I, kMaxCertOrder>, kMaxCertOrder>;

// The same with an interval matrix.
template <class V>
I quad(const IMat& P, const V& x, int n) {
  I s(0.0);
  for (int i = 0; i < n; ++i) {
    s += P[i][i] * boost::numeric::square(x[i]);
    for (int j = i + 1; j < n; ++j) s += 2.0 * P[i][j] * (x[i] * x[j]);
  }
  return s;
}

// X̃ ≈ P⁻¹ with a rigorous bound κ: |gᵀP⁻¹g − gᵀX̃g| ≤ κ|g|² for every g. With E = I − PX̃,
// P⁻¹ = X̃(I − E)⁻¹, so P⁻¹ − X̃ = X̃E(I − E)⁻¹ and ‖·‖₂ ≤ ‖X̃‖_F θ/(1 − θ), θ = ‖E‖_F < 1.
struct Inverse {
  Matrix X;
  double kappa = 0;
};

Inverse rigorous_inverse(const Matrix& P) {
  const int n = static_cast<int>(P.rows());
  Inverse r;
  r.X = P.llt().solve(Matrix::Identity(n, n));
  r.X = (0.5 * (r.X + r.X.transpose())).eval();
  I theta2(0.0), x2(0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      I e(i == j ? 1.0 : 0.0);
      for (int k = 0; k < n; ++k) e -= I(P(i, k)) * r.X(k, j);
      theta2 += boost::numeric::square(I(mag(e)));
      x2 += boost::numeric::square(I(r.X(i, j)));
    }
  const I theta = boost::numeric::sqrt(I(up(theta2)));
  if (!(up(theta) < 0.5))
    raise_error(
        NumericalError("the numeric certificate: P is too ill-conditioned to invert "
                       "with a rigorous error bound"));
  const I kappa = boost::numeric::sqrt(I(up(x2))) * I(up(theta)) / (1.0 - I(up(theta)));
  r.kappa = up(kappa);
  return r;
}

// A ⪰ 0 for every matrix in the interval matrix (lo, hi): interval Cholesky with every pivot's
// lower end > 0 (so A ≻ 0).
bool interval_positive_definite(const std::array<std::array<I, kMaxCertOrder>, kMaxCertOrder>& A,
                                int n) {
  std::array<std::array<I, kMaxCertOrder>, kMaxCertOrder> L;
  for (int j = 0; j < n; ++j) {
    I d = A[j][j];
    for (int k = 0; k < j; ++k) d -= boost::numeric::square(L[j][k]);
    if (!(d.lower() > 0.0)) return false;
    L[j][j] = boost::numeric::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      I e = A[i][j];
      for (int k = 0; k < j; ++k) e -= L[i][k] * L[j][k];
      L[i][j] = e / L[j][j];
    }
  }
  return true;
}

// {V ≤ 1} + box(ω) ⊂ {V ≤ s} (outer, s > 1): with ‖y‖_s = √(yᵀP_s y), P_s = D(s⁻¹)PD(s⁻¹)
// (V(y) ≤ s ⟺ ‖y‖_s ≤ 1), the triangle inequality gives ‖z + ω‖_s ≤ a + b with
// a² = max{zᵀP_s z : zᵀPz = 1} (< 1 for s > 1: the sets are nested) and b = max over the box's
// vertices of ‖ω‖_s (a convex function's maximum over a box); a² ≤ μ is certified by
// μP − P_s ≻ 0 (interval Cholesky). Inner (s < 1): V(z + ω) ≥ s for zᵀPz = 1 when
// ‖z + ω‖_s ≥ a − b ≥ 1, a² = min{zᵀP_s z : zᵀPz = 1} ≥ μ certified by P_s − μP ≻ 0.
//
// The base set may be another ellipsoid {zᵀBz ≤ 1} (B = P_a, the analysis norm's unit ball): the
// same argument with a² the generalized eigenvalues of (P_s, B).
bool sum_fits(const Matrix& P, const Matrix& B, const Vector& omega, double s, bool outer) {
  const int n = static_cast<int>(omega.size());
  std::array<I, kMaxCertOrder> sk;
  for (int i = 0; i < n; ++i) sk[i] = pw(I(s), n - i);
  IMat Ps, M;
  Matrix Psd(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Ps[i][j] = I(P(i, j)) / (sk[i] * sk[j]);
      Psd(i, j) = P(i, j) / (std::pow(s, n - i) * std::pow(s, n - j));
    }
  const Vector ev = Eigen::GeneralizedSelfAdjointEigenSolver<Matrix>(Psd, B, Eigen::EigenvaluesOnly)
                        .eigenvalues();
  double mu = outer ? ev.maxCoeff() * (1.0 + 1e-7) : ev.minCoeff() * (1.0 - 1e-7);
  bool ok = false;
  for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        M[i][j] = outer ? mu * I(B(i, j)) - Ps[i][j] : Ps[i][j] - mu * I(B(i, j));
    ok = interval_positive_definite(M, n);
    mu *= outer ? 1.0 + 1e-6 * std::pow(10.0, attempt) : 1.0 - 1e-6 * std::pow(10.0, attempt);
  }
  if (!ok || !(mu > 0.0)) return false;
  I bmax(0.0);
  for (int c = 0; c < (1 << n); ++c) {
    std::array<I, kMaxCertOrder> w;
    for (int i = 0; i < n; ++i) w[i] = I((c >> i) & 1 ? omega[i] : -omega[i]);
    bmax = I(std::max(bmax.upper(), quad(Ps, w, n).upper()));
  }
  if (outer) return up(boost::numeric::sqrt(I(mu)) + boost::numeric::sqrt(bmax)) <= 1.0;
  return down(boost::numeric::sqrt(I(mu)) - boost::numeric::sqrt(bmax)) >= 1.0;
}

// The largest s < 1 found with V(z + ω) ≥ s on {V(z) = 1} (0 when none), and the smallest
// s > 1 with {V ≤ 1} + box(ω) ⊂ {V ≤ s} (+inf when none): bisection on e = |s − 1| in log scale
// (to 0.1 % of e, which is what the branch and bound needs of ρ = v/f near 1).
double sum_norm_bound(const Matrix& P, const Vector& omega, bool outer) {
  if (omega.maxCoeff() <= 0.0) return 1.0;
  const double sign = outer ? 1.0 : -1.0;
  auto fits = [&](double e) { return sum_fits(P, P, omega, 1.0 + sign * e, outer); };
  double e_hi = 1e-14;
  while (!fits(e_hi)) {
    e_hi *= 4.0;
    if (outer ? e_hi > 1e30 : e_hi >= 1.0) return outer ? kInf : 0.0;
  }
  double e_lo = e_hi / 4.0;
  if (e_hi == 1e-14) return 1.0 + sign * e_hi;
  for (int it = 0; it < 40 && e_hi / e_lo > 1.001; ++it) {
    const double mid = std::sqrt(e_lo * e_hi);
    (fits(mid) ? e_hi : e_lo) = mid;
  }
  return 1.0 + sign * e_hi;
}

double sum_norm_inf(const Matrix& P, const Vector& omega) {
  return sum_norm_bound(P, omega, false);
}

// The same with the base ellipsoid {zᵀBz ≤ 1}, B ≠ P: the answer is not near 1, so a bisection
// in log s from a bracket (to 10⁻⁴ relative): outer, the smallest s found with
// {zᵀBz ≤ 1} + box ⊂ {V ≤ s} (+inf when none); inner, the largest s found with V(z + ω) ≥ s on
// zᵀBz = 1 (0 when none). fits(s) is monotone: increasing in s (outer), decreasing (inner).
double sum_norm_bound_base(const Matrix& P, const Matrix& B, const Vector& omega, bool outer) {
  auto fits = [&](double s) { return sum_fits(P, B, omega, s, outer); };
  double a = 1.0;  // outer: a fits, a/2 (or lo) does not; inner: a fits, 2a does not
  if (outer) {
    while (!fits(a)) {
      a *= 2.0;
      if (a > 1e30) return kInf;
    }
    double lo = a / 2.0;
    while (fits(lo) && lo > 1e-30) a = lo, lo /= 2.0;
    for (int it = 0; it < 60 && a / lo > 1.0 + 1e-4; ++it) {
      const double m = std::sqrt(lo * a);
      (fits(m) ? a : lo) = m;
    }
    return a;
  }
  while (!fits(a)) {
    a /= 2.0;
    if (a < 1e-30) return 0.0;
  }
  double hi = 2.0 * a;
  while (fits(hi) && hi < 1e30) a = hi, hi *= 2.0;
  for (int it = 0; it < 60 && hi / a > 1.0 + 1e-4; ++it) {
    const double m = std::sqrt(a * hi);
    (fits(m) ? a : hi) = m;
  }
  return a;
}

double sum_norm_sup_inv(const Matrix& P, const Vector& omega) {
  return sum_norm_bound(P, omega, true);
}

// ---- The level-set condition at one r_k ------------------------------------------------------

struct Level {
  double r = 0;
  Vector omega, eps;  ///< ω̄_i ≥ r^{−(n−i+1)} w̄_i, ε̄_i ≥ r^{i−n} δ̄_i (1-based i)
  double f_hi = 0;    ///< f = Ψ floor / r ∈ [0, f_hi]
  double v_lo = 0, v_hi = 0;  ///< V(z + ω) ∈ [v_lo, v_hi] for V(z) = 1, ω in its box
  double u_bar = 0;           ///< delayed: ū(q r)
};

struct Box {
  std::array<double, kMaxDim> lo, hi;
};

// The coordinates of the branch and bound: z = T t with TᵀPT ≈ I and Tᵀ(P A_cl + A_clᵀP)T ≈ Λ
// (A_cl = A + bK): t on the (near) unit sphere, the unperturbed 2zᵀPA_cl z = Σ λ_i t_i² without
// dependency. T is a double matrix; G = TᵀPT, S = Tᵀ(PA_cl + A_clᵀP)T and PT are enclosed in
// intervals, so z = Tt is exact in the argument and every z on ∂E is T t with tᵀGt = 1.
struct Problem {
  int n = 0;
  Vector K;
  Matrix P, T;
  IMat G, S, PT;
  Inverse inv;
  Vector scale;  // √(P⁻¹)_ii (+κ): the half-extent of {zᵀPz ≤ 1} along e_i
  double t_bound = 1.0;
  const HomogeneousNorm* norm = nullptr;
};

// Interval enclosures in the coordinates z = T t: PT = Pm T, G = TᵀPm T and S = Tᵀ M T with
// M = Pm A + AᵀPm, plus Pm b K + Kᵀbᵀ Pm when K is given (the closed loop), formed exactly. Returns
// the bound of |t| on tᵀGt = 1: |t|² ≤ 1/λmin(G), λmin(G) ≥ 1 − ‖G − I‖_F.
double interval_frame(const Matrix& Pm, const Matrix& T, const Vector* K, const char* name,
                      IMat& PT, IMat& G, IMat& S) {
  const int n = static_cast<int>(Pm.rows());
  IMat Mi;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      I m(0.0);
      // (PA)_ij = P_{i,j−1}; (AᵀP)_ij = (PA)_ji; (P b K)_ij = P_{i,n−1} K_j
      if (j >= 1) m += Pm(i, j - 1);
      if (i >= 1) m += Pm(j, i - 1);
      if (K) m += I(Pm(i, n - 1)) * (*K)[j] + I(Pm(j, n - 1)) * (*K)[i];
      Mi[i][j] = m;
      I pt(0.0);
      for (int k = 0; k < n; ++k) pt += I(Pm(i, k)) * T(k, j);
      PT[i][j] = pt;
    }
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      I g(0.0), s(0.0);
      for (int i = 0; i < n; ++i) {
        g += I(T(i, a)) * PT[i][b];
        I mt(0.0);
        for (int j = 0; j < n; ++j) mt += Mi[i][j] * T(j, b);
        s += I(T(i, a)) * mt;
      }
      G[a][b] = g;
      S[a][b] = s;
    }
  I e2(0.0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      e2 += boost::numeric::square(I(mag(G[a][b] - (a == b ? 1.0 : 0.0))));
  const I e = boost::numeric::sqrt(I(up(e2)));
  if (!(up(e) < 0.5))
    raise_error(NumericalError(std::string("the numeric certificate: the coordinates z = Tt are "
                                           "too inaccurate (") +
                               name + " ill-conditioned)"));
  return up(boost::numeric::sqrt(1.0 / (1.0 - I(up(e))))) * (1.0 + 1e-12);
}

void setup_coordinates(Problem& p) {
  const int n = p.n;
  const Matrix U = p.P.llt().matrixU();
  const Matrix Uinv = U.triangularView<Eigen::Upper>().solve(Matrix::Identity(n, n));
  Matrix Acl = Matrix::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) Acl(i, i + 1) = 1.0;
  Acl.row(n - 1) += p.K.transpose();
  const Matrix Mcl = p.P * Acl + Acl.transpose() * p.P;
  const Matrix C = Uinv.transpose() * Mcl * Uinv;
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (C + C.transpose()));
  p.T = Uinv * es.eigenvectors();
  p.t_bound = interval_frame(p.P, p.T, &p.K, "P", p.PT, p.G, p.S);
}

struct BbResult {
  bool certified = false;
  long boxes = 0;
  double N_upper = -kInf;
  std::optional<Box> stopped;  ///< the box at which the budget ran out
};

template <class V>
void z_of_t(const Problem& p, const V& t, std::array<I, kMaxCertOrder>& Z) {
  for (int i = 0; i < p.n; ++i) {
    I z(0.0);
    for (int j = 0; j < p.n; ++j) z += p.T(i, j) * t[j];
    Z[i] = z;
  }
}

// N over a box of (t, Δ, ρ), ẑ = z + Δ, maximised over |d| ≤ d̄, |ε_i| ≤ ε̄_i:
//   N = tᵀSt + 2g[K(D(ρ) − I)ẑ + KΔ] + 2|g| d̄ + Σ 2|(Pz)_i| ε̄_i,  g = (Pz)_n
// (2zᵀPAz + 2g K D(ρ)ẑ = 2zᵀPA_cl z + 2g(K D(ρ)ẑ − Kz), Kz cancelled exactly).
I numerator(const Problem& p, const std::array<I, kMaxCertOrder>& t,
            const std::array<I, kMaxCertOrder>& D, const I& R, const Vector& eps, double d_bar) {
  const int n = p.n;
  I N = quad(p.S, t, n);
  std::array<I, kMaxCertOrder> Z, Pz;
  z_of_t(p, t, Z);
  for (int i = 0; i < n; ++i) {
    I s(0.0);
    for (int j = 0; j < n; ++j) s += p.PT[i][j] * t[j];
    Pz[i] = s;
  }
  const I& g = Pz[n - 1];
  I du(0.0);
  for (int i = 0; i < n; ++i) du += p.K[i] * ((pw(R, n - i) - 1.0) * (Z[i] + D[i]) + D[i]);
  N += 2.0 * g * du + 2.0 * I(mag(g)) * d_bar;
  for (int i = 0; i < n; ++i)
    if (eps[i] != 0.0) N += 2.0 * I(mag(Pz[i])) * eps[i];
  return N;
}

// N at a point, directly from its definition 2zᵀP[Az + b(K D(ρ)ẑ + d) + ε] (double).
double numerator_double(const Problem& p, const double* z, const double* zh, double rho,
                        const Vector& eps, double d_bar) {
  const int n = p.n;
  double pz[kMaxCertOrder] = {};
  for (int i = 0; i < n; ++i) {
    pz[i] = 0;
    for (int j = 0; j < n; ++j) pz[i] += p.P(i, j) * z[j];
  }
  double t = 0;
  for (int i = 0; i + 1 < n; ++i) t += 2.0 * pz[i] * z[i + 1];
  double u = 0;
  for (int i = 0; i < n; ++i) u += p.K[i] * std::pow(rho, n - i) * zh[i];
  t += 2.0 * pz[n - 1] * u + 2.0 * std::abs(pz[n - 1]) * d_bar;
  for (int i = 0; i < n; ++i) t += 2.0 * std::abs(pz[i]) * eps[i];
  return t;
}

// N at the point (z ∈ ∂E, ω) for the floors f (double arithmetic), d = 0; the largest.
double point_value(const Problem& p, const double* z, const double* omega, const Level& L,
                   const double* floors, int nfloors) {
  const int n = p.n;
  Vector y(n);
  for (int i = 0; i < n; ++i) y[i] = z[i] + omega[i];
  const double v = (*p.norm)(y);
  if (!(v > 0.0) || !std::isfinite(v)) return -kInf;
  double zh[kMaxCertOrder];
  for (int i = 0; i < n; ++i) zh[i] = y[i] / std::pow(v, n - i);
  double best = -kInf;
  for (int k = 0; k < nfloors; ++k) {
    const double rho = floors[k] > v ? v / floors[k] : 1.0;
    best = std::max(best, numerator_double(p, z, zh, rho, L.eps, 0.0));
  }
  return best;
}

// Contracts the box by ω = D(v)(z + Δ) − z ∈ box(ω̄), tᵀGt = 1, ẑᵀPẑ = 1 and ρ ≥ min(1, v/f_hi);
// false when the box holds no admissible point.
bool contract(const Problem& p, const Level& L, Box& b) {
  const int n = p.n;
  const int iv = 2 * n, ir = 2 * n + 1;
  std::array<I, kMaxCertOrder> t, Z, D;
  for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]);
  const I qt = quad(p.G, t, n);
  if (qt.lower() > 1.0 || qt.upper() < 1.0) return false;
  z_of_t(p, t, Z);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const int k = n - i;
      const I Vk = pw(I(b.lo[iv], b.hi[iv]), k);
      const I W(-L.omega[i], L.omega[i]);
      I Di(b.lo[n + i], b.hi[n + i]);
      if (Vk.lower() > 0.0) {
        // v^k(z_i + Δ_i) − z_i ∈ W ⟺ Δ_i ∈ W/v^k + (v^{−k} − 1) z_i
        const I inv = 1.0 / Vk;
        Di = boost::numeric::intersect(Di, W * inv + (inv - 1.0) * Z[i]);
        if (is_empty(Di)) return false;
        b.lo[n + i] = Di.lower(), b.hi[n + i] = Di.upper();
      }
      const I Zh = Z[i] + Di;
      if (Zh.lower() > 0.0 || Zh.upper() < 0.0) {
        const I Tk = (W + Z[i]) / Zh;  // v^k
        if (Tk.upper() < 0.0) return false;
        double tlo = std::max(0.0, Tk.lower()), thi = Tk.upper();
        if (k > 1) {  // v ∈ [tlo^{1/k}, thi^{1/k}], widened by far more than pow's error
          tlo = std::pow(tlo, 1.0 / k) * (1.0 - 1e-12);
          thi = std::pow(thi, 1.0 / k) * (1.0 + 1e-12);
        }
        b.lo[iv] = std::max(b.lo[iv], tlo);
        b.hi[iv] = std::min(b.hi[iv], thi);
        if (b.lo[iv] > b.hi[iv]) return false;
      }
    }
  }
  // ẑᵀPẑ = 1 with zᵀPz = 1: 2(Pz)ᵀΔ + ΔᵀPΔ = 0.
  for (int i = 0; i < n; ++i) D[i] = I(b.lo[n + i], b.hi[n + i]);
  I lin(0.0);
  for (int i = 0; i < n; ++i) {
    I s(0.0);
    for (int j = 0; j < n; ++j) s += p.PT[i][j] * t[j];
    lin += s * D[i];
  }
  const I diff = 2.0 * lin + quad(p.P, D, n);
  if (diff.lower() > 0.0 || diff.upper() < 0.0) return false;
  if (L.f_hi > 0.0) {
    const double rmin = std::min(1.0, down(I(b.lo[iv]) / L.f_hi));
    b.lo[ir] = std::max(b.lo[ir], rmin);
    if (b.lo[ir] > b.hi[ir]) return false;
  }
  return true;
}

// Does the box hold a (double-arithmetic) point with N ≥ 0? Its centre, made admissible.
bool box_counterexample(const Problem& p, const Level& L, const Box& b, double d_bar) {
  const int n = p.n;
  Vector t(n), D(n);
  for (int i = 0; i < n; ++i)
    t[i] = 0.5 * (b.lo[i] + b.hi[i]), D[i] = 0.5 * (b.lo[n + i] + b.hi[n + i]);
  Vector z = p.T * t;
  const double qz = z.dot(p.P * z);
  if (!(qz > 0)) return false;
  z /= std::sqrt(qz);
  const double v = 0.5 * (b.lo[2 * n] + b.hi[2 * n]);
  double omega[kMaxCertOrder];
  for (int i = 0; i < n; ++i)
    omega[i] = std::clamp(std::pow(v, n - i) * (z[i] + D[i]) - z[i], -L.omega[i], L.omega[i]);
  const double floors[2] = {0.0, L.f_hi};
  const double N = point_value(p, z.data(), omega, L, floors, 2);
  const double g = (p.P.row(n - 1) * z)(0);
  return N + 2.0 * std::abs(g) * d_bar >= 0.0;
}

// The branch and bound of both problems, depth first: each box is contracted (false: no
// admissible point), bounded (N < 0 certifies it) or, if a point of it has N ≥ 0
// (counterexample) or the budget is spent, the run stops uncertified; otherwise it is split at
// the coordinate (among the first dim) widest relative to its width in box0 after the first
// contraction (the ranges of Δ and v shrink with the perturbations; a fixed scale would never
// split them).
template <class Contract, class Bound, class Counterexample>
BbResult branch_and_bound(Box box0, int dim, long budget, Contract&& contract, Bound&& bound,
                          Counterexample&& counterexample,
                          const std::array<double, kMaxDim>* weight = nullptr) {
  BbResult res;
  if (!contract(box0)) {
    res.certified = true;
    return res;
  }
  std::array<double, kMaxDim> sc;
  for (int i = 0; i < dim; ++i) {
    const double w0 = box0.hi[i] - box0.lo[i];
    sc[i] = w0 > 0.0 ? 1.0 / w0 : 0.0;
    if (weight) sc[i] *= (*weight)[i];  // 0: never split
  }
  std::vector<Box> stack{box0};
  while (!stack.empty()) {
    Box b = stack.back();
    stack.pop_back();
    if (++res.boxes > budget) {
      res.stopped = b;
      return res;
    }
    if (!contract(b)) continue;
    const double N = bound(b);
    if (N < 0.0) {
      res.N_upper = std::max(res.N_upper, N);
      continue;
    }
    if (counterexample(b)) return res;
    int k = 0;
    double w = -1;
    for (int i = 0; i < dim; ++i) {
      const double wi = (b.hi[i] - b.lo[i]) * sc[i];
      if (wi > w) w = wi, k = i;
    }
    if (w < 1e-9) return res;
    Box a = b, c = b;
    a.hi[k] = c.lo[k] = 0.5 * (b.lo[k] + b.hi[k]);
    stack.push_back(a);
    stack.push_back(c);
  }
  res.certified = true;
  return res;
}

// The design norm's problem: the box (t, Δ, v, ρ).
BbResult branch_and_bound(const Problem& p, const Level& L, double d_bar, long budget) {
  const int n = p.n;
  Box b0;
  for (int i = 0; i < n; ++i) {
    b0.lo[i] = -p.t_bound, b0.hi[i] = p.t_bound;
    b0.lo[n + i] = -2.0 * p.scale[i], b0.hi[n + i] = 2.0 * p.scale[i];
  }
  b0.lo[2 * n] = L.v_lo;
  b0.hi[2 * n] = L.v_hi;
  b0.lo[2 * n + 1] = L.f_hi > 0.0 ? 0.0 : 1.0;
  b0.hi[2 * n + 1] = 1.0;
  return branch_and_bound(
      b0, 2 * n + 2, budget, [&](Box& b) { return contract(p, L, b); },
      [&](const Box& b) {
        std::array<I, kMaxCertOrder> t, D;
        for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]), D[i] = I(b.lo[n + i], b.hi[n + i]);
        return up(numerator(p, t, D, I(b.lo[2 * n + 1], b.hi[2 * n + 1]), L.eps, d_bar));
      },
      [&](const Box& b) { return box_counterexample(p, L, b, d_bar); });
}

// ---- The analysis norm W = V_{P_a} ≠ V_P (docs/certificate.md, "An analysis norm") -----------
//
// On {W = r}: x = D(r)z, zᵀP_a z = 1, y = D(r)(z + ω), σ = Ψ/r = max(v, f), v = V_P(z + ω),
// u = K D(σ⁻¹)(z + ω), and dW/dt = N_a / zᵀ(HP_a + P_aH)z,
//   N_a = 2zᵀP_a[Az + b(u + d) + ε].
// The branch and bound runs over (t, σ) with z = T t (TᵀP_aT ≈ I), ω in its box unsplit and v
// enclosed per box from V_P's Q(s, z + ω) (V_P(y) ≤ s ⟺ Q(s, y) ≤ 1); σ ∈ [v, max(v, f_hi)].

struct ProblemA {
  int n = 0;
  Vector K;
  Matrix P, Pa, T;
  IMat G, SA, PaT;  // TᵀP_aT, Tᵀ(P_aA + AᵀP_a)T, P_aT
  Inverse inv;      // of P_a
  double t_bound = 1.0;
  double u_max = kInf;  // ≥ √(K P⁻¹ Kᵀ) ≥ |K D(v/σ) ẑ| for ẑᵀPẑ = 1, v/σ ≤ 1
  double den_lo = 0, den_hi = kInf;  // ẑᵀ(HP + PH)ẑ ∈ [den_lo, den_hi] on ẑᵀPẑ = 1
  const HomogeneousNorm* norm = nullptr;  // V_P
  // The branch variables: ẑ = Tt on V_P's sphere (true, "hat": T, G, t_bound are P's frame) or
  // z = Tt on W's (false: the frame above).
  bool hat = true;
  double dena_lo = 0, dena_hi = kInf;  // zᵀ(HP_a + P_aH)z ∈ [dena_lo, dena_hi] on zᵀP_az = 1
  double kappa_h = kInf;               // ‖Hy‖_{P_a} ≤ kappa_h ‖y‖_{P_a}
  // hat: priority of splitting ω's box relative to t (0: never). Measured at W = 3.1, 6.25, noise
  // scale 1 (docs/certificate.md): 0.5 and 0.1 spend the budget on ω; with ω in the centred form
  // not splitting it got furthest.
  double omega_weight = 0.0;
  bool planted_bug = false;  // tests only: the ω-centred form without its ∇_ω term
};

void setup_hat(ProblemA& p);

void setup_coordinates_a(ProblemA& p, double sigma0) {
  const int n = p.n;
  const Matrix U = p.Pa.llt().matrixU();
  const Matrix Uinv = U.triangularView<Eigen::Upper>().solve(Matrix::Identity(n, n));
  // T diagonalizes the closed loop's 2zᵀP_a(A + bK D(σ0⁻¹))z at a typical σ0 = V_P(z).
  Matrix Acl = Matrix::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) Acl(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) Acl(n - 1, j) += p.K[j] / std::pow(sigma0, n - j);
  const Matrix Mcl = p.Pa * Acl + Acl.transpose() * p.Pa;
  const Matrix C = Uinv.transpose() * Mcl * Uinv;
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (C + C.transpose()));
  p.T = Uinv * es.eigenvectors();
  p.t_bound = interval_frame(p.Pa, p.T, nullptr, "P_a", p.PaT, p.G, p.SA);
  // ū ≥ √(K X̃ Kᵀ + κ|K|²) ≥ √(K P⁻¹ Kᵀ) = max{|Kx| : xᵀPx ≤ 1}.
  const Inverse ip = rigorous_inverse(p.P);
  I kxk(0.0), k2(0.0);
  for (int i = 0; i < n; ++i) {
    k2 += boost::numeric::square(I(p.K[i]));
    for (int j = 0; j < n; ++j) kxk += I(p.K[i]) * ip.X(i, j) * p.K[j];
  }
  p.u_max = up(boost::numeric::sqrt(kxk + k2 * ip.kappa)) * (1.0 + 1e-12);
  // The generalized eigenvalues of (HP + PH, P), certified by interval Cholesky.
  Matrix HPd(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) HPd(i, j) = ((n - i) + (n - j)) * p.P(i, j);
  const Vector ev =
      Eigen::GeneralizedSelfAdjointEigenSolver<Matrix>(HPd, p.P, Eigen::EigenvaluesOnly)
          .eigenvalues();
  for (int side = 0; side < 2; ++side) {
    double mu = side == 0 ? ev.minCoeff() * (1.0 - 1e-6) : ev.maxCoeff() * (1.0 + 1e-6);
    for (int attempt = 0; attempt < 4; ++attempt) {
      IMat M;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const I hp = I(p.P(i, j)) * static_cast<double>((n - i) + (n - j));
          M[i][j] = side == 0 ? hp - mu * I(p.P(i, j)) : mu * I(p.P(i, j)) - hp;
        }
      if (interval_positive_definite(M, n)) {
        (side == 0 ? p.den_lo : p.den_hi) = mu;
        break;
      }
      mu *= side == 0 ? 1.0 - 1e-4 * std::pow(10.0, attempt) : 1.0 + 1e-4 * std::pow(10.0, attempt);
    }
  }
  if (p.hat) setup_hat(p);
}

// σ^{-(n−i)}, i = 0…n−1, for σ > 0.
void inverse_powers(const I& sigma, int n, std::array<I, kMaxCertOrder>& sk) {
  const I inv = 1.0 / sigma;
  I acc = inv;
  for (int i = n - 1; i >= 0; --i) {
    sk[i] = acc;
    acc *= inv;
  }
}

// Upper end of N_a over the box (t, σ), ω in its box, the worst d and ε: the smaller of two
// enclosures, (1) the quadratic form tᵀ[S_A + a b(σ)ᵀ + b(σ)aᵀ]t (a = row n of P_aT,
// b(σ)_k = Σ_i K_i σ^{-(n−i)} T_ik: z's dependency removed) plus the ω term, (2) with
// u ∈ [−ū, ū] (u = K D(v/σ)ẑ, ẑᵀPẑ = 1) intersected with its interval.
double numerator_a_upper(const ProblemA& p, const std::array<I, kMaxCertOrder>& t, const I& sigma,
                         const Vector& omega, const Vector& eps, double d_bar) {
  if (p.hat) return kInf;  // the hat path has only the centred form (it needs v's range)
  const int n = p.n;
  std::array<I, kMaxCertOrder> Z, Pz;
  for (int i = 0; i < n; ++i) {
    I z(0.0), s(0.0);
    for (int j = 0; j < n; ++j) z += p.T(i, j) * t[j], s += p.PaT[i][j] * t[j];
    Z[i] = z, Pz[i] = s;
  }
  const I& g = Pz[n - 1];
  I rest = 2.0 * I(mag(g)) * d_bar;
  for (int i = 0; i < n; ++i)
    if (eps[i] != 0.0) rest += 2.0 * I(mag(Pz[i])) * eps[i];
  I U(-p.u_max, p.u_max);
  double best = kInf;
  if (sigma.lower() > 0.0) {
    std::array<I, kMaxCertOrder> sk;
    inverse_powers(sigma, n, sk);
    std::array<I, kMaxCertOrder> bv;
    I wterm(0.0), u(0.0);
    for (int k = 0; k < n; ++k) {
      I b(0.0);
      for (int i = 0; i < n; ++i) b += (p.K[i] * sk[i]) * p.T(i, k);
      bv[k] = b;
    }
    for (int i = 0; i < n; ++i) {
      wterm += std::abs(p.K[i]) * I(up(sk[i])) * omega[i];
      u += p.K[i] * sk[i] * (Z[i] + I(-omega[i], omega[i]));
    }
    IMat M;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        M[j][k] = p.SA[j][k] + p.PaT[n - 1][j] * bv[k] + p.PaT[n - 1][k] * bv[j];
    best = up(quad(M, t, n) + 2.0 * I(mag(g)) * wterm + rest);
    if (u.lower() > U.lower()) U = I(u.lower(), U.upper());
    if (u.upper() < U.upper()) U = I(U.lower(), u.upper());
    if (is_empty(U)) return best;
  }
  return std::min(best, up(quad(p.SA, t, n) + 2.0 * g * U + rest));
}

// N_a at a point (double arithmetic), the worst d and ε.
double numerator_a_point(const ProblemA& p, const double* z, const double* omega, double sigma,
                         const Vector& eps, double d_bar) {
  const int n = p.n;
  double pz[kMaxCertOrder] = {};
  for (int i = 0; i < n; ++i) {
    pz[i] = 0;
    for (int j = 0; j < n; ++j) pz[i] += p.Pa(i, j) * z[j];
  }
  double t = 0;
  for (int i = 0; i + 1 < n; ++i) t += 2.0 * pz[i] * z[i + 1];
  double u = 0;
  for (int i = 0; i < n; ++i) u += p.K[i] * (z[i] + omega[i]) / std::pow(sigma, n - i);
  t += 2.0 * pz[n - 1] * u + 2.0 * std::abs(pz[n - 1]) * d_bar;
  for (int i = 0; i < n; ++i) t += 2.0 * std::abs(pz[i]) * eps[i];
  return t;
}

// The largest N_a at z (zᵀP_a z = 1) and ω over σ ∈ {v, max(v, f)}, v = V_P(z + ω).
double point_value_a(const ProblemA& p, const double* z, const double* omega, const Vector& eps,
                     double f, double d_bar, bool only_floor = false) {
  const int n = p.n;
  Vector y(n);
  for (int i = 0; i < n; ++i) y[i] = z[i] + omega[i];
  const double v = (*p.norm)(y);
  if (!(v > 0.0) || !std::isfinite(v)) return -kInf;
  if (only_floor) return numerator_a_point(p, z, omega, std::max(v, f), eps, d_bar);
  double best = numerator_a_point(p, z, omega, v, eps, d_bar);
  if (f > v) best = std::max(best, numerator_a_point(p, z, omega, f, eps, d_bar));
  return best;
}

// V_P(y) ≤ s for every y of a set when sup Q(s, ·) ≤ 1 there; V_P(y) > s when inf Q(s, ·) > 1.
// Q(s, Tt + ω) in the coordinates t: tᵀ(TᵀP_sT)t + 2ωᵀP_sTt + ωᵀP_sω, P_s = D(s⁻¹)PD(s⁻¹) —
// z's dependency removed (P is ill-conditioned: Σ P_ij Y_i Y_j over a box of z overestimates
// by far more).
I norm_q_t(const ProblemA& p, const std::array<I, kMaxCertOrder>& t, const Vector& omega,
           double s) {
  const int n = p.n;
  std::array<I, kMaxCertOrder> sk;
  inverse_powers(I(s), n, sk);
  IMat Ps, PsT, Ms;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Ps[i][j] = p.P(i, j) * (sk[i] * sk[j]);
  for (int i = 0; i < n; ++i)
    for (int b = 0; b < n; ++b) {
      I a(0.0);
      for (int j = 0; j < n; ++j) a += Ps[i][j] * p.T(j, b);
      PsT[i][b] = a;
    }
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      I m(0.0);
      for (int i = 0; i < n; ++i) m += p.T(i, a) * PsT[i][b];
      Ms[a][b] = Ms[b][a] = m;
    }
  // Centred at the box's midpoint t_c, h = t − t_c: Q = t_cᵀMt_c + 2(Mt_c)ᵀh + hᵀMh (the
  // linear term exact per component; P_s is ill-conditioned in these coordinates).
  std::array<I, kMaxCertOrder> tc, h;
  for (int i = 0; i < n; ++i) {
    const double c = 0.5 * (t[i].lower() + t[i].upper());
    tc[i] = I(c);
    h[i] = t[i] - c;
  }
  I q = quad(Ms, tc, n) + quad(Ms, h, n);
  for (int a = 0; a < n; ++a) {
    I mt(0.0);
    for (int b = 0; b < n; ++b) mt += Ms[a][b] * tc[b];
    q += 2.0 * mt * h[a];
  }
  if (omega.maxCoeff() > 0.0) {
    std::array<I, kMaxCertOrder> W;
    for (int i = 0; i < n; ++i) {
      W[i] = I(-omega[i], omega[i]);
      I z(0.0);
      for (int b = 0; b < n; ++b) z += PsT[i][b] * t[b];
      q += 2.0 * W[i] * z;
    }
    q += quad(Ps, W, n);
  }
  return q;
}

// ---- The analysis path in V_P's coordinates ("hat", the default) -----------------------------
//
// The branch variables t parametrize ẑ = T t on V_P's unit sphere (TᵀPT ≈ I) instead of z on
// W's: then u = K D(ρ)ẑ, ρ = v/σ ≤ 1, has no σ⁻ᵏ amplification (in z the gains K D(σ⁻¹) ~ 10³
// cancel to u ~ 10 and every enclosure pays for them), and z = D(v)ẑ − ω with v the root of
//   F(v) = (D(v)ẑ − ω)ᵀP_a(D(v)ẑ − ω) = 1           (z on W's sphere {zᵀP_a z = 1}),
// v = V_P(z + ω) ∈ [v_lo, v_hi] (the box's slot n + 1). At a root, F'(v) = 2zᵀP_aHy/v with
// y = z + ω and zᵀP_aHy = ½zᵀ(HP_a + P_aH)z + (P_a z)ᵀHω, ½zᵀ(HP_a + P_aH)z within the
// certified generalized eigenvalues of (HP_a + P_aH, P_a): positive, so the root is unique in
// any v-range where F − 1 changes sign, and v(t, ω) is C¹ (implicit function theorem).

// v^{n−i}, i = 0…n−1.
void powers_up(const I& v, int n, std::array<I, kMaxCertOrder>& vk) {
  I acc = v;
  for (int i = n - 1; i >= 0; --i) {
    vk[i] = acc;
    acc *= v;
  }
}

// Generalized eigenvalues of (HB + BH, B), certified by interval Cholesky: [lo, hi] (0, +inf
// when not certified).
void certified_h_range(const Matrix& B, double& lo, double& hi) {
  const int n = static_cast<int>(B.rows());
  Matrix HB(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) HB(i, j) = ((n - i) + (n - j)) * B(i, j);
  const Vector ev =
      Eigen::GeneralizedSelfAdjointEigenSolver<Matrix>(HB, B, Eigen::EigenvaluesOnly).eigenvalues();
  lo = 0.0, hi = kInf;
  for (int side = 0; side < 2; ++side) {
    double mu = side == 0 ? ev.minCoeff() * (1.0 - 1e-6) : ev.maxCoeff() * (1.0 + 1e-6);
    for (int attempt = 0; attempt < 4; ++attempt) {
      IMat M;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const I hb = I(B(i, j)) * static_cast<double>((n - i) + (n - j));
          M[i][j] = side == 0 ? hb - mu * I(B(i, j)) : mu * I(B(i, j)) - hb;
        }
      if (interval_positive_definite(M, n)) {
        (side == 0 ? lo : hi) = mu;
        break;
      }
      mu *= side == 0 ? 1.0 - 1e-4 * std::pow(10.0, attempt) : 1.0 + 1e-4 * std::pow(10.0, attempt);
    }
  }
}

// The frame of the hat path: T with TᵀPT ≈ I aligned with P_a (eigenvectors of U⁻ᵀP_aU⁻¹).
void setup_hat(ProblemA& p) {
  const int n = p.n;
  const Matrix U = p.P.llt().matrixU();
  const Matrix Uinv = U.triangularView<Eigen::Upper>().solve(Matrix::Identity(n, n));
  const Matrix C = Uinv.transpose() * p.Pa * Uinv;
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (C + C.transpose()));
  p.T = Uinv * es.eigenvectors();
  IMat PT, S;
  p.t_bound = interval_frame(p.P, p.T, nullptr, "P", PT, p.G, S);
  certified_h_range(p.Pa, p.dena_lo, p.dena_hi);
  // κ_H² ≥ λmax(HP_aH, P_a): μP_a − HP_aH ≻ 0 by interval Cholesky.
  const int nn = n;
  Matrix HPH(nn, nn);
  for (int i = 0; i < nn; ++i)
    for (int j = 0; j < nn; ++j) HPH(i, j) = (nn - i) * (nn - j) * p.Pa(i, j);
  double mu = Eigen::GeneralizedSelfAdjointEigenSolver<Matrix>(HPH, p.Pa, Eigen::EigenvaluesOnly)
                  .eigenvalues()
                  .maxCoeff() *
              (1.0 + 1e-6);
  for (int attempt = 0; attempt < 4; ++attempt, mu *= 1.0 + 1e-4 * std::pow(10.0, attempt)) {
    IMat M;
    for (int i = 0; i < nn; ++i)
      for (int j = 0; j < nn; ++j)
        M[i][j] = mu * I(p.Pa(i, j)) - I(p.Pa(i, j)) * static_cast<double>((nn - i) * (nn - j));
    if (interval_positive_definite(M, nn)) {
      p.kappa_h = up(boost::numeric::sqrt(I(mu)));
      break;
    }
  }
}

// F is increasing in v wherever F ≥ θ for some θ < 1 when ‖ω‖_{P_a}(1 + 2κ_H/λ) < 1
// (λ = dena_lo): v F' = yᵀ(HP_a + P_aH)y − 2ωᵀP_aHy ≥ ‖y‖(λ‖y‖ − 2κ_H‖ω‖) > 0 once
// ‖y‖ > 2κ_H‖ω‖/λ, and F = ‖y − ω‖² ≥ θ gives ‖y‖ ≥ √θ − ‖ω‖ (norms of P_a). F(0) = ‖ω‖² < θ,
// so F crosses 1 once, upward, for every (ẑ, ω): F(v) > 1 ⟺ v > the root ⟺ not F(v) < 1.
bool hat_monotone(const ProblemA& p, const Vector& omega) {
  const int n = p.n;
  if (!(p.dena_lo > 0.0) || !std::isfinite(p.kappa_h)) return false;
  double w2 = 0.0;
  for (int c = 0; c < (1 << n); ++c) {
    std::array<I, kMaxCertOrder> w;
    for (int i = 0; i < n; ++i) w[i] = I((c >> i) & 1 ? omega[i] : -omega[i]);
    w2 = std::max(w2, quad(p.Pa, w, n).upper());
  }
  const I nw = boost::numeric::sqrt(I(w2));
  return up(nw * (1.0 + 2.0 * I(p.kappa_h) / I(p.dena_lo))) < 1.0;
}

// D(v)T as an interval matrix.
void dv_t(const ProblemA& p, const I& v, IMat& M) {
  std::array<I, kMaxCertOrder> vk;
  powers_up(v, p.n, vk);
  for (int i = 0; i < p.n; ++i)
    for (int j = 0; j < p.n; ++j) M[i][j] = vk[i] * p.T(i, j);
}

// M t for an interval matrix and vector.
template <class M>
std::array<I, kMaxCertOrder> mat_vec(const M& A, const std::array<I, kMaxCertOrder>& t, int n) {
  std::array<I, kMaxCertOrder> r;
  for (int i = 0; i < n; ++i) {
    I s(0.0);
    for (int j = 0; j < n; ++j) s += A[i][j] * t[j];
    r[i] = s;
  }
  return r;
}

// tᵀMt for a symmetric interval matrix, centred at the box's midpoint (the linear term exact per
// component: the matrix is ill-conditioned in these coordinates).
I centred_quad(const IMat& M, const std::array<I, kMaxCertOrder>& t, int n) {
  std::array<I, kMaxCertOrder> tc, h;
  for (int i = 0; i < n; ++i) {
    const double c = 0.5 * (t[i].lower() + t[i].upper());
    tc[i] = I(c);
    h[i] = t[i] - c;
  }
  I q = quad(M, tc, n) + quad(M, h, n);
  for (int a = 0; a < n; ++a) {
    I mt(0.0);
    for (int b = 0; b < n; ++b) mt += M[a][b] * tc[b];
    q += 2.0 * mt * h[a];
  }
  return q;
}

// F(v) over the box of t (ẑ = Tt, on or off V_P's sphere), v ∈ V, ω in its box:
// tᵀ(M_vᵀP_aM_v)t − 2ωᵀP_aM_v t + ωᵀP_aω with M_v = D(v)T (z's dependency removed).
I hat_f(const ProblemA& p, const std::array<I, kMaxCertOrder>& t,
        const std::array<I, kMaxCertOrder>& W, const I& V) {
  const int n = p.n;
  IMat M, PM, Ms;
  dv_t(p, V, M);
  for (int i = 0; i < n; ++i)
    for (int b = 0; b < n; ++b) {
      I s(0.0);
      for (int j = 0; j < n; ++j) s += p.Pa(i, j) * M[j][b];
      PM[i][b] = s;
    }
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      I s(0.0);
      for (int i = 0; i < n; ++i) s += M[i][a] * PM[i][b];
      Ms[a][b] = Ms[b][a] = s;
    }
  I q = centred_quad(Ms, t, n);
  bool nonzero = false;
  for (int i = 0; i < n; ++i) nonzero = nonzero || W[i].lower() != 0.0 || W[i].upper() != 0.0;
  if (nonzero) {
    const std::array<I, kMaxCertOrder> pmt = mat_vec(PM, t, n);
    for (int i = 0; i < n; ++i) q += 2.0 * W[i] * pmt[i];
    q += quad(p.Pa, W, n);
  }
  return q;
}

// ω's box of the hat path: the box's slots omega_slot(n) + i (the branch and bound may split it).
constexpr int omega_slot(int n) {
  return n + 2;
}
std::array<I, kMaxCertOrder> omega_of(int n, const Box& b) {
  std::array<I, kMaxCertOrder> W;
  for (int i = 0; i < n; ++i) W[i] = I(b.lo[omega_slot(n) + i], b.hi[omega_slot(n) + i]);
  return W;
}
void set_omega(int n, const Vector& omega, Box& b) {
  for (int i = 0; i < n; ++i)
    b.lo[omega_slot(n) + i] = -omega[i], b.hi[omega_slot(n) + i] = omega[i];
}

// F(v) at a point (double arithmetic).
double hat_f_point(const ProblemA& p, const double* zh, const double* omega, double v) {
  const int n = p.n;
  double z[kMaxCertOrder], vk = 1.0;
  for (int i = n - 1; i >= 0; --i) {
    vk *= v;
    z[i] = vk * zh[i] - omega[i];
  }
  double s = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) s += p.Pa(i, j) * z[i] * z[j];
  return s;
}

// A root of F(v) = 1 (double arithmetic, bisection; F(0) = ωᵀP_aω < 1 assumed): 0 when none.
double hat_root(const ProblemA& p, const double* zh, const double* omega, double lo = 0.0,
                double hi = 0.0) {
  if (!(hi > lo)) {
    lo = 0.0, hi = 1.0;
    while (hat_f_point(p, zh, omega, hi) < 1.0) {
      lo = hi, hi *= 2.0;
      if (hi > 1e30) return 0.0;
    }
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double m = 0.5 * (lo + hi);
    (hat_f_point(p, zh, omega, m) < 1.0 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

// Contraction of the hat box: ẑᵀPẑ = 1, v shaved at both ends where F ≠ 1 on the whole slice,
// σ ≥ v and σ = v above the floor.
bool contract_hat(const ProblemA& p, const Level& L, Box& b) {
  const int n = p.n;
  const int is = n, iv = n + 1;
  std::array<I, kMaxCertOrder> t;
  for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]);
  const I qt = quad(p.G, t, n);
  if (qt.lower() > 1.0 || qt.upper() < 1.0) return false;
  double lo = b.lo[iv], hi = b.hi[iv];
  if (!std::isfinite(hi)) return true;
  const std::array<I, kMaxCertOrder> W = omega_of(n, b);
  auto F = [&](double a, double c) { return hat_f(p, t, W, I(a, c)); };
  if (hat_monotone(p, L.omega)) {
    // Every root is below c when F(c) > 1 on the box, above a when F(a) < 1.
    if (F(lo, lo).lower() > 1.0 || F(hi, hi).upper() < 1.0) return false;
    double a = lo, c = hi;
    for (int k = 0; k < 8; ++k) {
      const double m = 0.5 * (a + c);
      (F(m, m).lower() > 1.0 ? c : a) = m;
    }
    hi = c;
    a = lo;
    for (int k = 0; k < 8; ++k) {
      const double m = 0.5 * (a + c);
      (F(m, m).upper() < 1.0 ? a : c) = m;
    }
    lo = a;
  } else {
    const I whole = F(lo, hi);
    if (whole.lower() > 1.0 || whole.upper() < 1.0) return false;
    double a = lo, c = hi;
    for (int k = 0; k < 5; ++k) {
      const double m = 0.5 * (a + c);
      (F(m, c).lower() > 1.0 ? c : a) = m;
    }
    hi = c;
    a = lo;
    for (int k = 0; k < 5; ++k) {
      const double m = 0.5 * (a + c);
      (F(a, m).upper() < 1.0 ? a : c) = m;
    }
    lo = a;
  }
  // σ ≥ v; σ = v wherever σ > f_hi.
  hi = std::min(hi, b.hi[is]);
  if (b.lo[is] > L.f_hi) lo = std::max(lo, b.lo[is]);
  if (!(lo <= hi)) return false;
  b.lo[iv] = lo, b.hi[iv] = hi;
  b.lo[is] = std::max(b.lo[is], lo);
  b.hi[is] = std::min(b.hi[is], std::max(hi, L.f_hi));
  return b.lo[is] <= b.hi[is];
}

// The centred (mean-value) form over the hat box. With ρ ∈ R (an interval that holds v/σ for
// every admissible point of the box) and ω as parameters, ψ(t) = 2zᵀP_aAz + 2g·K D(ρ)ẑ +
// 2Σ c_i(P_a z)_i (c_i = ±(ε̄_i + [i = n]d̄) where (P_a z)_i has a sign on the box, the rest as
// 2|·| terms) is N_a's maximum over d and ε at admissible points, and is C¹ in t on the box:
//   N_a ≤ ψ(t_c) + ∇ψ(box)·(t − t_c) + the 2|·| terms,
//   ∇_ẑψ = 2gK D(ρ) + D(v)[a − (aᵀHy / zᵀP_aHy) P_a z],  a = ∂ψ/∂z,
// (z = D(v)ẑ − ω, ∇_ẑv = −v D(v)P_a z / zᵀP_aHy), ∇_tψ = Tᵀ∇_ẑψ. The overestimation is second
// order in the box width with moderate constants. +inf when a piece cannot be enclosed.
double numerator_hat(const ProblemA& p, const Level& L, const Box& b, double d_bar) {
  const int n = p.n;
  const int is = n, iv = n + 1;
  if (!std::isfinite(b.hi[iv]) || !(b.hi[iv] > 0.0)) return kInf;
  std::array<I, kMaxCertOrder> t, tc, W;
  double tcd[kMaxCertOrder];
  for (int i = 0; i < n; ++i) {
    t[i] = I(b.lo[i], b.hi[i]);
    tcd[i] = 0.5 * (b.lo[i] + b.hi[i]);
    tc[i] = I(tcd[i]);
  }
  W = omega_of(n, b);
  // A v-range [a, c] ⊇ the box's where F − 1 changes sign at every point of the box: with
  // F' > 0 at roots (below) the root in it is unique.
  const double va0 = b.lo[iv], vc0 = b.hi[iv];
  double a = 0, c = 0;
  bool ok = false;
  // (The roots spread over ω's box by ~|ω|: the widening grows to that scale too.)
  for (int attempt = 0; attempt < 8 && !ok; ++attempt) {
    const double d = std::min(0.5 * va0, std::max((vc0 - va0) * 0.05 * std::pow(4.0, attempt),
                                                  1e-9 * vc0 * std::pow(10.0, attempt)));
    a = std::max(0.0, va0 - d), c = vc0 + d;
    ok = hat_f(p, t, W, I(a)).upper() < 1.0 && hat_f(p, t, W, I(c)).lower() > 1.0;
  }
  if (!ok || !(a > 0.0)) return kInf;
  const I V(a, c);
  std::array<I, kMaxCertOrder> vk, Rk;
  powers_up(V, n, vk);
  IMat M, PM;
  dv_t(p, V, M);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      I s(0.0);
      for (int j = 0; j < n; ++j) s += p.Pa(i, j) * M[j][k];
      PM[i][k] = s;
    }
  const std::array<I, kMaxCertOrder> y = mat_vec(M, t, n), pmt = mat_vec(PM, t, n);
  std::array<I, kMaxCertOrder> z, Pz, zh;
  for (int i = 0; i < n; ++i) {
    z[i] = y[i] - W[i];
    I pw_(0.0), s(0.0);
    for (int j = 0; j < n; ++j) pw_ += p.Pa(i, j) * W[j], s += p.T(i, j) * t[j];
    Pz[i] = pmt[i] - pw_;
    zh[i] = s;
  }
  // Matrices in t (z's dependency removed: every product formed before multiplying by t):
  // C = P_aA + AᵀP_a, MᵀCM, MᵀP_aM, sym(MᵀCHM), sym(MᵀP_aHM).
  IMat CM, HM, MCM, MPM, QC, QD;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      I s(0.0);
      for (int j = 0; j < n; ++j) {
        I cij(0.0);  // (P_aA)_ij = P_a(i, j−1), (AᵀP_a)_ij = P_a(i−1, j)
        if (j >= 1) cij += p.Pa(i, j - 1);
        if (i >= 1) cij += p.Pa(i - 1, j);
        if (cij.lower() != 0.0 || cij.upper() != 0.0) s += cij * M[j][k];
      }
      CM[i][k] = s;
      HM[i][k] = static_cast<double>(n - i) * M[i][k];
    }
  for (int a2 = 0; a2 < n; ++a2)
    for (int b2 = 0; b2 < n; ++b2) {
      I mcm(0.0), mpm(0.0), mchm(0.0), mphm(0.0);
      for (int i = 0; i < n; ++i) {
        mcm += M[i][a2] * CM[i][b2];
        mpm += M[i][a2] * PM[i][b2];
        mchm += CM[i][a2] * HM[i][b2];  // (CM)ᵀ(HM) = MᵀCHM (C symmetric)
        mphm += PM[i][a2] * HM[i][b2];
      }
      MCM[a2][b2] = mcm, MPM[a2][b2] = mpm, QC[a2][b2] = mchm, QD[a2][b2] = mphm;
    }
  for (int a2 = 0; a2 < n; ++a2)
    for (int b2 = a2 + 1; b2 < n; ++b2) {
      QC[a2][b2] = QC[b2][a2] = 0.5 * (QC[a2][b2] + QC[b2][a2]);
      QD[a2][b2] = QD[b2][a2] = 0.5 * (QD[a2][b2] + QD[b2][a2]);
    }
  const std::array<I, kMaxCertOrder> hmt = mat_vec(HM, t, n);
  // zᵀP_aHy = tᵀQ_Dt − ωᵀP_aHMt, at roots also ½zᵀ(HP_a + P_aH)z + (P_a z)ᵀHω.
  I den = centred_quad(QD, t, n), dw(0.0);
  for (int i = 0; i < n; ++i) {
    I pw_(0.0);
    for (int j = 0; j < n; ++j) pw_ += p.Pa(i, j) * W[j];
    den -= pw_ * hmt[i];
    dw += static_cast<double>(n - i) * Pz[i] * W[i];
  }
  den = boost::numeric::intersect(den, 0.5 * I(p.dena_lo, p.dena_hi) + dw);
  if (is_empty(den) || !(den.lower() > 0.0)) return kInf;
  // Signs of (P_a z)_i on the box: the d and ε terms inside ψ or as 2|·| terms.
  double cf[kMaxCertOrder] = {};
  I extra(0.0);
  for (int i = 0; i < n; ++i) {
    const double coef = up(I(L.eps[i]) + (i == n - 1 ? d_bar : 0.0));
    if (!(coef > 0.0)) continue;
    if (Pz[i].lower() > 0.0)
      cf[i] = coef;
    else if (Pz[i].upper() < 0.0)
      cf[i] = -coef;
    else
      extra += 2.0 * I(mag(Pz[i])) * coef;
  }
  // ρ = v/σ: 1 above the floor, else within [v_lo/σ_hi, min(1, v_hi/σ_lo)] and ≥ min(1, v/f_hi).
  I R(1.0);
  if (!(b.lo[is] > L.f_hi)) {
    double rlo = down(I(b.lo[iv]) / b.hi[is]);
    if (L.f_hi > 0.0) rlo = std::max(rlo, std::min(1.0, down(I(b.lo[iv]) / L.f_hi)));
    const double rhi = b.lo[is] > 0.0 ? std::min(1.0, up(I(b.hi[iv]) / b.lo[is])) : 1.0;
    if (!(rlo <= rhi)) return -kInf;  // no admissible point
    R = I(std::max(0.0, rlo), rhi);
  }
  powers_up(R, n, Rk);
  // u = (K D(ρ) T) t, a linear form.
  std::array<I, kMaxCertOrder> kt;
  I u(0.0);
  for (int j = 0; j < n; ++j) {
    I s(0.0);
    for (int i = 0; i < n; ++i) s += (p.K[i] * Rk[i]) * p.T(i, j);
    kt[j] = s;
    u += s * t[j];
  }
  const I& g = Pz[n - 1];
  // a = ∂ψ/∂z = 2Cz + 2u P_a e_n + 2P_a c; aᵀHy = 2(tᵀQ_Ct − ωᵀCHMt) + (2u P_a e_n + 2P_a c)ᵀHMt.
  std::array<I, kMaxCertOrder> lin;  // 2u P_a e_n + 2P_a c, and Cω
  std::array<I, kMaxCertOrder> cw;
  for (int i = 0; i < n; ++i) {
    I pc(0.0), c2(0.0);
    for (int j = 0; j < n; ++j) {
      if (cf[j] != 0.0) pc += p.Pa(i, j) * cf[j];
      I cij(0.0);
      if (j >= 1) cij += p.Pa(i, j - 1);
      if (i >= 1) cij += p.Pa(i - 1, j);
      c2 += cij * W[j];
    }
    lin[i] = 2.0 * u * p.Pa(i, n - 1) + 2.0 * pc;
    cw[i] = c2;
  }
  I ahy = 2.0 * centred_quad(QC, t, n);
  for (int i = 0; i < n; ++i) ahy += (lin[i] - 2.0 * cw[i]) * hmt[i];
  const I sratio = ahy / den;
  // ∇_tψ = 2g·(K D(ρ)T)ᵀ + Mᵀa − s·MᵀP_a z, with Mᵀa = 2MᵀCMt − 2MᵀCω + Mᵀ lin and
  // MᵀP_a z = MᵀP_aMt − MᵀP_aω.
  std::array<I, kMaxCertOrder> gt;
  const std::array<I, kMaxCertOrder> mcmt = mat_vec(MCM, t, n), mpmt = mat_vec(MPM, t, n);
  for (int j = 0; j < n; ++j) {
    I ma(0.0), mpw(0.0);
    for (int i = 0; i < n; ++i) {
      ma += M[i][j] * (lin[i] - 2.0 * cw[i]);
      I pw_(0.0);
      for (int k = 0; k < n; ++k) pw_ += p.Pa(i, k) * W[k];
      mpw += M[i][j] * pw_;
    }
    gt[j] = 2.0 * g * kt[j] + 2.0 * mcmt[j] + ma - sratio * (mpmt[j] - mpw);
  }
  // ∇_ωψ = (∂z/∂ω)ᵀa = s·P_a z − a: z = D(v)ẑ − ω with ∂v/∂ω = v P_a z / zᵀP_aHy (F = 1
  // differentiated; ẑ, ρ fixed), so ∂z/∂ω = Hy(P_a z)ᵀ/zᵀP_aHy − I.
  std::array<I, kMaxCertOrder> gw;
  {
    const std::array<I, kMaxCertOrder> cmt = mat_vec(CM, t, n);
    for (int i = 0; i < n; ++i) {
      I paw(0.0);
      for (int k = 0; k < n; ++k) paw += p.Pa(i, k) * W[k];
      gw[i] = sratio * (pmt[i] - paw) - (2.0 * cmt[i] - 2.0 * cw[i] + lin[i]);
    }
  }
  // The centre t_c: ψ there for ω in its box (ω a parameter), and at the box's centre ω_c (ω a
  // variable of the mean-value form, ψ ≤ ψ(t_c, ω_c) + ∇_tψ·(t − t_c) + ∇_ωψ·(ω − ω_c)); both
  // are upper bounds, the smaller is returned. v verified on both sides of the double root.
  double zhc[kMaxCertOrder], omc[kMaxCertOrder];
  std::array<I, kMaxCertOrder> zhci, Wc;
  for (int i = 0; i < n; ++i) {
    I s(0.0);
    zhc[i] = 0;
    for (int j = 0; j < n; ++j) s += p.T(i, j) * tc[j], zhc[i] += p.T(i, j) * tcd[j];
    zhci[i] = s;
    omc[i] = 0.5 * (W[i].lower() + W[i].upper());
    Wc[i] = I(omc[i]);
  }
  I uc(0.0);
  for (int i = 0; i < n; ++i) uc += (p.K[i] * Rk[i]) * zhci[i];
  I lin_t(extra);
  for (int j = 0; j < n; ++j) lin_t += gt[j] * (t[j] - tcd[j]);
  // 2ψ/2 at t_c for ω in Wo (the root's range verified there), +inf when not verified.
  auto centre = [&](const std::array<I, kMaxCertOrder>& Wo, const double* om) {
    const double vd = hat_root(p, zhc, om, a, c);
    I Vc;
    bool found = false;
    for (double e = 1e-13; e < 1.0 && !found; e *= 10.0) {
      const double lo = std::max(a, vd * (1.0 - e)), hi = std::min(c, vd * (1.0 + e));
      if ((lo == a || hat_f(p, tc, Wo, I(lo)).upper() < 1.0) &&
          (hi == c || hat_f(p, tc, Wo, I(hi)).lower() > 1.0))
        Vc = I(lo, hi), found = true;
    }
    if (!found) return I(kInf);
    std::array<I, kMaxCertOrder> vkc, zc, Pzc;
    powers_up(Vc, n, vkc);
    for (int i = 0; i < n; ++i) zc[i] = vkc[i] * zhci[i] - Wo[i];
    for (int i = 0; i < n; ++i) {
      I s(0.0);
      for (int j = 0; j < n; ++j) s += p.Pa(i, j) * zc[j];
      Pzc[i] = s;
    }
    I psi(0.0);
    for (int i = 0; i + 1 < n; ++i) psi += Pzc[i] * zc[i + 1];
    psi += Pzc[n - 1] * uc;
    for (int i = 0; i < n; ++i)
      if (cf[i] != 0.0) psi += cf[i] * Pzc[i];
    return psi;
  };
  double best = kInf;
  const I psi_w = p.planted_bug ? I(kInf) : centre(W, omc);
  if (std::isfinite(psi_w.upper())) best = up(2.0 * psi_w + lin_t);
  const I psi_c = centre(Wc, omc);
  if (std::isfinite(psi_c.upper())) {
    I N = 2.0 * psi_c + lin_t;
    if (!p.planted_bug)
      for (int i = 0; i < n; ++i) N += gw[i] * (W[i] - omc[i]);
    best = std::min(best, up(N));
  }
  return best;
}

// A point of the box with N_a ≥ 0 (double arithmetic): ẑ = T t_c scaled onto V_P's sphere,
// ω at the centre of its box and at the corner of its box towards sign(g K_i), z = D(v)ẑ − ω
// on W's sphere.
bool box_counterexample_hat(const ProblemA& p, const Level& L, const Box& b, double d_bar) {
  const int n = p.n;
  const int io = omega_slot(n);
  Vector t(n);
  for (int i = 0; i < n; ++i) t[i] = 0.5 * (b.lo[i] + b.hi[i]);
  Vector zh = p.T * t;
  const double q = zh.dot(p.P * zh);
  if (!(q > 0)) return false;
  zh /= std::sqrt(q);
  double om[kMaxCertOrder] = {};
  for (int i = 0; i < n; ++i) om[i] = 0.5 * (b.lo[io + i] + b.hi[io + i]);
  double v = hat_root(p, zh.data(), om);
  if (!(v > 0.0)) return false;
  double z[kMaxCertOrder] = {}, vk = 1.0;
  for (int i = n - 1; i >= 0; --i) vk *= v, z[i] = vk * zh[i] - om[i];
  const double g = (p.Pa.row(n - 1) * Eigen::Map<const Vector>(z, n))(0);
  double corner[kMaxCertOrder];
  for (int i = 0; i < n; ++i) corner[i] = g * p.K[i] >= 0.0 ? b.hi[io + i] : b.lo[io + i];
  double best = point_value_a(p, z, om, L.eps, L.f_hi, d_bar);
  v = hat_root(p, zh.data(), corner);
  if (v > 0.0) {
    vk = 1.0;
    for (int i = n - 1; i >= 0; --i) vk *= v, z[i] = vk * zh[i] - corner[i];
    best = std::max(best, point_value_a(p, z, corner, L.eps, L.f_hi, d_bar));
  }
  if (best >= 0.0 && std::getenv("DHOSMC_NC_DEBUG"))
    std::fprintf(stderr, "hat counterexample: N = %g at z = (%g, %g, %g), v = %g\n", best, z[0],
                 z[1], z[2], v);
  return best >= 0.0;
}

// Box layout of the analysis path: t at 0…n−1, σ at n, v ∈ [lo[n+1], hi[n+1]] (not split).
bool contract_a(const ProblemA& p, const Level& L, Box& b) {
  if (p.hat) return contract_hat(p, L, b);
  const int n = p.n;
  const int is = n, iv = n + 1;
  std::array<I, kMaxCertOrder> t, Y;
  for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]);
  const I qt = quad(p.G, t, n);
  if (qt.lower() > 1.0 || qt.upper() < 1.0) return false;
  bool zero = true;
  for (int i = 0; i < n; ++i) {
    I z(0.0);
    for (int j = 0; j < n; ++j) z += p.T(i, j) * t[j];
    Y[i] = z + I(-L.omega[i], L.omega[i]);
    if (Y[i].lower() > 0.0 || Y[i].upper() < 0.0) zero = false;
  }
  // v's range, refined from the parent's by four bisection steps at each end.
  double lo = b.lo[iv], hi = b.hi[iv];
  if (std::isfinite(hi)) {
    double a = lo > 0.0 ? lo : hi * 1e-3, c = hi;
    for (int k = 0; k < 4; ++k) {
      const double m = std::sqrt(a * c);
      (norm_q_t(p, t, L.omega, m).upper() <= 1.0 ? c : a) = m;
    }
    hi = c;
  }
  if (!zero && std::isfinite(hi)) {
    double a = lo, c = hi;
    if (!(a > 0.0)) {
      for (double m = hi / 2.0; m > hi * 1e-6; m /= 4.0)
        if (norm_q_t(p, t, L.omega, m).lower() > 1.0) {
          a = m;
          break;
        }
    }
    if (a > 0.0) {
      for (int k = 0; k < 4; ++k) {
        const double m = std::sqrt(a * c);
        (norm_q_t(p, t, L.omega, m).lower() > 1.0 ? a : c) = m;
      }
      lo = a;
    }
  }
  b.lo[iv] = lo, b.hi[iv] = hi;
  b.lo[is] = std::max(b.lo[is], lo);
  b.hi[is] = std::min(b.hi[is], std::max(hi, L.f_hi));
  if (!(b.lo[is] <= b.hi[is])) return false;
  // σ ≥ v: no point with v ≤ σ_hi when Q(σ_hi, ·) > 1 on the box; σ = v wherever σ > f_hi: no
  // point with v ≥ σ_lo when Q(σ_lo, ·) < 1.
  if (norm_q_t(p, t, L.omega, b.hi[is]).lower() > 1.0) return false;
  if (b.lo[is] > L.f_hi && b.lo[is] > 0.0 && norm_q_t(p, t, L.omega, b.lo[is]).upper() < 1.0)
    return false;
  return true;
}

// N_0(t, σ) = tᵀS_At + 2g(t)·Σ_i K_i σ^{-(n−i)} z_i and its partial derivatives over boxes.
struct N0Parts {
  I value, dsigma;
  std::array<I, kMaxCertOrder> dt;
};

N0Parts n0_parts(const ProblemA& p, const std::array<I, kMaxCertOrder>& t, const I& sigma) {
  const int n = p.n;
  N0Parts r;
  std::array<I, kMaxCertOrder> Z, sk, St;
  I g(0.0);
  for (int i = 0; i < n; ++i) {
    I z(0.0), st(0.0);
    for (int j = 0; j < n; ++j) z += p.T(i, j) * t[j], st += p.SA[i][j] * t[j];
    Z[i] = z, St[i] = st;
    g += p.PaT[n - 1][i] * t[i];
  }
  inverse_powers(sigma, n, sk);
  I u(0.0), du(0.0);
  for (int i = 0; i < n; ++i) {
    u += (p.K[i] * sk[i]) * Z[i];
    du -= ((n - i) * p.K[i]) * (sk[i] / sigma) * Z[i];
  }
  r.value = quad(p.SA, t, n) + 2.0 * g * u;
  r.dsigma = 2.0 * g * du;
  for (int j = 0; j < n; ++j) {
    I kt(0.0);
    for (int i = 0; i < n; ++i) kt += (p.K[i] * sk[i]) * p.T(i, j);
    r.dt[j] = 2.0 * St[j] + 2.0 * p.PaT[n - 1][j] * u + 2.0 * g * kt;
  }
  return r;
}

// ∇_z V_P at z (= y) with V_P(y) ∈ Vr: implicit differentiation of Q(v, y) = 1,
// ∇v = 2v D(v⁻¹)Pẑ / ẑᵀ(HP + PH)ẑ, ẑ = D(v⁻¹)y. False when the denominator is not certified > 0.
bool norm_gradient(const ProblemA& p, const std::array<I, kMaxCertOrder>& Y, const I& Vr,
                   std::array<I, kMaxCertOrder>& grad) {
  const int n = p.n;
  std::array<I, kMaxCertOrder> sk, zh;
  inverse_powers(Vr, n, sk);
  for (int i = 0; i < n; ++i) zh[i] = Y[i] * sk[i];
  I den(0.0);
  for (int i = 0; i < n; ++i) {
    I pz(0.0);
    for (int j = 0; j < n; ++j) pz += p.P(i, j) * zh[j];
    grad[i] = 2.0 * Vr * sk[i] * pz;
  }
  for (int i = 0; i < n; ++i) {
    den += ((n - i) + (n - i)) * p.P(i, i) * boost::numeric::square(zh[i]);
    for (int j = i + 1; j < n; ++j)
      den += (2.0 * ((n - i) + (n - j)) * p.P(i, j)) * (zh[i] * zh[j]);
  }
  // At each point ẑᵀPẑ = 1 exactly, so den ∈ [den_lo, den_hi] too.
  den = boost::numeric::intersect(den, I(p.den_lo, p.den_hi));
  if (is_empty(den) || !(den.lower() > 0.0)) return false;
  for (int i = 0; i < n; ++i) grad[i] /= den;
  return true;
}

// The centred (mean-value) form of N_a's upper bound over the box: with φ(t) = N_0(t, v₀(t)),
// v₀ = V_P(Tt) (the loop on the manifold σ = v, where the large gains cancel),
//   N_a ≤ φ(t_c) + Σ_j ∇φ_j(box)(t_j − t_cj) + ∂_σN_0·(σ − v₀) + ω, d and ε terms,
// ∇φ = ∂_tN_0 + ∂_σN_0 ∇_t v₀, σ − v₀ ∈ [−L, L + max(0, f_hi − v_lo)], L = Σ_i sup|∂_i V_P| ω̄_i.
// Its overestimation is second order in the box width (the plain form's is first order, with the
// gains' large constant). +inf when a piece cannot be enclosed.
double numerator_a_centred(const ProblemA& p, const Level& L, const Box& b, double d_bar) {
  if (p.hat) return numerator_hat(p, L, b, d_bar);
  const int n = p.n;
  const int iv = n + 1;
  if (!(b.lo[iv] > 0.0) || !std::isfinite(b.hi[iv])) return kInf;
  std::array<I, kMaxCertOrder> t, tc, Y, Z, gz, gY;
  double tcd[kMaxCertOrder];
  for (int i = 0; i < n; ++i) {
    t[i] = I(b.lo[i], b.hi[i]);
    tcd[i] = 0.5 * (b.lo[i] + b.hi[i]);
    tc[i] = I(tcd[i]);
  }
  for (int i = 0; i < n; ++i) {
    I z(0.0);
    for (int j = 0; j < n; ++j) z += p.T(i, j) * t[j];
    Z[i] = z;
    Y[i] = z + I(-L.omega[i], L.omega[i]);
  }
  // v₀(t_c): the double value, verified by Q on both sides.
  Vector zc(n);
  for (int i = 0; i < n; ++i) {
    zc[i] = 0;
    for (int j = 0; j < n; ++j) zc[i] += p.T(i, j) * tcd[j];
  }
  const double vd = (*p.norm)(zc);
  if (!(vd > 0.0) || !std::isfinite(vd)) return kInf;
  const Vector none = Vector::Zero(n);
  I Vc;
  bool ok = false;
  for (double e = 1e-12; e < 1e-3 && !ok; e *= 100.0) {
    const double lo = vd * (1.0 - e), hi = vd * (1.0 + e);
    if (norm_q_t(p, tc, none, hi).upper() <= 1.0 && norm_q_t(p, tc, none, lo).lower() > 1.0)
      Vc = I(lo, hi), ok = true;
  }
  if (!ok) return kInf;
  const I Vb(b.lo[iv], b.hi[iv]);  // ⊇ v₀ over the box (ω = 0 is admissible)
  if (!norm_gradient(p, Z, Vb, gz) || !norm_gradient(p, Y, Vb, gY)) return kInf;
  const N0Parts c = n0_parts(p, tc, Vc);
  const N0Parts B = n0_parts(p, t, Vb);
  I phi = c.value;
  for (int j = 0; j < n; ++j) {
    I gv(0.0);
    for (int i = 0; i < n; ++i) gv += p.T(i, j) * gz[i];
    phi += (B.dt[j] + B.dsigma * gv) * (t[j] - tcd[j]);
  }
  // σ − v₀ and ∂_σN_0 over σ's and v₀'s hull.
  I Lw(0.0);
  for (int i = 0; i < n; ++i) Lw += I(mag(gY[i])) * L.omega[i];
  const double floor_gap = std::max(0.0, up(I(L.f_hi) - b.lo[iv]));
  const I Delta(-up(Lw), up(Lw + floor_gap));
  const I Xi(std::min(b.lo[n], b.lo[iv]), std::max(b.hi[n], b.hi[iv]));
  const I Sg(b.lo[n], b.hi[n]);
  const N0Parts X = n0_parts(p, t, Xi);
  I g(0.0);
  std::array<I, kMaxCertOrder> Pz, sk;
  for (int i = 0; i < n; ++i) {
    I s(0.0);
    for (int j = 0; j < n; ++j) s += p.PaT[i][j] * t[j];
    Pz[i] = s;
  }
  g = Pz[n - 1];
  inverse_powers(Sg, n, sk);
  I wterm(0.0);
  for (int i = 0; i < n; ++i) wterm += std::abs(p.K[i]) * I(up(sk[i])) * L.omega[i];
  I N = phi + X.dsigma * Delta + 2.0 * I(mag(g)) * (wterm + d_bar);
  for (int i = 0; i < n; ++i)
    if (L.eps[i] != 0.0) N += 2.0 * I(mag(Pz[i])) * L.eps[i];
  return up(N);
}

// A point of the box with N_a ≥ 0 (double arithmetic): its centre on zᵀP_a z = 1, ω = 0 and the
// corner that pushes u towards sign(g), σ ∈ {v, max(v, f_hi)}.
bool box_counterexample_a(const ProblemA& p, const Level& L, const Box& b, double d_bar) {
  if (p.hat) return box_counterexample_hat(p, L, b, d_bar);
  const int n = p.n;
  Vector t(n);
  for (int i = 0; i < n; ++i) t[i] = 0.5 * (b.lo[i] + b.hi[i]);
  Vector z = p.T * t;
  const double qz = z.dot(p.Pa * z);
  if (!(qz > 0)) return false;
  z /= std::sqrt(qz);
  const double g = (p.Pa.row(n - 1) * z)(0);
  double omega[kMaxCertOrder] = {}, corner[kMaxCertOrder];
  for (int i = 0; i < n; ++i) corner[i] = (g * p.K[i] >= 0.0 ? 1.0 : -1.0) * L.omega[i];
  return std::max(point_value_a(p, z.data(), omega, L.eps, L.f_hi, d_bar),
                  point_value_a(p, z.data(), corner, L.eps, L.f_hi, d_bar)) >= 0.0;
}

// The analysis norm's problem: the box (t, σ, v), v not split.
BbResult branch_and_bound_a(const ProblemA& p, const Level& L, double d_bar, long budget) {
  const int n = p.n;
  // σ is split only when the floor is active (σ ∈ [v, f]); on σ = v the centred form follows v.
  // The hat path also splits ω's box (slots n + 2 …), at a lower priority than t: at small
  // levels ω̄ is not small and v's range over ω's box keeps the enclosure wide.
  const bool floor = L.f_hi > L.v_lo;
  const int dim = p.hat ? 2 * n + 2 : floor ? n + 1 : n;
  std::array<double, kMaxDim> weight{};
  for (int i = 0; i < n; ++i) weight[i] = 1.0;
  weight[n] = floor ? 1.0 : 0.0;
  for (int i = 0; i < n; ++i) weight[omega_slot(n) + i] = p.omega_weight;
  Box b0;
  for (int i = 0; i < n; ++i) b0.lo[i] = -p.t_bound, b0.hi[i] = p.t_bound;
  b0.lo[n] = L.v_lo, b0.hi[n] = std::max(L.v_hi, L.f_hi);
  b0.lo[n + 1] = L.v_lo, b0.hi[n + 1] = L.v_hi;
  set_omega(n, L.omega, b0);
  auto bound = [&](const Box& b) {
    std::array<I, kMaxCertOrder> t;
    for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]);
    double N = numerator_a_upper(p, t, I(b.lo[n], b.hi[n]), L.omega, L.eps, d_bar);
    if (!(N < 0.0)) N = std::min(N, numerator_a_centred(p, L, b, d_bar));
    return N;
  };
  BbResult res = branch_and_bound(
      b0, dim, budget, [&](Box& b) { return contract_a(p, L, b); }, bound,
      [&](const Box& b) { return box_counterexample_a(p, L, b, d_bar); }, &weight);
  if (res.stopped && std::getenv("DHOSMC_NC_DEBUG")) {
    const Box& b = *res.stopped;
    for (int i = 0; i < (p.hat ? 2 * n + 2 : n + 2); ++i)
      std::fprintf(stderr, "[%.9g, %.9g] ", b.lo[i], b.hi[i]);
    std::array<I, kMaxCertOrder> t;
    for (int i = 0; i < n; ++i) t[i] = I(b.lo[i], b.hi[i]);
    std::fprintf(stderr, "N=%g centred=%g\n",
                 numerator_a_upper(p, t, I(b.lo[n], b.hi[n]), L.omega, L.eps, d_bar),
                 numerator_a_centred(p, L, b, d_bar));
  }
  return res;
}

struct Solver {
  Problem p;
  ProblemA pa;
  bool analysis = false;  // W = V_{P_a}, P_a ≠ P: the analysis path
  NumericCertificateOptions o;
  HomogeneousNorm norm;
  double e1chi_up = 1.0;  // ≥ e^{1−χ}
  long boxes_total = 0;
  int runs = 0;

  Solver(const Vector& K, const Matrix& P, const NumericCertificateOptions& opt,
         const Matrix* Pa = nullptr)
      : o(opt), norm(P) {
    p.n = static_cast<int>(P.rows());
    p.K = K;
    p.P = P;
    p.inv = rigorous_inverse(P);
    p.scale.resize(p.n);
    for (int i = 0; i < p.n; ++i)
      p.scale[i] = up(boost::numeric::sqrt(I(p.inv.X(i, i)) + p.inv.kappa)) * (1.0 + 1e-9);
    p.norm = &norm;
    setup_coordinates(p);
    if (o.controller == NumericController::kDelayedHosmc)
      e1chi_up = std::nextafter(std::nextafter(std::exp(1.0 - o.chi), kInf), kInf);
    if (Pa) {
      analysis = true;
      pa.n = p.n;
      pa.K = K;
      pa.P = P;
      pa.Pa = *Pa;
      pa.norm = &norm;
      pa.inv = rigorous_inverse(*Pa);
      const Vector zero = Vector::Zero(p.n);
      const double lo = sum_norm_bound_base(P, *Pa, zero, false);
      const double hi = sum_norm_bound_base(P, *Pa, zero, true);
      setup_coordinates_a(pa, lo > 0.0 && std::isfinite(hi) ? std::sqrt(lo * hi) : 1.0);
    }
  }

  Vector omega_at(double r) const {
    Vector w(p.n);
    for (int i = 0; i < p.n; ++i) w[i] = up(I(o.w_sup[i]) / pw(I(r), p.n - i));
    return w;
  }

  Level level(double r) const {
    const int n = p.n;
    Level L;
    L.r = r;
    L.omega = omega_at(r);
    L.eps.resize(n);
    for (int i = 0; i < n; ++i) L.eps[i] = up(I(o.delta_sup[i]) / pw(I(r), n - 1 - i));
    if (analysis) {
      L.v_hi = sum_norm_bound_base(p.P, pa.Pa, L.omega, true);
      L.v_lo = sum_norm_bound_base(p.P, pa.Pa, L.omega, false);
    } else {
      L.v_hi = sum_norm_sup_inv(p.P, L.omega);
      L.v_lo = sum_norm_inf(p.P, L.omega);
    }
    if (o.controller == NumericController::kHosmc) {
      L.f_hi = o.v_min > 0.0 ? up(I(o.v_min) / r) : 0.0;
    } else {
      // Razumikhin: sup{V_P(x + w) : W(x) ≤ qr} = qr·ū, ū over W's unit ball (P_a's ellipsoid).
      L.u_bar = analysis ? sum_norm_bound_base(p.P, pa.Pa, omega_at(o.q * r), true)
                         : sum_norm_sup_inv(p.P, omega_at(o.q * r));
      L.f_hi = up(I(e1chi_up) * o.q * L.u_bar);
    }
    return L;
  }

  BbResult bb(double r) {
    const Level L = level(r);
    BbResult res;
    if (!std::isfinite(L.v_hi) || !std::isfinite(L.f_hi)) return res;
    res = analysis ? branch_and_bound_a(pa, L, o.d_sup, o.box_budget)
                   : branch_and_bound(p, L, o.d_sup, o.box_budget);
    if (std::getenv("DHOSMC_NC_DEBUG"))
      std::fprintf(stderr, "bb r=%g f=%g vhi=%g cert=%d boxes=%ld N=%g\n", r, L.f_hi, L.v_hi,
                   res.certified, res.boxes, res.N_upper);
    boxes_total += res.boxes;
    ++runs;
    return res;
  }

  // The largest N over sampled points at exactly the level r: z uniform on ∂E's sphere image,
  // ω at the 2ⁿ corners and 8 random points of its box, the worst d and δ, Ψ's floors.
  double sampled(double r, int samples) const {
    if (analysis) return sampled_a(r, samples);
    const int n = p.n;
    const Level L = level(r);
    std::mt19937 gen(o.seed);
    std::normal_distribution<double> nd;
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    const Matrix U = p.P.llt().matrixU();  // P = UᵀU: z = U⁻¹s, |s| = 1 ⇒ zᵀPz = 1
    double floors[2] = {0.0, L.f_hi};
    if (o.controller == NumericController::kHosmc) floors[0] = floors[1];
    double best = -kInf;
    Vector s(n), z(n);
    double omega[kMaxCertOrder];
    for (int k = 0; k < samples; ++k) {
      for (int i = 0; i < n; ++i) s[i] = nd(gen);
      s.normalize();
      z = U.triangularView<Eigen::Upper>().solve(s);
      double g[kMaxCertOrder];
      for (int i = 0; i < n; ++i) g[i] = (p.P.row(i) * z)(0);
      const double dterm = 2.0 * std::abs(g[n - 1]) * o.d_sup;
      for (int c = 0; c < (1 << n) + 8; ++c) {
        for (int i = 0; i < n; ++i)
          omega[i] = L.omega[i] * (c < (1 << n) ? ((c >> i) & 1 ? 1.0 : -1.0) : ud(gen));
        best = std::max(best, point_value(p, z.data(), omega, L, floors, 2) + dterm);
      }
    }
    return best;
  }

  // The same on {W = r}: z uniform on P_a's sphere image; σ = max(v, f) for the ILF (its true
  // floor), σ ∈ {v, max(v, f_hi)} for the delayed law.
  double sampled_a(double r, int samples) const {
    const int n = p.n;
    const Level L = level(r);
    std::mt19937 gen(o.seed);
    std::normal_distribution<double> nd;
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    const Matrix U = pa.Pa.llt().matrixU();
    const bool ilf = o.controller == NumericController::kHosmc;
    double best = -kInf;
    Vector s(n), z(n);
    double omega[kMaxCertOrder];
    for (int k = 0; k < samples; ++k) {
      for (int i = 0; i < n; ++i) s[i] = nd(gen);
      s.normalize();
      z = U.triangularView<Eigen::Upper>().solve(s);
      for (int c = 0; c < (1 << n) + 8; ++c) {
        for (int i = 0; i < n; ++i)
          omega[i] = L.omega[i] * (c < (1 << n) ? ((c >> i) & 1 ? 1.0 : -1.0) : ud(gen));
        best = std::max(best, point_value_a(pa, z.data(), omega, L.eps, L.f_hi, o.d_sup, ilf));
      }
    }
    return best;
  }
};

// ---- Choosing P_a: a sampled proxy, NLopt (derivative-free, deterministic) --------------------
//
// Stage 1 (when P itself fails it): the margin at r → ∞, max over fixed samples z of
// N_a/zᵀ(HP_a + P_aH)z with ω = 0, ε = (0, …, δ̄_n), d = ±d̄ and σ ∈ {v, max(v, f∞)} (f∞ = 0
// for the ILF, e^{1−χ}q·max V_P(z) for the delayed law), must be < 0. Stage 2: the proxy's
// ultimate bound, max |x| on {W ≤ r_s}, r_s the smallest level (log bisection) above which the
// sampled N_a (ω at the box's corners and 0) is < 0. Only a proxy: the chosen P_a is then
// certified by the branch and bound like any other.
struct Proxy {
  const NumericCertificateOptions& o;
  Vector K;
  Matrix P;
  const HomogeneousNorm& norm;
  std::vector<Vector> s;  // fixed unit vectors (common random numbers across P_a's)
  double e1chi = 1.0;
  int evaluations = 0;

  struct Value {
    bool feasible = false;
    double margin = kInf, r_s = kInf, x_norm = kInf, J = 1e6;
    double spread = kInf;  // log(max/min of V_P on W's sampled sphere): the enclosures' cost
  };

  Value operator()(const Matrix& Pa) {
    ++evaluations;
    const int n = static_cast<int>(P.rows());
    Value val;
    Eigen::LLT<Matrix> llt(Pa);
    Matrix HP = Pa;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) HP(i, j) *= (n - i) + (n - j);
    if (llt.info() != Eigen::Success || Eigen::LLT<Matrix>(HP).info() != Eigen::Success ||
        !Pa.allFinite())
      return val;
    ProblemA p;
    p.n = n, p.K = K, p.P = P, p.Pa = Pa, p.norm = &norm;
    const Matrix U = llt.matrixU();
    std::vector<Vector> Z(s.size());
    std::vector<double> den(s.size());
    double vmax = 0, vmin = kInf;
    for (std::size_t k = 0; k < s.size(); ++k) {
      Z[k] = U.triangularView<Eigen::Upper>().solve(s[k]);
      den[k] = Z[k].dot(HP * Z[k]);
      const double vk = norm(Z[k]);
      vmax = std::max(vmax, vk), vmin = std::min(vmin, vk);
    }
    val.spread = std::log(vmax / vmin);
    const bool ilf = o.controller == NumericController::kHosmc;
    Vector eps_inf = Vector::Zero(n);
    eps_inf[n - 1] = o.delta_sup[n - 1];
    const double f_inf = ilf ? 0.0 : e1chi * o.q * vmax;
    const double zero[kMaxCertOrder] = {};
    val.margin = -kInf;
    for (std::size_t k = 0; k < s.size(); ++k)
      val.margin = std::max(val.margin,
                            point_value_a(p, Z[k].data(), zero, eps_inf, f_inf, o.d_sup) / den[k]);
    if (!(val.margin < 0.0)) {
      val.J = 100.0 + std::min(val.margin, 1e3);
      return val;
    }
    auto decreasing = [&](double r) {
      Vector om(n), eps(n), omq(n);
      for (int i = 0; i < n; ++i) {
        om[i] = o.w_sup[i] / std::pow(r, n - i);
        omq[i] = o.w_sup[i] / std::pow(o.q * r, n - i);
        eps[i] = o.delta_sup[i] / std::pow(r, n - 1 - i);
      }
      double omega[kMaxCertOrder];
      double f = ilf ? o.v_min / r : 0.0;
      if (!ilf) {
        double ub = 0;
        Vector y(n);
        for (std::size_t k = 0; k < s.size(); ++k)
          for (int c = 0; c < (1 << n); ++c) {
            for (int i = 0; i < n; ++i) y[i] = Z[k][i] + ((c >> i) & 1 ? omq[i] : -omq[i]);
            ub = std::max(ub, norm(y));
          }
        f = e1chi * o.q * ub;
      }
      for (std::size_t k = 0; k < s.size(); ++k)
        for (int c = 0; c <= (1 << n); ++c) {
          for (int i = 0; i < n; ++i)
            omega[i] = c == (1 << n) ? 0.0 : ((c >> i) & 1 ? om[i] : -om[i]);
          if (point_value_a(p, Z[k].data(), omega, eps, f, o.d_sup) >= 0.0) return false;
        }
      return true;
    };
    double hi = o.r_max, lo = o.r_max * 1e-12;
    if (!decreasing(hi)) {
      val.J = 50.0;
      return val;
    }
    if (decreasing(lo)) {
      hi = lo;
    } else {
      for (int it = 0; it < 14; ++it) {
        const double m = std::sqrt(lo * hi);
        (decreasing(m) ? hi : lo) = m;
      }
    }
    val.feasible = true;
    val.r_s = hi;
    const Matrix X = llt.solve(Matrix::Identity(n, n));
    Matrix DXD(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) DXD(i, j) = std::pow(hi, n - i) * X(i, j) * std::pow(hi, n - j);
    val.x_norm =
        std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Matrix>(DXD, Eigen::EigenvaluesOnly)
                                    .eigenvalues()
                                    .maxCoeff()));
    val.J = std::log(val.x_norm);
    return val;
  }
};

constexpr double kSpreadWeight = 0.25;

struct Choice {
  Matrix Pa;
  bool optimized = false;
  double margin = 0, margin_design = 0, proxy_x = 0, proxy_x_design = 0;
  int evaluations = 0;
  double seconds = 0;
};

// P_a = S L Lᵀ S, S = diag(√P_ii), L lower triangular (the entries scaled to O(1)); the start is
// P itself, so the result is P unless the proxy finds better.
Choice choose_analysis_matrix(const Vector& K, const Matrix& P,
                              const NumericCertificateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(P.rows());
  const HomogeneousNorm norm(P);
  Proxy proxy{o, K, P, norm, {}, 1.0, 0};
  if (o.controller == NumericController::kDelayedHosmc) proxy.e1chi = std::exp(1.0 - o.chi);
  std::mt19937 gen(o.seed);
  std::normal_distribution<double> nd;
  for (int k = 0; k < o.optimize_samples; ++k) {
    Vector v(n);
    for (int i = 0; i < n; ++i) v[i] = nd(gen);
    proxy.s.push_back(v.normalized());
  }
  Vector S(n);
  for (int i = 0; i < n; ++i) S[i] = std::sqrt(P(i, i));
  const Matrix C = S.cwiseInverse().asDiagonal() * P * S.cwiseInverse().asDiagonal();
  const Matrix L0 = C.llt().matrixL();
  std::vector<double> x0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) x0.push_back(L0(i, j));
  auto to_matrix = [&](const std::vector<double>& x) {
    Matrix L = Matrix::Zero(n, n);
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) L(i, j) = x[k++];
    return Matrix(S.asDiagonal() * (L * L.transpose()) * S.asDiagonal());
  };
  const Proxy::Value v0 = proxy(P);
  Choice ch;
  ch.Pa = P;
  ch.margin = ch.margin_design = v0.margin;
  ch.proxy_x = ch.proxy_x_design = v0.x_norm;
  std::vector<double> x = x0;
  struct Objective {
    Proxy* proxy;
    const std::function<Matrix(const std::vector<double>&)>* to_matrix;
    bool margin_stage;
    double margin_cap;  // stage 2: J is penalized above it (the branch and bound needs a margin)
  };
  const std::function<Matrix(const std::vector<double>&)> tm = to_matrix;
  auto stage = [&](bool margin_stage, double cap) {
    nlopt::opt opt(nlopt::LN_NELDERMEAD, static_cast<unsigned>(x.size()));
    opt.set_initial_step(std::vector<double>(x.size(), 0.1));
    opt.set_maxeval(o.optimize_evaluations);
    opt.set_xtol_rel(1e-5);
    Objective obj{&proxy, &tm, margin_stage, cap};
    opt.set_min_objective(
        [](unsigned m, const double* xx, double*, void* data) {
          const Objective& ob = *static_cast<const Objective*>(data);
          const Proxy::Value v = (*ob.proxy)((*ob.to_matrix)(std::vector<double>(xx, xx + m)));
          // Stage 1 also keeps V_P's spread on W's sphere small (the enclosures widen with it).
          if (ob.margin_stage) return v.J >= 1e6 ? 1e3 : v.margin + kSpreadWeight * v.spread;
          return v.margin > ob.margin_cap ? std::max(v.J, 50.0) + v.margin - ob.margin_cap : v.J;
        },
        &obj);
    double fx = 0;
    try {
      opt.optimize(x, fx);
    } catch (const nlopt::roundoff_limited&) {
    } catch (const std::invalid_argument&) {
    }
    return fx;
  };
  // Stage 1: the best margin m₁; stage 2 keeps half of it.
  const double m1 = stage(true, 0.0);
  stage(false, m1 < 0.0 ? 0.5 * m1 : 0.0);
  const Matrix Pa = to_matrix(x);
  const Proxy::Value v = proxy(Pa);
  if (v.feasible && (!v0.feasible || v.x_norm < v0.x_norm)) {
    ch.Pa = Pa;
    ch.optimized = true;
    ch.margin = v.margin;
    ch.proxy_x = v.x_norm;
  }
  ch.evaluations = proxy.evaluations;
  ch.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ch;
}

// The search for r* below r_max, where the branch and bound certified (hi, hi_res on entry):
// on return hi is the smallest level found certified, hi_res its run, c.r_lower the largest
// sampled level with N ≥ 0.
void search_below(Solver& S, const NumericCertificateOptions& o, NumericCertificate& c, double& hi,
                  BbResult& hi_res) {
  const BbResult top = hi_res;
  double lo = 0.0;
  // Sampled descent: the largest level (by factors of 2) with a sampled point N ≥ 0.
  for (double r = o.r_max / 2.0; r > o.r_max * 1e-15; r /= 2.0) {
    if (S.sampled(r, o.samples) >= 0.0) {
      lo = r;
      break;
    }
  }
  if (lo == 0.0) {
    // No sampled failure: walk the branch and bound down.
    for (double r = o.r_max / 16.0; r > o.r_max * 1e-15; r /= 16.0) {
      BbResult b = S.bb(r);
      if (!b.certified) {
        lo = r;
        break;
      }
      hi = r, hi_res = b;
    }
  } else {
    c.r_lower = lo;
    for (hi = 2.0 * lo; hi < o.r_max; hi *= 2.0) {
      hi_res = S.bb(hi);
      if (hi_res.certified) break;
      lo = hi;
    }
    if (hi >= o.r_max) hi = o.r_max, hi_res = top;
  }
  while (lo > 0.0 && hi / lo > 1.0 + o.rel_tol) {
    const double mid = std::sqrt(lo * hi);
    if (S.sampled(mid, o.samples) >= 0.0) {
      lo = mid;
      c.r_lower = std::max(c.r_lower, mid);
      continue;
    }
    BbResult b = S.bb(mid);
    if (b.certified)
      hi = mid, hi_res = b;
    else
      lo = mid;
  }
}

void check_sups(const Vector& v, int n, const char* name) {
  if (v.size() != n)
    raise_error(InputError(std::string(name) + " has " + std::to_string(v.size()) +
                           " entries, expected " + std::to_string(n)));
  for (int i = 0; i < n; ++i)
    if (!(v[i] >= 0.0) || !std::isfinite(v[i]))
      raise_error(InputError(std::string(name) + " must be finite and >= 0"));
}

}  // namespace

NumericCertificate numeric_certificate(const Vector& K, const Matrix& P,
                                       const NumericCertificateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const HomogeneousNorm check(P);  // P ≻ 0, PG + GP ≻ 0, square, symmetric
  const int n = check.order();
  if (n > kMaxCertOrder)
    raise_error(InputError("the numeric certificate handles n <= " + std::to_string(kMaxCertOrder) +
                           ", got n = " + std::to_string(n)));
  if (K.size() != n || !K.allFinite())
    raise_error(InputError("K must have " + std::to_string(n) + " finite entries"));
  NumericCertificateOptions o = options;
  check_sups(o.w_sup, n, "w_sup");
  check_sups(o.delta_sup, n, "delta_sup");
  if (!(o.d_sup >= 0.0) || !std::isfinite(o.d_sup))
    raise_error(InputError("d_sup must be finite and >= 0"));
  if (!(o.r_max > 0.0) || !std::isfinite(o.r_max)) raise_error(InputError("r_max must be > 0"));
  if (!(o.rel_tol > 0.0) || !(o.rel_tol < 1.0))
    raise_error(InputError("rel_tol must be in (0, 1)"));
  if (o.controller == NumericController::kHosmc) {
    if (!(o.v_min >= 0.0) || !std::isfinite(o.v_min))
      raise_error(InputError("v_min must be finite and >= 0"));
  } else {
    if (!(o.chi > 1.0) || !std::isfinite(o.chi)) raise_error(InputError("chi must be > 1"));
    if (!(o.eta > 0.0) || !std::isfinite(o.eta)) raise_error(InputError("eta must be > 0"));
    // q → 1 keeps the floor e^{1−χ}qū below v, so ρ = 1 at large r (the ILF law's bound); any
    // q > 1 proves attraction (docs/certificate.md), e^{(χ−1)/2} halfway.
    if (o.q == 0.0) o.q = std::exp(0.5 * (o.chi - 1.0));
    if (!(o.q >= 1.0) || !std::isfinite(o.q)) raise_error(InputError("q must be >= 1"));
  }

  NumericCertificate c;
  c.n = n;
  c.q = o.q;
  c.P_a = P;
  Matrix Pa;
  if (o.analysis == AnalysisNorm::kGiven) {
    if (o.P_a.rows() != n || o.P_a.cols() != n)
      raise_error(InputError("P_a must be " + std::to_string(n) + "x" + std::to_string(n) +
                             ", got " + std::to_string(o.P_a.rows()) + "x" +
                             std::to_string(o.P_a.cols())));
    try {
      const HomogeneousNorm check_a(o.P_a);
    } catch (const InputError& e) {
      raise_error(InputError(std::string("P_a: ") + e.what()));
    }
    Pa = o.P_a;
    c.analysis = "given";
  } else if (o.analysis == AnalysisNorm::kOptimized) {
    if (o.optimize_samples < 10 || o.optimize_samples > 100000)
      raise_error(InputError("optimize_samples must be in [10, 100000]"));
    if (o.optimize_evaluations < 1 || o.optimize_evaluations > 1000000)
      raise_error(InputError("optimize_evaluations must be in [1, 1000000]"));
    const Choice ch = choose_analysis_matrix(K, P, o);
    c.margin_sampled = ch.margin;
    c.margin_design = ch.margin_design;
    c.proxy_x = ch.proxy_x;
    c.proxy_x_design = ch.proxy_x_design;
    c.optimize_evaluations = ch.evaluations;
    c.optimize_seconds = ch.seconds;
    if (std::getenv("DHOSMC_NC_DEBUG"))
      std::fprintf(stderr, "choice: optimized=%d margin=%g (P %g) proxy=%g (P %g) evals=%d %gs\n",
                   ch.optimized, ch.margin, ch.margin_design, ch.proxy_x, ch.proxy_x_design,
                   ch.evaluations, ch.seconds);
    if (ch.optimized) {
      Pa = ch.Pa;
      c.analysis = "optimized";
    }
  }
  const bool analysis = Pa.size() > 0 && Pa != P;
  if (analysis) c.P_a = Pa;
  Solver S(K, P, o, analysis ? &Pa : nullptr);
  auto finish = [&](NumericCertificate& r) -> NumericCertificate& {
    r.boxes_total = S.boxes_total;
    r.bb_runs = S.runs;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };

  BbResult top = S.bb(o.r_max);
  if (!top.certified) {
    c.reason =
        "not ISS-certified at that size: the level sets are not proven decreasing even at "
        "V = r_max = " +
        std::to_string(o.r_max) +
        " (at large V only d_sup and delta_sup_n remain: they are not dominated)";
    return finish(c);
  }
  double hi = o.r_max;
  BbResult hi_res = top;
  if (!o.level_only) search_below(S, o, c, hi, hi_res);
  c.certified = true;
  c.r_star = hi;
  c.boxes = hi_res.boxes;
  c.N_upper = hi_res.N_upper;
  c.N_sampled = o.level_only ? -kInf : S.sampled(hi, o.samples);
  c.gap = c.r_lower > 0.0 ? c.r_star / c.r_lower : kInf;
  const Level L = S.level(hi);
  c.floor_bound = L.f_hi;
  c.u_bar = L.u_bar;
  // Extents of {W ≤ r*} = D(r*){zᵀP_a z ≤ 1} (P_a = P: V's), with X̃'s error bound κ.
  const Inverse& inv = analysis ? S.pa.inv : S.p.inv;
  const double kappa = inv.kappa;
  c.x_max.resize(n);
  Matrix DXD(n, n);
  double dmax = 0;
  for (int i = 0; i < n; ++i) {
    const double ri = std::pow(hi, n - i);
    dmax = std::max(dmax, ri);
    c.x_max[i] = up(boost::numeric::sqrt(I(inv.X(i, i)) + kappa) * pw(I(hi), n - i));
    for (int j = 0; j < n; ++j) DXD(i, j) = ri * inv.X(i, j) * std::pow(hi, n - j);
  }
  const double lmax =
      Eigen::SelfAdjointEigenSolver<Matrix>(DXD, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  // Eigenvalue error ≤ ~n·ε‖DXD‖ (backward stable), widened generously, plus κ·max D².
  c.x_norm_max = std::sqrt(lmax * (1.0 + 1e-10) + kappa * dmax * dmax) * (1.0 + 1e-12);
  return finish(c);
}

std::string numeric_certificate_summary(const NumericCertificate& c) {
  char buf[1024];
  if (!c.certified) {
    std::snprintf(buf, sizeof buf, "numeric certificate: NOT certified: %s\n", c.reason.c_str());
    return buf;
  }
  std::string s;
  std::snprintf(buf, sizeof buf,
                "numeric certificate (continuous-time loop): limsup V <= r* = %.6g, limsup |x| <= "
                "%.6g\n  max |x_i| on {V <= r*}:",
                c.r_star, c.x_norm_max);
  s += buf;
  for (int i = 0; i < c.x_max.size(); ++i) {
    std::snprintf(buf, sizeof buf, " %.6g", c.x_max[i]);
    s += buf;
  }
  std::snprintf(
      buf, sizeof buf,
      "\n  sampled lower level r = %.6g (gap r*/r = %.4g); at r*: sup N <= %.6g "
      "(certified), sampled max %.6g\n  branch and bound: %ld boxes at r*, %ld in %d runs, "
      "%.3g s\n",
      c.r_lower, c.gap, c.N_upper, c.N_sampled, c.boxes, c.boxes_total, c.bb_runs, c.seconds);
  s += buf;
  if (c.analysis != "design" || c.optimize_evaluations > 0) {
    std::snprintf(buf, sizeof buf, "  analysis norm W = V_{P_a}, P_a %s:",
                  c.analysis == "design" ? "= P (design)" : c.analysis.c_str());
    s += buf;
    for (int i = 0; i < c.P_a.rows(); ++i) {
      s += i == 0 ? " [" : "; ";
      for (int j = 0; j < c.P_a.cols(); ++j) {
        std::snprintf(buf, sizeof buf, "%s%.6g", j ? ", " : "", c.P_a(i, j));
        s += buf;
      }
    }
    s += "]\n";
    if (c.optimize_evaluations > 0) {
      std::snprintf(buf, sizeof buf,
                    "  chosen by a sampled proxy (%d evaluations, %.3g s): margin at large V %.4g "
                    "(P: %.4g), proxy max |x| %.4g (P: %.4g)\n",
                    c.optimize_evaluations, c.optimize_seconds, c.margin_sampled, c.margin_design,
                    c.proxy_x, c.proxy_x_design);
      s += buf;
    }
  }
  return s;
}

namespace numeric_certificate_detail {

Range enclose_norm(const Matrix& P, const Vector& lo, const Vector& hi) {
  const int n = static_cast<int>(P.rows());
  std::array<I, kMaxCertOrder> Y;
  for (int i = 0; i < n; ++i) Y[i] = I(lo[i], hi[i]);
  auto Q = [&](double s) {
    std::array<I, kMaxCertOrder> W;
    for (int i = 0; i < n; ++i) W[i] = Y[i] / pw(I(s), n - i);
    return quad(P, W, n) - 1.0;
  };
  Range r;
  // Upper: V(y) ≤ s for all y in the box when sup Q(s, ·) ≤ 0.
  double a = 1.0;
  while (Q(a).upper() > 0.0) a *= 2.0;
  double b = a;
  while (b > 1e-300 && Q(b / 2.0).upper() <= 0.0) b /= 2.0;
  double l = b / 2.0, h = b;  // Q(l) fails, Q(h) passes
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (l + h);
    (Q(m).upper() <= 0.0 ? h : l) = m;
  }
  r.hi = h;
  // Lower: V(y) > s for all y in the box when inf Q(s, ·) > 0.
  double s = h;
  while (s > 1e-300 && !(Q(s).lower() > 0.0)) s /= 2.0;
  if (!(Q(s).lower() > 0.0)) {
    r.lo = 0.0;
    return r;
  }
  l = s, h = 2.0 * s;  // Q(l) passes (lower > 0), Q(h) not known
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (l + h);
    (Q(m).lower() > 0.0 ? l : h) = m;
  }
  r.lo = l;
  return r;
}

double sum_norm_sup(const Matrix& P, const Vector& omega) {
  return sum_norm_sup_inv(P, omega);
}

double sum_norm_sup(const Matrix& P, const Matrix& P_a, const Vector& omega) {
  return sum_norm_bound_base(P, P_a, omega, true);
}

double sum_norm_inf(const Matrix& P, const Matrix& P_a, const Vector& omega) {
  return sum_norm_bound_base(P, P_a, omega, false);
}

double numerator_point_a(const Vector& K, const Matrix& P_a, const Vector& z, const Vector& omega,
                         double sigma, const Vector& eps_bar, double d_bar) {
  ProblemA p;
  p.n = static_cast<int>(P_a.rows());
  p.K = K;
  p.Pa = P_a;
  return numerator_a_point(p, z.data(), omega.data(), sigma, eps_bar, d_bar);
}

namespace {
ProblemA make_problem_a(const Vector& K, const Matrix& P, const Matrix& P_a, bool hat = false) {
  ProblemA p;
  p.hat = hat;
  p.n = static_cast<int>(P.rows());
  p.K = K;
  p.P = P;
  p.Pa = P_a;
  setup_coordinates_a(p, 1.0);
  return p;
}
}  // namespace

Matrix coordinates_a(const Vector& K, const Matrix& P, const Matrix& P_a) {
  return make_problem_a(K, P, P_a).T;
}

namespace {
// The centred enclosure of N_a over one box, after the branch and bound's contraction (v's range
// over the box), in W's coordinates or (hat) V_P's; -inf when the box holds no admissible point.
double numerator_upper_box(const Vector& K, const Matrix& P, const Matrix& P_a, bool hat,
                           int contractions, const Vector& t_lo, const Vector& t_hi,
                           const Vector& omega_bar, const Vector& eps_bar, double d_bar,
                           double f_hi, const Vector* omega_lo = nullptr,
                           const Vector* omega_hi = nullptr, bool planted_bug = false) {
  ProblemA p = make_problem_a(K, P, P_a, hat);
  p.planted_bug = planted_bug;
  const HomogeneousNorm norm(P);
  p.norm = &norm;
  const int n = p.n;
  Level L;
  L.omega = omega_bar, L.eps = eps_bar, L.f_hi = f_hi;
  L.v_lo = sum_norm_bound_base(P, P_a, omega_bar, false);
  L.v_hi = sum_norm_bound_base(P, P_a, omega_bar, true);
  Box b;
  for (int i = 0; i < n; ++i) b.lo[i] = t_lo[i], b.hi[i] = t_hi[i];
  b.lo[n] = L.v_lo, b.hi[n] = std::max(L.v_hi, f_hi);
  b.lo[n + 1] = L.v_lo, b.hi[n + 1] = L.v_hi;
  set_omega(n, omega_bar, b);
  if (omega_lo && omega_hi)
    for (int i = 0; i < n; ++i)
      b.lo[omega_slot(n) + i] = (*omega_lo)[i], b.hi[omega_slot(n) + i] = (*omega_hi)[i];
  for (int k = 0; k < contractions; ++k)
    if (!contract_a(p, L, b)) return -kInf;
  return numerator_a_centred(p, L, b, d_bar);
}
}  // namespace

double numerator_upper_a_centred(const Vector& K, const Matrix& P, const Matrix& P_a,
                                 const Vector& t_lo, const Vector& t_hi, const Vector& omega_bar,
                                 const Vector& eps_bar, double d_bar, double f_hi) {
  return numerator_upper_box(K, P, P_a, false, 8, t_lo, t_hi, omega_bar, eps_bar, d_bar, f_hi);
}

Matrix coordinates_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a) {
  return make_problem_a(K, P, P_a, true).T;
}

double numerator_upper_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a,
                             const Vector& t_lo, const Vector& t_hi, const Vector& omega_bar,
                             const Vector& eps_bar, double d_bar, double f_hi) {
  return numerator_upper_box(K, P, P_a, true, 4, t_lo, t_hi, omega_bar, eps_bar, d_bar, f_hi);
}

double numerator_upper_a_hat(const Vector& K, const Matrix& P, const Matrix& P_a,
                             const Vector& t_lo, const Vector& t_hi, const Vector& omega_lo,
                             const Vector& omega_hi, const Vector& omega_bar, const Vector& eps_bar,
                             double d_bar, double f_hi, bool planted_bug) {
  return numerator_upper_box(K, P, P_a, true, 4, t_lo, t_hi, omega_bar, eps_bar, d_bar, f_hi,
                             &omega_lo, &omega_hi, planted_bug);
}

double numerator_upper_a(const Vector& K, const Matrix& P, const Matrix& P_a, const Vector& t_lo,
                         const Vector& t_hi, double sigma_lo, double sigma_hi,
                         const Vector& omega_bar, const Vector& eps_bar, double d_bar) {
  const ProblemA p = make_problem_a(K, P, P_a);
  std::array<I, kMaxCertOrder> t;
  for (int i = 0; i < p.n; ++i) t[i] = I(t_lo[i], t_hi[i]);
  return numerator_a_upper(p, t, I(sigma_lo, sigma_hi), omega_bar, eps_bar, d_bar);
}

Matrix coordinates(const Vector& K, const Matrix& P) {
  Problem p;
  p.n = static_cast<int>(P.rows());
  p.K = K;
  p.P = P;
  setup_coordinates(p);
  return p.T;
}

double numerator_upper(const Vector& K, const Matrix& P, const Vector& t_lo, const Vector& t_hi,
                       const Vector& D_lo, const Vector& D_hi, double rho_lo, double rho_hi,
                       const Vector& eps_bar, double d_bar) {
  Problem p;
  p.n = static_cast<int>(P.rows());
  p.K = K;
  p.P = P;
  setup_coordinates(p);
  std::array<I, kMaxCertOrder> t, D;
  for (int i = 0; i < p.n; ++i) t[i] = I(t_lo[i], t_hi[i]), D[i] = I(D_lo[i], D_hi[i]);
  return up(numerator(p, t, D, I(rho_lo, rho_hi), eps_bar, d_bar));
}

double numerator_point(const Vector& K, const Matrix& P, const Vector& z, const Vector& zh,
                       double rho, const Vector& eps_bar, double d_bar) {
  Problem p;
  p.n = static_cast<int>(P.rows());
  p.K = K;
  p.P = P;
  return numerator_double(p, z.data(), zh.data(), rho, eps_bar, d_bar);
}

}  // namespace numeric_certificate_detail
}  // namespace dhosmc
