// certificate_curves: Theorem 3's certified ultimate bound against the swept noise scale, for
// the delayed HOSMC with a certifiable design, and no curve (with a note) otherwise.
#include <gtest/gtest.h>

#include <cmath>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/io/sweep.hpp"
#include "test_util.hpp"

namespace dhosmc {
namespace {

const std::string kLmi = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi.toml";

SweepSpec lmi_sweep(const std::string& grid, std::vector<std::string> sets = {}) {
  SweepSpec s;
  s.scenario_path = kLmi;
  s.sets = std::move(sets);
  s.sets.push_back("simulation.duration=1");
  s.axes.push_back(parse_grid(grid));
  s.seeds = 3;
  return s;
}

TEST(SweepCertificate, OneCurveForTheCertifiedDelayedController) {
  const SweepSpec spec = lmi_sweep("signals.w_scale=1,0.01,0.1");
  std::vector<std::string> notes;
  const auto curves = certificate_curves(spec, load_sweep_points(spec), &notes);
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_TRUE(notes.empty());
  const ReferenceCurve& c = curves[0];
  EXPECT_EQ(c.key, "signals.w_scale");
  EXPECT_EQ(c.metric, "ultimate_bound");
  EXPECT_EQ(c.title, "Theorem 3 certificate (delayed-lmi)");
  ASSERT_EQ(c.x, (std::vector<double>{0.01, 0.1, 1}));  // sorted
  // The same numbers from the design file directly: |w| < s·0.1·√3 (0.1·rand() per component,
  // nearly attained over 3 × 201 samples × 3 seeds), sup over t ≤ 1 of |δ| ≤ hypot(0.03, 0.05), Δ =
  // the design's 1.
  CertificateOptions o;
  o.chi = 1.1;
  const Certificate cert = certify(
      read_design_file(std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi_design.json"), o);
  ASSERT_TRUE(cert.gains);
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    const double w = c.x[i] * 0.1 * std::sqrt(3.0), delta = std::hypot(0.03, 0.05);
    EXPECT_LE(c.y[i], certified_ultimate_bound(cert, w, delta).x * (1 + 1e-9)) << c.x[i];
    EXPECT_GE(c.y[i], certified_ultimate_bound(cert, 0.9 * w, 0.8 * delta).x) << c.x[i];
    if (i) EXPECT_GT(c.y[i], c.y[i - 1]);
  }
}

TEST(SweepCertificate, DeltaScaleToo) {
  const SweepSpec spec = lmi_sweep("signals.delta_scale=0,1,10", {"signals.w_scale=0"});
  const auto curves = certificate_curves(spec, load_sweep_points(spec));
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_EQ(curves[0].key, "signals.delta_scale");
  ASSERT_EQ(curves[0].y.size(), 3u);
  EXPECT_EQ(curves[0].y[0], 0.0);  // no noise, no δ: the origin
  EXPECT_LT(curves[0].y[0], curves[0].y[1]);
  EXPECT_LT(curves[0].y[1], curves[0].y[2]);
}

TEST(SweepCertificate, NoCurveWithANoteOtherwise) {
  std::vector<std::string> notes;
  // Not a noise key: nothing, silently.
  SweepSpec spec = lmi_sweep("simulation.step=5e-3,1e-2");
  EXPECT_TRUE(certificate_curves(spec, load_sweep_points(spec), &notes).empty());
  EXPECT_TRUE(notes.empty());
  // χ too close to 1 for ρ_V to contract.
  spec = lmi_sweep("signals.w_scale=0.1,1", {"controller.delayed-lmi.chi=1.00001"});
  EXPECT_TRUE(certificate_curves(spec, load_sweep_points(spec), &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("delayed-lmi"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("--chi 1.00001"), std::string::npos) << notes[0];
  // The grid changes the controller.
  notes.clear();
  spec = lmi_sweep("signals.w_scale=0.1,1");
  spec.axes.push_back(parse_grid("controller.delayed-lmi.chi=1.1,1.2"));
  EXPECT_TRUE(certificate_curves(spec, load_sweep_points(spec), &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("the grid changes the controller"), std::string::npos) << notes[0];
  // The paper's printed P (4 digits) is not the closed-form design: its decay rate gives
  // ϱ1 ≤ ϱ2Δ², so no certificate.
  notes.clear();
  spec.scenario_path = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml";
  spec.axes.pop_back();
  EXPECT_TRUE(certificate_curves(spec, load_sweep_points(spec), &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("controller \"delayed\""), std::string::npos) << notes[0];
}

TEST(SweepCertificate, AnInlineDesignUsesItsDecayRate) {
  // K and P of the closed-form design at full precision, inline: ρ = decay_rate = 2 recovered.
  const auto dir = testing::fresh_dir("inline");
  const Design h = to_design(design_homogeneous(3, 2.0));
  auto row = [](const Vector& v) {
    std::string s = "[";
    for (int i = 0; i < v.size(); ++i) {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", v[i]);
      s += (i ? ", " : "") + std::string(b);
    }
    return s + "]";
  };
  std::string P = "[";
  for (int i = 0; i < 3; ++i) P += (i ? ", " : "") + row(h.P.row(i).transpose());
  P += "]";
  testing::write_file(dir / "s.toml",
                      "[plant]\norder = 3\nx0 = [0.1, 1, 3]\n[signals]\n"
                      "d = \"sin(10*t)\"\nw = [\"0.1*rand()\", \"0\", \"0\"]\n"
                      "[[controller]]\nname = \"d\"\nkind = \"delayed-hosmc\"\nK = " +
                          row(h.K) + "\nP = " + P + "\n");
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.sets = {"simulation.duration=0.5"};
  spec.axes = {parse_grid("signals.w_scale=0.1,1")};
  std::vector<std::string> notes;
  const auto curves = certificate_curves(spec, load_sweep_points(spec), &notes);
  ASSERT_EQ(curves.size(), 1u) << (notes.empty() ? "" : notes[0]);
  CertificateOptions o;
  o.chi = 1.1;
  o.Delta = 1.0;
  const Certificate c = certify(h, o);
  // |w| ≤ 0.1 s (one component); the bound there, within the sampled sup of sin(10t) in Δ.
  EXPECT_NEAR(curves[0].y[1] / certified_ultimate_bound(c, 0.1, 0).x, 1.0, 0.2);
}

}  // namespace
}  // namespace dhosmc
