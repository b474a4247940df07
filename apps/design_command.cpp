// dhosmc design homogeneous|lmi … and dhosmc certify …: the design side of the library.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/io/certificate_file.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc::cli {
namespace {

struct DesignArgs {
  std::string order;  // text, parsed by parse_integer: no octal "010", no wrapping
  double rho = 0, rho1 = 0, rho2 = 0, delta = 0, chi = 0, w_sup = 0, delta_sup = 0;
  double time_limit = LmiOptions{}.time_limit_s;
  std::string x0, objective = "balanced", out, design_file;
  bool have_delta = false;
  std::vector<double> rho12;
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

}  // namespace

void register_design(CLI::App& app, Action& run) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* design =
      app.add_subcommand("design", "compute controller gains K and the ILF matrix P");
  design->require_subcommand(1);

  CLI::App* hom = design->add_subcommand(
      "homogeneous", "closed-form homogeneous design (HCS toolbox, mu = -1): dV/dt = -rho");
  hom->add_option("--order", args->order, "order n of the chain of integrators")
      ->type_name("INT")
      ->required();
  hom->add_option("--rho", args->rho, "time-tuning parameter rho > 0")->required();
  hom->add_option("--x0", args->x0, "initial state a,b,c,...: prints the settling time V(x0)/rho");
  hom->add_option("--out", args->out, "write the design JSON here (default: stdout)");
  hom->callback([args, &run] {
    run = [args] {
      const int order = order_arg(args->order);
      checked_number(args->rho, "--rho", NumberRange::positive());
      const HomogeneousDesign h = design_homogeneous(order, args->rho);
      if (!args->x0.empty()) {
        const Vector x0 = parse_x0(args->x0, order);
        const HomogeneousNorm V(h.P);
        std::fprintf(stderr, "settling time bound V(x0)/rho = %.12g (V(x0) = %.12g)\n",
                     V(x0) / h.rho, V(x0));
      }
      emit(design_to_json_string(to_design(h)), args->out);
      return 0;
    };
  });

  CLI::App* lmi = design->add_subcommand("lmi", "solve (LMI_imp_Rn) of Theorem 1 with CSDP");
  lmi->add_option("--order", args->order, "order n")->type_name("INT")->required();
  lmi->add_option("--rho1", args->rho1, "rho1 > rho2*Delta^2")->required();
  lmi->add_option("--rho2", args->rho2, "rho2 > 0")->required();
  lmi->add_option("--delta", args->delta, "Delta > 0, the bound on |d|")->required();
  lmi->add_option("--objective", args->objective,
                  "balanced (default: min tr(W)+t, W >= X~^-1, t >= |Y~|^2), trace, gain, "
                  "feasibility");
  lmi->add_option("--time-limit", args->time_limit,
                  "CPU-time limit in seconds (default 0.95); exceeding it is a numerical failure");
  lmi->add_option("--out", args->out, "write the design JSON here (default: stdout)");
  lmi->callback([args, &run] {
    run = [args] {
      const int order = order_arg(args->order);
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
      emit(design_to_json_string(to_design(d)), args->out);
      return 0;
    };
  });

  CLI::App* cert = app.add_subcommand("certify", "Theorem 3 certificate of a design file");
  cert->add_option("design", args->design_file, "design JSON file")->required();
  cert->add_option("--chi", args->chi, "chi > 1")->required();
  CLI::Option* d_opt =
      cert->add_option("--delta", args->delta, "Delta > 0 (default: design's, or 1)");
  cert->add_option("--rho", args->rho12, "rho1,rho2 overriding the design's")
      ->delimiter(',')
      ->expected(2);
  cert->add_option("--out", args->out,
                   "write the certificate JSON here and the summary to stdout (default: the JSON "
                   "to stdout, the summary to stderr)");
  CLI::Option* w_opt =
      cert->add_option("--w-sup", args->w_sup,
                       "sup |w|: also print the certified ultimate bound (with --delta-sup)");
  CLI::Option* ds_opt =
      cert->add_option("--delta-sup", args->delta_sup, "sup |delta| for the ultimate bound");
  cert->callback([args, d_opt, w_opt, ds_opt, &run] {
    run = [args, have_delta = d_opt->count() > 0,
           have_bound = w_opt->count() > 0 || ds_opt->count() > 0] {
      checked_number(args->w_sup, "--w-sup", NumberRange::non_negative());
      checked_number(args->delta_sup, "--delta-sup", NumberRange::non_negative());
      // certify() bounds chi, Delta, rho1, rho2 too (the Python module's path); here the
      // messages name the options.
      checked_number(args->chi, "--chi", NumberRange::above(1.0));
      if (have_delta) checked_number(args->delta, "--delta", NumberRange::positive());
      for (double v : args->rho12) checked_number(v, "--rho", NumberRange::positive());
      const Design d = read_design_file(args->design_file);
      CertificateOptions o;
      o.chi = args->chi;
      if (have_delta) o.Delta = args->delta;
      if (!args->rho12.empty()) {
        o.rho1 = args->rho12[0];
        o.rho2 = args->rho12[1];
      }
      const Certificate c = certify(d, o);
      std::string json = certificate_to_json_string(c), summary = certificate_summary(c);
      if (have_bound) {
        const UltimateBound b = certified_ultimate_bound(c, args->w_sup, args->delta_sup);
        json = certificate_to_json_string(c, args->w_sup, args->delta_sup);
        char line[256];
        std::snprintf(line, sizeof line,
                      "  certified ultimate bound for sup|w| = %g, sup|delta| = %g: limsup V <= "
                      "%.6g, limsup |x| <= %.6g\n",
                      args->w_sup, args->delta_sup, b.V, b.x);
        summary += line;
      }
      // The JSON alone on stdout (so that it can be piped), the summary beside it on stderr.
      if (args->out.empty()) {
        std::fputs(json.c_str(), stdout);
        std::fputs(summary.c_str(), stderr);
      } else {
        write_file_atomically(args->out, json);
        std::fputs(summary.c_str(), stdout);
      }
      return 0;
    };
  });
}

}  // namespace dhosmc::cli
