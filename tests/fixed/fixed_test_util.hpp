// What the tests of the fixed-size core share: the kernel's norm at a runtime order, an
// independent long-double reference for eq. (Q) (plain bisection in ln V; nothing here calls a
// library solver), the P and y of the hard set, and the adversarial search of the norm's
// iteration count (tests/fixed/norm_iterations_test.cpp runs a subset, norm_search.cpp all of it).
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/fixed/kernels.hpp"

namespace dhosmc::test::fixed {

namespace kernel = dhosmc::fixed::kernel;

/// P rounded to T (row-major) and what the kernel's norm_setup derives from it.
template <class T>
struct KernelNorm {
  int n = 0;
  std::vector<T> P, half_log2_diag;
  int setup = -1;  // norm_setup's code: 0 when P (in T) is admissible
  explicit KernelNorm(const Matrix& Pd)
      : n(static_cast<int>(Pd.rows())), P(n * n), half_log2_diag(n) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P[i * n + j] = static_cast<T>(0.5 * (Pd(i, j) + Pd(j, i)));
    setup = kernel::norm_setup(n, P.data(), half_log2_diag.data());
  }
  T operator()(const T* y, T guess = T(0), int* iterations = nullptr,
               unsigned* status = nullptr) const {
    unsigned st = 0;
    return kernel::norm(n, P.data(), half_log2_diag.data(), y, guess, iterations,
                        status ? status : &st);
  }
};

/// q of eq. (Q) in long double on the exact values of a T-valued P and y, and V by bisection in
/// s = ln V: q(s) = Σ P_ij y_i y_j e^{−(r_i + r_j)s} is decreasing in s (P G_r + G_r P ≻ 0).
class ReferenceNorm {
 public:
  template <class T>
  ReferenceNorm(int n, const T* P) : n_(n), P_(P, P + n * n) {}

  int order() const { return n_; }

  /// q(e^s, y), and optionally Σ |z_i||P_ij||z_j| (the scale of its rounding) at z = D_r(e^{−s})y.
  template <class T>
  long double q(long double s, const T* y, long double* abs_q = nullptr) const {
    long double z[DHOSMC_KERNEL_MAX_ORDER], sum = 0, abs_sum = 0;
    for (int i = 0; i < n_; ++i) z[i] = static_cast<long double>(y[i]) * std::exp(-(n_ - i) * s);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) {
        const long double t = P_[i * n_ + j] * z[i] * z[j];
        sum += t;
        abs_sum += std::fabs(t);
      }
    if (abs_q) *abs_q = abs_sum;
    return sum;
  }

  /// V(y) for a finite y ≠ 0: a bracket of s found by doubling steps, then bisection down to
  /// adjacent long doubles (or 400 halvings).
  template <class T>
  long double solve(const T* y) const {
    long double lo = 0, hi = 0;  // q(lo) > 1 ≥ q(hi)
    for (long double d = 1; !(q(lo, y) > 1); d *= 2) lo -= d;
    for (long double d = 1; q(hi, y) > 1; d *= 2) hi += d;
    for (int it = 0; it < 400; ++it) {
      const long double mid = 0.5L * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (q(mid, y) > 1 ? lo : hi) = mid;
    }
    return std::exp(0.5L * (lo + hi));
  }

 private:
  int n_;
  std::vector<long double> P_;
};

/// The closed-form design's P for (n, ρ), or an empty matrix where it is refused in double.
inline Matrix design_P(int n, double rho) {
  try {
    return design_homogeneous(n, rho).P;
  } catch (const std::exception&) {
    return Matrix();
  }
}

/// P_ij = Q_ij/(r_i + r_j) for a random Q ≻ 0 with eigenvalues log-uniform over 10^[0, decades]:
/// then P G_r + G_r P = Q ≻ 0 and P ≻ 0 (P = ∫ e^{−G t} Q e^{−G t} dt), however ill-conditioned.
inline Matrix lyapunov_P(int n, double decades, std::mt19937_64& rng) {
  std::normal_distribution<double> N;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Matrix B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = N(rng);
  const Eigen::HouseholderQR<Matrix> qr(B);
  const Matrix Qm = qr.householderQ();
  Vector ev(n);
  for (int i = 0; i < n; ++i) ev[i] = std::pow(10.0, decades * U(rng));
  const Matrix Q = Qm * ev.asDiagonal() * Qm.transpose();
  Matrix P(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) P(i, j) = Q(i, j) / ((n - i) + (n - j));
  return 0.5 * (P + P.transpose());
}

/// A named P of the hard set.
struct NamedP {
  std::string name;
  Matrix P;
};

/// The P of the hard set for order n: the closed-form designs for ρ = 0.5, 1, 2, 5 (where valid in
/// double), the paper's printed P (n = 3), `random` admissible P of test_util.hpp (condition up
/// to ~1e3) and `ill` Lyapunov-built P with Q's eigenvalues over 10^6 and 10^10.
inline std::vector<NamedP> hard_P(int n, int random, int ill, std::uint64_t seed) {
  std::vector<NamedP> out;
  for (double rho : {0.5, 1.0, 2.0, 5.0}) {
    Matrix P = design_P(n, rho);
    if (P.size()) out.push_back({"design rho=" + std::to_string(rho), P});
  }
  if (n == 3) out.push_back({"paper", paper_P()});
  std::mt19937_64 rng(seed * 7919u + n);
  for (int k = 0; k < random; ++k) out.push_back({"random", random_admissible_P(n, rng)});
  for (int k = 0; k < ill; ++k)
    out.push_back({k % 2 ? "ill 1e10" : "ill 1e6", lyapunov_P(n, k % 2 ? 10.0 : 6.0, rng)});
  return out;
}

inline Matrix eigenvectors_of(const Matrix& P) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(P).eigenvectors();
}

/// The largest exponent E of the hard set's |y_i| = 10^U(−E, E) for T.
template <class T>
constexpr double kDecades = 30.0;

/// A hard y for order n (kind 0 … 5): 0 independent components ±10^U(−E, E); 1 the same with
/// random zeros (at least one left); 2 one component, the others zero (sometimes at the extremes
/// of T: max, min normal, denormal min); 3 a dilated random direction D_r(λ)u over all decades;
/// 4 D_r(λ)(v + 1e-3 noise), v the eigenvector of P's smallest or largest eigenvalue (the cold
/// estimate from the diagonal is worst there); 5 components of one decade 10^U(−1, 1).
/// `eigenvectors` are P's, in ascending order of eigenvalue (eigenvectors_of).
template <class T>
void hard_y(int n, int kind, const Matrix& eigenvectors, std::mt19937_64& rng, T* y) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> N;
  const double E = kDecades<T>;
  auto sign = [&] { return U(rng) < 0 ? -1.0 : 1.0; };
  switch (kind) {
    case 0:
    case 1:
    case 5: {
      const double e = kind == 5 ? 1.0 : E;
      for (int i = 0; i < n; ++i) y[i] = static_cast<T>(sign() * std::pow(10.0, e * U(rng)));
      if (kind == 1) {
        const int keep = static_cast<int>(std::uniform_int_distribution<>(0, n - 1)(rng));
        for (int i = 0; i < n; ++i)
          if (i != keep && U(rng) < 0) y[i] = T(0);
      }
      return;
    }
    case 2: {
      for (int i = 0; i < n; ++i) y[i] = T(0);
      const int i = static_cast<int>(std::uniform_int_distribution<>(0, n - 1)(rng));
      const int which = static_cast<int>(std::uniform_int_distribution<>(0, 5)(rng));
      const T extreme[] = {std::numeric_limits<T>::max(), std::numeric_limits<T>::min(),
                           std::numeric_limits<T>::denorm_min()};
      y[i] = which < 3 ? static_cast<T>(sign() * extreme[which])
                       : static_cast<T>(sign() * std::pow(10.0, E * U(rng)));
      return;
    }
    case 3: {
      const Vector u = random_direction(n, rng);
      const double log_lambda = std::log(10.0) * E / n * U(rng);
      for (int i = 0; i < n; ++i) y[i] = static_cast<T>(u[i] * std::exp(log_lambda * (n - i)));
      return;
    }
    default: {
      const Vector v = eigenvectors.col(U(rng) < 0.5 ? 0 : n - 1);
      const double log_lambda = std::log(10.0) * E / n * U(rng);
      for (int i = 0; i < n; ++i)
        y[i] = static_cast<T>((v[i] + 1e-3 * N(rng)) * std::exp(log_lambda * (n - i)));
      return;
    }
  }
}

/// What iteration_search found for one scalar.
struct SearchResult {
  long long cases = 0;       // norm evaluations
  long long limit_hits = 0;  // DHOSMC_STATUS_NORM_LIMIT set (must stay 0)
  long long bad = 0;         // V < 0 or NaN
  int max_iterations = 0;
  std::vector<int> histogram = std::vector<int>(64, 0);  // cases per iteration count (capped)
  std::string worst;                                     // the case that took max_iterations
};

/// The norm's iteration count over `samples` hard y per P of hard_P(n, random, ill), each y
/// evaluated cold, from warm guesses near (1e-3), e-folds (e^±3), 2^±4, 10^±12 and 10^±U(1, 30)
/// away, and from the previous sample's V. P valid in double but not after rounding to T are
/// skipped (norm_setup refuses them).
template <class T>
void iteration_search(int n, long long samples, int random, int ill, std::uint64_t seed,
                      SearchResult& r) {
  std::mt19937_64 rng(seed * 1000003u + static_cast<unsigned>(n));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N;
  for (const NamedP& np : hard_P(n, random, ill, seed)) {
    const KernelNorm<T> norm(np.P);
    if (norm.setup != 0) continue;
    const Matrix ev = eigenvectors_of(np.P);
    T y[DHOSMC_KERNEL_MAX_ORDER], previous = T(0);
    for (long long s = 0; s < samples; ++s) {
      hard_y<T>(n, static_cast<int>(s % 6), ev, rng, y);
      bool nonzero = false;
      for (int i = 0; i < n; ++i) nonzero = nonzero || y[i] != T(0);
      if (!nonzero) continue;
      auto run = [&](T guess, const char* what) {
        int it = 0;
        unsigned st = 0;
        const T V = norm(y, guess, &it, &st);
        ++r.cases;
        r.limit_hits += (st & DHOSMC_STATUS_NORM_LIMIT) != 0;
        r.bad += !(V >= T(0));  // (inf or 0 where V is beyond T's range)
        ++r.histogram[std::min(it, 63)];
        if (it > r.max_iterations) {
          r.max_iterations = it;
          r.worst = "n=" + std::to_string(n) + " P=" + np.name + " start=" + what +
                    " kind=" + std::to_string(s % 6);
        }
        return V;
      };
      const T V = run(T(0), "cold");
      const double Vd = static_cast<double>(V);
      auto guess = [&](double g) { return static_cast<T>(std::min(g, 1e300)); };
      run(guess(Vd * (1 + 1e-3 * N(rng))), "near");
      run(guess(Vd * std::exp(3.0 * (2 * U(rng) - 1))), "e-folds");
      run(guess(Vd * std::exp2(4.0 * (2 * U(rng) - 1))), "2^4");
      run(guess(Vd * (U(rng) < 0.5 ? 1e-12 : 1e12)), "1e12");
      run(guess(Vd * std::pow(10.0, (U(rng) < 0.5 ? -1 : 1) * (1 + 29 * U(rng)))), "decades");
      if (previous > T(0)) run(previous, "previous");
      previous = V;
    }
  }
}

}  // namespace dhosmc::test::fixed
