// dhosmc/control: every controller as an object with step(t, y) and reset(). A controller is
// built from keyword arguments that fill a ControllerSpec (the fields of a [[controller]] table of
// a scenario file) through make_controller, so the checks and messages are those of the CLI.
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "bindings.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc::python {
namespace {

using namespace pybind11::literals;

/// Sets one field of the spec (or the sampling step) from a keyword argument.
using Setter = std::function<void(ControllerSpec&, double& step, const py::handle&)>;

template <class T, class F>
Setter field(F member) {
  return [member](ControllerSpec& s, double&, const py::handle& v) { s.*member = v.cast<T>(); };
}

// Numbers are range-checked as the scenario reader checks them (finite, |x| <= 1e150), naming
// the keyword: k = inf is refused here, not found at t = 0 of a run.
Setter number(double ControllerSpec::*member, const char* key,
              NumberRange range = NumberRange::any()) {
  return [member, key, range](ControllerSpec& s, double&, const py::handle& v) {
    s.*member = checked_number(v.cast<double>(), key, range);
  };
}

template <class T>
T checked_entries(T m, const char* key) {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    checked_number(m.data()[i], std::string(key) + "[" + std::to_string(i) + "]");
  return m;
}

template <class T>
Setter array(T ControllerSpec::*member, const char* key) {
  return [member, key](ControllerSpec& s, double&, const py::handle& v) {
    s.*member = checked_entries(v.cast<T>(), key);
  };
}

// One line per keyword.
const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table{
      {"K", array(&ControllerSpec::K, "K")},
      {"P", array(&ControllerSpec::P, "P")},
      {"v_min", number(&ControllerSpec::v_min, "v_min")},
      {"v_max", number(&ControllerSpec::v_max, "v_max",
                       [] {
                         NumberRange r;
                         r.allow_inf = true;  // the default: no upper limit
                         return r;
                       }())},
      {"chi", number(&ControllerSpec::chi, "chi")},
      {"eta", number(&ControllerSpec::eta, "eta")},
      {"k", number(&ControllerSpec::k, "k")},
      {"c", array(&ControllerSpec::c, "c")},
      {"name", field<std::string>(&ControllerSpec::name)},
      {"norm",
       [](ControllerSpec& s, double&, const py::handle& v) {
         const auto m = v.cast<std::string>();
         if (m != "newton" && m != "bisection")
           throw InputError("norm must be \"newton\" or \"bisection\", got \"" + m + "\"");
         s.norm.method = m == "newton" ? NormMethod::kNewton : NormMethod::kBisection;
       }},
      {"bisection_tolerance",
       [](ControllerSpec& s, double&, const py::handle& v) {
         s.norm.bisection_tolerance =
             checked_number(v.cast<double>(), "bisection_tolerance", NumberRange::non_negative());
       }},
      {"bisection_max_steps",
       [](ControllerSpec& s, double&, const py::handle& v) {
         // As an int64 first: a cast to int must not wrap.
         s.norm.bisection_max_steps = static_cast<int>(
             checked_integer(v.cast<std::int64_t>(), "bisection_max_steps", 0, 10000));
       }},
      {"design",  // a design dict or file supplies K and P
       [](ControllerSpec& s, double&, const py::handle& v) {
         const Design d = design_from_object(v);
         s.K = d.K;
         s.P = d.P;
       }},
      {"step", [](ControllerSpec&, double& step,
                  const py::handle& v) { step = checked_number(v.cast<double>(), "step"); }},
  };
  return table;
}

std::unique_ptr<Controller> build(const std::string& kind, const py::kwargs& kwargs) {
  ControllerSpec spec;
  spec.kind = kind;
  spec.name = kind;
  double step = 0.0;
  std::vector<std::string> names;
  for (const auto& [key, setter] : setters()) names.push_back(key);
  for (const auto& [key, value] : kwargs) {
    const auto name = key.cast<std::string>();
    const auto it = setters().find(name);
    if (it == setters().end()) {
      const std::string near = nearest_name(name, names);
      throw InputError("unknown controller parameter \"" + name + "\"" +
                       (near.empty() ? "" : " (did you mean \"" + near + "\"?)"));
    }
    try {
      it->second(spec, step, value);
    } catch (const py::cast_error&) {
      throw InputError(name + " has the wrong type");
    }
  }
  try {
    return make_controller(spec, step);
  } catch (const InputError& e) {
    throw InputError(kind + ": " + e.what());
  }
}

/// Binds controller class T as dhosmc.<py_name>(**params), built by the factory as `kind`.
template <class T>
void bind_kind(py::module_& m, const char* py_name, const std::string& kind, const char* doc) {
  py::class_<T, Controller>(m, py_name, doc).def(py::init([kind](const py::kwargs& kw) {
    return std::unique_ptr<T>(static_cast<T*>(build(kind, kw).release()));
  }));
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

  m.def("controller_kinds", &controller_kinds, "The kind names of make_controller.");
  m.def("make_controller", &build, "kind"_a,
        "Any controller by its kind name (as in a scenario file) and keyword parameters.");
}

}  // namespace dhosmc::python
