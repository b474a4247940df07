#include "dhosmc/design/homogeneous_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "../detail/binary128.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

// The construction is numerically delicate: X spans ~30 orders of magnitude at n = 10 and the
// margins "+1" of the diagonal entries are far below double (and long double) resolution, so the
// result in double precision is wrong from n ≈ 8 on. It therefore runs in binary128 (__float128,
// soft-float arithmetic of libgcc, ~34 digits) with an LDLᵀ factorization (no square roots).
using Quad = detail::Binary128;

// Square matrix of order n, row-major, in precision T.
template <class T>
struct Square {
  explicit Square(int n) : n(n), a(static_cast<std::size_t>(n) * n, T(0)) {}
  T& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * n + j]; }
  T operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * n + j]; }
  int n;
  std::vector<T> a;
};

// Unit lower-triangular L and diagonal D with M = L D Lᵀ, grown one row at a time.
template <class T>
struct Ldl {
  explicit Ldl(int n) : L(n), d(n, T(0)) {}
  // w = L⁻¹ v (leading k entries).
  std::vector<T> forward(const std::vector<T>& v, int k) const {
    std::vector<T> w(v.begin(), v.begin() + k);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < i; ++j) w[i] -= L(i, j) * w[j];
    return w;
  }
  // vᵀ M⁻¹ v = Σ w_k² / d_k over the leading k×k block.
  T inverse_form(const std::vector<T>& v, int k) const {
    const std::vector<T> w = forward(v, k);
    T s = 0;
    for (int i = 0; i < k; ++i) s += w[i] * w[i] / d[i];
    return s;
  }
  // Append row k: off-diagonal column v (length k) and diagonal entry m.
  void append(const std::vector<T>& v, T m, int k) {
    const std::vector<T> w = forward(v, k);
    T s = m;
    for (int j = 0; j < k; ++j) {
      L(k, j) = w[j] / d[j];
      s -= w[j] * L(k, j);
    }
    L(k, k) = 1;
    d[k] = s;
  }
  Square<T> L;
  std::vector<T> d;
};

template <class T>
struct Raw {
  std::vector<T> K;
  Square<T> P, X;
  bool positive = true;  // every pivot of X and XG + GX stayed > 0
};

// docs/paper-facts.md §1, in precision T, for the time-tuning parameter rho.
template <class T>
Raw<T> construct(int n, T rho) {
  std::vector<T> g(n);  // G = ρ diag(n, …, 1)
  for (int i = 0; i < n; ++i) g[i] = rho * T(weight(n, i));
  Square<T> X(n), Z(n);  // Z = XG + GX
  Ldl<T> fx(n), fz(n);
  X(0, 0) = 1;
  Z(0, 0) = 2 * g[0];
  fx.append({}, X(0, 0), 0);
  fz.append({}, Z(0, 0), 0);
  for (int i = 1; i < n; ++i) {  // adding state i (0-based) to the leading i×i block
    // New column c: make rows 0..i−1 of column i−1 of (A + G)X + X(A + G)ᵀ vanish.
    std::vector<T> c(i), z(i);
    c[i - 1] = -Z(i - 1, i - 1) / 2;
    for (int j = i - 2; j >= 0; --j) c[j] = -(X(j + 1, i - 1) + (g[j] + g[i - 1]) * X(j, i - 1));
    for (int j = 0; j < i; ++j) z[j] = (g[j] + g[i]) * c[j];  // new column of XG + GX
    // λ = max(cᵀX⁻¹c + 1, zᵀZ⁻¹z/(2g) + 1) keeps X ≻ 0 and XG + GX ≻ 0 (Schur complements).
    const T lambda1 = fx.inverse_form(c, i) + 1;
    const T lambda2 = fz.inverse_form(z, i) / (2 * g[i]) + 1;
    const T lambda = lambda1 > lambda2 ? lambda1 : lambda2;
    for (int j = 0; j < i; ++j) {
      X(j, i) = X(i, j) = c[j];
      Z(j, i) = Z(i, j) = z[j];
    }
    X(i, i) = lambda;
    Z(i, i) = 2 * lambda * g[i];
    fx.append(c, X(i, i), i);
    fz.append(z, Z(i, i), i);
  }
  Raw<T> r{std::vector<T>(n), Square<T>(n), X};
  for (int i = 0; i < n; ++i) r.positive = r.positive && fx.d[i] > 0 && fz.d[i] > 0;

  // M = (A + G)X + X(A + G)ᵀ vanishes except in its last row/column; y = KX cancels those:
  // y_j = −M_{n,j} (j < n), y_n = −M_{n,n}/2, with M_{n,j} = g_n X_{n,j} + X_{n,j+1} + X_{n,j} g_j.
  std::vector<T> y(n);
  for (int j = 0; j < n; ++j) {
    const T AX = T(0);  // row n of A is zero
    const T XA = j + 1 < n ? X(n - 1, j + 1) : T(0);
    const T M = AX + XA + (g[n - 1] + g[j]) * X(n - 1, j);
    y[j] = j + 1 < n ? -M : -M / 2;
  }
  // K = X⁻¹y and the columns of P = X⁻¹ by LDLᵀ solves.
  auto solve = [&](std::vector<T> v) {
    std::vector<T> w = fx.forward(v, n);
    for (int i = 0; i < n; ++i) w[i] /= fx.d[i];
    for (int i = n - 1; i >= 0; --i)
      for (int j = i + 1; j < n; ++j) w[i] -= fx.L(j, i) * w[j];
    return w;
  };
  r.K = solve(y);
  for (int k = 0; k < n; ++k) {
    std::vector<T> e(n, T(0));
    e[k] = 1;
    const std::vector<T> col = solve(e);
    for (int i = 0; i < n; ++i) r.P(i, k) = col[i];
  }
  return r;
}

template <class T>
double to_double(T v) {
  return static_cast<double>(v);
}

// Largest relative change of the entries of K and P (row-scaled) between two runs.
double relative_change(const Raw<Quad>& a, const Raw<Quad>& b) {
  const int n = static_cast<int>(a.K.size());
  double worst = 0, kmax = 0;
  for (int i = 0; i < n; ++i) kmax = std::max(kmax, std::abs(to_double(a.K[i])));
  for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(to_double(a.K[i] - b.K[i])) / kmax);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double s = std::sqrt(std::abs(to_double(a.P(i, i))) * std::abs(to_double(a.P(j, j))));
      worst = std::max(worst, std::abs(to_double(a.P(i, j) - b.P(i, j))) / s);
    }
  return worst;
}

// A certified answer to "is the symmetric M ≻ 0?" for M = S A S, S = diag(s) (exact powers of
// two) and A given in binary128 (exactly: the entries checked below are doubles times small
// integers). Cholesky in binary128: the computed R is exact for M + E, |E| ≤ γ_{m+1}|Rᵀ||R|
// (Demmel), and λmin(RᵀR) ≥ 1/‖R⁻¹‖_F², so M ≻ 0 when that bound (halved for the rounding of
// R⁻¹) exceeds ‖E‖_F. Returns the bound 1/‖R⁻¹‖_F² on λmin(M) (an estimate within a factor m),
// or ≤ 0 if not certified.
Quad abs_q(Quad v) {
  return v < 0 ? -v : v;
}
Quad sqrt_q(Quad v) {  // Newton from the double root (no libquadmath)
  Quad x = std::sqrt(static_cast<double>(v));
  for (int i = 0; i < 2; ++i) x = (x + v / x) / 2;
  return x;
}

double certified_lambda_min(const Square<Quad>& A, const std::vector<Quad>& s) {
  const int m = A.n;
  Square<Quad> R(m);  // upper triangular, M = RᵀR
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i <= j; ++i) {
      Quad v = s[i] * A(i, j) * s[j];
      for (int k = 0; k < i; ++k) v -= R(k, i) * R(k, j);
      if (i < j) {
        R(i, j) = v / R(i, i);
      } else {
        if (!(v > 0)) return -1;
        R(j, j) = sqrt_q(v);
      }
    }
  }
  Square<Quad> Ri(m);  // R⁻¹, upper triangular
  for (int j = m - 1; j >= 0; --j) {
    Ri(j, j) = 1 / R(j, j);
    for (int i = j - 1; i >= 0; --i) {
      Quad v = 0;
      for (int k = i + 1; k <= j; ++k) v += R(i, k) * Ri(k, j);
      Ri(i, j) = -v / R(i, i);
    }
  }
  Quad inv_f2 = 0, abs_f2 = 0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      inv_f2 += Ri(i, j) * Ri(i, j);
      Quad e = 0;  // (|Rᵀ||R|)_ij
      for (int k = 0; k <= std::min(i, j); ++k) e += abs_q(R(k, i)) * abs_q(R(k, j));
      abs_f2 += e * e;
    }
  const double u = std::ldexp(1.0, -113), gamma = (m + 1) * u / (1 - (m + 1) * u);
  const double lower = static_cast<double>(1 / inv_f2);
  const double error = 2 * gamma * std::sqrt(static_cast<double>(abs_f2));
  return 0.5 * lower > error ? lower : -1;
}

// The power-of-two scaling s_i ≈ M_ii^{-1/2} (a dilation D_r(c) is the same up to a constant
// for the graded matrices of this design; powers of two keep S M S exact).
std::vector<Quad> jacobi_scaling(const Square<Quad>& M) {
  std::vector<Quad> s(M.n);
  for (int i = 0; i < M.n; ++i) {
    const double d = static_cast<double>(M(i, i));
    s[i] = d > 0 ? std::ldexp(1.0, -static_cast<int>(std::lround(std::log2(d) / 2))) : 1.0;
  }
  return s;
}

// λmin bounds of P and PG + GP for P given in binary128 (certified_lambda_min of each).
std::pair<double, double> definiteness(const Square<Quad>& P) {
  const int n = P.n;
  Square<Quad> PG(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) PG(i, j) = P(i, j) * Quad(weight(n, i) + weight(n, j));
  return {certified_lambda_min(P, jacobi_scaling(P)), certified_lambda_min(PG, jacobi_scaling(PG))};
}

std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2g", v);
  return s;
}

// Accept the binary128 result only if a relative perturbation of ρ by 2⁻⁹⁰ changes it by less
// than this: the change estimates the rounding error's amplification (the true change is ~1e-27).
constexpr double kSensitivityTolerance = 1e-13;

}  // namespace

HomogeneousDesign design_homogeneous(int n, double rho) {
  if (n < 1 || n > kMaxOrder)
    throw InputError("order n = " + std::to_string(n) + " is outside the supported range 1.." +
                     std::to_string(kMaxOrder));
  checked_number(rho, "rho", NumberRange::positive());

  const Quad q_rho = rho;
  const Raw<Quad> r = construct<Quad>(n, q_rho);
  const Raw<Quad> s = construct<Quad>(n, q_rho * (Quad(1) + Quad(std::ldexp(1.0, -90))));
  const double change = relative_change(r, s);
  if (!r.positive || !(change <= kSensitivityTolerance))
    throw NumericalError(
        "homogeneous design for n = " + std::to_string(n) + ", rho = " + std::to_string(rho) +
        " exceeds the working precision (binary128; sensitivity " + std::to_string(change) + ")");

  HomogeneousDesign d;
  d.n = n;
  d.rho = rho;
  d.K.resize(n);
  d.P.resize(n, n);
  d.X.resize(n, n);
  Square<Quad> Pd(n);  // P as written: each entry rounded once (upper triangle, mirrored)
  for (int i = 0; i < n; ++i) {
    d.K(i) = to_double(r.K[i]);
    for (int j = 0; j < n; ++j) {
      d.P(i, j) = to_double(i <= j ? r.P(i, j) : r.P(j, i));
      d.X(i, j) = to_double(i <= j ? r.X(i, j) : r.X(j, i));
      Pd(i, j) = d.P(i, j);
    }
  }
  // What is written must be what the rest of dhosmc accepts: P ≻ 0 and PG + GP ≻ 0 (V is a
  // norm) for the double P itself, certified in the dilation-scaled coordinates, and the
  // homogeneous norm's own checks. From n ≈ 9 the exact design's PG + GP has a relative margin
  // below the rounding of P's entries: then no double P represents it, and the design refuses.
  const auto [lp, lpg] = definiteness(Pd);
  std::string why;
  if (!(lp > 0) || !(lpg > 0)) {
    const auto [ep, epg] = definiteness(r.P);
    const double exact = !(lp > 0) ? ep : epg;
    why = std::string(!(lp > 0) ? "P" : "P G_r + G_r P") +
          " of the design rounded to double is not positive definite (exact check in "
          "dilation-scaled coordinates; there the exact design's smallest eigenvalue is " +
          (exact > 0 ? "about " + num(exact) + ", below the rounding of the entries, ~1e-16)"
                     : std::string("below what binary128 resolves)"));
  } else {
    try {
      HomogeneousNorm check(d.P);
    } catch (const InputError& e) {
      why = std::string("the homogeneous norm refuses its P: ") + e.what();
    }
  }
  if (!why.empty())
    throw NumericalError("homogeneous design for n = " + std::to_string(n) + ", rho = " + num(rho) +
                         " cannot be written: " + why);
  return d;
}

}  // namespace dhosmc
