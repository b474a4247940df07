// dhosmc design homogeneous|lmi …: gains K and the ILF matrix P.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc::cli {
namespace {

struct DesignArgs {
  std::string order;  // text, parsed by parse_integer: no octal "010", no wrapping
  double rho = 0, rho1 = 0, rho2 = 0, delta = 0;
  double time_limit = LmiOptions{}.time_limit_s;
  std::string x0, objective = "balanced", out, design_file;
  std::string A, b;  // a linear plant's A, b as TOML/JSON array literals
  double u_max = 0;
  bool have_delta = false, have_u_max = false;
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

// --order, or the order of --A; the plant options are checked here, before the design is
// computed (an uncontrollable pair is refused with its reason, exit 2).
int design_order(const DesignArgs& a) {
  if (a.have_u_max) checked_number(a.u_max, "--u-max", NumberRange::positive());
  if (a.A.empty() != a.b.empty()) throw InputError("--A and --b go together");
  if (a.A.empty()) {
    if (a.order.empty()) throw InputError("--order is required (or give the plant as --A and --b)");
    return order_arg(a.order);
  }
  const Matrix A = parse_matrix_literal(a.A, "--A");
  const Vector b = parse_vector_literal(a.b, "--b");
  chain_form(A, b);
  const int n = static_cast<int>(A.rows());
  if (!a.order.empty() && order_arg(a.order) != n)
    throw InputError("--order " + a.order + " does not match the order " + std::to_string(n) +
                     " of --A");
  return n;
}

void plant_options(CLI::App* c, DesignArgs& a) {
  c->add_option("--A", a.A,
                "a linear plant's A as an array literal, e.g. '[[0, 1], [0, -20]]': also write "
                "the design in its coordinates (\"plant\" in the JSON; needs --b)");
  c->add_option("--b", a.b, "the plant's b, e.g. '[0, 50]'");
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
  if (a.A.empty()) {
    if (a.have_u_max && v_bound > a.u_max)
      throw NumericalError(
          "the a-priori control bound sqrt(K P^-1 K^T) = " + shortest_number(v_bound) +
          " exceeds --u-max " + shortest_number(a.u_max) +
          ": the ILF law may saturate; nothing written");
    emit(design_to_json_string(d), a.out);
    std::fputs(summary.c_str(), stderr);
    return;
  }
  const Matrix A = parse_matrix_literal(a.A, "--A");
  const Vector b = parse_vector_literal(a.b, "--b");
  const PlantCoordinates p = plant_coordinates(d, A, b);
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
}

}  // namespace dhosmc::cli
