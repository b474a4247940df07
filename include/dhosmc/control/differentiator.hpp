// Levant's arbitrary-order robust exact differentiator (Levant 2003, Int. J. Control 76(9/10)),
// in the non-recursive form
//   ż_i = −λ̃_{k−i} L^{(i+1)/(k+1)} |z_0 − f|^{(k−i)/(k+1)} sign(z_0 − f) + z_{i+1},  i < k,
//   ż_k = −λ̃_0 L sign(z_0 − f),
// exact after a finite-time transient when |f^{(k+1)}| ≤ L. Sampled with step τ either by explicit
// Euler or by the discrete differentiator of Livne & Levant (Automatica 2014), which adds the
// Taylor terms Σ_{s=i+2}^{k} τ^{s−i}/(s−i)! z_s to each update and so keeps the accuracy
// |z_i − f^{(i)}| = O(L τ^{k+1−i}) of the continuous differentiator with sampled f.
#pragma once

#include <string_view>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

enum class DifferentiatorDiscretization {
  kExplicit,  ///< z ← z + τ ż (explicit Euler)
  kTaylor,    ///< Livne & Levant (2014): explicit Euler plus the Taylor terms of the chain
};

/// Largest order with published coefficients (λ = 1.1, 1.5, 2, 3, 5, 8).
inline constexpr int kMaxStandardDifferentiatorOrder = 5;

struct LevantParams {
  int order = 2;   ///< k: estimates f, ḟ, …, f^{(k)}
  double L = 1.0;  ///< Lipschitz constant of f^{(k)}: |f^{(k+1)} − known input terms| ≤ L
  DifferentiatorDiscretization discretization = DifferentiatorDiscretization::kTaylor;
  /// Recursive-form coefficients λ_0, …, λ_k (λ_j acts at stage k−j); empty: the standard
  /// 1.1, 1.5, 2, 3, 5, 8 (orders ≤ 5 only).
  Vector lambda;
  /// Derivative order m at which a known input enters (f^{(m)} = u + unknown), or −1 for none.
  /// Levant's observer form for a chain of n integrators: m = n, u the control.
  int input_order = -1;
};

/// Non-recursive coefficients λ̃_0, …, λ̃_k from the recursive λ_0, …, λ_k:
/// λ̃_k = λ_k, λ̃_j = λ_j λ̃_{j+1}^{j/(j+1)} (Levant 2003; e.g. k = 2: 1.1, 2.12, 2).
Vector nonrecursive_lambdas(const Eigen::Ref<const Vector>& lambda);

/// The standard recursive λ_0, …, λ_k for k ≤ 5 (1.1, 1.5, 2, 3, 5, 8).
Vector standard_lambdas(int order);

class LevantDifferentiator {
 public:
  /// z_0 … z_k for k ≤ kMaxOrder, and the model's derivatives up to k + 1, held inline.
  using Estimates = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxOrder + 2, 1>;

  /// Throws InputError naming the parameter (order, L, lambda, step, input_order).
  LevantDifferentiator(const LevantParams& params, double step);

  /// The estimates z_0 … z_k at the current sample time t_j (before update(f_j)).
  const Estimates& estimate() const { return z_; }
  /// Advances z(t_j) → z(t_{j+1}) with the sample f(t_j) and the known input held over
  /// [t_j, t_{j+1}] (ignored unless input_order ≥ 0). The first call sets z = (f, 0, …, 0) before
  /// advancing. Allocates nothing.
  void update(double f, double input = 0.0);
  /// z = (f, 0, …, 0): the estimate before any derivative is known.
  void initialize(double f);
  /// Back to the state before the first sample.
  void reset();

  int order() const { return k_; }
  double L() const { return L_; }
  double step() const { return tau_; }
  bool initialized() const { return initialized_; }
  const Estimates& coefficients() const { return gain_; }  ///< λ̃_{k−i} L^{(i+1)/(k+1)}

 private:
  int k_;
  double L_, tau_;
  DifferentiatorDiscretization disc_;
  int input_order_;
  Estimates gain_;    // gain_[i] = λ̃_{k−i} L^{(i+1)/(k+1)}
  Estimates taylor_;  // taylor_[m] = τ^m / m!
  Estimates z_;       // estimates
  bool initialized_ = false;
};

std::string_view to_string(DifferentiatorDiscretization d);

}  // namespace dhosmc
