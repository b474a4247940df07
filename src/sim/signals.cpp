#include "dhosmc/sim/signals.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/sim/simulator.hpp"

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

double SignalGenerator::rand_callback(void* draws) {
  return static_cast<Draws*>(draws)->next(false);
}
double SignalGenerator::randn_callback(void* draws) {
  return static_cast<Draws*>(draws)->next(true);
}

double SignalGenerator::Draws::next(bool gaussian) {
  if (!replay) return gaussian ? rng->normal() : rng->uniform();
  std::vector<double>& buffer = gaussian ? normal : uniform;
  int& drawn = (gaussian ? drawn_normal : drawn_uniform)[active];
  int& j = gaussian ? next_normal : next_uniform;
  // Each occurrence of rand()/randn() is called at most once per evaluation (muparser has no
  // loops), so `capacity` (their count in all expressions) bounds j.
  if (j >= capacity) throw std::logic_error("SignalGenerator: more draws than rand() calls");
  double* slot = &buffer[static_cast<std::size_t>(active) * capacity + j];
  if (j == drawn) {  // the first evaluation of this stage to get this far: draw
    *slot = gaussian ? rng->normal() : rng->uniform();
    ++drawn;
  }
  ++j;
  return *slot;
}

void SignalGenerator::Draws::select(int buffer) {
  active = buffer;
  next_uniform = next_normal = 0;
}

namespace {

bool valid_name(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

bool is_state_name(const std::string& s) {
  return s.size() >= 2 && s[0] == 'x' &&
         std::all_of(s.begin() + 1, s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// How many times rand/randn appear as names in expr (each is called at most once per evaluation).
int draw_calls(const std::string& expr) {
  int count = 0;
  for (std::size_t i = 0; (i = expr.find("rand", i)) != std::string::npos; i += 4) ++count;
  return count;
}

}  // namespace

namespace detail {

std::vector<std::pair<int, std::string>> state_variables(const std::string& expr) {
  std::vector<std::pair<int, std::string>> found;
  auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t i = 0; i < expr.size();) {
    if (!name_char(expr[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < expr.size() && (name_char(expr[j]) || expr[j] == '.')) ++j;
    // A run starting with a digit or '.' is a number (1e5, 2.5); a name starts with a letter.
    const std::string word = expr.substr(i, j - i);
    if (is_state_name(word)) {
      int index = -1;
      if (word[1] != '0' && word.size() <= 4) index = std::stoi(word.substr(1));
      if (word == "x0") index = 0;
      found.emplace_back(index, word);
    }
    i = j;
  }
  return found;
}

// The grammar of a signal expression, enforced here for every key: one muparser expression in t
// (and the let names) with one value; no assignment (muparser's "x = …" would write a variable
// mid-run) and no comma list (muparser returns several values, of which we would read one).
void check_expression(const std::string& expr, const std::string& key,
                      const std::string& assign_hint) {
  if (trim(expr).empty()) throw InputError(key + " is empty: write an expression in t, e.g. \"0\"");
  for (std::size_t i = 0; i < expr.size(); ++i) {
    if (expr[i] != '=') continue;
    const char before = i > 0 ? expr[i - 1] : ' ', after = i + 1 < expr.size() ? expr[i + 1] : ' ';
    if (after == '=') {  // "=="
      ++i;
      continue;
    }
    if (before != '<' && before != '>' && before != '!')
      throw InputError(key + " = \"" + expr + "\": '=' assigns; compare with '=='" + assign_hint);
  }
}

}  // namespace detail

void SignalGenerator::check_state_variables(const std::string& expr, const std::string& key) {
  for (const auto& [index, name] : detail::state_variables(expr)) {
    const std::string state = n_ == 1 ? "x1" : "x1…x" + std::to_string(n_);
    if (index > n_)
      throw InputError(key + " uses " + name + " but the plant has order " + std::to_string(n_) +
                       " (its state is " + state + ")");
    if (index < 1)
      throw InputError(key + " uses " + name + ", which is not a state component (" + state +
                       ", numbered from 1)");
    if (!state_dependent_) state_key_ = key;
    state_dependent_ = true;
  }
}

SignalGenerator::SignalGenerator(const SignalSpec& spec, int n, std::uint64_t seed,
                                 bool matched_delta_allowed)
    : n_(n), matched_delta_allowed_(matched_delta_allowed), rng_(seed), spec_(spec) {
  check_order(n);
  draws_ = std::make_unique<Draws>();
  draws_->rng = &rng_;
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
  std::vector<std::string> let_names, state_names;
  for (int i = 1; i <= n; ++i) state_names.push_back('x' + std::to_string(i));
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
    if (is_state_name(name))
      throw InputError(key + " = \"" + spec.let[i] + "\": the name " + name +
                       " is reserved for the state components (x1, x2, …): choose another");
    if (taken)
      throw InputError(key + " = \"" + spec.let[i] + "\": the name " + name +
                       " is taken (t, a constant or function of the expressions, or "
                       "an earlier let): choose another");
    let_names.push_back(name);
    let_values_.push_back(0.0);
  }
  auto make = [&](const std::string& expr, const std::string& key, std::size_t visible_lets) {
    detail::check_expression(expr, key, ", or define a name in signals.let");
    check_state_variables(expr, key);
    auto p = std::make_unique<mu::Parser>();
    try {
      p->DefineVar("t", &t_);
      for (int j = 0; j < n_; ++j) p->DefineVar(state_names[j], &x_[j]);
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
  // A record of d and δ by time alone cannot stand for state-dependent signals.
  deterministic_ = deterministic_ && !state_dependent_;

  // Trial evaluation (muparser reports unknown names at the first evaluation) and the structural
  // condition bᵀδ = 0 checked at a spread of times; then back to the first draw.
  StateVector delta, w;
  double d;
  if (state_dependent_) {
    int calls = draw_calls(spec.d);
    for (const auto* list : {&spec.delta, &spec.w, &spec.let})
      for (const auto& e : *list) calls += draw_calls(e);
    draws_->capacity = calls;
    draws_->replay = true;
    const StageTimes one{1, 0.0};
    reserve(one);
    // δ_n ≠ 0 is looked for at a few states too (at x = 0 alone, "x1" would pass).
    for (double level : {0.0, 0.6180339887, -1.75}) {
      StateVector x(n);
      for (int i = 0; i < n; ++i) x[i] = level * (1 + 0.5 * i) * (i % 2 ? -1 : 1);
      for (double t : {0.0, 0.1234567, 1.0, 2.718281828, 10.0, 123.456}) {
        begin_sample(t, one);
        disturbances(0, x, d, delta);  // InputError if δ_n ≠ 0
        noise(x, w);
      }
    }
  } else {
    for (double t : {0.0, 0.1234567, 1.0, 2.718281828, 10.0, 123.456}) {
      disturbances(t, d, delta);  // InputError if δ_n ≠ 0
      noise(w);
    }
  }
  reseed(seed);
}

SignalGenerator::~SignalGenerator() = default;

void SignalGenerator::define_functions(mu::Parser& p) {
  p.DefineConst("pi", 3.14159265358979323846);
  p.DefineFunUserData("rand", rand_callback, draws_.get(), false);
  p.DefineFunUserData("randn", randn_callback, draws_.get(), false);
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
  if (state_dependent_)
    throw InputError(state_key_ +
                     " uses the plant state (x1…): this computation needs signals "
                     "that depend on t alone");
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
  check_unmatched(delta, t);
  if (call_ == recorded_ && recorded_ < record_capacity_) {
    double* r = &record_[recorded_++ * width];
    r[0] = t;
    r[1] = d;
    for (int i = 0; i < n_; ++i) r[2 + i] = delta[i];
    for (std::size_t i = 0; i < lets_.size(); ++i) r[2 + n_ + i] = let_values_[i];
  }
  ++call_;
}

void SignalGenerator::check_unmatched(const StateVector& delta, double t) const {
  if (delta[n_ - 1] != 0.0 && !matched_delta_allowed_)
    throw InputError("signals.delta[" + std::to_string(n_ - 1) + "] = \"" + spec_.delta.back() +
                     "\" is not zero (at t = " + std::to_string(t) +
                     "): δ must satisfy bᵀδ = 0; put the matched part into signals.d");
}

void SignalGenerator::noise(StateVector& w) {
  if (state_dependent_)
    throw InputError(state_key_ +
                     " uses the plant state (x1…): this computation needs signals "
                     "that depend on t alone");
  w.setZero(n_);
  for (int i = 0; i < static_cast<int>(w_.size()); ++i) w[i] = spec_.w_scale * w_[i]->Eval();
}

void SignalGenerator::reserve(const StageTimes& stages) {
  if (stages.count <= reserved_stages_) return;
  const std::size_t buffers = static_cast<std::size_t>(stages.count) + 1;  // + w's draws
  draws_->uniform.assign(buffers * draws_->capacity, 0.0);
  draws_->normal.assign(buffers * draws_->capacity, 0.0);
  draws_->drawn_uniform.assign(buffers, 0);
  draws_->drawn_normal.assign(buffers, 0);
  reserved_stages_ = stages.count;
}

void SignalGenerator::begin_sample(double t, const StageTimes& stages) {
  reserve(stages);
  sample_t_ = t;
  stage_count_ = stages.count;
  stage_spacing_ = stages.spacing;
  const std::size_t buffers = static_cast<std::size_t>(stage_count_) + 1;
  std::fill_n(draws_->drawn_uniform.begin(), buffers, 0);
  std::fill_n(draws_->drawn_normal.begin(), buffers, 0);
}

void SignalGenerator::evaluate(double& d, StateVector& delta) {
  delta.setZero(n_);
  for (std::size_t i = 0; i < lets_.size(); ++i) let_values_[i] = lets_[i]->Eval();
  d = spec_.d_scale * d_->Eval();
  for (int i = 0; i < static_cast<int>(delta_.size()); ++i)
    delta[i] = spec_.delta_scale * delta_[i]->Eval();
  check_unmatched(delta, t_);
}

void SignalGenerator::disturbances(int stage, const StateVector& x, double& d, StateVector& delta) {
  if (stage < 0 || stage >= stage_count_)
    throw std::logic_error("SignalGenerator::disturbances: stage outside the open sample");
  // The same time as the state-independent path's stages.at(t, stage).
  t_ = StageTimes{stage_count_, stage_spacing_}.at(sample_t_, stage);
  for (int i = 0; i < n_; ++i) x_[i] = x[i];
  draws_->select(stage);
  evaluate(d, delta);
}

void SignalGenerator::noise(const StateVector& x, StateVector& w) {
  t_ = sample_t_;
  for (int i = 0; i < n_; ++i) x_[i] = x[i];
  draws_->select(0);  // the lets as at stage 0
  for (std::size_t i = 0; i < lets_.size(); ++i) let_values_[i] = lets_[i]->Eval();
  draws_->select(stage_count_);  // w's own draws
  w.setZero(n_);
  for (int i = 0; i < static_cast<int>(w_.size()); ++i) w[i] = spec_.w_scale * w_[i]->Eval();
}

}  // namespace dhosmc
