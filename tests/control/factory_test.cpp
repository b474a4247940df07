// make_controller forwards every ILF key of a spec to Hosmc / DelayedHosmc: the factory's
// controller equals the one built directly from the same parameters, bit for bit, and each key
// set alone changes the outputs (so a key the factory dropped would be seen).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/control/hosmc.hpp"

namespace dhosmc {
namespace {

constexpr double kH = 5e-3;

// Samples y_k = D_r(s_k) R_k y_0 with s_k sweeping 1e-6 … 1e3 and back (V_y spans nine decades,
// so v_min, v_max, psi_min and u_max are all active somewhere) and a turning direction; two lost
// measurements (a NaN) for on_nonfinite.
std::vector<Vector> samples() {
  std::vector<Vector> out;
  const int m = 400;
  for (int k = 0; k < m; ++k) {
    const double e = -6.0 + 9.0 * std::abs(std::sin(3.0 * k / m * M_PI));
    const double s = std::pow(10.0, e), a = 0.05 * k;
    Vector y(3);
    y << std::pow(s, 3) * std::cos(a), s * s * std::sin(a), s * std::cos(2 * a);
    if (k == 150 || k == 151) y[1] = std::nan("");
    out.push_back(y);
  }
  return out;
}

std::vector<double> run(Controller& c) {
  std::vector<double> r;
  const auto y = samples();
  for (std::size_t k = 0; k < y.size(); ++k) {
    const ControlSample s = c.step(k * kH, y[k]);
    r.insert(r.end(), {s.u, s.V, s.psi});
  }
  return r;
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {  // NaN equal to NaN
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

struct Change {
  std::string key;
  std::function<void(ControllerSpec&)> apply;
  bool bisection = false;  // compared with norm = "bisection" (the key's precondition)
};

// Every key of the two ILF kinds, each at a value that is active on samples().
const std::vector<Change>& changes() {
  static const std::vector<Change> c{
      {"v_min", [](ControllerSpec& s) { s.v_min = 1e-2; }},
      {"v_max", [](ControllerSpec& s) { s.v_max = 10.0; }},
      {"u_max", [](ControllerSpec& s) { s.u_max = 50.0; }},
      {"norm", [](ControllerSpec& s) { s.norm.method = NormMethod::kBisection; }},
      {"bisection_tolerance", [](ControllerSpec& s) { s.norm.bisection_tolerance = 1e-1; }, true},
      {"bisection_max_steps", [](ControllerSpec& s) { s.norm.bisection_max_steps = 3; }, true},
      {"discretization",
       [](ControllerSpec& s) { s.discretization = IlfDiscretization::kSemiImplicit; }},
      {"chi", [](ControllerSpec& s) { s.chi = 1.7; }},
      {"eta", [](ControllerSpec& s) { s.eta = 40 * kH; }},
      {"psi_min", [](ControllerSpec& s) { s.psi_min = 1e-2; }},
      {"on_nonfinite", [](ControllerSpec& s) { s.on_nonfinite = fixed::OnNonFinite::kZero; }},
  };
  return c;
}

ControllerSpec base(ControllerKind kind, bool bisection = false) {
  ControllerSpec s;
  if (bisection) s.norm.method = NormMethod::kBisection;
  s.kind = kind;
  s.K = test::paper_K();
  s.P = test::paper_P();
  return s;
}

std::unique_ptr<Controller> direct(const ControllerSpec& s) {
  if (s.kind == ControllerKind::kHosmc)
    return std::make_unique<Hosmc>(HosmcParams{.gains = {s.K, s.P},
                                               .v_min = s.v_min,
                                               .v_max = s.v_max,
                                               .norm = s.norm,
                                               .discretization = s.discretization,
                                               .u_max = s.u_max,
                                               .step = kH,
                                               .on_nonfinite = s.on_nonfinite});
  return std::make_unique<DelayedHosmc>(DelayedHosmcParams{.gains = {s.K, s.P},
                                                           .chi = s.chi,
                                                           .eta = s.eta,
                                                           .norm = s.norm,
                                                           .discretization = s.discretization,
                                                           .psi_min = s.psi_min,
                                                           .u_max = s.u_max,
                                                           .step = kH,
                                                           .on_nonfinite = s.on_nonfinite});
}

TEST(Factory, ForwardsEveryIlfKey) {
  for (const ControllerKind kind : {ControllerKind::kHosmc, ControllerKind::kDelayedHosmc}) {
    int tried = 0;
    for (const Change& c : changes()) {
      const std::vector<double> plain = run(*make_controller(base(kind, c.bisection), kH, 3));
      ControllerSpec s = base(kind, c.bisection);
      c.apply(s);
      if (!not_applicable(kind, c.key).empty()) continue;
      ++tried;
      const std::vector<double> made = run(*make_controller(s, kH, 3));
      EXPECT_TRUE(same(made, run(*direct(s)))) << to_string(kind) << " " << c.key;
      EXPECT_FALSE(same(made, plain)) << to_string(kind) << " " << c.key << " has no effect";
    }
    EXPECT_EQ(tried, kind == ControllerKind::kHosmc ? 8 : 9) << to_string(kind);
  }
}

}  // namespace
}  // namespace dhosmc
