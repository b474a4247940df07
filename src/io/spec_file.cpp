#include "dhosmc/io/spec_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "dhosmc/io/certificate_file.hpp"
#include "dhosmc/io/design_file.hpp"

namespace dhosmc {

std::string spec_to_json_string(const Specification& s, const SpecOptions& o, const SpecDesign& r) {
  using nlohmann::json;
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j =
      json::parse(r.plant ? design_to_json_string(r.design, plant_coordinates(r.design, s.A, s.b))
                          : design_to_json_string(r.design));
  json box = json::object();
  for (int k = 0; k < s.n; ++k) {
    std::string name = "x";  // (not "x" + …: GCC 12's -Wrestrict false positive)
    name += std::to_string(k + 1);
    box[name] = {s.lo(k), s.hi(k)};
  }
  json vertex = json::array();
  for (int k = 0; k < s.n; ++k) vertex.push_back(r.vmax.vertex(k));
  json spec = {{"u_max", s.u_max},
               {"settle", s.settle},
               {"x0_box", box},
               {"method", o.method == SpecMethod::kLmi ? "lmi" : "homogeneous"},
               {"prefer", o.prefer == SpecPreference::kSpeed ? "speed" : "effort"},
               {"binding", r.binding},
               {"rho", r.rho},
               {"settle_bound", r.settle_bound},
               {"control_bound", r.control_bound},
               {"V_max", r.vmax.V},
               {"V_max_vertex", vertex},
               {"V_max_residual", r.vmax.residual},
               {"grid_max", r.vmax.grid_max},
               {"grid_points", r.vmax.grid_points},
               {"rho_settle", r.rho_settle},
               {"rho_control", r.rho_control},
               {"designs", r.designs},
               {"meaning",
                "rho: decay rate, dV/dt <= -rho; settle_bound = V_max/rho >= the settling time "
                "from every x0 of x0_box (V_max at a vertex: V is quasi-convex; grid_max checks "
                "it); control_bound = sqrt(K P^-1 K^T) >= |u| of the ILF law; binding: the "
                "specifications met within 1 %"}};
  if (s.Delta != 0) spec["Delta"] = s.Delta;
  if (r.plant) {
    spec["v_bound"] = r.v_bound;
    spec["u_plant"] = r.u_plant;
    spec["meaning"] =
        "rho: decay rate, dV/dt <= -rho; x0_box and V_max_vertex in the plant's x, V at z = T x; "
        "settle_bound = V_max/rho >= the settling time from every x0 of x0_box; control_bound = "
        "v_bound/|beta| + u_plant >= |u| = |v - a^T z|/|beta| of the ILF law, v_bound = "
        "sqrt(K P^-1 K^T), u_plant = max{|a^T z| : V(z) <= V_max}/|beta|; binding: the "
        "specifications met within 1 %";
  }
  if (r.noise) {
    const SpecNoise& z = *r.noise;
    json noise = {{"w_sup", z.w_sup},
                  {"w_sup_z", z.w_sup_z},
                  {"chi", s.chi},
                  {"d_from_noise", z.d_from_noise},
                  {"certified", z.certified},
                  {"ultimate_V", finite(z.bound.V)},
                  {"ultimate_x", finite(z.ultimate_x)},
                  {"meaning",
                   "Theorem 3 for the delayed HOSMC with chi under |w| <= w_sup (w_sup_z in z = "
                   "T x): limsup V <= ultimate_V, limsup |x| <= ultimate_x; d_from_noise: the "
                   "matched |d| a plant's cancellation a^T T y adds, within the certificate's "
                   "Delta"}};
    if (!z.why.empty()) noise["why"] = z.why;
    if (s.ultimate) noise["ultimate"] = *s.ultimate;
    if (!z.why.empty() && z.why.rfind("no certificate", 0) == 0)
      noise["certificate"] = nullptr;
    else
      noise["certificate"] =
          json::parse(certificate_to_json_string(z.certificate, z.w_sup_z, 0.0, r.v_bound));
    spec["noise"] = noise;
  }
  j["spec"] = spec;
  return j.dump(2) + "\n";
}

}  // namespace dhosmc
