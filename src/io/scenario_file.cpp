// Scenario files in TOML: parsing, --set overrides, strict conversion to a Scenario.
#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "dhosmc/analysis/controller_design.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/lqr.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/input_file.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

// ---- schema ------------------------------------------------------------------------------------

const std::vector<std::string> kTopLevel{"plant",     "signals",  "simulation",
                                         "output",    "actuator", "sensor",
                                         "reference", "design",   "controller"};

const std::map<std::string, std::vector<std::string>>& section_keys() {
  static const std::map<std::string, std::vector<std::string>> keys{
      {"plant", {"order", "x0", "kind", "A", "b", "c", "f", "g", "f_nominal", "g_nominal"}},
      {"signals", {"d", "delta", "w", "let", "d_scale", "delta_scale", "w_scale"}},
      {"simulation", {"step", "duration", "method", "substeps", "seed", "divergence_limit"}},
      {"output", {"every", "figures", "settle_radius", "settle_dwell", "hf_cutoff"}},
      {"actuator", {"u_max", "rate_max", "delay_samples"}},
      {"sensor", {"quantization"}},
      {"reference", {"r", "derivatives", "differentiator", "L"}},
      {"design", {"method", "rho", "rho1", "rho2", "delta", "objective", "time_limit"}},
  };
  return keys;
}

// kind = "lqr" (resolved at load into a linear controller): its keys.
const std::vector<std::string> kLqrKeys{"name", "kind", "Q", "R"};

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string unknown_key(const std::string& key, const std::vector<std::string>& candidates) {
  const std::string best = nearest_name(key, candidates);
  if (!best.empty()) return "unknown key '" + key + "' — did you mean '" + best + "'?";
  return "unknown key '" + key + "' (valid keys: " + join(candidates) + ")";
}

// ---- typed access ------------------------------------------------------------------------------

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

std::string shown(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](auto&& v) { os << v; });
  std::string s = os.str();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return type_name(n) + " (" + s + ")";
}

[[noreturn]] void wrong_type(const toml::node& n, const std::string& key, const char* expected) {
  throw InputError(key + " must be " + expected + ", got " + shown(n));
}

// Every number is range-checked here, where it is read (TOML has inf and nan): by default finite
// with |x| <= kMaxInputMagnitude; keys with a narrower range pass it.
double number(const toml::node& n, const std::string& key,
              const NumberRange& range = NumberRange::any()) {
  if (const auto* i = n.as_integer())
    return checked_number(static_cast<double>(i->get()), key, range);
  if (const auto* f = n.as_floating_point()) return checked_number(f->get(), key, range);
  wrong_type(n, key, "a number");
}

// TOML integers are 64-bit: checked against [lo, hi] before the caller narrows them.
std::int64_t integer(const toml::node& n, const std::string& key, std::int64_t lo,
                     std::int64_t hi) {
  if (const auto* i = n.as_integer()) return checked_integer(i->get(), key, lo, hi);
  wrong_type(n, key, "an integer");
}

bool boolean(const toml::node& n, const std::string& key) {
  if (const auto* b = n.as_boolean()) return b->get();
  wrong_type(n, key, "a boolean (true or false)");
}

std::string string(const toml::node& n, const std::string& key) {
  if (const auto* s = n.as_string()) return s->get();
  wrong_type(n, key, "a string");
}

std::string choice(const toml::node& n, const std::string& key,
                   const std::vector<std::string>& choices) {
  const std::string s = string(n, key);
  if (contains(choices, s)) return s;
  const std::string best = nearest_name(s, choices);
  throw InputError(key + " = \"" + s + "\" is not one of " + join(choices, " | ") +
                   (best.empty() ? "" : " — did you mean \"" + best + "\"?"));
}

const toml::array& array(const toml::node& n, const std::string& key, const char* expected) {
  if (const auto* a = n.as_array()) return *a;
  wrong_type(n, key, expected);
}

Vector vector(const toml::node& n, const std::string& key) {
  const auto& a = array(n, key, "an array of numbers");
  Vector v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = number(a[i], key + "[" + std::to_string(i) + "]");
  return v;
}

Matrix matrix(const toml::node& n, const std::string& key) {
  const auto& rows = array(n, key, "an array of arrays of numbers");
  const auto r = static_cast<Eigen::Index>(rows.size());
  Matrix m(r, r);
  for (Eigen::Index i = 0; i < r; ++i) {
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    const Vector row = vector(rows[static_cast<std::size_t>(i)], row_key);
    if (row.size() != r)
      throw InputError(key + " must be square: it has " + std::to_string(r) + " rows but row " +
                       std::to_string(i) + " has " + std::to_string(row.size()) + " entries");
    m.row(i) = row.transpose();
  }
  return m;
}

std::string expression(const toml::node& n, const std::string& key) {
  if (const auto* s = n.as_string()) return s->get();
  if (n.is_number()) {  // a constant
    char buf[32];
    const auto r =
        std::to_chars(buf, buf + sizeof buf, number(n, key), std::chars_format::general, 17);
    return std::string(buf, r.ptr);
  }
  wrong_type(n, key, "an expression (a string)");
}

std::vector<std::string> expressions(const toml::node& n, const std::string& key) {
  const auto& a = array(n, key, "an array of expressions (strings)");
  std::vector<std::string> v;
  for (std::size_t i = 0; i < a.size(); ++i)
    v.push_back(expression(a[i], key + "[" + std::to_string(i) + "]"));
  return v;
}

// A [section] of the root: nullptr if absent, InputError if not a table.
const toml::table* section(const toml::table& root, const std::string& name) {
  const toml::node* n = root.get(name);
  if (n == nullptr) return nullptr;
  if (const auto* t = n->as_table()) return t;
  throw InputError(name + " must be a table ([" + name + "]), got " + shown(*n));
}

// Unknown keys of table t; `prefix` is prepended to the names shown (e.g. "simulation.").
void check_keys(const toml::table& t, const std::vector<std::string>& allowed,
                const std::string& prefix, const std::string& context = "") {
  std::vector<std::string> shown_allowed;
  for (const auto& k : allowed) shown_allowed.push_back(prefix + k);
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (!contains(allowed, key))
      throw InputError(context + unknown_key(prefix + key, shown_allowed));
  }
}

// ---- --set overrides ---------------------------------------------------------------------------

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  return parts;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The name a controller table goes by (its name, else its kind), or "" if neither is a string.
std::string controller_name(const toml::table& t) {
  if (const auto* n = t.get_as<std::string>("name")) return n->get();
  if (const auto* k = t.get_as<std::string>("kind")) return k->get();
  return "";
}

toml::array* controller_array(toml::table& root) {
  toml::node* n = root.get("controller");
  if (n == nullptr) return nullptr;
  toml::array* a = n->as_array();
  if (a == nullptr) throw InputError("controller must be an array of tables ([[controller]])");
  return a;
}

toml::table& select_controller(toml::table& root, const std::string& selector,
                               const std::string& where) {
  toml::array* a = controller_array(root);
  if (a == nullptr || a->empty())
    throw InputError(where + ": the scenario has no [[controller]] table to override");
  std::vector<std::string> names;
  for (auto& e : *a) names.push_back(e.is_table() ? controller_name(*e.as_table()) : "");
  std::size_t index = a->size();
  if (all_digits(selector)) {
    if (selector.size() < 6) index = std::stoul(selector);
  } else {
    index =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), selector) - names.begin());
  }
  if (index >= a->size()) {
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i)
      list += (i ? ", " : "") + std::to_string(i) + " \"" + names[i] + "\"";
    const std::string best = all_digits(selector) ? "" : nearest_name(selector, names);
    throw InputError(where + ": no controller '" + selector + "'" +
                     (best.empty() ? "" : " — did you mean '" + best + "'?") +
                     " (controllers: " + list + ")");
  }
  toml::table* t = (*a)[index].as_table();
  if (t == nullptr) throw InputError("controller must be an array of tables ([[controller]])");
  return *t;
}

void apply_override(toml::table& root, const std::string& text) {
  const std::string where = "--set '" + text + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw InputError(where + ": expected key=value");
  const std::string key = trim(text.substr(0, eq)), value = text.substr(eq + 1);
  const auto parts = split(key, '.');

  toml::table* target = nullptr;
  std::vector<toml::table*> more;  // controller.*.key: the other controllers whose kind has key
  std::string leaf;
  const auto& sections = section_keys();
  if (parts.size() == 3 && parts[0] == "controller" && parts[1] == "*" &&
      contains(controller_keys(), parts[2])) {
    toml::array* a = controller_array(root);
    std::string list;
    for (std::size_t i = 0; a != nullptr && i < a->size(); ++i) {
      toml::table* t = (*a)[i].as_table();
      const auto* k = t ? t->get_as<std::string>("kind") : nullptr;
      const auto kind = k ? parse_controller_kind(k->get()) : std::nullopt;
      list += (i ? ", " : "") + std::to_string(i) + " \"" + (t ? controller_name(*t) : "") + "\"" +
              (k ? " (" + k->get() + ")" : "");
      if (kind && contains(kind_keys(*kind), parts[2])) {
        if (target)
          more.push_back(t);
        else
          target = t;
      }
    }
    if (target == nullptr)
      throw InputError(where + ": no controller has the key '" + parts[2] +
                       "' (controllers: " + (list.empty() ? "none" : list) + ")");
    leaf = parts[2];
  } else if (parts.size() == 1 && parts[0] == "design") {
    // The whole [design] table as one inline table: how a --set or a grid value switches the
    // method (each method refuses the other's keys).
    target = &root;
    leaf = "design";
  } else if (parts.size() == 2 && sections.count(parts[0]) &&
             contains(sections.at(parts[0]), parts[1])) {
    toml::node* n = root.get(parts[0]);
    if (n == nullptr) {
      root.insert(parts[0], toml::table{});
      n = root.get(parts[0]);
    }
    target = n->as_table();
    if (target == nullptr) throw InputError(parts[0] + " must be a table ([" + parts[0] + "])");
    leaf = parts[1];
  } else if (parts.size() == 3 && parts[0] == "controller" &&
             (contains(controller_keys(), parts[2]) || contains(kLqrKeys, parts[2]))) {
    target = &select_controller(root, parts[1], where);
    leaf = parts[2];
  } else if (parts.size() == 4 && parts[0] == "controller" && parts[2] == "observer" &&
             contains(observer_keys(), parts[3])) {  // controller.<sel>.observer.<key>
    toml::table& ctl = select_controller(root, parts[1], where);
    if (!ctl.contains("observer")) ctl.insert("observer", toml::table{});
    target = ctl.get("observer")->as_table();
    if (target == nullptr) throw InputError(where + ": observer must be a table");
    leaf = parts[3];
  } else if (parts.size() == 4 && parts[0] == "controller" && parts[2] == "design" &&
             contains(section_keys().at("design"), parts[3])) {
    // controller.<sel>.design.<key>: the controller's own design table (created if absent).
    toml::table& ctl = select_controller(root, parts[1], where);
    if (!ctl.contains("design")) ctl.insert("design", toml::table{});
    target = ctl.get("design")->as_table();
    if (target == nullptr)
      throw InputError(where + ": controller." + parts[1] +
                       ".design is not a table (design = {method = …}) here");
    leaf = parts[3];
  } else {
    std::vector<std::string> candidates;
    for (const auto& [s, keys] : sections)
      for (const auto& k : keys) candidates.push_back(s + "." + k);
    const std::string sel = parts.size() >= 3 && parts[0] == "controller" ? parts[1] : "0";
    for (const auto& k : controller_keys()) candidates.push_back("controller." + sel + "." + k);
    const std::string best = nearest_name(key, candidates);
    throw InputError(where + ": unknown key '" + key + "'" +
                     (best.empty() ? " (keys are section.key or controller.<index|name>.key)"
                                   : " — did you mean '" + best + "'?"));
  }

  toml::table parsed;
  try {
    parsed = toml::parse(std::string_view("v = " + value), std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    throw InputError(where + ": the value '" + value + "' is not a TOML value (" +
                     std::string(e.description()) +
                     "); quote strings, e.g. simulation.method=\"rk4\"");
  }
  if (parsed.size() != 1 || !parsed.contains("v"))
    throw InputError(where + ": the value must be one TOML value");
  parsed.get("v")->visit([&](auto&& v) {
    for (toml::table* t : more) t->insert_or_assign(leaf, v);  // (a copy each)
    target->insert_or_assign(leaf, std::move(v));
  });
}

// ---- conversion --------------------------------------------------------------------------------

template <class F>
void if_present(const toml::table* t, const char* key, F&& f) {
  if (t == nullptr) return;
  if (const toml::node* n = t->get(key)) f(*n);
}

// A value of the table's type as TOML holds it; the ranges are set_parameter's, checked here as
// well so that the messages show the TOML value (`label` names the key).
ParameterValue toml_value(const toml::node& n, const ControllerParameter& p,
                          const std::string& label) {
  switch (p.type) {
    case ParameterType::kNumber:
      return number(n, label, p.range);
    case ParameterType::kInteger:
      return integer(n, label, p.lo, p.hi);
    case ParameterType::kVector:
      return vector(n, label);
    case ParameterType::kMatrix:
      return matrix(n, label);
    case ParameterType::kChoice:
      return choice(n, label, p.choices);
    case ParameterType::kString:
    case ParameterType::kDesign:
      return string(n, label);
  }
  return 0.0;
}

std::vector<std::string> keys_of(const toml::table& t, const std::string& prefix = "") {
  std::vector<std::string> keys;
  for (auto&& [k, v] : t) keys.push_back(prefix + std::string(k.str()));
  return keys;
}

// ---- [design]: a design computed at load -------------------------------------------------------

// A controller says design = "inline" to take its K and P from the scenario's [design] table
// rather than from a file (a file of that name is written "./inline"). One table for all such
// controllers: the paper's comparison (delayed vs ILF HOSMC) needs both on one design, so that
// one key (design.rho) moves both.
const char* const kInlineDesign = "inline";

struct InlineDesign {
  bool present = false, used = false;
  std::string method;  // "homogeneous" | "lmi"
  double rho = 0, rho1 = 0, rho2 = 0, delta = 0;
  std::string objective = "balanced";
  double time_limit = LmiOptions{}.time_limit_s;
  std::string provenance;  // where a design file's path goes: names the method and parameters
  std::string json;        // the design as its file would hold it (computed on first use)
};

// The keys of each method; the other method's keys are refused by name.
const std::vector<std::string> kHomogeneousKeys{"method", "rho"};
const std::vector<std::string> kLmiKeys{"method", "rho1",      "rho2",
                                        "delta",  "objective", "time_limit"};

// `ctx` prefixes the messages (a controller's tag for its own design table); `origin` starts the
// provenance.
InlineDesign read_design_table(const toml::table* t, const std::string& ctx = "",
                               const std::string& origin = kInlineDesignPrefix) {
  InlineDesign d;
  if (t == nullptr) return d;
  d.present = true;
  check_keys(*t, section_keys().at("design"), "design.", ctx);
  const toml::node* m = t->get("method");
  if (m == nullptr)
    throw InputError(ctx +
                     "design.method is required (\"homogeneous\" with design.rho, or \"lmi\" "
                     "with design.rho1, design.rho2, design.delta)");
  d.method = choice(*m, ctx + "design.method", {"homogeneous", "lmi"});
  const bool hom = d.method == "homogeneous";
  const auto& own = hom ? kHomogeneousKeys : kLmiKeys;
  std::vector<std::string> own_names;
  for (const auto& o : own) own_names.push_back("design." + o);
  for (auto&& [k, v] : *t)
    if (const std::string key(k.str()); !contains(own, key))
      throw InputError(ctx + "design." + key + " needs design.method = \"" +
                       (hom ? "lmi" : "homogeneous") + "\" (design.method = \"" + d.method +
                       "\" takes " + join(own_names) + ")");
  auto required = [&](const char* key) -> double {
    const toml::node* n = t->get(key);
    const std::string name = ctx + "design." + key;
    if (n == nullptr)
      throw InputError(name + " is required for design.method = \"" + d.method + "\"");
    return number(*n, name, NumberRange::positive());
  };
  if (hom) {
    d.rho = required("rho");
    d.provenance = origin + "homogeneous rho=" + shortest_number(d.rho);
    return d;
  }
  d.rho1 = required("rho1");
  d.rho2 = required("rho2");
  d.delta = required("delta");
  if (!(d.rho1 > d.rho2 * d.delta * d.delta))
    throw InputError(ctx + "design.rho1 = " + shortest_number(d.rho1) +
                     " must exceed design.rho2*design.delta^2 = " +
                     shortest_number(d.rho2 * d.delta * d.delta) + " (Theorem 1)");
  if_present(t, "objective", [&](auto& v) {
    d.objective = choice(v, ctx + "design.objective", {"balanced", "trace", "gain", "feasibility"});
  });
  if_present(t, "time_limit", [&](auto& v) {
    NumberRange r = NumberRange::positive();
    r.hi = 3600;  // CPU seconds of one design: a sweep computes one per distinct value
    d.time_limit = number(v, ctx + "design.time_limit", r);
  });
  d.provenance = origin + "lmi rho1=" + shortest_number(d.rho1) +
                 " rho2=" + shortest_number(d.rho2) + " delta=" + shortest_number(d.delta) +
                 " objective=" + d.objective;
  return d;
}

// The design's JSON (design_to_json_string, as `dhosmc design …` writes it), computed once per
// process for each (order, parameters): a sweep reads the scenario once per point and per axis
// value, and identical parameters must give one design (the LMI's time limit could otherwise let
// a loaded machine pick another scaling).
std::string inline_design_json(const InlineDesign& d, int n) {
  const std::string key =
      std::to_string(n) + " " + d.provenance + " time_limit=" + shortest_number(d.time_limit);
  static std::mutex mutex;
  static std::map<std::string, std::string> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  Design g;
  try {
    if (d.method == "homogeneous") {
      g = to_design(design_homogeneous(n, d.rho));
    } else {
      LmiOptions o;
      o.objective = parse_lmi_objective(d.objective);
      // As `design lmi --time-limit`: each CSDP run gets its share of the budget.
      const LmiOptions defaults;
      o.time_limit_s = d.time_limit;
      o.solve_time_limit_s = defaults.solve_time_limit_s / defaults.time_limit_s * d.time_limit;
      g = to_design(design_lmi(n, d.rho1, d.rho2, d.delta, o));
    }
  } catch (const InputError& e) {
    throw InputError("design (" + d.provenance + "): " + e.what());
  } catch (const NumericalError& e) {
    throw NumericalError("design (" + d.provenance + "): " + e.what());
  }
  if (cache.size() >= 4096) cache.clear();  // bounded: a long-lived Python process
  return cache.emplace(key, design_to_json_string(g)).first->second;
}

// Driven by controller_parameters(): the keys, their types, ranges and kinds.
void read_controller(const toml::table& t, std::size_t index, ScenarioFile& file,
                     InlineDesign& inline_design, ControllerSpec& c) {
  const std::string tag = "controller[" + std::to_string(index) + "]";
  if (const toml::node* n = t.get("name")) c.name = string(*n, tag + ".name");
  const std::string prefix = tag + (c.name.empty() ? "" : " \"" + c.name + "\"") + ": ";
  check_keys(t, controller_keys(), "", prefix);
  const toml::node* kind = t.get("kind");
  if (kind == nullptr)
    throw InputError(prefix + "kind is required (" + join(controller_kinds(), " | ") + ")");
  const std::string kind_name = string(*kind, prefix + "kind");
  try {
    c.kind = controller_kind(kind_name);
  } catch (const InputError& e) {
    throw InputError(prefix + e.what());
  }
  if (c.name.empty()) c.name = kind_name;
  const std::string p = tag + " \"" + c.name + "\": ";
  for (const auto& key : keys_of(t))
    if (const std::string why = not_applicable(c.kind, key); !why.empty())
      throw InputError(p + why);
  // chi > 1, eta > 0, v_min <= v_max, … are the constructors' checks (make_controllers); here
  // every number is bounded (finite, |x| <= 1e150), so that inf never reaches a controller.
  for (const ControllerParameter& param : controller_parameters()) {
    if (param.key == "name" || param.key == "kind" || param.type == ParameterType::kDesign ||
        param.key.rfind("observer.", 0) == 0)
      continue;
    if_present(&t, param.key.c_str(), [&](auto& n) {
      set_parameter(c, param.key, toml_value(n, param, p + param.key), p + param.key);
    });
  }
  std::vector<std::string> given = keys_of(t);
  given.erase(std::remove(given.begin(), given.end(), "observer"), given.end());  // just below
  if (const std::string m = missing_parameter(c.kind, given); !m.empty()) throw InputError(p + m);
  if_present(&t, "observer", [&](auto& n) {
    const toml::table* ot = n.as_table();
    if (ot == nullptr) wrong_type(n, p + "observer", "a table ([controller.observer])");
    check_keys(*ot, observer_keys(), "observer.", p);
    given = keys_of(t);  // with "observer": observer.kind is required
    for (const auto& k : keys_of(*ot, "observer.")) given.push_back(k);
    if (const std::string m = missing_parameter(c.kind, given); !m.empty()) throw InputError(p + m);
    for (const ControllerParameter& param : controller_parameters())
      if (param.key.rfind("observer.", 0) == 0)
        if_present(ot, param.key.c_str() + 9, [&](auto& v) {
          set_parameter(c, param.key, toml_value(v, param, p + param.key), p + param.key);
        });
  });
  // The design file: the TOML conversion of the table's kDesign key.
  if_present(&t, "design", [&](auto& n) {
    if (t.contains("K") || t.contains("P"))
      throw InputError(p + "design and K/P are exclusive: the design file supplies K and P");
    // A design computed here: the [design] table (design = "inline") or the controller's own
    // table (design = {method = …}), checked as a design file is (the same parser and order check).
    auto computed = [&](InlineDesign& d) {
      if (d.json.empty()) d.json = inline_design_json(d, file.scenario.order);
      const bool known = std::any_of(file.sources.begin(), file.sources.end(),
                                     [&](const auto& f) { return f.first == d.provenance; });
      if (!known) file.sources.emplace_back(d.provenance, d.json);  // the sweep's identity
      d.used = true;
      try {
        use_design(c, design_from_json_string(d.json, d.provenance, file.scenario.order),
                   d.provenance);
      } catch (const InputError& e) {
        throw InputError(p + "design: " + e.what());
      }
    };
    if (const toml::table* own = n.as_table()) {
      InlineDesign d = read_design_table(own, p, "controller design table: ");
      computed(d);
      return;
    }
    if (!n.is_string())
      wrong_type(n, p + "design",
                 "a design file, \"inline\" ([design]) or a table {method = \"homogeneous\", "
                 "rho = …}");
    const std::string rel = string(n, p + "design");
    if (rel == kInlineDesign) {
      if (!inline_design.present)
        throw InputError(p +
                         "design = \"inline\" needs a [design] table (design.method = "
                         "\"homogeneous\" with design.rho, or \"lmi\" with design.rho1, "
                         "design.rho2, design.delta)");
      computed(inline_design);
      return;
    }
    std::filesystem::path path(rel);
    if (path.is_relative()) path = std::filesystem::path(file.path).parent_path() / path;
    try {
      file.sources.emplace_back(
          path.string(), read_input_file(path.string(), "design file \"" + path.string() + "\""));
      const Design g = design_from_json_string(
          file.sources.back().second, "file \"" + path.string() + "\"", file.scenario.order);
      use_design(c, g, path.string());
    } catch (const InputError& e) {
      throw InputError(p + "design: " + e.what());
    }
  });
}

// [plant] kind and its model; a linear plant's chain form is computed (and verified) here, by
// design's chain_form, so that every run object downstream holds plain data.
void read_plant(const toml::table& t, Scenario& s) {
  PlantSpec& p = s.plant;
  if_present(&t, "kind", [&](auto& v) {
    const std::string k = choice(v, "plant.kind", {"chain", "linear", "normal-form"});
    p.kind = k == "chain"    ? PlantKind::kChain
             : k == "linear" ? PlantKind::kLinear
                             : PlantKind::kNormalForm;
  });
  if_present(&t, "A", [&](auto& v) { p.A = matrix(v, "plant.A"); });
  if_present(&t, "b", [&](auto& v) { p.b = vector(v, "plant.b"); });
  if_present(&t, "c", [&](auto& v) { p.c = vector(v, "plant.c"); });
  if_present(&t, "f", [&](auto& v) { p.f = expression(v, "plant.f"); });
  if_present(&t, "g", [&](auto& v) { p.g = expression(v, "plant.g"); });
  if_present(&t, "f_nominal", [&](auto& v) { p.f_nominal = expression(v, "plant.f_nominal"); });
  if_present(&t, "g_nominal", [&](auto& v) { p.g_nominal = expression(v, "plant.g_nominal"); });
  const char* wrong_kind = nullptr;
  if (p.kind != PlantKind::kLinear)
    for (const char* k : {"A", "b", "c"})
      if (t.contains(k)) wrong_kind = k;
  if (wrong_kind)
    throw InputError(std::string("plant.") + wrong_kind + " needs plant.kind = \"linear\"");
  if (p.kind != PlantKind::kNormalForm)
    for (const char* k : {"f", "g", "f_nominal", "g_nominal"})
      if (t.contains(k))
        throw InputError(std::string("plant.") + k + " needs plant.kind = \"normal-form\"");
  if (p.kind == PlantKind::kLinear) {
    if (!t.contains("A")) throw InputError("plant.A is required for plant.kind = \"linear\"");
    if (!t.contains("b")) throw InputError("plant.b is required for plant.kind = \"linear\"");
    if (p.A.rows() != s.order)
      throw InputError("plant.A is " + std::to_string(p.A.rows()) + "x" +
                       std::to_string(p.A.cols()) + ", expected " + std::to_string(s.order) + "x" +
                       std::to_string(s.order) + " (plant.order)");
    p.form = chain_form(p.A, p.b);
  }
  if (p.kind == PlantKind::kNormalForm) {
    if (!t.contains("f")) throw InputError("plant.f is required for plant.kind = \"normal-form\"");
    if (!t.contains("g")) throw InputError("plant.g is required for plant.kind = \"normal-form\"");
  }
}

// kind = "lqr": Q (n×n) and R (> 0) resolved here, for the scenario's plant, by design's
// lqr_gain into the linear controller of the chain coordinates: u = −K x in the plant's
// coordinates is v = (aᵀ − β K T⁻¹) z (chain and normal form: A_chain, e_n, T = I, a = 0, β = 1;
// for the normal form the LQR is that of the chain its nominal cancellation leaves).
void read_lqr(const toml::table& t, std::size_t index, const Scenario& s, ControllerSpec& c) {
  const std::string tag = "controller[" + std::to_string(index) + "]";
  if (const toml::node* n = t.get("name")) c.name = string(*n, tag + ".name");
  if (c.name.empty()) c.name = "lqr";
  const std::string p = tag + " \"" + c.name + "\": ";
  check_keys(t, kLqrKeys, "", p);
  const toml::node* q = t.get("Q");
  const toml::node* r = t.get("R");
  if (q == nullptr)
    throw InputError(p + "Q (the state weight, n x n, symmetric >= 0) is required for kind lqr");
  if (r == nullptr) throw InputError(p + "R (the input weight, > 0) is required for kind lqr");
  const Matrix Q = matrix(*q, p + "Q");
  const double R = number(*r, p + "R");
  const int n = s.order;
  const bool linear = s.plant.kind == PlantKind::kLinear;
  const Matrix A = linear ? s.plant.A : shift_matrix(n);
  const Vector b = linear ? s.plant.b : input_vector(n);
  const LqrGain g = lqr_gain(A, b, Q, R, p);
  c.kind = ControllerKind::kLinear;
  c.resolved_from = "lqr";  // outputs report the kind the user chose
  c.lqr_Q = Q;
  c.lqr_R = R;
  if (!linear) {
    c.K = -g.K;
    return;
  }
  const ChainForm& F = s.plant.form;
  c.K = F.a - F.beta * (F.T_inv.transpose() * g.K);
}

void convert(const toml::table& root, ScenarioFile& f) {
  Scenario& s = f.scenario;
  check_keys(root, kTopLevel, "");
  const auto& keys = section_keys();

  const toml::table* plant = section(root, "plant");
  if (plant == nullptr) throw InputError("plant.order is required (there is no [plant] table)");
  check_keys(*plant, keys.at("plant"), "plant.");
  const toml::node* order = plant->get("order");
  if (order == nullptr) throw InputError("plant.order is required");
  s.order = static_cast<int>(integer(*order, "plant.order", 1, kMaxOrder));
  const toml::node* x0 = plant->get("x0");
  if (x0 == nullptr) throw InputError("plant.x0 is required");
  s.x0 = vector(*x0, "plant.x0");
  read_plant(*plant, s);

  const toml::table* sig = section(root, "signals");
  if (sig) check_keys(*sig, keys.at("signals"), "signals.");
  SignalSpec& g = s.signals;
  if_present(sig, "d", [&](auto& v) { g.d = expression(v, "signals.d"); });
  if_present(sig, "delta", [&](auto& v) { g.delta = expressions(v, "signals.delta"); });
  if_present(sig, "w", [&](auto& v) { g.w = expressions(v, "signals.w"); });
  if_present(sig, "let", [&](auto& v) { g.let = expressions(v, "signals.let"); });
  if_present(sig, "d_scale", [&](auto& v) { g.d_scale = number(v, "signals.d_scale"); });
  if_present(sig, "delta_scale",
             [&](auto& v) { g.delta_scale = number(v, "signals.delta_scale"); });
  if_present(sig, "w_scale", [&](auto& v) { g.w_scale = number(v, "signals.w_scale"); });

  const toml::table* sim = section(root, "simulation");
  if (sim) check_keys(*sim, keys.at("simulation"), "simulation.");
  SimulationSpec& m = s.simulation;
  // step, duration > 0: validate(SimulationSpec), with the work limit.
  if_present(sim, "step", [&](auto& v) { m.step = number(v, "simulation.step"); });
  if_present(sim, "duration", [&](auto& v) { m.duration = number(v, "simulation.duration"); });
  if_present(sim, "method", [&](auto& v) {
    m.method =
        choice(v, "simulation.method", {"euler", "rk4"}) == "euler" ? Method::kEuler : Method::kRk4;
  });
  if_present(sim, "substeps", [&](auto& v) {
    m.substeps = static_cast<int>(integer(v, "simulation.substeps", 1, kMaxSubsteps));
  });
  if_present(sim, "seed", [&](auto& v) {
    m.seed = static_cast<std::uint64_t>(
        integer(v, "simulation.seed", 0, std::numeric_limits<std::int64_t>::max()));
  });
  if_present(sim, "divergence_limit", [&](auto& v) {
    m.divergence_limit = number(v, "simulation.divergence_limit", NumberRange::positive());
  });

  const toml::table* act = section(root, "actuator");
  if (act) check_keys(*act, keys.at("actuator"), "actuator.");
  NumberRange positive_or_inf = NumberRange::positive();
  positive_or_inf.allow_inf = true;  // inf: no limit (the default)
  if_present(act, "u_max",
             [&](auto& v) { s.actuator.u_max = number(v, "actuator.u_max", positive_or_inf); });
  if_present(act, "rate_max", [&](auto& v) {
    s.actuator.rate_max = number(v, "actuator.rate_max", positive_or_inf);
  });
  if_present(act, "delay_samples", [&](auto& v) {
    s.actuator.delay_samples =
        static_cast<int>(integer(v, "actuator.delay_samples", 0, kMaxDelaySamples));
  });
  const toml::table* sen = section(root, "sensor");
  if (sen) check_keys(*sen, keys.at("sensor"), "sensor.");
  if_present(sen, "quantization", [&](auto& v) {
    s.sensor.quantization = vector(v, "sensor.quantization");
    validate(s.sensor, s.order);
  });
  // [reference]: checked against plant.order by ReferenceGenerator (the simulator builds it).
  const toml::table* ref = section(root, "reference");
  if (ref) check_keys(*ref, keys.at("reference"), "reference.");
  if_present(ref, "r", [&](auto& v) { s.reference.r = expression(v, "reference.r"); });
  if_present(ref, "derivatives",
             [&](auto& v) { s.reference.derivatives = expressions(v, "reference.derivatives"); });
  if_present(ref, "differentiator", [&](auto& v) {
    s.reference.differentiate =
        choice(v, "reference.differentiator", {"levant", "none"}) == "levant";
  });
  if_present(ref, "L",
             [&](auto& v) { s.reference.L = number(v, "reference.L", NumberRange::positive()); });

  const toml::table* out = section(root, "output");
  if (out) check_keys(*out, keys.at("output"), "output.");
  if_present(out, "every", [&](auto& v) {
    f.output.every = static_cast<int>(integer(v, "output.every", 1, 1000000000));
  });
  if_present(out, "figures", [&](auto& v) { f.output.figures = boolean(v, "output.figures"); });
  for (const auto& entry : {std::pair{"settle_radius", &f.output.settle_radius},
                            std::pair{"hf_cutoff", &f.output.hf_cutoff}}) {
    const char* key = entry.first;  // no structured binding: clang 14 cannot capture one
    double* field = entry.second;
    if_present(out, key, [&](auto& v) {
      const std::string name = std::string("output.") + key;
      *field = number(v, name, NumberRange::positive());
    });
  }

  if_present(out, "settle_dwell", [&](auto& v) {
    f.output.settle_dwell = number(v, "output.settle_dwell", NumberRange::non_negative());
  });

  InlineDesign inline_design = read_design_table(section(root, "design"));

  const toml::node* ctl = root.get("controller");
  if (ctl == nullptr) throw InputError("the scenario has no [[controller]] table");
  const toml::array* arr = ctl->as_array();
  if (arr == nullptr || !arr->is_array_of_tables())
    throw InputError("controller must be an array of tables ([[controller]]), got " + shown(*ctl));
  if (arr->empty()) throw InputError("the scenario has no [[controller]] table");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    ControllerSpec c;
    const toml::table& t = *(*arr)[i].as_table();
    if (const auto* k = t.get_as<std::string>("kind"); k && k->get() == "lqr")
      read_lqr(t, i, s, c);
    else
      read_controller(t, i, f, inline_design, c);
    s.controllers.push_back(std::move(c));
  }
  // An unused table would make design.* keys (--set, --grid) silently change nothing.
  if (inline_design.present && !inline_design.used)
    throw InputError(
        "design: the [design] table is used by no controller; give each controller that should "
        "use it design = \"inline\" (instead of K and P)");
}

// A syntax error names the file, line and column.
toml::table parse_toml(const std::string& text, const std::string& path) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
}

}  // namespace

bool uses_inline_design(const ControllerSpec& c) {
  return c.design.path.rfind(kInlineDesignPrefix, 0) == 0;
}

ScenarioFile read_scenario_text(const std::string& text, const std::string& path,
                                const std::vector<std::string>& overrides, ScenarioChecks checks) {
  toml::table root = parse_toml(text, path);
  for (const auto& o : overrides) apply_override(root, o);
  ScenarioFile f;
  f.path = path;
  convert(root, f);
  if (checks == ScenarioChecks::kAll)
    validate_scenario(f.scenario);
  else
    check_scenario(f.scenario);
  return f;
}

ScenarioFile read_scenario_file(const std::string& path, const std::vector<std::string>& overrides,
                                ScenarioChecks checks) {
  std::string text = read_input_file(path, "scenario file \"" + path + "\"");
  ScenarioFile f = read_scenario_text(text, path, overrides, checks);
  f.sources.insert(f.sources.begin(), {path, std::move(text)});
  return f;
}

ScenarioPlant read_scenario_plant(const std::string& path) {
  const std::string text = read_input_file(path, "scenario file \"" + path + "\"");
  const toml::table root = parse_toml(text, path);
  const toml::table* plant = section(root, "plant");
  if (plant == nullptr) throw InputError("plant.order is required (there is no [plant] table)");
  check_keys(*plant, section_keys().at("plant"), "plant.");
  const toml::node* order = plant->get("order");
  if (order == nullptr) throw InputError("plant.order is required");
  Scenario s;
  s.order = static_cast<int>(integer(*order, "plant.order", 1, kMaxOrder));
  read_plant(*plant, s);
  return {s.order, s.plant};
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return read_scenario_file(path, overrides).scenario;
}

namespace {

toml::table overridden_root(const std::string& path, const std::vector<std::string>& overrides) {
  const std::string text = read_input_file(path, "scenario file \"" + path + "\"");
  toml::table root = parse_toml(text, path);
  for (const auto& o : overrides) apply_override(root, o);
  return root;
}

}  // namespace

std::string scenario_toml(const std::string& path, const std::vector<std::string>& overrides) {
  toml::table root = overridden_root(path, overrides);
  if (toml::array* a = root.get_as<toml::array>("controller"))
    for (auto& e : *a)
      if (toml::table* t = e.as_table())
        if (const auto* d = t->get_as<std::string>("design")) {
          std::filesystem::path p(d->get());
          if (p.is_relative() && d->get() != kInlineDesign)  // "inline": the [design] table
            t->insert_or_assign(
                "design",
                std::filesystem::absolute(std::filesystem::path(path).parent_path() / p).string());
        }
  std::ostringstream out;
  out << root << "\n";
  return out.str();
}

std::optional<double> scenario_number(const std::string& path,
                                      const std::vector<std::string>& overrides,
                                      const std::string& key) {
  toml::table root = overridden_root(path, overrides);
  const auto parts = split(key, '.');
  const toml::node* n = nullptr;
  if (parts.size() == 2) {
    if (const toml::table* t = root.get_as<toml::table>(parts[0])) n = t->get(parts[1]);
  } else if (parts.size() >= 3 && parts[0] == "controller") {
    const toml::table* t = nullptr;
    if (parts[1] == "*") {  // the first controller whose kind has the key, as --set sets it
      if (const toml::array* a = root.get_as<toml::array>("controller"))
        for (const auto& e : *a) {
          const toml::table* c = e.as_table();
          const auto* k = c ? c->get_as<std::string>("kind") : nullptr;
          const auto kind = k ? parse_controller_kind(k->get()) : std::nullopt;
          if (kind && contains(kind_keys(*kind), parts[2])) {
            t = c;
            break;
          }
        }
    } else {
      t = &select_controller(root, parts[1], "--set '" + key + "'");
    }
    if (t && parts.size() == 3) n = t->get(parts[2]);
    if (t && parts.size() == 4 && (parts[2] == "observer" || parts[2] == "design"))
      if (const toml::table* o = t->get_as<toml::table>(parts[2])) n = o->get(parts[3]);
  }
  if (n == nullptr) return std::nullopt;
  if (const auto* f = n->as_floating_point()) return f->get();
  if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

}  // namespace dhosmc
