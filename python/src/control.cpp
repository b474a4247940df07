// dhosmc/control: every controller as an object with step(t, y) and reset(). A controller is
// built from keyword arguments that are the keys of a [[controller]] table, checked and stored by
// the table of dhosmc/control/controller_parameters.hpp, so the checks and messages are those of
// the CLI.
#include <algorithm>
#include <cstdint>
#include <string>

#include "bindings.hpp"
#include "dhosmc/analysis/controller_design.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/classics.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc::python {
namespace {

using namespace pybind11::literals;

std::string type_name(const py::handle& v) {
  return py::str(py::type::of(v).attr("__name__")).cast<std::string>();
}

// A Python value as the table's type wants it; anything else is refused with the words of the
// other front-ends ("chi must be a number, got str"). Ranges are set_parameter's.
ParameterValue python_value(const py::handle& v, const ControllerParameter& p) {
  auto wrong = [&] {
    return InputError(p.key + " must be " + std::string(expected_text(p.type)) + ", got " +
                      type_name(v));
  };
  const bool text = py::isinstance<py::str>(v), boolean = py::isinstance<py::bool_>(v);
  try {
    switch (p.type) {
      case ParameterType::kNumber:
        if (text || boolean) throw wrong();
        return v.cast<double>();
      case ParameterType::kInteger:
        if (text || boolean || py::isinstance<py::float_>(v)) throw wrong();
        try {
          return v.cast<std::int64_t>();
        } catch (const py::cast_error&) {  // beyond int64: out of any range, not wrapped
          if (!py::isinstance<py::int_>(v)) throw;
          throw InputError(p.key + " must be " + integer_range(p.lo, p.hi) + ", got " +
                           py::str(v).cast<std::string>());
        }
      case ParameterType::kVector:
        if (text) throw wrong();
        return v.cast<Vector>();
      case ParameterType::kMatrix:
        if (text) throw wrong();
        return v.cast<Matrix>();
      case ParameterType::kChoice:
      case ParameterType::kString:
      case ParameterType::kDesign:
        if (!text) throw wrong();
        return v.cast<std::string>();
    }
  } catch (const py::cast_error&) {
    throw wrong();
  }
  throw wrong();
}

py::object python_object(const ParameterValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

// A controller as Python holds it: the library's controller and the values it was built from,
// which the read-only properties return. HeldAs<T> is the C++ type of the Python class of T, so
// that make_controller("hosmc", ...) is an instance of dhosmc.Hosmc.
class Held : public Controller {
 public:
  Held(std::unique_ptr<Controller> c, ControllerSpec spec, double step)
      : c_(std::move(c)), spec_(std::move(spec)), step_(step) {}
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override {
    return c_->step(t, y);
  }
  void reset() override { c_->reset(); }
  int order() const override { return c_->order(); }
  std::string_view kind() const override { return c_->kind(); }
  const Controller& controller() const { return *c_; }
  const ControllerSpec& spec() const { return spec_; }
  double sampling_step() const { return step_; }

 private:
  std::unique_ptr<Controller> c_;
  ControllerSpec spec_;
  double step_;
};

template <class T>
class HeldAs final : public Held {
 public:
  using Held::Held;
  const T& controller() const { return static_cast<const T&>(Held::controller()); }
};

// The held controller, as the HeldAs of its class (Held for output feedback: dhosmc.Controller).
template <class T, class... Ts>
std::unique_ptr<Held> hold(std::unique_ptr<Controller> c, ControllerSpec spec, double step) {
  if (dynamic_cast<const T*>(c.get()) != nullptr)
    return std::make_unique<HeldAs<T>>(std::move(c), std::move(spec), step);
  if constexpr (sizeof...(Ts) > 0) {
    return hold<Ts...>(std::move(c), std::move(spec), step);
  } else {
    return std::make_unique<Held>(std::move(c), std::move(spec), step);
  }
}

// make_controller's keyword arguments: the keys of controller_parameters() (observer options as
// observer={...} or "observer.<key>"), plus step (the sampling step h) and n (the plant order,
// 0: from the parameters) that a scenario file has elsewhere.
std::unique_ptr<Held> build(const std::string& kind, const py::kwargs& kwargs) {
  ControllerBuilder b(kind);
  double step = 0.0;
  std::vector<std::pair<std::string, py::handle>> items;
  for (const auto& [key, value] : kwargs) {
    const auto name = key.cast<std::string>();
    if (name != "observer") {
      items.emplace_back(name, value);
      continue;
    }
    if (!py::isinstance<py::dict>(value))
      throw InputError("observer must be a dict (kind=\"levant\", order, L, ...), got " +
                       type_name(value));
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(value))
      items.emplace_back("observer." + py::str(k).cast<std::string>(), v);
  }
  for (const auto& [name, value] : items) {
    const ControllerParameter& p = b.parameter(name);
    if (p.type == ParameterType::kDesign) {  // a design dict or file supplies K and P
      use_design(b.spec(), design_from_object(value));
      b.given(name);
    } else {
      const ParameterValue v = python_value(value, p);
      b.set(name, v);
      if (name == "step") step = std::get<double>(v);
    }
  }
  return hold<Hosmc, DelayedHosmc, LinearFeedback, FirstOrderSmc, SuperTwisting, Twisting,
              QuasiContinuous>(b.build(), b.spec(), step);
}

// A copy of v that numpy refuses to write to: the properties are read-only, their entries too.
py::array_t<double> read_only(const Vector& v) {
  py::array_t<double> a(v.size(), v.data());
  a.attr("setflags")("write"_a = false);
  return a;
}
py::array_t<double> read_only(const Matrix& M) {
  const auto d = static_cast<py::ssize_t>(sizeof(double));
  py::array_t<double> a({M.rows(), M.cols()}, {d, d * M.rows()}, M.data());  // column-major
  a.attr("setflags")("write"_a = false);
  return a;
}

/// Binds controller class T as dhosmc.<py_name>(**params), built by the factory as `kind`.
template <class T>
py::class_<HeldAs<T>, Controller> bind_kind(py::module_& m, const char* py_name,
                                            const std::string& kind, const char* doc) {
  py::class_<HeldAs<T>, Controller> c(m, py_name, doc);
  c.def(py::init([kind, py_name](const py::kwargs& kw) {
    std::unique_ptr<Held> c = build(kind, kw);
    if (dynamic_cast<HeldAs<T>*>(c.get()) == nullptr)  // an observer wraps it
      throw InputError(std::string(py_name) + ": use make_controller(\"" + kind +
                       "\", observer=...) for output feedback");
    return std::unique_ptr<HeldAs<T>>(static_cast<HeldAs<T>*>(c.release()));
  }));
  return c;
}

// The read-only parameter `name` of a class: the value given, from the spec.
template <class T, class F>
void parameter(py::class_<HeldAs<T>, Controller>& c, const char* name, F get, const char* doc) {
  c.def_property_readonly(
      name, [get](const HeldAs<T>& h) { return get(h.spec()); }, doc);
}

py::list parameters() {
  py::list out;
  for (const auto& p : controller_parameters()) {
    py::dict d;
    static const char* const types[] = {"number", "integer", "vector", "matrix",
                                        "choice", "string",  "design"};
    d["key"] = p.key;
    d["type"] = types[static_cast<int>(p.type)];
    if (p.type == ParameterType::kInteger) {
      d["lo"] = p.lo;
      d["hi"] = p.hi;
    } else if (p.type == ParameterType::kNumber || p.type == ParameterType::kVector ||
               p.type == ParameterType::kMatrix) {
      d["range"] = describe(p.range);
    }
    if (!p.choices.empty()) d["choices"] = p.choices;
    py::list kinds;
    for (const ControllerKind k : p.kinds) kinds.append(std::string(to_string(k)));
    d["kinds"] = kinds;
    d["doc"] = p.doc;
    d["default"] = p.default_text;
    d["example"] = python_object(p.example);
    out.append(d);
  }
  return out;
}

py::list parameter_cases() {
  py::list out;
  for (const auto& c : controller_parameter_cases()) {
    py::list params;
    for (const auto& [k, v] : c.params) params.append(py::make_tuple(k, python_object(v)));
    out.append(py::dict("name"_a = c.name, "kind"_a = c.kind, "params"_a = params,
                        "error"_a = c.error, "n"_a = kCaseOrder, "step"_a = kCaseStep));
  }
  return out;
}

}  // namespace

void bind_control(py::module_& m) {
  py::class_<ControlSample>(m, "ControlSample",
                            "u, and V = V_y(y), psi = Psi(y_t) where defined, and status")
      .def_readonly("u", &ControlSample::u)
      .def_readonly("V", &ControlSample::V)
      .def_readonly("psi", &ControlSample::psi)
      .def_readonly("status", &ControlSample::status,
                    "bits of fixed/kernel.h (0: a normal sample; 1 time rejected, 2 non-finite y: "
                    "u held, 4 early, 8 gap, 16 saturated)")
      .def("__iter__",
           [](const ControlSample& s) { return py::iter(py::make_tuple(s.u, s.V, s.psi)); })
      .def("__repr__", [](const ControlSample& s) {
        return py::str("ControlSample(u={!r}, V={!r}, psi={!r})").format(s.u, s.V, s.psi);
      });

  py::class_<Controller>(m, "Controller", "A sampled controller: step(t, y) -> ControlSample.")
      .def(
          "step",
          [](Controller& c, double t, const Eigen::Ref<const Vector>& y) {
            if (y.size() != c.order())
              throw InputError("y has " + std::to_string(y.size()) + " entries, expected " +
                               std::to_string(c.order()));
            return c.step(t, y);
          },
          "t"_a, "y"_a, "The control for the measurement y taken at t.")
      .def("reset", &Controller::reset, "Back to the state before the first sample.")
      .def_property_readonly("order", &Controller::order)
      .def_property_readonly("kind", [](const Controller& c) { return std::string(c.kind()); });

  // One line per controller class; the keyword arguments are those of its [[controller]] table
  // (see examples/README.md), plus step (the sampling step h) where the controller needs it.
  auto hosmc =
      bind_kind<Hosmc>(m, "Hosmc", "hosmc", "ILF HOSMC of Theorem 1: Hosmc(K=, P=, v_min=0, ...)");
  using S = const ControllerSpec&;
  auto on_nonfinite_name = [](S s) {
    return std::string(s.on_nonfinite == fixed::OnNonFinite::kHold ? "hold" : "zero");
  };
  parameter(
      hosmc, "K", [](S s) { return read_only(s.K); }, "the gain row K");
  parameter(
      hosmc, "P", [](S s) { return read_only(s.P); }, "the ILF matrix P of eq. (Q)");
  parameter(
      hosmc, "v_min", [](S s) { return s.v_min; }, "lower clamp of V in the control");
  parameter(
      hosmc, "v_max", [](S s) { return s.v_max; }, "upper clamp of V in the control");
  parameter(
      hosmc, "u_max", [](S s) { return s.u_max; }, "saturation |u| <= u_max");
  parameter(hosmc, "on_nonfinite", on_nonfinite_name, "u for a non-finite y: hold | zero");

  auto delayed = bind_kind<DelayedHosmc>(
      m, "DelayedHosmc", "delayed-hosmc",
      "Delayed HOSMC of Theorem 2: DelayedHosmc(K=, P=, chi=, eta=, step=)");
  parameter(
      delayed, "K", [](S s) { return read_only(s.K); }, "the gain row K");
  parameter(
      delayed, "P", [](S s) { return read_only(s.P); }, "the ILF matrix P of eq. (Q)");
  parameter(
      delayed, "chi", [](S s) { return s.chi; }, "chi of eq. (Psi), > 1");
  parameter(
      delayed, "eta", [](S s) { return s.eta; }, "the window of eq. (Psi), in seconds");
  parameter(
      delayed, "psi_min", [](S s) { return s.psi_min; }, "floor on Psi (0: none)");
  parameter(
      delayed, "u_max", [](S s) { return s.u_max; }, "saturation |u| <= u_max");
  parameter(delayed, "on_nonfinite", on_nonfinite_name, "u for a non-finite y: hold | zero");
  delayed.def_property_readonly(
      "window_length", [](const HeldAs<DelayedHosmc>& h) { return h.controller().window_length(); },
      "samples the window of eq. (Psi) holds: eta / step + 1");

  auto linear =
      bind_kind<LinearFeedback>(m, "LinearFeedback", "linear", "u = K y: LinearFeedback(K=)");
  parameter(
      linear, "K", [](S s) { return read_only(s.K); }, "the gain row K");
  bind_kind<FirstOrderSmc>(m, "FirstOrderSmc", "smc", "u = -k sign(c'y): FirstOrderSmc(k=, c=)");
  bind_kind<SuperTwisting>(m, "SuperTwisting", "super-twisting",
                           "Super-twisting on sigma = c'y: SuperTwisting(c=, L=, k1=, k2=, step=)");
  bind_kind<Twisting>(m, "Twisting", "twisting", "Twisting (n = 2): Twisting(r1=, r2=)");
  bind_kind<QuasiContinuous>(m, "QuasiContinuous", "quasi-continuous",
                             "Levant's quasi-continuous controller: QuasiContinuous(alpha=, "
                             "betas=, n=)");

  m.def("controller_kinds", &controller_kinds, "The kind names of make_controller.");
  m.def("controller_parameters", &parameters,
        "The keys of a [[controller]] table (observer.* for [controller.observer]): type, range, "
        "kinds, default, meaning; the keyword arguments of make_controller.");
  m.def("controller_parameter_cases", &parameter_cases,
        "Test cases generated from controller_parameters(): kind, params (key, value), n, step "
        "and the error expected (empty: accepted). A design value stands for a valid design.");
  m.def(
      "make_controller",
      [](const std::string& kind, const py::kwargs& kw) -> std::unique_ptr<Controller> {
        return build(kind, kw);
      },
      "kind"_a,
      "Any controller by its kind name (as in a scenario file) and keyword parameters: the keys "
      "of its [[controller]] table (controller_parameters(); observer={...} for "
      "[controller.observer]), step (the sampling step) and n (the plant order).");
}

}  // namespace dhosmc::python
