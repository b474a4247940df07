// dhosmc/design: the homogeneous and the LMI designs, the Theorem 3 certificate, design files.
#include <cmath>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/spec_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/certificate_file.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/spec_file.hpp"

namespace dhosmc::python {

using namespace pybind11::literals;

namespace {
// The design's arrays as numpy arrays in a dict made from its JSON.
py::dict with_arrays(py::dict out, const Design& d) {
  out["K"] = py::cast(d.K);
  out["P"] = py::cast(d.P);
  if (d.X) out["X"] = py::cast(*d.X);
  if (d.Y) out["Y"] = py::cast(*d.Y);
  if (d.T) out["T"] = py::cast(*d.T);
  return out;
}
}  // namespace

py::dict design_to_dict(const Design& d) {
  return with_arrays(from_json(design_to_json_string(d)), d);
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
      "design_spec",
      [](double u_max, double settle, const py::object& x0_box, std::optional<int> n,
         std::optional<Matrix> A, std::optional<Vector> b, std::optional<std::string> plant,
         const std::string& method, const std::string& prefer, std::optional<double> delta,
         std::optional<double> w_sup, std::optional<double> chi, std::optional<double> ultimate) {
        // Marshalling only: the checks and messages are design_spec's (and the CLI's names).
        Specification s;
        if (plant) {
          if (A || b) throw InputError("plant excludes A and b");
          const ScenarioPlant p = read_scenario_plant(*plant);
          s.n = p.order;
          if (p.plant.kind == PlantKind::kLinear) {
            s.A = p.plant.A;
            s.b = p.plant.b;
          }
        } else if (A || b) {
          if (!(A && b)) throw InputError("A and b go together");
          s.A = *A;
          s.b = *b;
          s.n = static_cast<int>(A->rows());
        }
        if (n) {
          if (s.n != 0 && *n != s.n)
            throw InputError("n = " + std::to_string(*n) + " does not match the plant's order " +
                             std::to_string(s.n));
          s.n = *n;
        }
        if (s.n == 0) throw InputError("n is required (or give the plant as A, b or plant)");
        s.u_max = u_max;
        s.settle = settle;
        // x0_box: {"x1": (lo, hi), …} or a sequence of n (lo, hi) pairs.
        std::vector<std::pair<double, double>> box;
        if (py::isinstance<py::dict>(x0_box)) {
          const py::dict d = x0_box.cast<py::dict>();
          if (static_cast<int>(d.size()) != s.n)
            throw InputError("--x0-box must give all " + std::to_string(s.n) + " states x1..x" +
                             std::to_string(s.n) + ", got " + std::to_string(d.size()));
          for (int k = 0; k < s.n; ++k) {
            const std::string key = "x" + std::to_string(k + 1);
            if (!d.contains(key)) throw InputError("--x0-box: " + key + " is missing");
            box.push_back(d[key.c_str()].cast<std::pair<double, double>>());
          }
        } else {
          box = x0_box.cast<std::vector<std::pair<double, double>>>();
        }
        s.lo.resize(static_cast<Eigen::Index>(box.size()));
        s.hi.resize(s.lo.size());
        for (std::size_t k = 0; k < box.size(); ++k) {
          s.lo(static_cast<Eigen::Index>(k)) = box[k].first;
          s.hi(static_cast<Eigen::Index>(k)) = box[k].second;
        }
        SpecOptions o;
        if (method != "homogeneous" && method != "lmi")
          throw InputError("--method must be homogeneous or lmi, got \"" + method + "\"");
        if (prefer != "effort" && prefer != "speed")
          throw InputError("--prefer must be effort or speed, got \"" + prefer + "\"");
        o.method = method == "lmi" ? SpecMethod::kLmi : SpecMethod::kHomogeneous;
        o.prefer = prefer == "speed" ? SpecPreference::kSpeed : SpecPreference::kEffort;
        if (delta) s.Delta = checked_number(*delta, "--delta", NumberRange::positive());
        if (chi && !w_sup) throw InputError("--chi needs --w-sup (the noise to certify)");
        s.w_sup = w_sup;
        if (chi) s.chi = *chi;
        s.ultimate = ultimate;
        std::string json;
        Design d;
        {
          py::gil_scoped_release release;
          const SpecDesign r = design_spec(s, o);
          json = spec_to_json_string(s, o, r);
          d = r.design;
        }
        return with_arrays(from_json(json), d);
      },
      "u_max"_a, "settle"_a, "x0_box"_a, py::kw_only(), "n"_a = py::none(), "A"_a = py::none(),
      "b"_a = py::none(), "plant"_a = py::none(), "method"_a = "homogeneous", "prefer"_a = "effort",
      "delta"_a = py::none(), "w_sup"_a = py::none(), "chi"_a = py::none(),
      "ultimate"_a = py::none(),
      "A design from a specification, as `dhosmc design spec`: x0_box a dict {'x1': (lo, hi), "
      "...} or n (lo, hi) pairs; the plant as n (the chain), A and b, or plant (a scenario "
      "file's [plant]); w_sup (with chi, default 1.1) adds Theorem 3's certified ultimate bound, "
      "ultimate requires it. Returns the JSON of `dhosmc design spec` as a dict (K, P, X, Y, T "
      "as numpy arrays).");

  m.def(
      "read_design", [](const std::string& path) { return design_to_dict(read_design_file(path)); },
      "path"_a, "Reads and validates a design JSON file.");
  m.def(
      "design_to_json",
      [](const py::object& design) { return design_to_json_string(design_from_object(design)); },
      "design"_a, "The design (dict or path) as design-file JSON text.");
}

}  // namespace dhosmc::python
