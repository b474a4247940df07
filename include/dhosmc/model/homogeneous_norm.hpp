// The implicit Lyapunov function of eq. (Q), the "homogeneous norm":
//   V(y) > 0 solves Q(V, y) = yᵀ D_r(V⁻¹) P D_r(V⁻¹) y − 1 = 0,   V(0) = 0,
// with D_r(λ) = diag(λ^n, …, λ^1). It is homogeneous: V(D_r(λ) y) = λ V(y).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "dhosmc/detail/norm_batch.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// How V is computed. Both are bracketed in s = ln V, so they terminate for every finite y.
enum class NormMethod {
  kNewton,     ///< safeguarded Newton on ln(q(s)) with a bisection fallback; full precision
  kBisection,  ///< the paper's/toolbox's plain bisection, stopped at |Q| ≤ tolerance
};

struct NormOptions {
  NormMethod method = NormMethod::kNewton;
  double bisection_tolerance = 1e-6;  ///< |Q| at which kBisection stops (toolbox: 1e-6)
  int bisection_max_steps = 20;       ///< toolbox: 20; 0 means "until the bracket is one ulp"
};

/// Diagnostics of one evaluation.
struct NormStats {
  int iterations = 0;  ///< Newton or bisection steps taken
  int bisections = 0;  ///< of which safeguarding bisection steps
};

/// Immutable: construct once from P (validated), evaluate from any thread; no heap per call.
class HomogeneousNorm {
 public:
  /// Throws InputError unless P is n×n symmetric with P ≻ 0 and P G_r + G_r P ≻ 0.
  explicit HomogeneousNorm(const Eigen::Ref<const Matrix>& P, NormOptions options = {});

  int order() const { return n_; }
  const StateMatrix& P() const { return P_; }
  const NormOptions& options() const { return options_; }
  double lambda_min() const { return lambda_min_; }
  double lambda_max() const { return lambda_max_; }

  /// V(y), cold start. NaN if y has a NaN, +inf if it has an infinite entry.
  double operator()(const Eigen::Ref<const Vector>& y) const { return evaluate(y, 0.0); }
  /// V(y) starting from a guess (e.g. the previous sample's V); guess ≤ 0 means cold start.
  double evaluate(const Eigen::Ref<const Vector>& y, double guess,
                  NormStats* stats = nullptr) const;

  /// Q(V, y) of eq. (Q), by direct evaluation (the unit of cost in the benchmarks).
  double Q(double V, const Eigen::Ref<const Vector>& y) const;

  /// Two evaluations at once, Va = a.evaluate(ya, guess_a) and Vb = b.evaluate(yb, guess_b) bit
  /// for bit: evaluate_batch of the two (two lanes of one vector when both are of one order
  /// n ≤ 7). The norms may be the same object or differ.
  static void evaluate_pair(const HomogeneousNorm& a, const Eigen::Ref<const Vector>& ya,
                            double guess_a, double& Va, const HomogeneousNorm& b,
                            const Eigen::Ref<const Vector>& yb, double guess_b, double& Vb);

  /// The lockstep simulator's (Simulator, step_lockstep), not an API: many evaluations, each bit
  /// for bit what evaluate() gives: consecutive jobs of one order n ≤ 7 four at a time in the
  /// lanes of one vector (AVX2 when the CPU has it), so that four latency chains cost about one;
  /// others one at a time. Allocates nothing.
  static void evaluate_batch(const detail::NormJob* jobs, int count);
  /// out[i] = evaluate(row i, guess) for `count` rows of n values each (row-major), through
  /// evaluate_batch: the vectorized norm of the bindings.
  void evaluate_rows(const double* rows, std::size_t count, double* out, double guess = 0.0) const;

 private:
  static void evaluate_quad(const detail::NormJob* jobs, int count);
  // An evaluation reduced to solving q(inv) = 1 for inv = V0/V, V0 = 2^k (or already answered).
  struct Start {
    double ys[kMaxOrder];         // D_r(V0⁻¹) y, exact
    detail::AprioriData apriori;  // what the a-priori bracket of ln(V/V0) is computed from
    double inv0;                  // first iterate
    int k;
    bool answered;  // y = 0, non-finite or bisection: V is `answer`
    double answer;
  };
  void prepare(const Eigen::Ref<const Vector>& y, double guess, Start& s, NormStats* stats) const;
  double bisection(const double* y_scaled, double t_lo, double t_hi, int k, NormStats* stats) const;
  template <int N>  // N > 0: the order, fixed at compile time; 0: any
  double newton(const Start& s, NormStats* stats) const;

  int n_;
  StateMatrix P_;
  NormOptions options_;
  double lambda_min_ = 0, lambda_max_ = 0;
  double half_log_lmin_ = 0, half_log_nlmax_ = 0;  // ½ ln λmin(P), ½ ln(n λmax(P))
  StateVector half_log_diag_;                      // ½ ln P_ii
  StateVector inv_weight_;                         // 1/r_i
  bool check_rounding_ = false;                    // detail::AprioriData::check_rounding
};

/// z = D_r(V⁻¹) y computed without overflow for any V > 0 (exact power-of-two scaling).
void inverse_dilate(double V, const Eigen::Ref<const Vector>& y, StateVector& z);

}  // namespace dhosmc
