// Exogenous signals of eq. (LS): matched disturbance d(t), mismatched δ(t) (bᵀδ = 0) and noise
// w(t), as muparser expressions in t with rand() ~ U[0,1) and randn() ~ N(0,1) from a seeded
// generator. They may also use the true plant state x1…xn (Coulomb friction "0.3*sign(x2)", a
// model error "-x2/0.05"): then each loop evaluates them at its own state (issue 17).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dhosmc/model/chain.hpp"

namespace mu {
class Parser;
}

namespace dhosmc {

struct StageTimes;  // simulator.hpp: the times within a sample at which d and δ are evaluated

/// Expressions of the signals. Empty δ or w means zero. `let` holds "name = expr" assignments
/// evaluated in order at every evaluation time before d, δ and w (e.g. "r = rand()" for one draw
/// shared by all components of w). Scales multiply the expressions (for amplitude sweeps).
struct SignalSpec {
  std::string d = "0";
  std::vector<std::string> delta;
  std::vector<std::string> w;
  std::vector<std::string> let;
  double d_scale = 1.0, delta_scale = 1.0, w_scale = 1.0;
};

/// Deterministic random source: same seed ⇒ same draws on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }
  void reseed(std::uint64_t seed);
  double uniform();  ///< U[0, 1), 53 random bits
  double normal();   ///< N(0, 1), Box–Muller

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Evaluates the signals; mutable (parsers, generator), one per simulation. Each evaluation time
/// draws fresh random numbers, so every caller sharing one generator sees one realization.
///
/// State-dependent signals (state_dependent()): the expressions see x1…xn, bound to the state
/// passed to disturbances(stage, x, …) / noise(x, …). Every loop of a simulation must see the same
/// realization whatever its state (common random numbers), so begin_sample() opens a sample and
/// the j-th rand() (and, separately, the j-th randn()) evaluated at a stage is drawn once, by the
/// first loop that asks, and replayed to every later evaluation of that stage in the sample (the
/// other loops, and RK4's two evaluations at the midpoint). w has its own draws (as d and w are
/// independent without the state); the lets it uses replay stage 0's.
class SignalGenerator {
 public:
  /// Throws InputError naming the key (signals.d, signals.delta[i], signals.w[i],
  /// signals.let[i]) on a parse error, an unknown variable, a state component beyond n
  /// ("signals.d uses x4 but the plant has order 3"), a wrong count, or δ_n ≠ 0 (unless
  /// matched_delta_allowed: a linear plant takes δ in any channel and reports its split).
  SignalGenerator(const SignalSpec& spec, int n, std::uint64_t seed,
                  bool matched_delta_allowed = false);
  ~SignalGenerator();
  SignalGenerator(const SignalGenerator&) = delete;
  SignalGenerator& operator=(const SignalGenerator&) = delete;

  int order() const { return n_; }
  /// Back to the first draw of `seed`.
  void reseed(std::uint64_t seed);
  /// d(t) and δ(t) (evaluates the lets at t first). Throws InputError if δ_n(t) ≠ 0 (unless
  /// allowed), and if state_dependent() (naming the key that uses x: such signals need the
  /// state-dependent calls below).
  void disturbances(double t, double& d, StateVector& delta);
  /// w at the time of the last disturbances() call.
  void noise(StateVector& w);

  /// Whether any expression (d, δ, w, a let) uses x1…xn.
  bool state_dependent() const { return state_dependent_; }
  /// The key of the first expression using the state ("" if none), for messages.
  const std::string& state_key() const { return state_key_; }
  /// Reserves the draws of samples with `stages` (else the first begin_sample() does).
  void reserve(const StageTimes& stages);
  /// Opens the sample at t: stage i is at stages.at(t, i); forgets the previous sample's draws.
  /// Allocates nothing once reserved for stages.count.
  void begin_sample(double t, const StageTimes& stages);
  /// d and δ at stage `stage` of the open sample, the expressions seeing x. Allocates nothing.
  void disturbances(int stage, const StateVector& x, double& d, StateVector& delta);
  /// w at the sample time (stage 0), seeing x. Allocates nothing.
  void noise(const StateVector& x, StateVector& w);

  /// True when d, δ and the lets draw no random numbers (no rand()/randn()): then they are the
  /// same for every seed.
  bool deterministic() const { return deterministic_; }
  /// For many realizations of one scenario (sweeps): when deterministic(), the first realization
  /// records d, δ and the lets at its first `calls` disturbances() calls, and later ones (after
  /// reseed) replay the record wherever the time matches bit for bit — the same values, without
  /// re-evaluating the expressions. Reserves the record here: no allocation while simulating.
  void record_deterministic(std::size_t calls);
  /// disturbances() calls answered from the record so far.
  std::size_t replayed() const { return replayed_; }

 private:
  // The random draws: straight from rng_, or (state-dependent signals) recorded per stage of the
  // open sample and replayed.
  struct Draws {
    Rng* rng = nullptr;
    bool replay = false;
    int capacity = 0;                     // most draws of one kind in one evaluation of a stage
    std::vector<double> uniform, normal;  // buffers × capacity
    std::vector<int> drawn_uniform, drawn_normal;  // per buffer: draws made this sample
    int active = 0, next_uniform = 0, next_normal = 0;
    double next(bool gaussian);
    void select(int buffer);
  };
  static double rand_callback(void* draws);
  static double randn_callback(void* draws);
  void define_functions(mu::Parser& p);  // pi, rand(), randn() (this generator's draws)
  void bind(mu::Parser& p, const std::string& expr, const std::string& key);
  void check_state_variables(const std::string& expr, const std::string& key);
  void evaluate(double& d, StateVector& delta);  // lets, d, δ at t_ and x_
  // InputError unless δ_n = 0 (the chain and the normal form; linear plants allow any channel).
  void check_unmatched(const StateVector& delta, double t) const;

  int n_;
  bool matched_delta_allowed_ = false;
  double t_ = 0.0;
  double x_[kMaxOrder] = {};  // x1…xn as the expressions see them
  Rng rng_;
  std::unique_ptr<Draws> draws_;
  bool state_dependent_ = false;
  std::string state_key_;
  double sample_t_ = 0.0;
  int stage_count_ = 0, reserved_stages_ = 0;
  double stage_spacing_ = 0.0;
  SignalSpec spec_;
  std::deque<double> let_values_;  // stable addresses for muparser
  std::vector<std::unique_ptr<mu::Parser>> lets_, delta_, w_;
  std::unique_ptr<mu::Parser> d_;
  bool deterministic_ = false;
  std::size_t record_capacity_ = 0, recorded_ = 0, call_ = 0, replayed_ = 0;
  std::vector<double> record_;  // per call: t, d, δ (n), lets
};

namespace detail {
/// The grammar of every signal and reference expression: one muparser expression with one value,
/// no assignment ("x = …"), no comma list. InputError naming `key` otherwise; `assign_hint` ends
/// the message about '=' (where a name can be defined instead).
void check_expression(const std::string& expr, const std::string& key,
                      const std::string& assign_hint);
/// The state components x<i> an expression names, as indices i (1-based; 0 for "x0", −1 for a
/// malformed one such as "x01"), in order of appearance, with their spelling.
std::vector<std::pair<int, std::string>> state_variables(const std::string& expr);
}  // namespace detail

}  // namespace dhosmc
