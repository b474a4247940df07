#include "dhosmc/sim/signals.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

#include <muParser.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dhosmc {

void Rng::reseed(std::uint64_t seed) {
  engine_.seed(seed);
  has_spare_ = false;
}

double Rng::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * 3.14159265358979323846 * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

namespace {

double rand_callback(void* rng) {
  return static_cast<Rng*>(rng)->uniform();
}
double randn_callback(void* rng) {
  return static_cast<Rng*>(rng)->normal();
}

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

// The grammar of a signal expression, enforced here for every key: one muparser expression in t
// (and the let names) with one value; no assignment (muparser's "x = …" would write a variable
// mid-run) and no comma list (muparser returns several values, of which we would read one).
void check_expression(const std::string& expr, const std::string& key) {
  if (trim(expr).empty()) throw InputError(key + " is empty: write an expression in t, e.g. \"0\"");
  for (std::size_t i = 0; i < expr.size(); ++i) {
    if (expr[i] != '=') continue;
    const char before = i > 0 ? expr[i - 1] : ' ', after = i + 1 < expr.size() ? expr[i + 1] : ' ';
    if (after == '=') {  // "=="
      ++i;
      continue;
    }
    if (before != '<' && before != '>' && before != '!')
      throw InputError(key + " = \"" + expr +
                       "\": '=' assigns; compare with '==', or define a name in "
                       "signals.let");
  }
}

}  // namespace

SignalGenerator::SignalGenerator(const SignalSpec& spec, int n, std::uint64_t seed)
    : n_(n), rng_(seed), spec_(spec) {
  check_order(n);
  auto count = [&](const std::vector<std::string>& v, const char* key) {
    if (!v.empty() && static_cast<int>(v.size()) != n)
      throw InputError(std::string(key) + " has " + std::to_string(v.size()) +
                       " expressions, expected " + std::to_string(n) + " (the plant order)");
  };
  count(spec.delta, "signals.delta");
  count(spec.w, "signals.w");
  for (auto [scale, key] : {std::pair{spec.d_scale, "signals.d_scale"},
                            {spec.delta_scale, "signals.delta_scale"},
                            {spec.w_scale, "signals.w_scale"}})
    if (!std::isfinite(scale)) throw InputError(std::string(key) + " must be finite");

  // let: "name = expr"; each name becomes a variable visible to later lets and to d, δ, w. A name
  // must be new: not t, not a muparser constant or function (_pi, _e, sin, …), not a let before.
  std::vector<std::string> let_names;
  const mu::Parser builtins = [&] {
    mu::Parser p;
    p.DefineVar("t", &t_);
    define_functions(p);
    return p;
  }();
  for (std::size_t i = 0; i < spec.let.size(); ++i) {
    const std::string key = "signals.let[" + std::to_string(i) + "]";
    const auto eq = spec.let[i].find('=');
    const std::string name = eq == std::string::npos ? "" : trim(spec.let[i].substr(0, eq));
    if (!valid_name(name))
      throw InputError(key + " = \"" + spec.let[i] +
                       "\": expected \"name = expression\" with a variable name");
    const bool taken = builtins.GetConst().count(name) || builtins.GetFunDef().count(name) ||
                       builtins.GetVar().count(name) ||
                       std::find(let_names.begin(), let_names.end(), name) != let_names.end();
    if (taken)
      throw InputError(key + " = \"" + spec.let[i] + "\": the name " + name +
                       " is taken (t, a constant or function of the expressions, or "
                       "an earlier let): choose another");
    let_names.push_back(name);
    let_values_.push_back(0.0);
  }
  auto make = [&](const std::string& expr, const std::string& key, std::size_t visible_lets) {
    check_expression(expr, key);
    auto p = std::make_unique<mu::Parser>();
    try {
      p->DefineVar("t", &t_);
      for (std::size_t j = 0; j < visible_lets; ++j) p->DefineVar(let_names[j], &let_values_[j]);
    } catch (const mu::Parser::exception_type& e) {
      throw InputError(key + " = \"" + expr + "\": " + e.GetMsg());
    }
    bind(*p, expr, key);
    return p;
  };
  for (std::size_t i = 0; i < spec.let.size(); ++i) {
    const std::string expr = spec.let[i].substr(spec.let[i].find('=') + 1);
    lets_.push_back(make(expr, "signals.let[" + std::to_string(i) + "]", i));
  }
  d_ = make(spec.d, "signals.d", let_names.size());
  for (std::size_t i = 0; i < spec.delta.size(); ++i)
    delta_.push_back(
        make(spec.delta[i], "signals.delta[" + std::to_string(i) + "]", let_names.size()));
  for (std::size_t i = 0; i < spec.w.size(); ++i)
    w_.push_back(make(spec.w[i], "signals.w[" + std::to_string(i) + "]", let_names.size()));

  auto random = [](const std::string& e) { return e.find("rand") != std::string::npos; };
  deterministic_ = !random(spec.d);
  for (const auto& e : spec.delta) deterministic_ = deterministic_ && !random(e);
  for (const auto& e : spec.let) deterministic_ = deterministic_ && !random(e);

  // Trial evaluation (muparser reports unknown names at the first evaluation) and the structural
  // condition bᵀδ = 0 checked at a spread of times; then back to the first draw.
  StateVector delta, w;
  double d;
  for (double t : {0.0, 0.1234567, 1.0, 2.718281828, 10.0, 123.456}) {
    disturbances(t, d, delta);  // InputError if δ_n ≠ 0
    noise(w);
  }
  reseed(seed);
}

SignalGenerator::~SignalGenerator() = default;

void SignalGenerator::define_functions(mu::Parser& p) {
  p.DefineConst("pi", 3.14159265358979323846);
  p.DefineFunUserData("rand", rand_callback, &rng_, false);
  p.DefineFunUserData("randn", randn_callback, &rng_, false);
}

void SignalGenerator::bind(mu::Parser& p, const std::string& expr, const std::string& key) {
  try {
    define_functions(p);
    p.SetExpr(expr);
    p.Eval();  // syntax and unknown variables surface here
    if (p.GetNumResults() != 1)
      throw InputError(key + " = \"" + expr + "\" has " + std::to_string(p.GetNumResults()) +
                       " comma-separated values: one expression gives one value");
  } catch (const mu::Parser::exception_type& e) {
    throw InputError(key + " = \"" + expr + "\": " + e.GetMsg());
  }
}

void SignalGenerator::reseed(std::uint64_t seed) {
  rng_.reseed(seed);
  for (double& v : let_values_) v = 0.0;
  call_ = 0;
}

void SignalGenerator::record_deterministic(std::size_t calls) {
  if (!deterministic_) return;
  record_capacity_ = calls;
  recorded_ = 0;
  record_.assign(calls * (2 + n_ + lets_.size()), 0.0);
}

void SignalGenerator::disturbances(double t, double& d, StateVector& delta) {
  t_ = t;
  delta.setZero(n_);
  const std::size_t width = 2 + n_ + lets_.size();
  if (call_ < recorded_ && record_[call_ * width] == t) {  // replay: same t, same values
    const double* r = &record_[call_ * width];
    d = r[1];
    for (int i = 0; i < n_; ++i) delta[i] = r[2 + i];
    for (std::size_t i = 0; i < lets_.size(); ++i) let_values_[i] = r[2 + n_ + i];
    ++call_;
    ++replayed_;
    return;
  }
  for (std::size_t i = 0; i < lets_.size(); ++i) let_values_[i] = lets_[i]->Eval();
  d = spec_.d_scale * d_->Eval();
  for (int i = 0; i < static_cast<int>(delta_.size()); ++i)
    delta[i] = spec_.delta_scale * delta_[i]->Eval();
  if (delta[n_ - 1] != 0.0)
    throw InputError("signals.delta[" + std::to_string(n_ - 1) + "] = \"" + spec_.delta.back() +
                     "\" is not zero (at t = " + std::to_string(t) +
                     "): δ must satisfy bᵀδ = 0; put the matched part into signals.d");
  if (call_ == recorded_ && recorded_ < record_capacity_) {
    double* r = &record_[recorded_++ * width];
    r[0] = t;
    r[1] = d;
    for (int i = 0; i < n_; ++i) r[2 + i] = delta[i];
    for (std::size_t i = 0; i < lets_.size(); ++i) r[2 + n_ + i] = let_values_[i];
  }
  ++call_;
}

void SignalGenerator::noise(StateVector& w) {
  w.setZero(n_);
  for (int i = 0; i < static_cast<int>(w_.size()); ++i) w[i] = spec_.w_scale * w_[i]->Eval();
}

}  // namespace dhosmc
