// Exogenous signals of eq. (LS): matched disturbance d(t), mismatched δ(t) (bᵀδ = 0) and noise
// w(t), as muparser expressions in t with rand() ~ U[0,1) and randn() ~ N(0,1) from a seeded
// generator.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dhosmc/model/chain.hpp"

namespace mu {
class Parser;
}

namespace dhosmc {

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
class SignalGenerator {
 public:
  /// Throws InputError naming the key (signals.d, signals.delta[i], signals.w[i],
  /// signals.let[i]) on a parse error, an unknown variable, a wrong count, or δ_n ≠ 0.
  SignalGenerator(const SignalSpec& spec, int n, std::uint64_t seed);
  ~SignalGenerator();
  SignalGenerator(const SignalGenerator&) = delete;
  SignalGenerator& operator=(const SignalGenerator&) = delete;

  int order() const { return n_; }
  /// Back to the first draw of `seed`.
  void reseed(std::uint64_t seed);
  /// d(t) and δ(t) (evaluates the lets at t first). Throws InputError if δ_n(t) ≠ 0.
  void disturbances(double t, double& d, StateVector& delta);
  /// w at the time of the last disturbances() call.
  void noise(StateVector& w);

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
  void define_functions(mu::Parser& p);  // pi, rand(), randn() (this generator's draws)
  void bind(mu::Parser& p, const std::string& expr, const std::string& key);

  int n_;
  double t_ = 0.0;
  Rng rng_;
  SignalSpec spec_;
  std::deque<double> let_values_;  // stable addresses for muparser
  std::vector<std::unique_ptr<mu::Parser>> lets_, delta_, w_;
  std::unique_ptr<mu::Parser> d_;
  bool deterministic_ = false;
  std::size_t record_capacity_ = 0, recorded_ = 0, call_ = 0, replayed_ = 0;
  std::vector<double> record_;  // per call: t, d, δ (n), lets
};

}  // namespace dhosmc
