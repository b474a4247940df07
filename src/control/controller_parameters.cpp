#include "dhosmc/control/controller_parameters.hpp"

#include <algorithm>
#include <charconv>

#include "dhosmc/control/factory.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

using K = ControllerKind;

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

bool is_observer_key(std::string_view key) {
  return key.rfind("observer.", 0) == 0;
}

// "observer" for observer.*, else the key itself: the key of the [[controller]] table.
std::string top_level(const std::string& key) {
  return is_observer_key(key) ? "observer" : key;
}

double as_double(const ParameterValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

NumberRange with_inf() {
  NumberRange r;
  r.allow_inf = true;  // v_max = inf (the default): no upper limit
  return r;
}

NumberRange positive_or_inf() {
  NumberRange r = NumberRange::positive();
  r.allow_inf = true;  // u_max = inf (the default): no saturation
  return r;
}

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// Stores of the table: the value is checked (and converted to its type's alternative) already.
template <auto Member>
void store_number(ControllerSpec& s, const ParameterValue& v) {
  s.*Member = as_double(v);
}
template <auto Member>
void store_array(ControllerSpec& s, const ParameterValue& v) {
  using T = std::remove_reference_t<decltype(s.*Member)>;
  s.*Member = std::get<T>(v);
}

std::vector<ControllerParameter> make_table() {
  const std::vector<K> all(std::begin(kControllerKinds), std::end(kControllerKinds));
  const std::vector<K> ilf{K::kHosmc, K::kDelayedHosmc};
  std::vector<K> observed;
  for (K k : all)
    if (accepts_observer(k)) observed.push_back(k);
  const auto num = ParameterType::kNumber;
  const auto vector = ParameterType::kVector;
  const auto choice = ParameterType::kChoice;
  const NumberRange any = NumberRange::any(), positive = NumberRange::positive();
  std::vector<std::string> kind_names;
  for (K k : all) kind_names.emplace_back(to_string(k));

  std::vector<ControllerParameter> t;
  using Store = void (*)(ControllerSpec&, const ParameterValue&);
  auto add = [&](std::string key, ParameterType type, NumberRange range, std::int64_t lo,
                 std::int64_t hi, std::vector<std::string> choices, std::vector<K> kinds,
                 std::string doc, std::string default_text, ParameterValue example,
                 Store store) -> ControllerParameter& {
    ControllerParameter p;
    p.key = std::move(key);
    p.type = type;
    p.range = range;
    p.lo = lo;
    p.hi = hi;
    p.choices = std::move(choices);
    p.kinds = std::move(kinds);
    p.doc = std::move(doc);
    p.default_text = std::move(default_text);
    p.example = std::move(example);
    p.store = store;
    return t.emplace_back(std::move(p));
  };
  add("name", ParameterType::kString, any, 0, 0, {}, all,
      "label of the output files: letters, digits, `_ - .`, not all digits, unique", "the kind",
      std::string("ctl"),
      [](ControllerSpec& s, const ParameterValue& v) { s.name = std::get<std::string>(v); });
  add("kind", choice, any, 0, 0, kind_names, all, "the control law (required)", "",
      std::string("hosmc"), [](ControllerSpec& s, const ParameterValue& v) {
        s.kind = controller_kind(std::get<std::string>(v));
      });
  add("K", vector, any, 0, 0, {}, {K::kHosmc, K::kDelayedHosmc, K::kLinear},
      "gains K, `plant.order` numbers (required unless `design`)", "", vec({-2, -3}),
      store_array<&ControllerSpec::K>);
  add("P", ParameterType::kMatrix, any, 0, 0, {}, ilf,
      "ILF matrix P, `plant.order` × `plant.order` (required unless `design`)", "",
      Matrix(Matrix::Identity(2, 2)), store_array<&ControllerSpec::P>);
  add("v_min", num, any, 0, 0, {}, {K::kHosmc},
      "lower clamp of V in the control (toolbox V_min), >= 0", "0", 0.1,
      store_number<&ControllerSpec::v_min>);
  add("v_max", num, with_inf(), 0, 0, {}, {K::kHosmc}, "upper clamp of V in the control", "inf",
      10.0, store_number<&ControllerSpec::v_max>);
  add("chi", num, any, 0, 0, {}, {K::kDelayedHosmc}, "χ of eq. (Psi), > 1", "1.1", 1.2,
      store_number<&ControllerSpec::chi>);
  add("eta", num, any, 0, 0, {}, {K::kDelayedHosmc},
      "window η of eq. (Psi) in seconds, > 0, a multiple of `simulation.step`", "0.1", 0.05,
      store_number<&ControllerSpec::eta>);
  add("psi_min", num, NumberRange::non_negative(), 0, 0, {}, {K::kDelayedHosmc},
      "floor on Ψ, >= 0 (a safeguard for noise-free or fine-step loops; 0: none)", "0", 1e-3,
      store_number<&ControllerSpec::psi_min>);
  add("u_max", num, positive_or_inf(), 0, 0, {}, ilf, "saturation |u| <= u_max, > 0", "inf", 50.0,
      store_number<&ControllerSpec::u_max>);
  add("on_nonfinite", choice, any, 0, 0, {"hold", "zero"}, ilf,
      "u for a non-finite y (a lost measurement): the last u, or 0; flagged either way (as "
      "`codegen --on-nonfinite`)",
      "hold", std::string("zero"), [](ControllerSpec& s, const ParameterValue& v) {
        s.on_nonfinite = std::get<std::string>(v) == "hold" ? fixed::OnNonFinite::kHold
                                                            : fixed::OnNonFinite::kZero;
      });
  add("k", num, any, 0, 0, {}, {K::kSmc}, "amplitude of u = −k sign(cᵀy)", "1", 2.0,
      store_number<&ControllerSpec::k>);
  add("c", vector, any, 0, 0, {}, {K::kSmc, K::kSuperTwisting},
      "sliding vector of σ = cᵀy, `plant.order` numbers, last one nonzero (required)", "",
      vec({1, 1}), store_array<&ControllerSpec::c>);
  add("norm", choice, any, 0, 0, {"newton", "bisection"}, ilf, "how V is computed", "newton",
      std::string("bisection"), [](ControllerSpec& s, const ParameterValue& v) {
        s.norm.method =
            std::get<std::string>(v) == "newton" ? NormMethod::kNewton : NormMethod::kBisection;
      });
  add("bisection_tolerance", num, NumberRange::non_negative(), 0, 0, {}, ilf,
      "|Q| at which `norm = \"bisection\"` stops", "1e-6", 1e-5,
      [](ControllerSpec& s, const ParameterValue& v) {
        s.norm.bisection_tolerance = as_double(v);
      });
  add("bisection_max_steps", ParameterType::kInteger, any, 0, 10000, {}, ilf,
      "most steps of `norm = \"bisection\"` (0: until the bracket is one ulp)", "20",
      std::int64_t{30}, [](ControllerSpec& s, const ParameterValue& v) {
        s.norm.bisection_max_steps = static_cast<int>(std::get<std::int64_t>(v));
      });
  add("design", ParameterType::kDesign, any, 0, 0, {}, ilf,
      "a design supplying K and P, exclusive with them (TOML: a design file, relative to the "
      "scenario file, or \"inline\": the scenario's [design] table; Python: a dict of "
      "design_homogeneous/design_lmi or a path; Octave: a "
      "struct of dhosmc_design_* or a path)",
      "", std::string("design.json"), nullptr);
  add("discretization", choice, any, 0, 0, {"explicit", "semi-implicit", "consistent"}, ilf,
      "u from K D_r(λ⁻¹): the continuous law sampled, Polyakov–Efimov–Brogliato's "
      "semi-implicit one, or the consistent one (λ from V of the implicit Euler step)",
      "explicit", std::string("semi-implicit"), [](ControllerSpec& s, const ParameterValue& v) {
        s.discretization = parse_ilf_discretization(std::get<std::string>(v));
      });
  add("L", num, positive, 0, 0, {}, {K::kSuperTwisting}, "bound of the unknown part of σ̈", "1", 2.0,
      store_number<&ControllerSpec::L>);
  add("k1", num, positive, 0, 0, {}, {K::kSuperTwisting}, "gain of −k1 |σ|^½ sign σ", "1.5 √L", 3.0,
      store_number<&ControllerSpec::k1>);
  add("k2", num, positive, 0, 0, {}, {K::kSuperTwisting}, "gain of v̇ = −k2 sign σ", "1.1 L", 5.0,
      store_number<&ControllerSpec::k2>);
  add("r1", num, positive, 0, 0, {}, {K::kTwisting}, "gain of −r1 sign y₁, > r2", "5", 6.0,
      store_number<&ControllerSpec::r1>);
  add("r2", num, positive, 0, 0, {}, {K::kTwisting}, "gain of −r2 sign y₂", "3", 2.0,
      store_number<&ControllerSpec::r2>);
  ControllerParameter& alpha =
      add("alpha", num, positive, 0, 0, {}, {K::kQuasiContinuous}, "amplitude α (required)", "",
          1.0, store_number<&ControllerSpec::alpha>);
  alpha.required_for = {K::kQuasiContinuous};
  alpha.required_note = "the amplitude, > 0";
  add("betas", vector, any, 0, 0, {}, {K::kQuasiContinuous},
      "β_1 … β_{r−1}, finite and > 0 (r = `plant.order` ≤ 5)", "Levant (2005)", vec({1}),
      store_array<&ControllerSpec::betas>);
  add("observer.kind", choice, any, 0, 0, {"levant"}, observed,
      "Levant's differentiator on y₁ in place of the measured y (required in "
      "[controller.observer])",
      "none", std::string("levant"),
      [](ControllerSpec& s, const ParameterValue&) { s.observer.kind = ObserverKind::kLevant; });
  add("observer.order", ParameterType::kInteger, any, 1, kMaxOrder, {}, observed,
      "differentiator order k, >= `plant.order` − 1, <= 5 unless `observer.lambda` is given",
      "`plant.order` − 1", std::int64_t{2}, [](ControllerSpec& s, const ParameterValue& v) {
        s.observer.order = static_cast<int>(std::get<std::int64_t>(v));
      });
  add("observer.L", num, positive, 0, 0, {}, observed, "bound of the unknown part of y₁^(k+1)", "1",
      2.0, [](ControllerSpec& s, const ParameterValue& v) { s.observer.L = as_double(v); });
  add("observer.discretization", choice, any, 0, 0, {"explicit", "taylor"}, observed,
      "the differentiator's discrete form", "taylor", std::string("explicit"),
      [](ControllerSpec& s, const ParameterValue& v) {
        s.observer.discretization = std::get<std::string>(v) == "explicit"
                                        ? DifferentiatorDiscretization::kExplicit
                                        : DifferentiatorDiscretization::kTaylor;
      });
  add("observer.lambda", vector, any, 0, 0, {}, observed,
      "k + 1 recursive-form coefficients λ_0 … λ_k", "1.1, 1.5, 2, 3, 5, 8", vec({1.1, 1.5}),
      [](ControllerSpec& s, const ParameterValue& v) { s.observer.lambda = std::get<Vector>(v); });
  return t;
}

std::string_view alternative_text(const ParameterValue& v) {
  switch (v.index()) {
    case 0:
      return "a number";
    case 1:
      return "an integer";
    case 2:
      return "a string";
    case 3:
      return "an array";
    default:
      return "a matrix";
  }
}

std::string unknown_kind_message(const std::string& name) {
  const auto& kinds = controller_kinds();
  const std::string best = nearest_name(name, kinds);
  return "unknown kind \"" + name + "\"" +
         (best.empty() ? "" : " — did you mean \"" + best + "\"?") + " (kinds: " + join(kinds) +
         ")";
}

[[noreturn]] void wrong_type(const ControllerParameter& p, const ParameterValue& v,
                             const std::string& label) {
  raise_error(InputError(label + " must be " + std::string(expected_text(p.type)) + ", got " +
                         std::string(alternative_text(v))));
}

}  // namespace

std::string_view to_string(ControllerKind kind) {
  switch (kind) {
    case K::kHosmc:
      return "hosmc";
    case K::kDelayedHosmc:
      return "delayed-hosmc";
    case K::kLinear:
      return "linear";
    case K::kSmc:
      return "smc";
    case K::kSuperTwisting:
      return "super-twisting";
    case K::kTwisting:
      return "twisting";
    case K::kQuasiContinuous:
      return "quasi-continuous";
  }
  return "?";
}

std::optional<ControllerKind> parse_controller_kind(std::string_view name) {
  for (K k : kControllerKinds)
    if (to_string(k) == name) return k;
  return std::nullopt;
}

ControllerKind controller_kind(const std::string& name) {
  if (const auto k = parse_controller_kind(name)) return *k;
  raise_error(InputError(unknown_kind_message(name)));
}

std::string_view to_string(ObserverKind kind) {
  return kind == ObserverKind::kLevant ? "levant" : "";
}

bool accepts_observer(ControllerKind kind) {
  return kind != K::kSmc && kind != K::kSuperTwisting;
}

std::string_view expected_text(ParameterType type) {
  switch (type) {
    case ParameterType::kNumber:
      return "a number";
    case ParameterType::kInteger:
      return "an integer";
    case ParameterType::kVector:
      return "an array of numbers";
    case ParameterType::kMatrix:
      return "an array of arrays of numbers";
    case ParameterType::kChoice:
    case ParameterType::kString:
      return "a string";
    case ParameterType::kDesign:
      return "a design";
  }
  return "?";
}

const std::vector<ControllerParameter>& controller_parameters() {
  static const std::vector<ControllerParameter> table = make_table();
  return table;
}

const ControllerParameter* find_controller_parameter(std::string_view key) {
  for (const auto& p : controller_parameters())
    if (p.key == key) return &p;
  return nullptr;
}

bool applies(const ControllerParameter& p, ControllerKind kind) {
  return std::find(p.kinds.begin(), p.kinds.end(), kind) != p.kinds.end();
}

const std::vector<std::string>& controller_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> v;
    for (const auto& p : controller_parameters())
      if (!contains(v, top_level(p.key))) v.push_back(top_level(p.key));
    return v;
  }();
  return keys;
}

const std::vector<std::string>& observer_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> v;
    for (const auto& p : controller_parameters())
      if (is_observer_key(p.key)) v.push_back(p.key.substr(9));
    return v;
  }();
  return keys;
}

std::vector<std::string> kind_keys(ControllerKind kind) {
  std::vector<std::string> v;
  for (const auto& p : controller_parameters())
    if (p.key != "name" && p.key != "kind" && applies(p, kind) && !contains(v, top_level(p.key)))
      v.push_back(top_level(p.key));
  return v;
}

std::string not_applicable(ControllerKind kind, const std::string& key) {
  const std::string k = top_level(key);
  const std::string name(to_string(kind));
  if (k == "observer") {
    if (accepts_observer(kind)) return "";
    return "observer does not apply to kind \"" + name +
           "\": its sliding variable σ = cᵀy is a measured output of relative degree one (an "
           "observer serves the state-feedback kinds)";
  }
  const ControllerParameter* p = find_controller_parameter(k);
  if (p == nullptr || applies(*p, kind)) return "";
  return k + " does not apply to kind \"" + name + "\" (its keys: " + join(kind_keys(kind)) + ")";
}

std::string missing_parameter(ControllerKind kind, const std::vector<std::string>& given) {
  for (const auto& p : controller_parameters()) {
    const bool required =
        std::find(p.required_for.begin(), p.required_for.end(), kind) != p.required_for.end();
    if (required && !contains(given, p.key))
      return p.key + " (" + p.required_note + ") is required for kind " +
             std::string(to_string(kind));
  }
  const bool observed = std::any_of(given.begin(), given.end(), [](const std::string& k) {
    return k == "observer" || is_observer_key(k);
  });
  if (observed && !contains(given, "observer.kind"))
    return "observer.kind is required (" +
           join(find_controller_parameter("observer.kind")->choices, " | ") + ")";
  return "";
}

void set_parameter(ControllerSpec& spec, const std::string& key, const ParameterValue& value,
                   const std::string& label) {
  const ControllerParameter* p = find_controller_parameter(key);
  if (p == nullptr) raise_error(InputError("unknown controller parameter \"" + key + "\""));
  ParameterValue v = value;
  switch (p->type) {
    case ParameterType::kNumber:
      if (v.index() > 1) wrong_type(*p, v, label);
      v = checked_number(as_double(v), label, p->range);
      break;
    case ParameterType::kInteger:
      if (v.index() != 1) wrong_type(*p, v, label);
      checked_integer(std::get<std::int64_t>(v), label, p->lo, p->hi);
      break;
    case ParameterType::kVector: {
      const Vector* x = std::get_if<Vector>(&v);
      if (x == nullptr) wrong_type(*p, v, label);
      for (Eigen::Index i = 0; i < x->size(); ++i)
        checked_number((*x)[i], label + "[" + std::to_string(i) + "]", p->range);
      break;
    }
    case ParameterType::kMatrix: {
      const Matrix* m = std::get_if<Matrix>(&v);
      if (m == nullptr) wrong_type(*p, v, label);
      if (m->rows() != m->cols())
        raise_error(InputError(label + " must be square: it has " + std::to_string(m->rows()) +
                               " rows but row 0 has " + std::to_string(m->cols()) + " entries"));
      for (Eigen::Index i = 0; i < m->rows(); ++i)
        for (Eigen::Index j = 0; j < m->cols(); ++j)
          checked_number((*m)(i, j),
                         label + "[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                         p->range);
      break;
    }
    case ParameterType::kChoice: {
      const std::string* s = std::get_if<std::string>(&v);
      if (s == nullptr) wrong_type(*p, v, label);
      if (!contains(p->choices, *s)) {
        const std::string best = nearest_name(*s, p->choices);
        raise_error(InputError(label + " = \"" + *s + "\" is not one of " +
                               join(p->choices, " | ") +
                               (best.empty() ? "" : " — did you mean \"" + best + "\"?")));
      }
      break;
    }
    case ParameterType::kString:
      if (v.index() != 2) wrong_type(*p, v, label);
      break;
    case ParameterType::kDesign:
      raise_error(InputError("set_parameter: \"" + key + "\" is converted by each front-end"));
  }
  p->store(spec, v);
}

std::vector<ParameterCase> controller_parameter_cases() {
  const auto& table = controller_parameters();
  auto example = [](const char* key) { return find_controller_parameter(key)->example; };
  // The least valid controller of each kind (plant order kCaseOrder).
  auto base = [&](K kind) {
    std::vector<std::pair<std::string, ParameterValue>> b;
    for (const auto& p : table)
      if (applies(p, kind) && (p.key == "K" || p.key == "P" || p.key == "c" || p.key == "alpha"))
        b.emplace_back(p.key, p.example);
    return b;
  };
  // base(kind) with `key` set to `value` (observer options get observer.kind; design replaces K,
  // P).
  auto with = [&](K kind, const std::string& key, const ParameterValue& value) {
    auto b = base(kind);
    if (key == "design")
      b.erase(std::remove_if(b.begin(), b.end(),
                             [](const auto& e) { return e.first == "K" || e.first == "P"; }),
              b.end());
    if (is_observer_key(key) && key != "observer.kind")
      b.emplace_back("observer.kind", example("observer.kind"));
    const auto it = std::find_if(b.begin(), b.end(), [&](const auto& e) { return e.first == key; });
    if (it != b.end())
      it->second = value;
    else
      b.emplace_back(key, value);
    return b;
  };
  std::vector<ParameterCase> cases;
  for (K kind : kControllerKinds) {
    const std::string kn(to_string(kind));
    for (const auto& p : table) {
      if (p.key == "kind" || !applies(p, kind)) continue;
      cases.push_back({kn + " " + p.key + " valid", kn, with(kind, p.key, p.example), ""});
      // Out of range, where the range can be left.
      std::optional<ParameterValue> bad;
      std::string error;
      const bool bounded_below = p.range.lo > -kMaxInputMagnitude;
      const double outside = bounded_below ? p.range.lo - 1.0 : 1e200;
      const std::string got = ", got " + shortest_number(outside);
      switch (p.type) {
        case ParameterType::kNumber:
          bad = outside;
          error = p.key + " must be " + describe(p.range) + got;
          break;
        case ParameterType::kInteger:
          bad = p.hi + 1;
          error =
              p.key + " must be " + integer_range(p.lo, p.hi) + ", got " + std::to_string(p.hi + 1);
          break;
        case ParameterType::kVector: {
          Vector x = std::get<Vector>(p.example);
          x[0] = outside;
          bad = x;
          error = p.key + "[0] must be " + describe(p.range) + got;
          break;
        }
        case ParameterType::kMatrix: {
          Matrix m = std::get<Matrix>(p.example);
          m(0, 0) = outside;
          bad = m;
          error = p.key + "[0][0] must be " + describe(p.range) + got;
          break;
        }
        case ParameterType::kChoice:
          bad = std::string("bogus-choice");
          error = p.key + " = \"bogus-choice\" is not one of " + join(p.choices, " | ");
          break;
        default:
          break;
      }
      if (bad)
        cases.push_back({kn + " " + p.key + " out of range", kn, with(kind, p.key, *bad), error});
      // Of the wrong type (a design is converted by each front-end its own way).
      if (p.type != ParameterType::kDesign) {
        const bool text = p.type == ParameterType::kChoice || p.type == ParameterType::kString;
        cases.push_back({kn + " " + p.key + " wrong type", kn,
                         with(kind, p.key, text ? ParameterValue(1.0) : std::string("x")),
                         p.key + " must be " + std::string(expected_text(p.type))});
      }
    }
  }
  // Every key on a kind it does not apply to.
  for (const auto& p : table)
    for (K kind : kControllerKinds)
      if (!applies(p, kind)) {
        cases.push_back({std::string(to_string(kind)) + " " + p.key + " not applicable",
                         std::string(to_string(kind)), with(kind, p.key, p.example),
                         not_applicable(kind, p.key)});
        break;
      }
  // Required keys.
  for (K kind : kControllerKinds)
    for (const auto& p : table)
      if (std::find(p.required_for.begin(), p.required_for.end(), kind) != p.required_for.end()) {
        auto b = base(kind);
        b.erase(std::remove_if(b.begin(), b.end(), [&](const auto& e) { return e.first == p.key; }),
                b.end());
        cases.push_back({std::string(to_string(kind)) + " without " + p.key,
                         std::string(to_string(kind)), b, missing_parameter(kind, {})});
      }
  cases.push_back({"linear observer.order without observer.kind",
                   "linear",
                   {{"K", example("K")}, {"observer.order", example("observer.order")}},
                   missing_parameter(K::kLinear, {"observer.order"})});
  // An unknown kind.
  const std::string unknown = unknown_kind_message("delayed-hosm");
  cases.push_back({"unknown kind", "delayed-hosm", {}, unknown});
  return cases;
}

std::string controller_parameters_markdown() {
  auto code = [](const std::string& s) { return "`" + s + "`"; };
  auto cell = [](const std::string& s) {  // a '|' would end the cell
    std::string out;
    for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  auto type_text = [&](const ControllerParameter& p) -> std::string {
    switch (p.type) {
      case ParameterType::kNumber:
        return describe(p.range).substr(2);  // "finite number > 0 and <= 1e150"
      case ParameterType::kInteger:
        return integer_range(p.lo, p.hi).substr(3);
      case ParameterType::kVector:
        return "array of numbers";
      case ParameterType::kMatrix:
        return "array of arrays of numbers";
      case ParameterType::kChoice: {
        std::vector<std::string> quoted;
        for (const auto& c : p.choices) quoted.push_back(code("\"" + c + "\""));
        return join(quoted, " | ");
      }
      case ParameterType::kString:
        return "string";
      case ParameterType::kDesign:
        return "design";
    }
    return "";
  };
  std::string out = "| key | type | kinds | default | meaning |\n|---|---|---|---|---|\n";
  for (const auto& p : controller_parameters()) {
    std::vector<std::string> kinds;
    if (p.kinds.size() == std::size(kControllerKinds))
      kinds.push_back("all");
    else
      for (K k : p.kinds) kinds.push_back(code(std::string(to_string(k))));
    out += "| " + cell(code(p.key)) + " | " + cell(type_text(p)) + " | " + cell(join(kinds)) +
           " | " + cell(p.default_text.empty() ? "—" : p.default_text) + " | " + cell(p.doc) +
           " |\n";
  }
  return out;
}

}  // namespace dhosmc
