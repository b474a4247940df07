// dhosmc/design: the homogeneous and the LMI designs, the Theorem 3 certificate, design files.
#include <cmath>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/io/certificate_file.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

namespace dhosmc::python {

using namespace pybind11::literals;

py::dict design_to_dict(const Design& d) {
  py::dict out = from_json(design_to_json_string(d));
  out["K"] = py::cast(d.K);
  out["P"] = py::cast(d.P);
  if (d.X) out["X"] = py::cast(*d.X);
  if (d.Y) out["Y"] = py::cast(*d.Y);
  if (d.T) out["T"] = py::cast(*d.T);
  return out;
}

Design design_from_object(const py::handle& obj, int expected_order) {
  if (py::isinstance<py::str>(obj))
    return read_design_file(obj.cast<std::string>(), expected_order);
  if (!py::isinstance<py::dict>(obj))
    throw InputError(
        "design must be a dict (as returned by design_homogeneous/design_lmi) or "
        "the path of a design file");
  // Through the design file format, so that a dict is validated exactly like a file. numpy
  // arrays and scalars become lists and numbers (tolist()).
  py::object tolist = py::module_::import("operator").attr("methodcaller")("tolist");
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(obj, "default"_a = tolist).cast<std::string>();
  } catch (const py::error_already_set& e) {
    throw InputError(std::string("design: cannot be converted to JSON: ") + e.what());
  }
  return design_from_json_string(text, "design", expected_order);
}

void bind_design(py::module_& m) {
  using namespace pybind11::literals;
  m.def(
      "design_homogeneous",
      [](int n, double rho) { return design_to_dict(to_design(design_homogeneous(n, rho))); },
      "n"_a, "rho"_a,
      "Closed-form homogeneous design (HCS toolbox, mu = -1): dV/dt = -rho. Returns a dict with "
      "kind, n, K, P, X, Y, rho.");

  m.def(
      "design_lmi",
      [](int n, double rho1, double rho2, double Delta, const std::string& objective, double margin,
         double upsilon_margin, std::optional<std::vector<double>> scalings, double schur_margin,
         double time_limit) {
        LmiOptions o;
        o.objective = parse_lmi_objective(objective);
        o.margin = checked_number(margin, "margin", NumberRange::non_negative());
        o.upsilon_margin =
            checked_number(upsilon_margin, "upsilon_margin", NumberRange::non_negative());
        o.schur_margin = checked_number(schur_margin, "schur_margin", NumberRange::non_negative());
        checked_number(time_limit, "time_limit", NumberRange::positive());
        if (scalings)
          for (std::size_t i = 0; i < scalings->size(); ++i)
            checked_number((*scalings)[i], "scalings[" + std::to_string(i) + "]",
                           NumberRange::positive());
        o.solve_time_limit_s *= time_limit / o.time_limit_s;
        o.time_limit_s = time_limit;
        if (scalings) o.scalings = *scalings;
        Design d;
        {
          py::gil_scoped_release release;
          d = to_design(design_lmi(n, rho1, rho2, Delta, o));
        }
        return design_to_dict(d);
      },
      "n"_a, "rho1"_a, "rho2"_a, "Delta"_a, py::kw_only(), "objective"_a = "balanced",
      "margin"_a = LmiOptions{}.margin, "upsilon_margin"_a = LmiOptions{}.upsilon_margin,
      "scalings"_a = py::none(), "schur_margin"_a = LmiOptions{}.schur_margin,
      "time_limit"_a = LmiOptions{}.time_limit_s,
      "LMI design of Theorem 1, (LMI_imp_Rn), solved with CSDP and certified. Returns a dict with "
      "kind, n, K, P, X, Y, T (the coordinates of the certified margins), rho1, rho2, Delta, "
      "objective, margins, solver.");

  m.def(
      "certify",
      [](const py::object& design, double chi, std::optional<double> Delta,
         std::optional<double> rho1, std::optional<double> rho2, std::optional<double> w_sup,
         std::optional<double> delta_sup) {
        for (auto [v, name] : {std::pair{w_sup, "w_sup"}, std::pair{delta_sup, "delta_sup"}})
          if (v) checked_number(*v, name, NumberRange::non_negative());
        const Design d = design_from_object(design);
        CertificateOptions o;
        o.chi = chi;
        o.Delta = Delta;
        o.rho1 = rho1;
        o.rho2 = rho2;
        std::string json;
        {
          py::gil_scoped_release release;
          const Certificate c = certify(d, o);
          json = w_sup || delta_sup
                     ? certificate_to_json_string(c, w_sup.value_or(0.0), delta_sup.value_or(0.0))
                     : certificate_to_json_string(c);
        }
        return from_json(json);
      },
      "design"_a, py::kw_only(), "chi"_a = CertificateOptions{}.chi, "Delta"_a = py::none(),
      "rho1"_a = py::none(), "rho2"_a = py::none(), "w_sup"_a = py::none(),
      "delta_sup"_a = py::none(),
      "Theorem 3 certificate of a design (dict or design file path); returns the certificate "
      "JSON of `dhosmc certify` as a dict. With w_sup and/or delta_sup (sup|w|, sup|delta|) it "
      "also holds the certified ultimate bound, as `dhosmc certify --w-sup --delta-sup`.");

  m.def(
      "read_design", [](const std::string& path) { return design_to_dict(read_design_file(path)); },
      "path"_a, "Reads and validates a design JSON file.");
  m.def(
      "design_to_json",
      [](const py::object& design) { return design_to_json_string(design_from_object(design)); },
      "design"_a, "The design (dict or path) as design-file JSON text.");
}

}  // namespace dhosmc::python
