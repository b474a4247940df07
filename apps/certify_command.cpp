// dhosmc certify DESIGN …: Theorem 3's certificate of a design file (and its ultimate bound).
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dhosmc/analysis/adversarial_perturbation.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/design/plant_transform.hpp"  // ilf_control_bound
#include "dhosmc/design/sampled_certificate.hpp"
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
  // --numeric
  bool numeric = false;
  std::string controller;
  double eta = 0, v_min = 0, d_sup = 0, r_max = 1e6, q = 0;
  std::string box_budget;         // per branch and bound (parsed: no CLI11 wrapping)
  bool box_budget_given = false;  // else the library's default
  std::vector<double> w_box, delta_box;
  double step = 0;  // --numeric --step h: the sampled-data certificate
  std::string analysis = "design";
  // --numeric --adversary: a greedy worst-case run against r* (analysis/adversarial_perturbation)
  bool adversary = false;
  double adversary_step = 1e-4, adversary_duration = 10.0;
  std::vector<double> adversary_levels = {0.1, 0.3, 1.0};
};

// One value for every component or n values, each finite and >= 0.
Vector component_sups(const std::vector<double>& v, int n, const std::string& option) {
  if (v.size() != 1 && static_cast<int>(v.size()) != n)
    throw InputError(option + " takes 1 or " + std::to_string(n) + " values (per component), got " +
                     std::to_string(v.size()));
  Vector r(n);
  for (int i = 0; i < n; ++i)
    r[i] = checked_number(v.size() == 1 ? v[0] : v[i], option, NumberRange::non_negative());
  return r;
}

void write_output(const std::string& out, const std::string& json, const std::string& summary) {
  // The JSON alone on stdout (so that it can be piped), the summary beside it on stderr.
  if (out.empty()) {
    std::fputs(json.c_str(), stdout);
    std::fputs(summary.c_str(), stderr);
  } else {
    write_file_atomically(out, json);
    std::fputs(summary.c_str(), stdout);
  }
}

// dhosmc certify DESIGN --numeric …: numeric_certificate.hpp.
int run_numeric(const CertifyArgs& a, bool have_chi, bool have_eta, bool have_vmin, bool have_w,
                bool have_ds, bool have_d, bool have_step, bool have_adversary_option) {
  NumericCertificateOptions o;
  if (a.controller == "hosmc") {
    o.controller = NumericController::kHosmc;
    if (have_chi || have_eta)
      throw InputError("--chi/--eta are the delayed law's: not with --controller hosmc");
    o.v_min = checked_number(a.v_min, "--v-min", NumberRange::non_negative());
  } else if (a.controller == "delayed") {
    o.controller = NumericController::kDelayedHosmc;
    if (have_vmin) throw InputError("--v-min is the ILF law's: not with --controller delayed");
    if (!have_chi) throw InputError("--chi is required with --controller delayed");
    if (!have_eta) throw InputError("--eta is required with --controller delayed");
    o.chi = checked_number(a.chi, "--chi", NumberRange::above(1.0));
    o.eta = checked_number(a.eta, "--eta", NumberRange::positive());
    if (a.q != 0.0) o.q = checked_number(a.q, "--q", NumberRange{1.0, 1e150});
  } else {
    throw InputError("--controller must be hosmc or delayed with --numeric, got \"" + a.controller +
                     "\"");
  }
  if (!have_w) throw InputError("--w-sup is required with --numeric");
  if (!have_ds) throw InputError("--delta-sup is required with --numeric");
  if (!have_d) throw InputError("--d-sup is required with --numeric");
  o.d_sup = checked_number(a.d_sup, "--d-sup", NumberRange::non_negative());
  o.r_max = checked_number(a.r_max, "--r-max", NumberRange::positive());
  if (a.box_budget_given)
    o.box_budget = static_cast<long>(parse_integer(a.box_budget, "--box-budget", 1, 1000000000));
  if (a.analysis == "optimize")
    o.analysis = AnalysisNorm::kOptimized;
  else if (a.analysis != "design")
    throw InputError("--analysis must be design or optimize, got \"" + a.analysis + "\"");
  const Design d = read_design_file(a.design_file);
  const int n = d.n > 0 ? d.n : static_cast<int>(d.P.rows());
  o.w_sup = component_sups(a.w_box, n, "--w-sup");
  o.delta_sup = component_sups(a.delta_box, n, "--delta-sup");
  AdversaryOptions adv;
  if (have_adversary_option && !a.adversary)
    throw InputError("--adversary-step/--adversary-duration/--adversary-levels need --adversary");
  if (a.adversary) {
    if (have_step)
      throw InputError("--adversary: the adversary runs the continuous loop, not with --step");
    adv.step = checked_number(a.adversary_step, "--adversary-step", NumberRange::positive());
    adv.duration =
        checked_number(a.adversary_duration, "--adversary-duration", NumberRange::positive());
    if (adv.duration < 2.0 * adv.step)
      throw InputError("--adversary-duration must be at least two --adversary-step");
    if (adv.duration / adv.step > 1e9)
      throw InputError("--adversary-duration / --adversary-step exceeds 1e9 steps");
    if (a.adversary_levels.empty()) throw InputError("--adversary-levels needs a value");
    for (double r : a.adversary_levels)
      checked_number(r, "--adversary-levels", NumberRange::positive());
    if (o.controller == NumericController::kDelayedHosmc) {
      const double k = o.eta / adv.step;
      if (std::abs(k - std::round(k)) > 1e-9 * k)
        throw InputError("--adversary-step must divide --eta (" + shortest_number(o.eta) + ")");
    }
  }
  // --- --step h: the Euler loop's certificate (design/sampled_certificate.hpp) ---
  if (have_step) {
    const double h = checked_number(a.step, "--step", NumberRange::positive());
    const bool delayed = o.controller == NumericController::kDelayedHosmc;
    if (delayed) {  // the simulator's window rule: η/h + 1 samples, η a multiple of h
      const double k = o.eta / h;
      if (!(std::round(k) >= 1.0) || !(std::abs(k - std::round(k)) <= 1e-9 * k))
        throw InputError("--step must divide --eta (" + shortest_number(o.eta) +
                         "): the delayed law's window holds eta/h + 1 samples, got --step " +
                         shortest_number(h));
    }
    if (o.analysis != AnalysisNorm::kDesign)  // its deviation bound is on V_P's level sets
      throw InputError("--step: the sampled-data certificate needs --analysis design");
    const SampledCertificate s = sampled_certificate(d.K, d.P, o, h);
    if (!s.certified)
      throw NumericalError("--step " + shortest_number(h) + ": " + s.reason + "; nothing written");
    nlohmann::ordered_json j;
    j["kind"] = "sampled-data numeric ISS certificate";
    j["controller"] = a.controller;
    j["n"] = n;
    if (delayed) {
      j["chi"] = o.chi;
      j["eta"] = o.eta;
      j["q"] = s.q;
    } else {
      j["v_min"] = o.v_min;
    }
    j["step"] = h;
    j["w_sup"] = std::vector<double>(o.w_sup.data(), o.w_sup.data() + n);
    j["delta_sup"] = std::vector<double>(o.delta_sup.data(), o.delta_sup.data() + n);
    j["d_sup"] = o.d_sup;
    j["r_star"] = s.r_star;
    j["r_star_continuous"] = s.r_continuous;
    j["x_max"] = std::vector<double>(s.x_max.data(), s.x_max.data() + n);
    j["x_norm_max"] = s.x_norm_max;
    j["d_extra"] = s.deviation.d_extra;
    j["delta_extra"] =
        std::vector<double>(s.deviation.delta_extra.data(), s.deviation.delta_extra.data() + n);
    j["v_lo"] = s.deviation.v_lo;
    if (delayed) {
      j["window"] = s.window;
      j["floor_bound"] = s.floor_bound;
      j["u_bar"] = s.u_bar;
    }
    j["outer_runs"] = s.outer_runs;
    write_output(a.out, j.dump(2) + "\n", sampled_certificate_summary(s));
    return 0;
  }
  // --- end of --step ---
  const NumericCertificate c = numeric_certificate(d.K, d.P, o);
  if (!c.certified) throw NumericalError(c.reason + "; nothing written");
  nlohmann::ordered_json j;
  j["kind"] = "numeric ISS certificate";
  j["controller"] = a.controller;
  j["n"] = n;
  if (o.controller == NumericController::kHosmc) {
    j["v_min"] = o.v_min;
  } else {
    j["chi"] = o.chi;
    j["eta"] = o.eta;
    j["q"] = c.q;
  }
  j["w_sup"] = std::vector<double>(o.w_sup.data(), o.w_sup.data() + n);
  j["delta_sup"] = std::vector<double>(o.delta_sup.data(), o.delta_sup.data() + n);
  j["d_sup"] = o.d_sup;
  j["r_star"] = c.r_star;
  j["x_max"] = std::vector<double>(c.x_max.data(), c.x_max.data() + n);
  j["x_norm_max"] = c.x_norm_max;
  j["r_lower"] = c.r_lower;
  j["gap"] = std::isfinite(c.gap) ? nlohmann::ordered_json(c.gap) : nlohmann::ordered_json();
  j["N_upper"] = c.N_upper;
  j["N_sampled"] = c.N_sampled;
  j["floor_bound"] = c.floor_bound;
  if (o.controller == NumericController::kDelayedHosmc) j["u_bar"] = c.u_bar;
  j["boxes"] = c.boxes;
  j["boxes_total"] = c.boxes_total;
  j["bb_runs"] = c.bb_runs;
  j["analysis"] = c.analysis;
  std::vector<std::vector<double>> pa(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) pa[static_cast<std::size_t>(i)].push_back(c.P_a(i, k));
  j["P_a"] = pa;
  if (o.analysis == AnalysisNorm::kOptimized) {
    j["margin_sampled"] = c.margin_sampled;
    j["margin_design"] = c.margin_design;
    j["optimize_evaluations"] = c.optimize_evaluations;
  }
  std::string summary = numeric_certificate_summary(c);
  if (a.adversary) {
    // Started inside {W ≤ r*}, which the certificate makes invariant: a run above r* refutes it.
    adv.levels.clear();
    for (double r : a.adversary_levels) adv.levels.push_back(r < c.r_star ? r : c.r_star);
    adv.P_a = c.P_a;
    const AdversarialResult r = adversarial_perturbation(d.K, d.P, o, adv);
    // A constant-perturbation rest point is an exact solution; the greedy runs carry RK4's error.
    const bool exact = !(r.equilibrium_W <= c.r_star);
    if (!(r.max_W <= c.r_star))
      throw NumericalError(
          "--adversary: a realizable perturbation reaches V = " + shortest_number(r.max_W) +
          (exact ? " at a constant vertex perturbation's rest point"
                 : " after the transient of the greedy runs (RK4 at --adversary-step " +
                       shortest_number(adv.step) + ")") +
          ", above the certified r* = " + shortest_number(c.r_star) +
          (exact ? ": the certificate is wrong (a bug)"
                 : ": the step is too coarse for this loop (try a smaller --adversary-step) or "
                   "the certificate is wrong") +
          "; nothing written");
    j["adversarial_max_V"] = r.max_W;
    j["adversarial_greedy_max_V"] = r.greedy_max_W;
    j["adversarial_equilibrium_V"] = r.equilibrium_W;
    j["adversarial_max_x_norm"] = r.max_x_norm;
    j["certified_over_adversarial"] = c.r_star / r.max_W;
    j["adversary"] = {{"step", adv.step},
                      {"duration", adv.duration},
                      {"levels", adv.levels},
                      {"directions", adv.directions},
                      {"steps", r.steps}};
    summary += adversarial_summary(r);
    char line[200];
    std::snprintf(line, sizeof line, "  certified r* / adversarial max V = %.6g\n",
                  c.r_star / r.max_W);
    summary += line;
  }
  write_output(a.out, j.dump(2) + "\n", summary);
  return 0;
}

}  // namespace

void register_certify(CLI::App& app, Action& run) {
  auto args = std::make_shared<CertifyArgs>();
  CLI::App* cert = app.add_subcommand("certify", "Theorem 3 certificate of a design file");
  cert->add_option("design", args->design_file, "design JSON file")->required();
  CLI::Option* chi_opt = cert->add_option("--chi", args->chi, "chi > 1");
  CLI::Option* d_opt =
      cert->add_option("--delta", args->delta, "Delta > 0 (default: design's, or 1)");
  cert->add_option("--rho", args->rho12, "rho1,rho2 overriding the design's")
      ->delimiter(',')
      ->expected(2);
  cert->add_option("--out", args->out,
                   "write the certificate JSON here and the summary to stdout (default: the JSON "
                   "to stdout, the summary to stderr)");
  CLI::Option* w_opt = cert->add_option(
      "--w-sup", args->w_box,
      "sup |w|: also print the certified ultimate bound (with --delta-sup); with --numeric: "
      "per component, one value or n comma-separated");
  w_opt->delimiter(',');
  CLI::Option* ds_opt = cert->add_option(
      "--delta-sup", args->delta_box,
      "sup |delta| for the ultimate bound; with --numeric: per component, 1 or n values");
  ds_opt->delimiter(',');
  cert->add_flag("--numeric", args->numeric,
                 "the numeric certificate (branch and bound on the level sets of V)");
  cert->add_option("--controller", args->controller, "with --numeric: hosmc | delayed");
  CLI::Option* eta_opt = cert->add_option("--eta", args->eta, "with --numeric delayed: eta > 0");
  CLI::Option* vmin_opt =
      cert->add_option("--v-min", args->v_min, "with --numeric hosmc: V_min >= 0 (default 0)");
  CLI::Option* dsup_opt = cert->add_option("--d-sup", args->d_sup, "with --numeric: sup |d|");
  CLI::Option* an_opt =
      cert->add_option("--analysis", args->analysis,
                       "with --numeric: the analysis norm W = V_{P_a}: design (P_a = P, default) | "
                       "optimize (P_a chosen by a sampled proxy, P kept when it is as good)");
  cert->add_option("--r-max", args->r_max,
                   "with --numeric: the largest level searched (default 1e6)");
  CLI::Option* bb_opt =
      cert->add_option("--box-budget", args->box_budget,
                       "with --numeric: boxes per branch and bound before a level counts as not "
                       "certified (default 50000, or 300000 with --analysis optimize)");
  cert->add_option("--q", args->q,
                   "with --numeric delayed: Razumikhin factor q >= 1 (default e^((chi-1)/2))");
  CLI::Option* step_opt = cert->add_option(
      "--step", args->step,
      "with --numeric: the explicit-Euler loop sampled at step h > 0 (u held; delayed: h must "
      "divide --eta)");
  cert->add_flag("--adversary", args->adversary,
                 "with --numeric: also run a greedy worst-case perturbation (RK4) from inside "
                 "{V <= r*} and report its max V after the transient against r* (exit 3 if above)");
  CLI::Option* as_opt = cert->add_option("--adversary-step", args->adversary_step,
                                         "with --adversary: RK4 step (default 1e-4)");
  CLI::Option* ad_opt = cert->add_option("--adversary-duration", args->adversary_duration,
                                         "with --adversary: seconds per run (default 10)");
  CLI::Option* al_opt =
      cert->add_option("--adversary-levels", args->adversary_levels,
                       "with --adversary: initial levels V(x0), comma-separated (default "
                       "0.1,0.3,1; each capped at r*)");
  al_opt->delimiter(',');
  CLI::Option* cu_opt =
      cert->add_option("--u-max", args->u_max,
                       "fail (exit 3, nothing written) when the a-priori control bound exceeds U");
  cert->callback([args, d_opt, w_opt, ds_opt, cu_opt, chi_opt, eta_opt, vmin_opt, dsup_opt,
                  step_opt, an_opt, as_opt, ad_opt, al_opt, bb_opt, &run] {
    args->box_budget_given = bb_opt->count() > 0;
    const bool have_adv_option = as_opt->count() + ad_opt->count() + al_opt->count() > 0;
    if (args->numeric) {
      run = [args, have_chi = chi_opt->count() > 0, have_eta = eta_opt->count() > 0,
             have_vmin = vmin_opt->count() > 0, have_w = w_opt->count() > 0,
             have_ds = ds_opt->count() > 0, have_d = dsup_opt->count() > 0,
             have_step = step_opt->count() > 0, have_adv_option] {
        return run_numeric(*args, have_chi, have_eta, have_vmin, have_w, have_ds, have_d, have_step,
                           have_adv_option);
      };
      return;
    }
    if (args->adversary || have_adv_option)
      throw CLI::ValidationError("--adversary", "needs --numeric");
    if (chi_opt->count() == 0) throw CLI::RequiredError("--chi");
    if (!args->controller.empty() || eta_opt->count() || vmin_opt->count() || dsup_opt->count() ||
        step_opt->count())
      throw CLI::ValidationError("--controller/--eta/--v-min/--d-sup/--step", "need --numeric");
    if (an_opt->count()) throw CLI::ValidationError("--analysis", "needs --numeric");
    if (args->w_box.size() > 1 || args->delta_box.size() > 1)
      throw CLI::ValidationError("--w-sup/--delta-sup",
                                 "take one number (Euclidean) without --numeric");
    if (!args->w_box.empty()) args->w_sup = args->w_box[0];
    if (!args->delta_box.empty()) args->delta_sup = args->delta_box[0];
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
      write_output(args->out, json, summary);
      return 0;
    };
  });
}

}  // namespace dhosmc::cli
