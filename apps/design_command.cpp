// dhosmc design homogeneous|lmi …: gains K and the ILF matrix P.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

#include <cmath>
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/design/spec_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/spec_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc::cli {
namespace {

struct DesignArgs {
  std::string order;  // text, parsed by parse_integer: no octal "010", no wrapping
  double rho = 0, rho1 = 0, rho2 = 0, delta = 0;
  double time_limit = LmiOptions{}.time_limit_s;
  std::string x0, objective = "balanced", out, design_file;
  std::string A, b;   // a linear plant's A, b as TOML/JSON array literals
  std::string plant;  // --plant SCENARIO.toml: its [plant] table
  double u_max = 0;
  bool have_delta = false, have_u_max = false;
  // The plant resolved by design_order (from --A/--b or a linear --plant): empty for the chain.
  Matrix plant_A;
  Vector plant_b;
  // design spec
  double settle = 0, w_sup = 0, chi = 1.1, ultimate = 0;
  std::string box, method = "homogeneous", prefer = "effort";
};

int order_arg(const std::string& text) {
  return static_cast<int>(parse_integer(text, "--order", 1, kMaxOrder));
}

void emit(const std::string& text, const std::string& out) {
  if (out.empty())
    std::fputs(text.c_str(), stdout);
  else
    write_file_atomically(out, text);
}

Vector parse_x0(const std::string& s, int n) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))  // each entry finite and bounded: no NaN bound printed
    v.push_back(parse_number(item, "--x0[" + std::to_string(v.size()) + "]"));
  if (static_cast<int>(v.size()) != n)
    throw InputError("--x0 must have " + std::to_string(n) + " comma-separated numbers, got " +
                     std::to_string(v.size()));
  return Eigen::Map<Vector>(v.data(), n);
}

// --order, or the order of --A or --plant; the plant options are checked here, before the
// design is computed (an uncontrollable pair is refused with its reason, exit 2).
int design_order(DesignArgs& a) {
  if (a.have_u_max) checked_number(a.u_max, "--u-max", NumberRange::positive());
  if (a.A.empty() != a.b.empty()) throw InputError("--A and --b go together");
  if (!a.plant.empty() && !a.A.empty()) throw InputError("--plant excludes --A and --b");
  int n = 0;
  std::string from;
  if (!a.plant.empty()) {
    ScenarioPlant p;
    try {
      p = read_scenario_plant(a.plant);
    } catch (const InputError& e) {
      throw InputError("--plant " + a.plant + ": " + e.what());
    }
    n = p.order;
    from = "--plant " + a.plant + " (plant.order)";
    // A normal-form plant's nominal cancellation leaves the chain: designed as the chain.
    if (p.plant.kind == PlantKind::kLinear) {
      a.plant_A = p.plant.A;
      a.plant_b = p.plant.b;
    }
  } else if (!a.A.empty()) {
    a.plant_A = parse_matrix_literal(a.A, "--A");
    a.plant_b = parse_vector_literal(a.b, "--b");
    chain_form(a.plant_A, a.plant_b);
    n = static_cast<int>(a.plant_A.rows());
    from = "--A";
  } else {
    if (a.order.empty())
      throw InputError("--order is required (or give the plant as --A and --b, or --plant)");
    return order_arg(a.order);
  }
  if (!a.order.empty() && order_arg(a.order) != n)
    throw InputError("--order " + a.order + " does not match the order " + std::to_string(n) +
                     " of " + from);
  return n;
}

void plant_options(CLI::App* c, DesignArgs& a) {
  c->add_option("--A", a.A,
                "a linear plant's A as an array literal, e.g. '[[0, 1], [0, -20]]': also write "
                "the design in its coordinates (\"plant\" in the JSON; needs --b)");
  c->add_option("--b", a.b, "the plant's b, e.g. '[0, 50]'");
  c->add_option("--plant", a.plant,
                "design for the [plant] of this scenario file (kind chain, normal-form: the "
                "chain; linear: its A, b as --A, --b); only that table is read");
  c->add_option("--u-max", a.u_max,
                "fail (exit 3, nothing written) when the a-priori control bound exceeds U");
}

// The a-priori bound of the ILF law (and with a plant, its part of u), checked against --u-max
// before anything is written, then the JSON written and the bound printed on stderr.
void design_output(const DesignArgs& a, const Design& d) {
  const double v_bound = ilf_control_bound(d.P, d.K);
  char line[320];
  std::snprintf(line, sizeof line, "a-priori control bound |v| <= sqrt(K P^-1 K^T) = %.12g\n",
                v_bound);
  std::string summary = line;
  if (a.plant_A.size() == 0) {
    if (a.have_u_max && v_bound > a.u_max)
      throw NumericalError(
          "the a-priori control bound sqrt(K P^-1 K^T) = " + shortest_number(v_bound) +
          " exceeds --u-max " + shortest_number(a.u_max) +
          ": the ILF law may saturate; nothing written");
    emit(design_to_json_string(d), a.out);
    std::fputs(summary.c_str(), stderr);
    return;
  }
  const PlantCoordinates p = plant_coordinates(d, a.plant_A, a.plant_b);
  std::snprintf(line, sizeof line,
                "plant: z = T x with cond(T) = %.6g (residual %.3g), beta = %.12g; |u| <= %.12g + "
                "|a^T T x|/|beta|\n",
                p.form.cond_T, p.residual, p.form.beta, p.u_bound_ilf);
  summary += line;
  if (a.have_u_max && p.u_bound_ilf > a.u_max)
    throw NumericalError("the a-priori bound of the ILF part of u, sqrt(K P^-1 K^T)/|beta| = " +
                         shortest_number(p.u_bound_ilf) + ", exceeds --u-max " +
                         shortest_number(a.u_max) +
                         " (before the plant's own |a^T T x|/|beta|); "
                         "nothing written");
  emit(design_to_json_string(d, p), a.out);
  std::fputs(summary.c_str(), stderr);
}

// --x0-box x1=lo:hi,x2=lo:hi,…: every state x1..xn exactly once, lo < hi.
void parse_box(const std::string& text, int n, Vector& lo, Vector& hi) {
  lo = Vector::Constant(n, std::nan(""));
  hi = lo;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::size_t eq = item.find('='), colon = item.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw InputError("--x0-box: each entry is xK=lo:hi, got \"" + item + "\"");
    const std::string name = item.substr(0, eq);
    int k = 0;
    if (name.size() < 2 || name[0] != 'x' ||
        name.find_first_not_of("0123456789", 1) != std::string::npos ||
        (k = static_cast<int>(parse_integer(name.substr(1), "--x0-box " + name, 1, kMaxOrder))) > n)
      throw InputError("--x0-box: \"" + name + "\" is not a state of order " + std::to_string(n) +
                       " (x1..x" + std::to_string(n) + ")");
    if (!std::isnan(lo(k - 1))) throw InputError("--x0-box: " + name + " is given twice");
    const std::string key = "--x0-box " + name;
    lo(k - 1) = parse_number(item.substr(eq + 1, colon - eq - 1), key + " lo");
    hi(k - 1) = parse_number(item.substr(colon + 1), key + " hi");
    if (!(lo(k - 1) < hi(k - 1)))
      throw InputError(key + ": lo < hi required, got " + shortest_number(lo(k - 1)) + ":" +
                       shortest_number(hi(k - 1)));
  }
  for (int k = 0; k < n; ++k)
    if (std::isnan(lo(k)))
      throw InputError("--x0-box: x" + std::to_string(k + 1) + " is missing (give x1..x" +
                       std::to_string(n) + ")");
}

// The summary on stderr: one row per specification, the binding ones marked.
std::string spec_summary(const Specification& s, const SpecDesign& r) {
  auto binds = [&](const char* name) {
    return r.binding.find(name) != std::string::npos ? "  binding" : "";
  };
  std::string out;
  char line[400];
  std::snprintf(line, sizeof line, "spec: rho = %.12g; binding: %s (%d designs tried)\n", r.rho,
                r.binding.c_str(), r.designs);
  out += line;
  std::snprintf(line, sizeof line, "  settling time  max V/rho = %-12.6g <= --settle %.6g%s\n",
                r.settle_bound, s.settle, binds("settle"));
  out += line;
  std::snprintf(line, sizeof line, "  control bound  %-21s = %-12.6g <= --u-max %.6g%s\n",
                r.plant ? "|u|" : "sqrt(K P^-1 K^T)", r.control_bound, s.u_max, binds("control"));
  out += line;
  if (r.plant) {
    std::snprintf(line, sizeof line,
                  "  plant: z = T x with cond(T) = %.6g (residual %.3g), beta = %.12g; |u| <= "
                  "%.6g/|beta| + %.6g\n",
                  r.plant->cond_T, r.plant_residual, r.plant->beta, r.v_bound, r.u_plant);
    out += line;
  }
  if (r.noise) {
    const SpecNoise& z = *r.noise;
    if (z.certified && s.ultimate)
      std::snprintf(line, sizeof line,
                    "  ultimate bound limsup |x| = %-12.6g <= --ultimate %.6g%s (Theorem 3, "
                    "|w| <= %.6g, chi = %.6g; limsup V <= %.6g)\n",
                    z.ultimate_x, *s.ultimate, binds("ultimate"), z.w_sup, s.chi, z.bound.V);
    else if (z.certified)
      std::snprintf(line, sizeof line,
                    "  ultimate bound limsup |x| = %.6g (Theorem 3, |w| <= %.6g, chi = %.6g; "
                    "limsup V <= %.6g)\n",
                    z.ultimate_x, z.w_sup, s.chi, z.bound.V);
    else
      std::snprintf(line, sizeof line, "  ultimate bound: not certified (%s)\n", z.why.c_str());
    out += line;
  }
  return out;
}

}  // namespace

void register_design(CLI::App& app, Action& run) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* design =
      app.add_subcommand("design", "compute controller gains K and the ILF matrix P");
  design->require_subcommand(1);

  CLI::App* hom = design->add_subcommand(
      "homogeneous", "closed-form homogeneous design (HCS toolbox, mu = -1): dV/dt = -rho");
  hom->add_option("--order", args->order, "order n of the chain of integrators (default: of --A)")
      ->type_name("INT");
  hom->add_option("--rho", args->rho, "time-tuning parameter rho > 0")->required();
  hom->add_option("--x0", args->x0, "initial state a,b,c,...: prints the settling time V(x0)/rho");
  hom->add_option("--out", args->out, "write the design JSON here (default: stdout)");
  plant_options(hom, *args);
  CLI::Option* hom_u = hom->get_option("--u-max");
  hom->callback([args, hom_u, &run] {
    args->have_u_max = hom_u->count() > 0;
    run = [args] {
      const int order = design_order(*args);
      checked_number(args->rho, "--rho", NumberRange::positive());
      const HomogeneousDesign h = design_homogeneous(order, args->rho);
      if (!args->x0.empty()) {
        const Vector x0 = parse_x0(args->x0, order);
        const HomogeneousNorm V(h.P);
        std::fprintf(stderr, "settling time bound V(x0)/rho = %.12g (V(x0) = %.12g)\n",
                     V(x0) / h.rho, V(x0));
      }
      design_output(*args, to_design(h));
      return 0;
    };
  });

  CLI::App* lmi = design->add_subcommand("lmi", "solve (LMI_imp_Rn) of Theorem 1 with CSDP");
  lmi->add_option("--order", args->order, "order n (default: of --A)")->type_name("INT");
  lmi->add_option("--rho1", args->rho1, "rho1 > rho2*Delta^2")->required();
  lmi->add_option("--rho2", args->rho2, "rho2 > 0")->required();
  lmi->add_option("--delta", args->delta, "Delta > 0, the bound on |d|")->required();
  lmi->add_option("--objective", args->objective,
                  "balanced (default: min tr(W)+t, W >= X~^-1, t >= |Y~|^2), trace, gain, "
                  "feasibility");
  lmi->add_option("--time-limit", args->time_limit,
                  "CPU-time limit in seconds (default 0.95); exceeding it is a numerical failure");
  lmi->add_option("--out", args->out, "write the design JSON here (default: stdout)");
  plant_options(lmi, *args);
  CLI::Option* lmi_u = lmi->get_option("--u-max");
  lmi->callback([args, lmi_u, &run] {
    args->have_u_max = lmi_u->count() > 0;
    run = [args] {
      const int order = design_order(*args);
      checked_number(args->rho1, "--rho1", NumberRange::positive());
      checked_number(args->rho2, "--rho2", NumberRange::positive());
      checked_number(args->delta, "--delta", NumberRange::positive());
      checked_number(args->time_limit, "--time-limit", NumberRange::positive());
      LmiOptions o;
      o.objective = parse_lmi_objective(args->objective);
      // Each CSDP run gets part of the budget, so that one that hangs leaves time for the next
      // scaling.
      const LmiOptions defaults;
      o.time_limit_s = args->time_limit;
      o.solve_time_limit_s = defaults.solve_time_limit_s / defaults.time_limit_s * args->time_limit;
      const LmiDesign d = design_lmi(order, args->rho1, args->rho2, args->delta, o);
      design_output(*args, to_design(d));
      return 0;
    };
  });
  CLI::App* spec = design->add_subcommand(
      "spec",
      "choose rho (and the gains) so that every x0 of a box settles within --settle with "
      "|u| <= --u-max (and, under --w-sup noise, a certified ultimate bound <= --ultimate)");
  spec->add_option("--order", args->order,
                   "order n of the chain of integrators (default: of --plant)")
      ->type_name("INT");
  spec->add_option("--plant", args->plant,
                   "design for the [plant] of this scenario file (chain, normal-form: the chain; "
                   "linear: its Brunovsky form z = T x, the box in x); only that table is read");
  spec->add_option("--u-max", args->u_max,
                   "U > 0: the a-priori bound on |u| to meet (a linear plant's u)")
      ->required();
  spec->add_option("--settle", args->settle, "T > 0: the settling time to meet over the box")
      ->required();
  spec->add_option("--x0-box", args->box, "the initial states, x1=lo:hi,x2=lo:hi,... (all n)")
      ->required();
  spec->add_option("--delta", args->delta, "Delta > 0, the bound on |d| (--method lmi)");
  spec->add_option("--w-sup,--noise", args->w_sup,
                   "sup |w| >= 0 of the measurement noise (Euclidean, in x): the design carries "
                   "Theorem 3's certified ultimate bound for the delayed HOSMC with --chi");
  spec->add_option("--chi", args->chi, "chi > 1 of that certificate (default 1.1, the paper's)");
  spec->add_option("--ultimate", args->ultimate,
                   "X > 0: require the certified limsup |x| <= X under --w-sup");
  spec->add_option("--method", args->method,
                   "homogeneous (default: the closed form, dV/dt = -rho) or lmi (Theorem 1's "
                   "LMIs with rho1 = 2 rho, rho2 = rho/Delta^2 and [U^2 Y; Y' X] >= 0)");
  spec->add_option("--prefer", args->prefer,
                   "effort (default: the smallest rho meeting every specification) or speed "
                   "(the largest)");
  spec->add_option("--out", args->out, "write the design JSON here (default: stdout)");
  CLI::Option* spec_delta = spec->get_option("--delta");
  CLI::Option* spec_w = spec->get_option("--w-sup");
  CLI::Option* spec_chi = spec->get_option("--chi");
  CLI::Option* spec_ult = spec->get_option("--ultimate");
  spec->callback([args, spec_delta, spec_w, spec_chi, spec_ult, &run] {
    args->have_delta = spec_delta->count() > 0;
    run = [args, have_w = spec_w->count() > 0, have_chi = spec_chi->count() > 0,
           have_ult = spec_ult->count() > 0] {
      Specification s;
      if (args->plant.empty() && args->order.empty())
        throw InputError("--order is required (or give the plant as --plant)");
      s.n = design_order(*args);
      if (s.n > kMaxSpecOrder)
        throw InputError("--order must be in 1.." + std::to_string(kMaxSpecOrder) +
                         " for design spec, got " + std::to_string(s.n));
      s.A = args->plant_A;
      s.b = args->plant_b;
      s.u_max = checked_number(args->u_max, "--u-max", NumberRange::positive());
      s.settle = checked_number(args->settle, "--settle", NumberRange::positive());
      parse_box(args->box, s.n, s.lo, s.hi);
      SpecOptions o;
      if (args->method != "homogeneous" && args->method != "lmi")
        throw InputError("--method must be homogeneous or lmi, got \"" + args->method + "\"");
      if (args->prefer != "effort" && args->prefer != "speed")
        throw InputError("--prefer must be effort or speed, got \"" + args->prefer + "\"");
      o.method = args->method == "lmi" ? SpecMethod::kLmi : SpecMethod::kHomogeneous;
      o.prefer = args->prefer == "speed" ? SpecPreference::kSpeed : SpecPreference::kEffort;
      if (args->have_delta) {
        s.Delta = checked_number(args->delta, "--delta", NumberRange::positive());
      }
      if (have_chi && !have_w) throw InputError("--chi needs --w-sup (the noise to certify)");
      if (have_w) {
        s.w_sup = checked_number(args->w_sup, "--w-sup", NumberRange::non_negative());
        s.chi = checked_number(args->chi, "--chi", NumberRange::above(1.0));
      }
      if (have_ult) {
        if (!have_w) throw InputError("--ultimate needs --w-sup (the noise it is certified for)");
        s.ultimate = checked_number(args->ultimate, "--ultimate", NumberRange::positive());
      }
      const SpecDesign r = design_spec(s, o);
      emit(spec_to_json_string(s, o, r), args->out);
      std::fputs(spec_summary(s, r).c_str(), stderr);
      return 0;
    };
  });
}

}  // namespace dhosmc::cli
