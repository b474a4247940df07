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

// make_controller's keyword arguments: the keys of controller_parameters() (observer options as
// observer={...} or "observer.<key>"), plus step (the sampling step h) and n (the plant order,
// 0: from the parameters) that a scenario file has elsewhere.
std::unique_ptr<Controller> build(const std::string& kind, const py::kwargs& kwargs) {
  ControllerBuilder b(kind);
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
      b.set(name, python_value(value, p));
    }
  }
  return b.build();
}

/// Binds controller class T as dhosmc.<py_name>(**params), built by the factory as `kind`.
template <class T>
void bind_kind(py::module_& m, const char* py_name, const std::string& kind, const char* doc) {
  py::class_<T, Controller>(m, py_name, doc).def(py::init([kind, py_name](const py::kwargs& kw) {
    std::unique_ptr<Controller> c = build(kind, kw);
    if (dynamic_cast<T*>(c.get()) == nullptr)  // an observer wraps it
      throw InputError(std::string(py_name) + ": use make_controller(\"" + kind +
                       "\", observer=...) for output feedback");
    return std::unique_ptr<T>(static_cast<T*>(c.release()));
  }));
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
  py::class_<ControlSample>(m, "ControlSample", "u, and V = V_y(y), psi = Psi(y_t) where defined")
      .def_readonly("u", &ControlSample::u)
      .def_readonly("V", &ControlSample::V)
      .def_readonly("psi", &ControlSample::psi)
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
  bind_kind<Hosmc>(m, "Hosmc", "hosmc", "ILF HOSMC of Theorem 1: Hosmc(K=, P=, v_min=0, ...)");
  bind_kind<DelayedHosmc>(m, "DelayedHosmc", "delayed-hosmc",
                          "Delayed HOSMC of Theorem 2: DelayedHosmc(K=, P=, chi=, eta=, step=)");
  bind_kind<LinearFeedback>(m, "LinearFeedback", "linear", "u = K y: LinearFeedback(K=)");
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
  m.def("make_controller", &build, "kind"_a,
        "Any controller by its kind name (as in a scenario file) and keyword parameters: the keys "
        "of its [[controller]] table (controller_parameters(); observer={...} for "
        "[controller.observer]), step (the sampling step) and n (the plant order).");
}

}  // namespace dhosmc::python
