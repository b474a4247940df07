// dhosmc certify DESIGN …: Theorem 3's certificate of a design file (and its ultimate bound).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/plant_transform.hpp"  // ilf_control_bound
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/certificate_file.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"

namespace dhosmc::cli {
namespace {

struct CertifyArgs {
  std::string design_file, out;
  double chi = 0, delta = 0, w_sup = 0, delta_sup = 0, u_max = 0;
  std::vector<double> rho12;
};

}  // namespace

void register_certify(CLI::App& app, Action& run) {
  auto args = std::make_shared<CertifyArgs>();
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
  CLI::Option* cu_opt =
      cert->add_option("--u-max", args->u_max,
                       "fail (exit 3, nothing written) when the a-priori control bound exceeds U");
  cert->callback([args, d_opt, w_opt, ds_opt, cu_opt, &run] {
    run = [args, have_delta = d_opt->count() > 0,
           have_bound = w_opt->count() > 0 || ds_opt->count() > 0, have_u = cu_opt->count() > 0] {
      if (have_u) checked_number(args->u_max, "--u-max", NumberRange::positive());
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
      // A file's P need not be ≻ 0 (the certificate then says so): no bound, NaN.
      double u_bound = NAN;
      try {
        u_bound = ilf_control_bound(d.P, d.K);
      } catch (const InputError&) {
        if (have_u) throw;
      }
      if (have_u && u_bound > args->u_max)
        throw NumericalError(
            "the a-priori control bound sqrt(K P^-1 K^T) = " + shortest_number(u_bound) +
            " exceeds --u-max " + shortest_number(args->u_max) +
            ": the ILF law may saturate; nothing written");
      std::string json = certificate_to_json_string(c, u_bound), summary = certificate_summary(c);
      if (std::isfinite(u_bound)) {
        char line[160];
        std::snprintf(line, sizeof line,
                      "  a-priori control bound of the ILF law: |u| <= sqrt(K P^-1 K^T) = %.6g\n",
                      u_bound);
        summary += line;
      }
      if (have_bound) {
        const UltimateBound b = certified_ultimate_bound(c, args->w_sup, args->delta_sup);
        json = certificate_to_json_string(c, args->w_sup, args->delta_sup, u_bound);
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
