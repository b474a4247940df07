#include "dhosmc/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <stdexcept>
#include <string>
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

// ẋ = A x + b(u + d) + δ for the chain of integrators, eq. (LS).
inline void chain_rhs(const StateVector& x, double u_plus_d, const StateVector& delta,
                      StateVector& xdot) {
  const int n = static_cast<int>(x.size());
  for (int i = 0; i + 1 < n; ++i) xdot[i] = x[i + 1] + delta[i];
  xdot[n - 1] = u_plus_d + delta[n - 1];
}

}  // namespace

void validate(const SimulationSpec& s) {
  auto positive = [](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(std::string(key) + " must be a finite number > 0, got " + std::to_string(v));
  };
  positive(s.step, "simulation.step");
  positive(s.duration, "simulation.duration");
  positive(s.divergence_limit, "simulation.divergence_limit");
  if (s.substeps < 1 || s.substeps > kMaxSubsteps)
    throw InputError("simulation.substeps must be an integer >= 1 and <= " +
                     std::to_string(kMaxSubsteps) + ", got " + std::to_string(s.substeps));
  // The limit counts work, not samples: every sub-step of every sample costs `stages`
  // right-hand sides (in double: the product of in-range inputs cannot overflow).
  const int stages = rhs_per_substep(s.method);
  const double work = s.duration / s.step * s.substeps * stages;
  if (!(work <= kMaxRhsEvaluations)) {
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "simulation: (duration / step) x substeps x stages = (%g / %g) x %d x %d = %.3g "
                  "right-hand-side evaluations exceed the limit of %.0e (method %s: %d per "
                  "substep); take a longer simulation.step, a shorter simulation.duration or "
                  "fewer simulation.substeps",
                  s.duration, s.step, s.substeps, stages, work, kMaxRhsEvaluations,
                  s.method == Method::kRk4 ? "rk4" : "euler", stages);
    throw InputError(msg);
  }
  if (s.duration / s.step < 0.5)
    throw InputError("simulation.duration is shorter than half a step");
}

std::int64_t step_count(const SimulationSpec& s) {
  return static_cast<std::int64_t>(std::llround(s.duration / s.step));
}

StageTimes stage_times(const SimulationSpec& s) {
  if (s.method == Method::kRk4) return {2 * s.substeps + 1, 0.5 * s.step / s.substeps};
  return {s.substeps, s.step / s.substeps};
}

std::int64_t disturbance_calls(const SimulationSpec& s) {
  // The last sample integrates no further: d and δ at t_N alone.
  return step_count(s) * stage_times(s).count + 1;
}

Simulator::Simulator(const SimulationSpec& spec, const Eigen::Ref<const Vector>& x0,
                     SignalGenerator& signals, const std::vector<Controller*>& controllers,
                     const PlantSpec& plant, const LoopHardware& hardware)
    : Simulator(spec, x0, signals, controllers) {
  validate(hardware.actuator);
  validate(hardware.sensor, n_);
  hardware_ = hardware;
  state_signals_ = signals.state_dependent();
  // The chain with nothing between controller and plant: today's code path, bit for bit.
  if (plant.kind == PlantKind::kChain && hardware.identity() && !state_signals_) {
    validate(plant, n_);
    return;
  }
  plant_ = std::make_unique<Plant>(plant, n_);
  for (std::size_t j = 0; j < controllers_.size(); ++j)
    actuators_.emplace_back(hardware.actuator, spec_.step);
  sd_delta_.setZero(n_);
  delta_chain_.setZero(n_);
  if (!hardware.reference.r.empty()) {
    if (plant.kind == PlantKind::kLinear) {
      if (plant.c.size() == 0)
        throw InputError(
            "reference.r: a linear plant tracks its output y = c x; give plant.c (n entries)");
      // The output in chain coordinates, y = (c T⁻¹) z: it must be γ z_1 (relative degree n),
      // so that y ≡ r fixes the whole reference state z_ref = (r, …, r^(n−1))/γ.
      const Vector row = plant.form.T_inv.transpose() * plant.c;
      const double scale = plant.c.norm() * plant.form.T_inv.norm(), tol = kOutputTolerance;
      double worst = 0.0;
      for (int i = 1; i < n_; ++i) worst = std::max(worst, std::abs(row[i]));
      gamma_ = row[0];
      if (!(std::abs(gamma_) > tol * scale) || !(worst <= tol * scale)) {
        std::string shown;
        for (int i = 0; i < n_; ++i) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.6g", i ? ", " : "", row[i]);
          shown += buf;
        }
        char tail[160];
        std::snprintf(tail, sizeof tail,
                      "] is not gamma e_1' (each later entry <= %g x |c| |T^-1| = %.3g, gamma "
                      "nonzero)",
                      tol, tol * scale);
        throw InputError(
            "plant.c: the output c x must have relative degree n (c b = ... = c A^(n-2) "
            "b = 0, c A^(n-1) b != 0) to track a reference: c T^-1 = [" +
            shown + tail);
      }
    }
    reference_ = std::make_unique<ReferenceGenerator>(hardware.reference, n_, spec_.step);
    r_.assign(static_cast<std::size_t>(n_) + 1, 0.0);
    z_ref_.setZero(n_);
    x_ref_.setZero(n_);
    e_.assign(controllers_.size(), StateVector::Zero(n_));
  }
  if (state_signals_) signals_.reserve(stages_);
  plant_->start(StateVector(x0));
  z_.assign(controllers_.size(), StateVector::Zero(n_));
  for (StateVector* v : {&xdot_, &k1_, &k2_, &k3_, &k4_, &tmp_}) v->setZero(n_);
}

Simulator::Simulator(const SimulationSpec& spec, const Eigen::Ref<const Vector>& x0,
                     SignalGenerator& signals, const std::vector<Controller*>& controllers)
    : spec_(spec), n_(static_cast<int>(x0.size())), signals_(signals), controllers_(controllers) {
  validate(spec_);
  check_order(n_);
  if (signals.order() != n_)
    throw InputError("the signals are of order " + std::to_string(signals.order()) +
                     ", the plant of order " + std::to_string(n_));
  if (!x0.allFinite()) throw InputError("plant.x0 has a non-finite entry");
  for (Controller* c : controllers_) {
    if (c->order() != n_)
      throw InputError("a controller of order " + std::to_string(c->order()) +
                       " cannot drive a plant of order " + std::to_string(n_));
    c->reset();
  }
  x_.assign(controllers_.size(), StateVector(x0));
  status_.assign(controllers_.size(), LoopStatus{});
  stages_ = stage_times(spec_);
  stage_d_.assign(stages_.count, 0.0);
  stage_delta_.assign(stages_.count, StateVector::Zero(n_));
  y_.assign(controllers_.size(), StateVector::Zero(n_));
  V_.assign(controllers_.size(), 0.0);
  jobs_.reserve(controllers_.size());
  requests_.assign(controllers_.size(), NormRequest{});
  w_.setZero(n_);
  steps_ = step_count(spec_);
  alive_ = static_cast<int>(controllers_.size());
}

void Simulator::diverge(int loop, double t, const char* what) {
  status_[loop] = LoopStatus{true, t, what};
  --alive_;
}

void Simulator::integrate(StateVector& x, double u) const {
  const double hs = spec_.step / spec_.substeps;
  StateVector k1(n_), k2(n_), k3(n_), k4(n_), tmp(n_);
  for (int j = 0; j < spec_.substeps; ++j) {
    if (spec_.method == Method::kEuler) {
      chain_rhs(x, u + stage_d_[j], stage_delta_[j], k1);
      x += hs * k1;
      continue;
    }
    const int s = 2 * j;  // stages s (t_j), s+1 (t_j + hs/2), s+2 (t_j + hs)
    chain_rhs(x, u + stage_d_[s], stage_delta_[s], k1);
    tmp = x + 0.5 * hs * k1;
    chain_rhs(tmp, u + stage_d_[s + 1], stage_delta_[s + 1], k2);
    tmp = x + 0.5 * hs * k2;
    chain_rhs(tmp, u + stage_d_[s + 1], stage_delta_[s + 1], k3);
    tmp = x + hs * k3;
    chain_rhs(tmp, u + stage_d_[s + 2], stage_delta_[s + 2], k4);
    x += (hs / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

// d and δ of a stage: shared by the loops, or (state-dependent signals) evaluated with the
// loop's own state at that stage, the random draws common to all loops.
void Simulator::stage_signals(int stage, const StateVector& x, double& d, StateVector& delta) {
  if (!state_signals_) {
    d = stage_d_[stage];
    delta = stage_delta_[stage];
    return;
  }
  signals_.disturbances(stage, x, d, delta);
}

int Simulator::integrate_plant(StateVector& x, double u, double t, const StateVector& xdot0) {
  const double hs = spec_.step / spec_.substeps;
  Plant& p = *plant_;
  double& d = sd_d_;
  StateVector& delta = sd_delta_;
  for (int j = 0; j < spec_.substeps; ++j) {
    // The first stage of substep j is (t_j, x): for j = 0 the sample's rhs, given.
    const StateVector& k1 = j == 0 ? xdot0 : k1_;
    if (spec_.method == Method::kEuler) {
      if (j > 0) {
        stage_signals(j, x, d, delta);
        if (!p.rhs(stages_.at(t, j), x, u + d, delta, k1_)) return j;
      }
      x += hs * k1;
      continue;
    }
    const int s = 2 * j;  // stages s (t_j), s+1 (t_j + hs/2), s+2 (t_j + hs)
    const double t0 = stages_.at(t, s), t1 = stages_.at(t, s + 1), t2 = stages_.at(t, s + 2);
    if (j > 0) {
      stage_signals(s, x, d, delta);
      if (!p.rhs(t0, x, u + d, delta, k1_)) return s;
    }
    tmp_ = x + 0.5 * hs * k1;
    stage_signals(s + 1, tmp_, d, delta);
    if (!p.rhs(t1, tmp_, u + d, delta, k2_)) return s + 1;
    tmp_ = x + 0.5 * hs * k2_;
    stage_signals(s + 1, tmp_, d, delta);
    if (!p.rhs(t1, tmp_, u + d, delta, k3_)) return s + 1;
    tmp_ = x + hs * k3_;
    stage_signals(s + 2, tmp_, d, delta);
    if (!p.rhs(t2, tmp_, u + d, delta, k4_)) return s + 2;
    x += (hs / 6.0) * (k1 + 2.0 * k2_ + 2.0 * k3_ + k4_);
  }
  return -1;
}

bool Simulator::finished() const {
  return k_ > steps_ || alive_ == 0;
}

void Simulator::sample(std::vector<detail::NormJob>& jobs) {
  const double h = spec_.step;
  const double t = static_cast<double>(k_) * h;
  if (state_signals_) {
    signals_.begin_sample(t, stages_);
  } else {
    signals_.disturbances(t, stage_d_[0], stage_delta_[0]);
    signals_.noise(w_);
    if (k_ != steps_)  // d and δ at the remaining stage times, shared by all loops
      for (int i = 1; i < stages_.count; ++i)
        signals_.disturbances(stages_.at(t, i), stage_d_[i], stage_delta_[i]);
  }
  if (reference_) {  // the same reference for every loop
    reference_->sample(t, r_.data());
    for (int i = 0; i < n_; ++i) z_ref_[i] = r_[i] / gamma_;
    feedforward_ = r_[n_] / gamma_;
    plant_->from_chain(z_ref_, x_ref_);
  }
  // The norms the ILF controllers begin with, evaluated together (their latencies overlap).
  const int loops = static_cast<int>(controllers_.size());
  for (int j = 0; j < loops; ++j) {
    if (status_[j].diverged) continue;
    // The controller's input: the chain coordinates of the measurement.
    const StateVector* in = &y_[j];
    if (plant_) {
      if (state_signals_) signals_.noise(x_[j], w_);
      y_[j] = x_[j] + w_;
      quantize(hardware_.sensor, y_[j]);
      plant_->to_chain(y_[j], z_[j]);
      in = &z_[j];
      if (reference_) {
        e_[j] = z_[j] - z_ref_;
        in = &e_[j];
      }
    } else {
      y_[j] = x_[j] + w_;
    }
    requests_[j] = controllers_[j]->norm_request();
    if (requests_[j].norm)
      jobs.push_back(detail::NormJob{requests_[j].norm, in->data(), requests_[j].guess, &V_[j]});
  }
}

bool Simulator::advance(Observer& observer) {
  const double h = spec_.step;
  const double t = static_cast<double>(k_) * h;
  const bool last = k_ == steps_;
  const int loops = static_cast<int>(controllers_.size());
  for (int j = 0; j < loops; ++j) {
    if (status_[j].diverged) continue;
    StateVector& x = x_[j];
    const StateVector& y = y_[j];
    if (plant_) {
      advance_plant(observer, j, t, last);
      continue;
    }
    const ControlSample c = requests_[j].norm ? controllers_[j]->step_with_norm(t, y, V_[j])
                                              : controllers_[j]->step(t, y);
    observer.on_sample(j, Sample{t, x, y, c.u, stage_d_[0], c.V, c.psi, c.xhat, c.u});
    if (!std::isfinite(c.u)) {
      diverge(j, t, "the control u is not finite");
      continue;
    }
    if (last) {
      status_[j].time = t;
      continue;
    }
    integrate(x, c.u);
    if (!x.allFinite()) {
      diverge(j, t + h, "the state x is not finite");
    } else if (x.cwiseAbs().maxCoeff() > spec_.divergence_limit) {
      diverge(j, t + h, "|x| exceeds simulation.divergence_limit");
    }
  }
  ++k_;
  return !finished();
}

void Simulator::advance_plant(Observer& observer, int j, double t, bool last) {
  const double h = spec_.step;
  StateVector& x = x_[j];
  const StateVector& z = z_[j];
  const StateVector& in = reference_ ? e_[j] : z;  // tracking: the controller sees z − z_ref
  const ControlSample c = requests_[j].norm ? controllers_[j]->step_with_norm(t, in, V_[j])
                                            : controllers_[j]->step(t, in);
  // Tracking: ė_n = v + d_eff − r^(n)/γ, so v carries the feed-forward r^(n)/γ.
  const double v = reference_ ? c.u + feedforward_ : c.u;
  double u_command = std::numeric_limits<double>::quiet_NaN();
  const bool input_ok = std::isfinite(v) && plant_->input(t, y_[j], z, v, u_command);
  // The actuator between the controller and the plant: delay, rate limit, saturation.
  const double u = input_ok ? actuators_[j].apply(u_command) : u_command;
  const bool limited = input_ok && actuators_[j].limited();
  // d_eff = ż_n − v at the sample, with the true state and the applied u.
  double d_eff = std::numeric_limits<double>::quiet_NaN();
  bool g_ok = true;
  const bool linear = plant_->kind() == PlantKind::kLinear;
  double beta_d = std::numeric_limits<double>::quiet_NaN();
  if (input_ok) {
    double& d = sd_d_;
    StateVector& delta = sd_delta_;
    stage_signals(0, x, d, delta);
    // ẋ at the sample (stage 0 of the integration below) and d_eff from the same evaluation.
    g_ok = plant_->sample_rhs(t, x, z, u_command, u, d, delta, v, xdot_, d_eff);
    if (linear) plant_->signals_to_chain(d, delta, beta_d, delta_chain_);
  }
  Sample sample{t,     x,   y_[j], input_ok ? u : std::numeric_limits<double>::quiet_NaN(),
                d_eff, c.V, c.psi, c.xhat,
                v};
  sample.limited = limited;
  if (reference_) sample.x_ref = &x_ref_;
  if (linear && input_ok) sample.beta_d = beta_d, sample.delta_chain = &delta_chain_;
  observer.on_sample(j, sample);
  if (!std::isfinite(v)) return diverge(j, t, "the control v is not finite");
  if (!input_ok)
    return diverge(j, t,
                   plant_->kind() == PlantKind::kNormalForm
                       ? "u = (v - f_nominal)/g_nominal is undefined: plant.g_nominal is 0 or u is "
                         "not finite at the sample"
                       : "the plant input u = (v - a'z)/beta is not finite");
  if (!g_ok)
    return diverge(j, t, "plant.g reached 0 (changed sign or is not finite) at the sample");
  if (last) {
    status_[j].time = t;
    return;
  }
  const int stage = integrate_plant(x, u, t, xdot_);
  if (stage >= 0)
    return diverge(j, stages_.at(t, stage),
                   "plant.g reached 0 (changed sign or is not finite) during the integration");
  if (!x.allFinite()) {
    diverge(j, t + h, "the state x is not finite");
  } else if (x.cwiseAbs().maxCoeff() > spec_.divergence_limit) {
    diverge(j, t + h, "|x| exceeds simulation.divergence_limit");
  }
}

bool Simulator::step(Observer& observer) {
  if (finished()) return false;
  jobs_.clear();
  sample(jobs_);
  HomogeneousNorm::evaluate_batch(jobs_.data(), static_cast<int>(jobs_.size()));
  return advance(observer);
}

bool step_lockstep(Simulator& a, Observer& oa, Simulator& b, Observer& ob,
                   std::vector<detail::NormJob>& jobs) {
  if (a.finished() || b.finished()) {  // the other one alone
    a.step(oa);
    b.step(ob);
    return !(a.finished() && b.finished());
  }
  jobs.clear();
  a.sample(jobs);
  b.sample(jobs);
  HomogeneousNorm::evaluate_batch(jobs.data(), static_cast<int>(jobs.size()));
  a.advance(oa);
  b.advance(ob);
  return !(a.finished() && b.finished());
}

const std::vector<LoopStatus>& Simulator::run(Observer& observer) {
  while (step(observer)) {
  }
  return status_;
}

}  // namespace dhosmc
