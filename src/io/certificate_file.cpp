#include "dhosmc/io/certificate_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace dhosmc {

std::string certificate_to_json_string(const Certificate& c, double w_sup, double delta_sup,
                                       double control_bound) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  const UltimateBound b = certified_ultimate_bound(c, w_sup, delta_sup);
  nlohmann::json j = nlohmann::json::parse(certificate_to_json_string(c, control_bound));
  j["ultimate_bound"] = {{"w_sup", w_sup},
                         {"delta_sup", delta_sup},
                         {"rho_d", num(rho_d(c, w_sup))},
                         {"rho_delta", num(rho_delta(c, delta_sup))},
                         {"V", num(b.V)},
                         {"x", num(b.x)},
                         {"x_proof", num(b.x_proof)}};
  return j.dump(2) + "\n";
}

std::string certificate_to_json_string(const Certificate& c, double control_bound) {
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["n"] = c.n;
  j["chi"] = c.chi;
  j["rho1"] = c.rho1;
  j["rho2"] = c.rho2;
  j["Delta"] = c.Delta;
  j["rho_source"] = c.rho_source;
  j["Q_feasible"] = c.Q_feasible;
  j["gamma1"] = num(c.gamma1);
  j["gamma2"] = num(c.gamma2);
  j["gamma3"] = num(c.gamma3);
  j["Q_max_eig"] = num(c.Q_max_eig);
  j["xi"] = num(c.xi);
  j["alpha"] = num(c.alpha);
  j["rho_delta"] = {{"kappa", num(c.kappa_delta)},
                    {"formula", "max(sqrt(kappa s^2), (kappa s^2)^(1/(2(n-1))))"}};
  j["rhoV_factor"] = num(c.rhoV_factor);
  j["chi_min"] = num(c.chi_min);
  j["rhoV_contracts"] = c.rhoV_contracts;
  j["hypotheses"] = {{"P_positive", c.P_positive},
                     {"PG_positive", c.PG_positive},
                     {"PG_min_eig", c.PG_min_eig},
                     {"PG_at_least_identity", c.PG_at_least_identity},
                     {"rho1_gt_rho2_Delta2", c.rho_condition},
                     {"LMI_imp_Rn", c.lmi_imp_Rn},
                     {"LMI_min_eig",
                      {{"X", c.lmi_X},
                       {"Upsilon", c.lmi_Upsilon},
                       {"Schur", c.lmi_Schur},
                       {"error_bound", c.lmi_error_bound},
                       {"coordinates", c.lmi_coordinates}}},
                     {"theorem1", c.theorem1},
                     {"theorem3", c.theorem3}};
  j["solver"] = {{"status", c.solver_status}, {"time_s", c.solver_time_s}};
  j["gains"] = {
      {"valid", c.gains},
      {"xi_gain", num(c.xi_gain)},
      {"xi_gain_formula",
       "(1 + sqrt(q))^(1/n), q = (rho1 - rho2 Delta^2) min(1, lambda_min(PG+GP)) "
       "/ (4 gamma2)"},
      {"rhoV_factor_gain", num(c.rhoV_factor_gain)},
      {"r_xi", num(c.r_xi)},
      {"lambda_max_X", num(c.lambda_max_X)},
      {"rho_d",
       "max(s/r_xi, (s/r_xi)^(1/n), xi_gain s/sqrt(alpha), xi_gain (s/sqrt(alpha))^(1/n))"},
      {"rho_delta", "max(sqrt(kappa s^2), (kappa s^2)^(1/(2(n-1))))"},
      {"ultimate_bound",
       "limsup V <= max(rho_d(sup|w|), rho_delta(sup|delta|)), limsup |x| <= "
       "sqrt(lambda_max(D_r(V) X D_r(V))) <= sqrt(lambda_max_X) max(V, V^n)"}};
  if (std::isfinite(control_bound)) j["control_bound"] = control_bound;
  return j.dump(2) + "\n";
}

}  // namespace dhosmc
