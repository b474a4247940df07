// A greedy worst-case perturbation for the loop the numeric certificate covers
// (design/numeric_certificate.hpp): ẋ = Ax + b(u + d) + δ, y = x + w, with u the ILF HOSMC
// (Ψ = max(V(y), V_min)) or the delayed HOSMC (Ψ of eq. (Psi)) evaluated continuously.
//
// At each step t_k the adversary picks w, δ, d in the certificate's box |w_i| ≤ w̄_i,
// |δ_i| ≤ δ̄_i, |d| ≤ d̄ to maximise dW/dt = ∇W(x)·(Ax + b(u(x + w) + d) + δ), W = V_{P_a} the
// analysis norm: δ and d enter linearly (δ_i = δ̄_i sign ∂_iW, d = d̄ sign ∂_nW), w only through
// u, so w maximises sign(∂_nW)·u over the box's vertices, its centre and face centres and a few
// random points. They are held over the step; x follows by RK4 with u evaluated at every stage.
// The trajectory is realizable (w, δ, d are piecewise constant inside the box), so the largest
// W it reaches after the transient is a lower bound of the worst-case ultimate bound: a
// certificate r* below it is wrong.
//
// Greedy is myopic: it settles on one equilibrium. So every constant vertex perturbation's
// equilibrium is computed too (ẋ = 0: x_{i+1} = −δ_i, u(x + w) = −d − δ_n, x₁ by bisection;
// x(t) ≡ x_eq is a solution, for the delayed law with a constant history: Ψ = V(y) there), n ≤ 6,
// and one more greedy run starts at the worst of them. The lower bound is the larger of both.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct AdversaryOptions {
  double step = 1e-4;      ///< RK4 step h > 0 (the delayed law needs η a multiple of h)
  double duration = 10.0;  ///< per run; the maximum is taken over t ≥ duration/2
  /// Initial levels r: x₀ = D(r) z on {W = r}, `directions` z's per level (fixed by seed).
  std::vector<double> levels = {0.1, 0.3, 1.0};
  int directions = 2;
  int random_candidates = 4;  ///< random points of the w box tried per step besides the fixed set
  unsigned seed = 1;
  Matrix P_a;  ///< the analysis norm W = V_{P_a} (empty: the design's P)
  /// Called with every perturbation the adversary applies (t_k, w, δ, d), if set.
  std::function<void(double, const Vector&, const Vector&, double)> observer;
};

struct AdversarialRun {
  double level = 0;  ///< W(x₀)
  Vector x0;
  double max_W = 0;         ///< max W(x(t_k)) over t_k ≥ T/2
  double max_W_third = 0;   ///< the same over [T/2, 3T/4) and
  double max_W_fourth = 0;  ///< over [3T/4, T]: close when the run has settled
  double max_W_all = 0;     ///< over the whole run
  double max_x_norm = 0;    ///< max |x| (Euclidean) over t_k ≥ T/2
  bool finite = true;       ///< false: x became non-finite (max_W = +inf)
};

struct AdversarialResult {
  double max_W = 0;          ///< the lower bound: max(greedy_max_W, equilibrium_W)
  double greedy_max_W = 0;   ///< max over the greedy runs of their max_W
  double equilibrium_W = 0;  ///< W at the worst constant vertex equilibrium (0: none, n > 6)
  Vector equilibrium_x;      ///< that equilibrium (its run is the last of `runs`)
  int equilibria = 0;        ///< constant vertex perturbations with an equilibrium found
  double max_x_norm = 0;     ///< max over the runs of max |x| over t ≥ T/2
  int worst_run = -1;        ///< index of the run with the largest max_W
  std::vector<AdversarialRun> runs;
  long steps = 0;  ///< RK4 steps over all runs
  double seconds = 0;
};

/// Runs the adversary for the loop `loop` describes (controller, v_min or χ and η, the sups; its
/// other fields are unused). Throws InputError naming the field on bad options (sizes, P or P_a,
/// step, duration, levels, directions, η not a multiple of the step).
AdversarialResult adversarial_perturbation(const Vector& K, const Matrix& P,
                                           const NumericCertificateOptions& loop,
                                           const AdversaryOptions& options);

std::string adversarial_summary(const AdversarialResult& r);

}  // namespace dhosmc
