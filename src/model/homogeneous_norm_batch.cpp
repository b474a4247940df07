// HomogeneousNorm::evaluate_batch: four solves in the lanes of one vector. Each lane performs the
// IEEE operations of the scalar solve (norm_kernels.hpp, one source for both), and a lane leaves
// the vector for the scalar solver whenever its next step is not the plain series step
// (safeguarding, a rare libm path): results are the scalar ones, bit for bit.
#include <algorithm>

#include "dhosmc/model/homogeneous_norm.hpp"
#include "norm_kernels.hpp"

#pragma GCC diagnostic ignored "-Wpsabi"  // v4d never crosses a function boundary

namespace dhosmc {
namespace {
using namespace norm_detail;

// What a lane needs: the solve after HomogeneousNorm::prepare (Start's fields).
struct QuadLane {
  const double* P;
  const double* ys;
  detail::AprioriData apriori;
  double inv0;
  int k;
};

template <int N>
[[gnu::always_inline]] inline void solve_quad_body(const QuadLane* lanes, int count, int n,
                                                   double* const* out) {
  // The lanes' dilation polynomials and power-sum coefficients, formed lane-wise in vectors
  // (the scalar solver's operations); unused lanes repeat lane 0 (their results are dropped).
  const QuadLane* L[4];
  for (int l = 0; l < 4; ++l) L[l] = &lanes[l < count ? l : 0];
  v4d ys[N];
  for (int i = 0; i < N; ++i) ys[i] = v4d{L[0]->ys[i], L[1]->ys[i], L[2]->ys[i], L[3]->ys[i]};
  const LaneEntries entry{{L[0]->P, L[1]->P, L[2]->P, L[3]->P},
                          n,
                          L[1]->P == L[0]->P && L[2]->P == L[0]->P && L[3]->P == L[0]->P};
  v4d C[2 * N + 1];
  dilation_polynomial<N, v4d>(entry, n, ys, C);
  const EstrinForms<N, v4d> f(C);
  v4d inv = {L[0]->inv0, L[1]->inv0, L[2]->inv0, L[3]->inv0};
  v4d lo = {0.0, 0.0, 0.0, 0.0}, hi = lo + kInf, last = hi;
  v4i active = {count > 0 ? -1 : 0, count > 1 ? -1 : 0, count > 2 ? -1 : 0, count > 3 ? -1 : 0};
  constexpr double kMin = std::numeric_limits<double>::min();
  for (int it = 1;; ++it) {  // NewtonLane::iterate, lane-wise
    v4d S[kSums];
    f(inv, S);
    const v4d q = S[0], g = S[1];
    const v4i above = (q > 1.0) | ~(q > -kInf);
    const v4d hi2 = select(above, inv, hi), lo2 = select(above, lo, inv);
    const v4i valid = step_defined(q, g);
    v4d bound;
    const v4d step = select(valid, series_step(S, log_q_core(q), bound), lo + kNaN);
    const v4d astep = abs_of(step);
    const v4d e = exp_minus_core(step);
    const v4d next = inv * e;
    // The lane leaves for the scalar solver on its rare paths (log of a subnormal q; exp of a
    // huge or NaN step; a negative q, decided by the direct form), on safeguarding (the step
    // leaves the bracket or stops shrinking fast; an unverified step within kNoiseStep, whose
    // residual the rounding bound decides, is one) and at the iteration cap.
    const v4i rare = (valid & (q < kMin)) | ~(astep < 700.0) | ((q < 0.0) & (q > -kInf));
    // A step below kStepTol proposes `next` as the root: verified by a sign change of q across
    // next·(1 ± kVerifyWidth), else the scalar solver goes on from it (NewtonLane::iterate).
    const v4i bounded = valid & (bound <= kVerifyWidth);  // (series_step's Newton bound)
    const v4i small = active & ~bounded & (astep <= kStepTol);
    v4i verified = bounded, unverified = {};
    if (small[0] | small[1] | small[2] | small[3]) {
      v4d q_lo, q_hi;
      f.q_pair(next * (1.0 - kVerifyWidth), next * (1.0 + kVerifyWidth), q_lo, q_hi);
      verified |= small & (q_lo < 1.0) & (q_hi > 1.0);
      unverified = small & ~verified;
    }
    v4i guard = unverified | ~((next > lo2) & (next < hi2));
    if (it > 3) guard |= ~(astep < 0.5 * last);
    const v4i leave = active & (verified | rare | guard | (it >= kMaxIterations ? -1 : 0));
    const v4i commit = active & ~leave;
    inv = select(commit, next, inv);
    lo = select(commit, lo2, lo);
    hi = select(commit, hi2, hi);
    last = select(commit, astep, last);
    if (!(leave[0] | leave[1] | leave[2] | leave[3])) continue;
    for (int l = 0; l < count; ++l) {
      if (!leave[l]) continue;
      const QuadLane& L = lanes[l];
      if (verified[l] && !rare[l]) {  // (the scalar solver's order)
        *out[l] = verified_root<N>(L.P, n, L.ys, next[l], L.k, g[l], L.apriori.check_rounding);
      } else {  // this iteration again, in the scalar solver, from the lane's state before it
        NewtonLane<N> s(L.P, n, L.ys, L.apriori, inv[l], L.k);
        s.lo = lo[l];
        s.hi = hi[l];
        s.last_step = last[l];
        s.it = it - 1;
        while (!s.done) s.iterate();
        *out[l] = s.result;
      }
    }
    active &= ~leave;
    if (!(active[0] | active[1] | active[2] | active[3])) return;
  }
}

// The same body for every instruction set: v4d is GCC's generic vector, lowered to AVX2, to two
// SSE2 halves or to two NEON halves (aarch64). IEEE operations lane by lane and no contraction
// into fused multiply-adds (-ffp-contract=off) give the scalar solver's bits on each.
#if defined(__x86_64__) || defined(__i386__)
template <int N>
[[gnu::target("avx2")]] void solve_quad_avx2(const QuadLane* lanes, int count, int n,
                                             double* const* out) {
  solve_quad_body<N>(lanes, count, n, out);
}
#endif
template <int N>
void solve_quad_generic(const QuadLane* lanes, int count, int n, double* const* out) {
  solve_quad_body<N>(lanes, count, n, out);
}

}  // namespace

namespace norm_detail {
#if defined(__x86_64__) || defined(__i386__)
bool g_vector_avx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));  // init: may run first
#else
bool g_vector_avx2 = false;  // (no such instruction set)
#endif
}  // namespace norm_detail

void HomogeneousNorm::evaluate_quad(const detail::NormJob* jobs, int count) {
  Start s[4];
  QuadLane lanes[4];
  double* out[4];
  int m = 0, n = 0;
  for (int j = 0; j < count; ++j) {
    const HomogeneousNorm& V = *jobs[j].norm;
    V.prepare(Eigen::Map<const Vector>(jobs[j].y, V.n_), jobs[j].guess, s[m], nullptr);
    if (s[m].answered) {
      *jobs[j].V = s[m].answer;
      continue;
    }
    lanes[m] = QuadLane{V.P_.data(), s[m].ys, s[m].apriori, s[m].inv0, s[m].k};
    out[m] = jobs[j].V;
    n = V.n_;
    ++m;
  }
  if (m == 0) return;
  dispatch_order(n, [&]<int N>() {
    if constexpr (N >= 1 && N < 8) {
#if defined(__x86_64__) || defined(__i386__)
      if (g_vector_avx2) return solve_quad_avx2<N>(lanes, m, n, out), 0;
#endif
      solve_quad_generic<N>(lanes, m, n, out);
    }
    return 0;
  });
}

void HomogeneousNorm::evaluate_batch(const detail::NormJob* jobs, int count) {
  for (int j = 0; j < count;) {
    // Up to four consecutive jobs of one order n ≤ 7 share a vector; others go one at a time
    // (interleaving two scalar solves gained ≤ 6 % for n = 8, 10 and lost for n = 13).
    const int n = jobs[j].norm->n_;
    int m = 1;
    while (n < 8 && m < 4 && j + m < count && jobs[j + m].norm->n_ == n) ++m;
    if (m > 1)
      evaluate_quad(jobs + j, m);
    else
      *jobs[j].V = jobs[j].norm->evaluate(Eigen::Map<const Vector>(jobs[j].y, n), jobs[j].guess);
    j += m;
  }
}

void HomogeneousNorm::evaluate_rows(const double* rows, std::size_t count, double* out,
                                    double guess) const {
  detail::NormJob jobs[4];
  for (std::size_t i = 0; i < count; i += 4) {
    const int m = static_cast<int>(std::min<std::size_t>(4, count - i));
    for (int l = 0; l < m; ++l)
      jobs[l] = detail::NormJob{this, rows + (i + l) * n_, guess, out + i + l};
    evaluate_batch(jobs, m);
  }
}

}  // namespace dhosmc
