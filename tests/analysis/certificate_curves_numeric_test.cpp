// numeric_certificate_curves: the numeric ISS certificate's max |x| against the swept noise scale,
// from the per-component sups the runs use (computed here from the expressions), and no curve (with
// a note) where the certificate's loop is not the scenario's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/certificate_curves.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

std::string row(const Vector& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v[i]);
    s += (i ? ", " : "") + std::string(b);
  }
  return s + "]";
}

// The ILF HOSMC of the closed-form design n = 2, ρ = 1 (fast to certify), deterministic signals
// (so that the sups the runs use can be computed here), explicit Euler at h = 1e-2 for 1 s; a
// second controller with u_max is not the certificate's loop.
std::string scenario(const HomogeneousDesign& d) {
  const std::string P =
      "[" + row(d.P.row(0).transpose()) + ", " + row(d.P.row(1).transpose()) + "]";
  const std::string law = "kind = \"hosmc\"\nK = " + row(d.K) + "\nP = " + P + "\n";
  return "[plant]\norder = 2\nx0 = [0.1, 0.2]\n[signals]\nd = \"0.05*sin(10*t)\"\n"
         "delta = [\"0.002*cos(3*t)\", \"0\"]\nw = [\"0.001*sin(7*t)\", \"0.002*cos(11*t)\"]\n"
         "[simulation]\nstep = 1e-2\nduration = 1\nmethod = \"euler\"\n"
         "[[controller]]\nname = \"ilf\"\n" +
         law +
         "v_min = 0.1\n"
         "[[controller]]\nname = \"limited\"\n" +
         law + "u_max = 50\n";
}

// A sweep of `toml` over `grid`, written to a fresh directory `name`.
SweepSpec sweep_of(const std::string& name, const std::string& toml, const std::string& grid,
                   int seeds) {
  const auto dir = testing::fresh_dir(name);
  testing::write_file(dir / "s.toml", toml);
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.axes = {parse_grid(grid)};
  spec.seeds = seeds;
  return spec;
}

// The ILF controller's certificate options from the sups the Euler runs see at t = k h, computed
// here from scenario()'s expressions at noise scale `w_scale`.
NumericCertificateOptions runs_sups(double w_scale) {
  NumericCertificateOptions o;
  o.controller = NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = Vector::Zero(2);
  o.delta_sup = Vector::Zero(2);
  for (int k = 0; k <= 100; ++k) {
    const double t = k * 1e-2;
    o.w_sup[0] = std::max(o.w_sup[0], std::abs(w_scale * (0.001 * std::sin(7 * t))));
    o.w_sup[1] = std::max(o.w_sup[1], std::abs(w_scale * (0.002 * std::cos(11 * t))));
    o.delta_sup[0] = std::max(o.delta_sup[0], std::abs(0.002 * std::cos(3 * t)));
    o.d_sup = std::max(o.d_sup, std::abs(0.05 * std::sin(10 * t)));
  }
  return o;
}

TEST(SweepNumericCertificate, OneCurvePerCertifiedControllerFromTheRunsSups) {
  const HomogeneousDesign d = design_homogeneous(2, 1.0);
  const SweepSpec spec = sweep_of("numeric_curves", scenario(d), "signals.w_scale=1,0.1", 2);
  std::vector<std::string> notes;
  const auto curves =
      numeric_certificate_curves(load_sweep_points(spec), spec.seeds, curve_axes(spec), &notes);
  ASSERT_EQ(curves.size(), 1u);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("\"limited\": the controller has u_max"), std::string::npos) << notes[0];
  const ReferenceCurve& c = curves[0];
  EXPECT_EQ(c.title, "numeric certificate (ilf)");
  EXPECT_EQ(c.key, "signals.w_scale");
  EXPECT_EQ(c.metric, "ultimate_bound");
  ASSERT_EQ(c.x, (std::vector<double>{0.1, 1}));
  // The sups the Euler runs see, at t = k h, computed here from the expressions: the same
  // certificate, bit for bit.
  for (std::size_t i = 0; i < 2; ++i) {
    const NumericCertificate nc = numeric_certificate(d.K, d.P, runs_sups(c.x[i]));
    ASSERT_TRUE(nc.certified);
    EXPECT_EQ(c.y[i], nc.x_norm_max) << c.x[i];
  }
}

// On an optimized analysis norm W: the curve is the same certificate with --analysis optimize's
// choice of P_a, bit for bit, titled apart from V's.
TEST(SweepNumericCertificate, OptimizedAnalysisNormIsTheCertificateOnW) {
  const HomogeneousDesign d = design_homogeneous(2, 1.0);
  const SweepSpec spec = sweep_of("numeric_curves_w", scenario(d), "signals.w_scale=1", 1);
  const auto points = load_sweep_points(spec);
  std::vector<std::string> notes;
  const auto v = numeric_certificate_curves(points, 1, curve_axes(spec), &notes);
  const auto w =
      numeric_certificate_curves(points, 1, curve_axes(spec), &notes, AnalysisNorm::kOptimized);
  ASSERT_EQ(v.size(), 1u);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].title, "numeric certificate, W (ilf)");
  NumericCertificateOptions o = runs_sups(1.0);
  o.analysis = AnalysisNorm::kOptimized;
  const NumericCertificate nc = numeric_certificate(d.K, d.P, o);
  ASSERT_TRUE(nc.certified) << nc.reason;
  ASSERT_EQ(w[0].y.size(), 1u);
  EXPECT_EQ(w[0].y[0], nc.x_norm_max);
}

TEST(SweepNumericCertificate, NoCurveWhereTheLoopDiffers) {
  SweepSpec spec = sweep_of("numeric_curves_none",
                            scenario(design_homogeneous(2, 1.0)) + "[actuator]\nu_max = 100\n",
                            "signals.w_scale=0.1,1", 1);
  std::vector<std::string> notes;
  auto points = load_sweep_points(spec);
  EXPECT_TRUE(numeric_certificate_curves(points, 1, curve_axes(spec), &notes).empty());
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("actuator"), std::string::npos) << notes[0];
  // Not a noise key: nothing, silently.
  notes.clear();
  spec.axes = {parse_grid("simulation.step=1e-2,2e-2")};
  EXPECT_TRUE(
      numeric_certificate_curves(load_sweep_points(spec), 1, curve_axes(spec), &notes).empty());
  EXPECT_TRUE(notes.empty());
}

}  // namespace
}  // namespace dhosmc
