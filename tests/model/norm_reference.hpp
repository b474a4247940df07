// An independent long-double solver for the homogeneous norm (the oracle of the randomized
// accuracy tests), and the random inputs those tests draw. Nothing here calls the library's solver.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc::test {

class LongDoubleNorm {
 public:
  explicit LongDoubleNorm(const Matrix& P) : n_(static_cast<int>(P.rows())), P_(n_ * n_) {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) P_[i * n_ + j] = P(i, j);
  }

  /// q(s) = zᵀPz with z = D_r(e^{−s}) y in long double (range 1e±4932: no overflow here), and
  /// optionally dq/ds = −zᵀ(GP + PG)z, G = diag(r).
  long double q(long double s, const double* y, long double* dq = nullptr) const {
    long double z[kMaxOrder];
    const long double inv = std::exp(-s);
    long double p = inv;
    for (int i = n_ - 1; i >= 0; --i, p *= inv) z[i] = y[i] * p;
    long double sum = 0, dsum = 0;
    for (int i = 0; i < n_; ++i) {
      long double row = 0, drow = 0;
      for (int j = 0; j < n_; ++j) {
        const long double t = P_[i * n_ + j] * z[j];
        row += t;
        drow += t * ((n_ - i) + (n_ - j));
      }
      sum += z[i] * row;
      dsum += z[i] * drow;
    }
    if (dq) *dq = -dsum;
    return sum;
  }

  /// Whether V(y) lies strictly inside [V(1 − rel), V(1 + rel)]: q changes sign across it.
  bool brackets(double V, long double rel, const double* y) const {
    const long double s = std::log(static_cast<long double>(V));
    return q(s + std::log1p(-rel), y) > 1 && q(s + std::log1p(rel), y) < 1;
  }

  /// V(y) for y ≠ 0 finite: bracket s = ln V by doubling steps, then Newton on ln q(s) (the
  /// derivative from zᵀ(GP + PG)z), kept inside the bracket (bisection otherwise), to a bracket
  /// of relative width 1e-18.
  long double solve(const double* y) const {
    long double lo = 0, hi = 0;  // q(lo) > 1 > q(hi)
    for (long double step = 1; q(lo, y) <= 1; step *= 2) lo -= step;
    for (long double step = 1; q(hi, y) >= 1; step *= 2) hi += step;
    long double s = 0.5L * (lo + hi);
    for (int it = 0; it < 1000 && hi - lo > 1e-18L * (1 + std::fabs(s)); ++it) {
      long double dq;
      const long double qs = q(s, y, &dq);
      (qs > 1 ? lo : hi) = s;
      long double next = s - std::log(qs) * qs / dq;  // Newton on ln q: (ln q)' = q'/q
      if (!(next > lo && next < hi)) next = 0.5L * (lo + hi);
      if (next == s) break;
      s = next;
    }
    return std::exp(s);
  }

 private:
  int n_;
  std::vector<long double> P_;
};

/// The P of the randomized tests: the closed-form design for ρ = 0.5, 1, 2 and a random
/// admissible P (index 0 … 3).
inline Matrix accuracy_test_P(int n, int which, std::mt19937_64& rng) {
  if (which < 3) return design_homogeneous(n, which == 0 ? 0.5 : which == 1 ? 1.0 : 2.0).P;
  return random_admissible_P(n, rng);
}

/// y with components ±10^U(−e, e) (independent), e = 4 or 150 (kind 0, 1), or a dilated random
/// direction D_r(λ)u, λ = 10^U(−150/n, 150/n) (kind 2).
inline void accuracy_test_y(int n, int kind, std::mt19937_64& rng, double* y) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  if (kind < 2) {
    const double e = kind == 0 ? 4.0 : 150.0;
    for (int i = 0; i < n; ++i) y[i] = std::copysign(std::pow(10.0, e * U(rng)), U(rng));
    return;
  }
  const Vector u = random_direction(n, rng);
  const double log_lambda = std::log(10.0) * 150.0 / n * U(rng);
  for (int i = 0; i < n; ++i) y[i] = u[i] * std::exp(log_lambda * weight(n, i));
}

/// What accuracy_run found.
struct AccuracyResult {
  int designs = 0;  // of the four P, closed-form designs (the rest are random admissible P)
  long long evaluations = 0;  // scalar evaluations checked (cold and warm), as many batch lanes
  long long wrong = 0;        // relative error > tolerance against the long-double solver
  long long batch_mismatches = 0;  // batch result not bit-identical to the scalar one
  long long slow = 0;              // evaluations that needed more than 8 iterations
  int max_iterations = 0;
  double worst = 0;  // largest relative error among those the sign-change check did not clear
  std::vector<double> worst_y;  // its input
  double worst_guess = 0, worst_V = 0;
  long double worst_ref = 0;
  struct Failure {  // the first few wrong answers (regression-test material)
    std::vector<double> y;
    int norm;  // index into accuracy_test_P's draws
    double guess, V;
    long double ref;
  };
  std::vector<Failure> failures;
};

/// `count` random inputs for order n, each evaluated cold and from one warm guess (near the
/// answer, a few e-folds off, 10^±U(1, 30) off), one P of accuracy_test_P per input in turn,
/// inputs of every accuracy_test_y kind; every result is checked against the long-double
/// oracle (its sign change across V(1 ± tol), else its own solve), and evaluate_batch over the
/// same jobs must reproduce the scalar bits.
inline AccuracyResult accuracy_run(int n, long long count, std::uint64_t seed, double tol = 1e-12) {
  std::mt19937_64 rng(seed * 1000003u + n);
  AccuracyResult r;
  std::vector<HomogeneousNorm> norms;
  std::vector<LongDoubleNorm> refs;
  for (int w = 0; norms.size() < 4; ++w) {
    try {  // the design for ρ = 2 is refused in double from n = 9 on (NumericalError)
      norms.emplace_back(accuracy_test_P(n, std::min(w, 3), rng));
    } catch (const std::exception&) {
      continue;  // then one more random P
    }
    refs.emplace_back(norms.back().P());
    r.designs += w < 3;
  }
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N;
  constexpr int kGroup = 4;  // inputs per batch, one norm per group
  double y[kGroup][kMaxOrder], guess[2 * kGroup], V[2 * kGroup], Vb[2 * kGroup];
  auto check = [&](int w, const double* yy, double g, double v, const NormStats& st) {
    ++r.evaluations;
    r.slow += st.iterations > 8;
    r.max_iterations = std::max(r.max_iterations, st.iterations);
    if (refs[w].brackets(v, tol, yy)) return;
    const long double ref = refs[w].solve(yy);
    const double err = static_cast<double>(std::fabs(v - ref) / ref);
    if (!(err <= tol)) {
      ++r.wrong;
      if (r.failures.size() < 32) r.failures.push_back({{yy, yy + n}, w, g, v, ref});
    }
    if (!(err <= r.worst)) {
      r.worst = err;
      r.worst_y.assign(yy, yy + n);
      r.worst_guess = g;
      r.worst_V = v;
      r.worst_ref = ref;
    }
  };
  for (long long done = 0; done < count; done += kGroup) {
    const int w = static_cast<int>((done / kGroup) % norms.size());
    const HomogeneousNorm& norm = norms[w];
    const int m = static_cast<int>(std::min<long long>(kGroup, count - done));
    detail::NormJob jobs[2 * kGroup];
    for (int l = 0; l < m; ++l) {
      accuracy_test_y(n, static_cast<int>((done + l) % 3), rng, y[l]);
      const Eigen::Map<const Vector> yv(y[l], n);
      NormStats st[2];
      guess[2 * l] = 0.0;
      V[2 * l] = norm.evaluate(yv, 0.0, &st[0]);
      const double kind = U(rng), cold = V[2 * l];
      double g = cold * std::exp(1e-3 * N(rng));                    // near
      if (kind < 0.5) g = cold * std::exp(3.0 * (2 * U(rng) - 1));  // e-folds off
      if (kind < 0.2) g = cold * std::pow(10.0, (U(rng) < 0.5 ? -1 : 1) * (1 + 29 * U(rng)));
      guess[2 * l + 1] = g;
      V[2 * l + 1] = norm.evaluate(yv, g, &st[1]);
      for (int j = 0; j < 2; ++j) {
        jobs[2 * l + j] = detail::NormJob{&norm, y[l], guess[2 * l + j], &Vb[2 * l + j]};
        check(w, y[l], guess[2 * l + j], V[2 * l + j], st[j]);
      }
    }
    HomogeneousNorm::evaluate_batch(jobs, 2 * m);
    for (int j = 0; j < 2 * m; ++j)
      if (std::bit_cast<std::uint64_t>(Vb[j]) != std::bit_cast<std::uint64_t>(V[j]))
        ++r.batch_mismatches;
  }
  return r;
}

}  // namespace dhosmc::test
