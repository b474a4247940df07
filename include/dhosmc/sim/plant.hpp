// The plant a scenario's controllers drive, and its map to the chain of integrators of eq. (LS)
// the controllers are designed for:
//   chain        ẋ = A_chain x + e_n (u + d) + δ                       (today's plant; z = y, u =
//   v) linear       ẋ = A x + b (u + d) + δ,  z = T y,  u = (v − aᵀz)/β  (ChainForm, Brunovsky)
//   normal-form  ẋ_i = x_{i+1}, ẋ_n = f(x, t) + g(x, t)(u + d) + δ_n,
//                z = y,  u = (v − f̂(y, t))/ĝ(y, t)  (f̂, ĝ the nominal model, default f, g)
// In chain coordinates every plant is ż = A_chain z + e_n (v + d_eff) + δ_chain: the model error,
// the noise through aᵀ or f̂, ĝ and the actuator's clipping all become the matched d_eff that
// Theorem 3 bounds (Simulator reports it per sample).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "dhosmc/model/chain.hpp"
#include "dhosmc/model/chain_form.hpp"

namespace mu {
class Parser;
}

namespace dhosmc {

enum class PlantKind { kChain, kLinear, kNormalForm };
/// "chain", "linear", "normal-form".
std::string_view to_string(PlantKind kind);

/// [plant] beyond order and x0 (which stay Scenario::order and Scenario::x0), as plain data.
struct PlantSpec {
  PlantKind kind = PlantKind::kChain;
  Matrix A;  ///< linear: n×n
  Vector b;  ///< linear: n
  Vector c;  ///< linear, optional: the scalar output c x a reference is tracked on
  /// normal-form: muparser expressions in x1…xn and t; f_nominal, g_nominal empty: f, g.
  std::string f, g, f_nominal, g_nominal;
  /// linear: z = T x, filled in by whoever reads A and b (the io layer calls design's
  /// chain_form); checked again by validate().
  ChainForm form;
};

/// The relative residual below which validate() accepts a ChainForm against A and b:
/// ‖T A − (A_chain + e_n aᵀ) T‖ + ‖T b − β e_n‖ over (‖T‖(‖A‖ + ‖b‖) + |β| + ‖a‖‖T‖).
inline constexpr double kChainFormTolerance = 1e-9;

/// InputError naming plant.KEY: sizes against n, non-finite entries, a linear plant without its
/// ChainForm or with one that does not transform (A, b) to the chain, cond(T) over
/// kMaxChainFormCondition-like limits are the design layer's; f, g missing, an expression that
/// does not parse, uses x_k with k > n or an unknown name.
void validate(const PlantSpec& spec, int n);

/// The run-time plant: muparser state for the normal form (mutable; one per simulator).
/// Every member allocates nothing after construction.
class Plant {
 public:
  Plant(const PlantSpec& spec, int n);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  PlantKind kind() const { return kind_; }
  int order() const { return n_; }

  /// The sign g must keep: that of g(x0, 0) (normal form). InputError naming plant.g when
  /// g(x0, 0) is 0 or not finite. rhs() refuses g until this is called.
  void start(const StateVector& x0);
  /// ẋ at (t, x) with the plant input u + d held and the mismatched δ. False when the true
  /// g(x, t) of a normal-form plant is 0, not finite or of the other sign than at the start: the
  /// plant went through g = 0, where u no longer acts (xdot is then unspecified).
  bool rhs(double t, const StateVector& x, double u_plus_d, const StateVector& delta,
           StateVector& xdot);
  /// z = T y (linear) or z = y.
  void to_chain(const StateVector& y, StateVector& z) const;
  /// x = T⁻¹ z (linear) or x = z.
  void from_chain(const StateVector& z, StateVector& x) const;
  /// The plant input for the chain input v, at (t, y) with z = to_chain(y): (v − aᵀz)/β or
  /// (v − f̂(y, t))/ĝ(y, t). False when ĝ(y, t) = 0 or the result is not finite.
  bool input(double t, const StateVector& y, const StateVector& z, double v, double& u);
  /// The signals d, δ in chain coordinates: beta_d = β d (all of d is matched, it enters
  /// through b) and delta_z = T δ (z = x for the chain and the normal form: β = 1, T = I).
  void signals_to_chain(double d, const StateVector& delta, double& beta_d,
                        StateVector& delta_z) const;
  /// The plant at a sample, from one evaluation of its right-hand side: xdot = ẋ at (t, x) with
  /// the applied input u_applied + d and the mismatched δ (what rhs() gives, the integrator's
  /// stage 0), and d_eff = ż_n − v, the matched disturbance the chain sees when the controller
  /// asked for v, measured z_meas = T y, was given u_applied (u_command the input for v) and the
  /// plant has the true x, d and δ. Linear: β d + β (u_applied − u_command) + aᵀ(T x − z_meas) +
  /// (T δ)_n, each term added only when it is not structurally zero (so the chain's own A, b
  /// give d itself, bit for bit); chain: d + (u_applied − u_command); normal form: ẋ_n − v =
  /// f(x, t) + g(x, t)(u_applied + d) + δ_n − v, the last entry of xdot. Returns what rhs()
  /// returns (false: g = 0 at the sample).
  bool sample_rhs(double t, const StateVector& x, const StateVector& z_meas, double u_command,
                  double u_applied, double d, const StateVector& delta, double v, StateVector& xdot,
                  double& d_eff) {
    const bool ok = rhs(t, x, u_applied + d, delta, xdot);
    // Normal form: z = x, so ż_n = ẋ_n, which rhs() has just summed (no second round of f, g).
    // Inline: once per sample on the hot path, as cheap as the rhs call alone.
    d_eff = kind_ == PlantKind::kNormalForm
                ? xdot[n_ - 1] - v
                : matched_disturbance(x, z_meas, u_command, u_applied, d, delta);
    return ok;
  }

 private:
  struct Sparse {  // the nonzero entries of a row, so that structural zeros add no -0.0 + 0.0
    std::vector<int> col;
    std::vector<double> val;
  };
  double eval(mu::Parser& p, double t, const StateVector& x);
  /// sample_rhs's d_eff of the chain and the linear plant (no rhs needed).
  double matched_disturbance(const StateVector& x, const StateVector& z_meas, double u_command,
                             double u_applied, double d, const StateVector& delta) const;

  PlantKind kind_;
  int n_;
  std::vector<Sparse> A_, T_, T_inv_;
  Sparse a_;
  Vector b_;
  double beta_ = 1.0;
  double g_sign_ = 0.0;
  double vars_[kMaxOrder + 1] = {};  // x1…xn, t (muparser binds their addresses)
  std::unique_ptr<mu::Parser> f_, g_, f_hat_, g_hat_;
};

}  // namespace dhosmc
