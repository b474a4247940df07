// Closed-loop simulation of eq. (LS) with sampled controllers. All controllers of a run advance in
// lockstep on one signal realization (identical d, δ, w for every controller).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/detail/norm_batch.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/actuator.hpp"
#include "dhosmc/sim/plant.hpp"
#include "dhosmc/sim/reference.hpp"
#include "dhosmc/sim/sensor.hpp"
#include "dhosmc/sim/signals.hpp"

namespace dhosmc {

enum class Method {
  kEuler,  ///< x_{k+1} = x_k + h(A x_k + b(u_k + d(t_k)) + δ(t_k)), exactly as in Section 6
  kRk4,    ///< classic Runge–Kutta 4 for the plant, u held over the sample (zero-order hold)
};

struct SimulationSpec {
  double step = 5e-3;      ///< sampling step h > 0
  double duration = 10.0;  ///< T > 0; samples t_k = k h for k = 0 … round(T/h)
  Method method = Method::kEuler;
  int substeps = 1;               ///< integration steps per sample (RK4 and Euler alike)
  std::uint64_t seed = 1;         ///< seed of rand()/randn() in the signals
  double divergence_limit = 1e6;  ///< |x|∞ beyond this stops a loop as diverged
};

/// The most integration substeps per sample (simulation.substeps).
inline constexpr int kMaxSubsteps = 10000;
/// The most right-hand-side evaluations of the plant in one run: (duration / step) × substeps ×
/// rhs_per_substep(method) (docs/limits.md). The paper's scenario needs 2000.
inline constexpr double kMaxRhsEvaluations = 1e9;
/// Right-hand sides per substep: euler 1, rk4 4.
constexpr int rhs_per_substep(Method m) {
  return m == Method::kRk4 ? 4 : 1;
}

/// Throws InputError naming the key (simulation.step, …) on bad values, and when the
/// run would exceed kMaxRhsEvaluations.
void validate(const SimulationSpec& spec);
/// Number of steps N = round(T/h) (the last sample is t_N ≈ T).
std::int64_t step_count(const SimulationSpec& spec);
/// The times within a sample at which the integrator evaluates d and δ: the sample at t_k calls
/// SignalGenerator::disturbances() at t_k + i·spacing for i = 0 … count − 1 (euler: the start of
/// each substep; rk4: the start and midpoint of each substep and the end of the last). The
/// simulator and every replay of its signals (the sweep's certificate curves) share them.
struct StageTimes {
  int count = 1;
  double spacing = 0.0;
  double at(double t, int i) const { return t + static_cast<double>(i) * spacing; }
};
StageTimes stage_times(const SimulationSpec& spec);

/// Number of SignalGenerator::disturbances() calls of one run (one per sample, plus the inner
/// stage times of the integrator).
std::int64_t disturbance_calls(const SimulationSpec& spec);

/// One sample of one closed loop, as written to the output files.
struct Sample {
  double t;
  const StateVector& x;
  const StateVector& y;
  double u, d, V, psi;
  const StateVector* xhat = nullptr;  ///< the controller's state estimate (output feedback)
  /// The chain input v the controller asked for (u for a chain plant). For a linear or
  /// normal-form plant, u is the plant input that realizes it and d is d_eff = ż_n − v at the
  /// sample (z the chain coordinates of the true x): the matched disturbance the chain sees.
  double v = 0.0;
  /// Whether the actuator clipped this sample's command (u_max or rate_max).
  bool limited = false;
  /// With a [reference]: x_ref in the plant's coordinates (T⁻¹ z_ref for a linear plant), the
  /// same for every loop at t; the tracking error is x − x_ref. Null without a reference.
  const StateVector* x_ref = nullptr;
  /// Linear plant: the sample's true d and δ (at t, at the loop's state) in chain coordinates,
  /// T (b d + δ) = e_n (β d + (T δ)_n) + ((T δ)_1, …, (T δ)_{n−1}, 0): beta_d = β d and
  /// delta_chain = T δ, whose last entry is matched and the others the mismatched δ of
  /// Theorem 3. NaN and null for the other plants (there δ_n = 0 is required: no split).
  double beta_d = std::numeric_limits<double>::quiet_NaN();
  const StateVector* delta_chain = nullptr;
};

/// What stands between a controller and the plant, the same for every loop: the actuator
/// (applied to the plant input u), the sensor's quantization (of y = x + w) and the reference
/// the controllers track (their input is z − z_ref, v gains the feed-forward).
struct LoopHardware {
  ActuatorSpec actuator;
  SensorSpec sensor;
  ReferenceSpec reference;
  bool identity() const { return actuator.identity() && sensor.identity() && reference.r.empty(); }
};

/// The relative tolerance of the test c T⁻¹ = γ e_1ᵀ (a linear plant with a reference): each
/// |(c T⁻¹)_i|, i ≥ 2, must be ≤ this × ‖c‖ ‖T⁻¹‖ (rounding of T⁻¹ is ~1e-16 ‖T⁻¹‖).
inline constexpr double kOutputTolerance = 1e-9;

/// Receives the samples of every loop, in time order (loop index = controller index).
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_sample(int loop, const Sample& s) = 0;
};

struct LoopStatus {
  bool diverged = false;
  double time = 0.0;   ///< time of divergence, or the final time
  std::string reason;  ///< why it diverged
};

class Simulator {
 public:
  /// Controllers are borrowed (not owned) and reset at construction. Throws InputError
  /// on bad spec, x0 of the wrong size, or a controller of another order.
  Simulator(const SimulationSpec& spec, const Eigen::Ref<const Vector>& x0,
            SignalGenerator& signals, const std::vector<Controller*>& controllers);
  /// The same for any plant (dhosmc/sim/plant.hpp): each loop measures y = x + w in the plant's
  /// coordinates, its controller acts on z = T y (linear) or y, and its v is applied as the
  /// plant input u. A chain plant without hardware runs exactly the constructor above. Throws
  /// InputError as validate(plant, n) does. With hardware.reference (tracking): each loop's
  /// controller acts on z − z_ref and v = v_controller + r^(n)/γ, where z_ref = (r, …, r^(n−1))
  /// (chain, normal form: γ = 1) or (r, …, r^(n−1))/γ for a linear plant whose output c x = γ z_1
  /// (c T⁻¹ = γ e_1ᵀ within kOutputTolerance, else InputError naming plant.c; no plant.c:
  /// InputError naming reference.r). ReferenceGenerator's errors name reference.KEY.
  Simulator(const SimulationSpec& spec, const Eigen::Ref<const Vector>& x0,
            SignalGenerator& signals, const std::vector<Controller*>& controllers,
            const PlantSpec& plant, const LoopHardware& hardware = {});

  /// Takes sample k (all loops), then integrates to t_{k+1}; false once the run is over.
  /// Allocates nothing.
  bool step(Observer& observer);
  /// Whether the run is over (every sample taken, or every loop diverged).
  bool finished() const;
  /// Runs to the end; returns the status of each loop.
  const std::vector<LoopStatus>& run(Observer& observer);

  std::int64_t current_step() const { return k_; }
  const std::vector<LoopStatus>& status() const { return status_; }
  const StateVector& state(int loop) const { return x_[loop]; }

 private:
  friend bool step_lockstep(Simulator& a, Observer& oa, Simulator& b, Observer& ob,
                            std::vector<detail::NormJob>& jobs);
  /// step() in two halves around the norm evaluations, for lockstep runs (step_lockstep): takes
  /// sample k's signals and measurements and appends the norm evaluations its controllers begin
  /// with; advance() then runs the controllers (with those norms) and integrates to t_{k+1}.
  void sample(std::vector<detail::NormJob>& jobs);
  bool advance(Observer& observer);
  void integrate(StateVector& x, double u) const;
  /// integrate() for a linear or normal-form plant from (t, x) with u held; xdot0 is its first
  /// stage, ẋ at (t, x) with u and the signals of stage 0 (the sample's Plant::sample_rhs).
  /// The stage index at which g = 0, or −1.
  int integrate_plant(StateVector& x, double u, double t, const StateVector& xdot0);
  void stage_signals(int stage, const StateVector& x, double& d, StateVector& delta);
  void advance_plant(Observer& observer, int loop, double t, bool last);
  void diverge(int loop, double t, const char* what);

  SimulationSpec spec_;
  int n_;
  SignalGenerator& signals_;
  std::vector<Controller*> controllers_;
  std::vector<StateVector> x_;
  std::vector<LoopStatus> status_;
  StageTimes stages_;
  std::vector<double> stage_d_;  // d and δ at the integrator's stage times of the current sample
  std::vector<StateVector> stage_delta_;
  StateVector w_;
  std::vector<StateVector> y_;  // per loop: y = x + w
  std::vector<double> V_;       // per loop: V_y(y) when its controller asked for it
  std::vector<NormRequest> requests_;
  std::vector<detail::NormJob> jobs_;    // the norms of the current sample
  std::unique_ptr<Plant> plant_;         // null: the chain, today's code path
  std::vector<StateVector> z_;           // per loop: the chain coordinates of y (plant_ only)
  StateVector xdot_;                     // ẋ at the sample (advance_plant)
  StateVector k1_, k2_, k3_, k4_, tmp_;  // integrate_plant's stages
  LoopHardware hardware_;
  std::vector<Actuator> actuators_;  // per loop (general path only)
  bool state_signals_ = false;       // the signals use x: evaluated per loop and stage
  std::unique_ptr<ReferenceGenerator> reference_;  // null: regulation to 0
  double gamma_ = 1.0;                             // c x = γ z_1 (linear plant with c)
  std::vector<double> r_;                          // r, r^(1), …, r^(n) at the sample
  StateVector z_ref_, x_ref_;                      // the reference in chain / plant coordinates
  double feedforward_ = 0.0;                       // r^(n)/γ
  std::vector<StateVector> e_;                     // per loop: z − z_ref (the controller's input)
  double sd_d_ = 0.0;                              // a state-dependent stage's d and δ
  StateVector sd_delta_;
  StateVector delta_chain_;  // T δ of the current sample (linear plant)
  std::int64_t k_ = 0, steps_;
  int alive_;
};

/// One step of two simulators (two realizations) in lockstep: the norms of all their loops in one
/// batch, so that four ILF controllers share a vector. Each run is exactly what step() gives it
/// alone. `jobs` is scratch (reserve it once: no allocation then). False once both are finished.
bool step_lockstep(Simulator& a, Observer& oa, Simulator& b, Observer& ob,
                   std::vector<detail::NormJob>& jobs);

}  // namespace dhosmc
