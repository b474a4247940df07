// numeric_certificate_curves: the numeric ISS certificate's max |x| against the swept noise scale,
// from the per-component sups the runs use, and no curve (with a note) where the certificate's
// loop is not the scenario's.
#include <gtest/gtest.h>

#include <cmath>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/certificate_curves.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

// Section 6's ILF HOSMC with d = 0.1 sin 10t, and a second controller with u_max (not the
// certificate's loop).
std::string scenario() {
  return "[plant]\norder = 3\nx0 = [0.1, 1, 3]\n[signals]\nd = \"sin(10*t)\"\nd_scale = 0.1\n"
         "delta = [\"0.03*sin(3*t)\", \"0.05*cos(5*t)\", \"0\"]\n"
         "w = [\"0.1*rand()\", \"0.1*rand()\", \"0.1*rand()\"]\n"
         "[simulation]\nstep = 1e-3\nduration = 1\n"
         "[[controller]]\nname = \"ilf\"\nkind = \"hosmc\"\nK = [-310.4, -91.7333, -12.0]\n"
         "P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]\n"
         "v_min = 0.1\n"
         "[[controller]]\nname = \"limited\"\nkind = \"hosmc\"\nK = [-310.4, -91.7333, -12.0]\n"
         "P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]\n"
         "u_max = 50\n";
}

TEST(SweepNumericCertificate, OneCurvePerCertifiedControllerFromTheRunsSups) {
  const auto dir = testing::fresh_dir("numeric_curves");
  testing::write_file(dir / "s.toml", scenario());
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.axes = {parse_grid("signals.w_scale=1,0.01")};
  spec.seeds = 2;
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
  ASSERT_EQ(c.x, (std::vector<double>{0.01, 1}));
  EXPECT_GT(c.y[1], c.y[0]);
  // The same certificate from the sups read off the expressions (0.1·rand() < 0.1, |sin| ≤ 1):
  // the sampled sups are a little below them, so the curve is at most that bound and, the
  // search's tolerance aside, not far below it.
  for (std::size_t i = 0; i < 2; ++i) {
    NumericCertificateOptions o;
    o.controller = NumericController::kHosmc;
    o.v_min = 0.1;
    o.w_sup = Vector::Constant(3, 0.1 * c.x[i]);
    o.delta_sup = Vector(3);
    o.delta_sup << 0.03 * c.x[i], 0.05 * c.x[i], 0;
    o.d_sup = 0.1;
    Vector K(3);
    K << -310.4, -91.7333, -12.0;
    Matrix P(3, 3);
    P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
    const NumericCertificate nc = numeric_certificate(K, P, o);
    ASSERT_TRUE(nc.certified);
    EXPECT_GT(c.y[i], nc.x_norm_max / 1.5) << c.x[i];
    EXPECT_LT(c.y[i], nc.x_norm_max * 1.5) << c.x[i];
  }
}

TEST(SweepNumericCertificate, NoCurveWhereTheLoopDiffers) {
  const auto dir = testing::fresh_dir("numeric_curves_none");
  testing::write_file(dir / "s.toml", scenario() + "[actuator]\nu_max = 100\n");
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.axes = {parse_grid("signals.w_scale=0.1,1")};
  spec.seeds = 1;
  std::vector<std::string> notes;
  auto points = load_sweep_points(spec);
  EXPECT_TRUE(numeric_certificate_curves(points, 1, curve_axes(spec), &notes).empty());
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("actuator"), std::string::npos) << notes[0];
  // Not a noise key: nothing, silently.
  notes.clear();
  spec.axes = {parse_grid("simulation.step=1e-3,2e-3")};
  EXPECT_TRUE(
      numeric_certificate_curves(load_sweep_points(spec), 1, curve_axes(spec), &notes).empty());
  EXPECT_TRUE(notes.empty());
}

}  // namespace
}  // namespace dhosmc
