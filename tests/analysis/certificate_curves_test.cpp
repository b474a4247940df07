// certificate_curves: Theorem 3's certified ultimate bound against the swept noise scale, for
// the delayed HOSMC with a certifiable design, and no curve (with a note) otherwise; fed by the
// design file's provenance on the controller spec.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "dhosmc/analysis/certificate_curves.hpp"

#include "../io/test_util.hpp"
#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

const std::string kLmi = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi.toml";
const std::string kLmiDesign = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi_design.json";

// The curves of a sweep as `dhosmc sweep` draws them.
std::vector<ReferenceCurve> curves_of(const SweepSpec& spec,
                                      std::vector<std::string>* notes = nullptr) {
  return certificate_curves(load_sweep_points(spec), spec.seeds, curve_axes(spec), notes);
}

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
  const auto curves = curves_of(spec, &notes);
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
  const Certificate cert = certify(read_design_file(kLmiDesign), o);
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
  const auto curves = curves_of(spec);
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
  EXPECT_TRUE(curves_of(spec, &notes).empty());
  EXPECT_TRUE(notes.empty());
  // χ too close to 1 for ρ_V to contract.
  spec = lmi_sweep("signals.w_scale=0.1,1", {"controller.delayed-lmi.chi=1.00001"});
  EXPECT_TRUE(curves_of(spec, &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("delayed-lmi"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("--chi 1.00001"), std::string::npos) << notes[0];
  // The grid changes the controller.
  notes.clear();
  spec = lmi_sweep("signals.w_scale=0.1,1");
  spec.axes.push_back(parse_grid("controller.delayed-lmi.chi=1.1,1.2"));
  EXPECT_TRUE(curves_of(spec, &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("the grid changes the controller"), std::string::npos) << notes[0];
  // The paper's printed P (4 digits) is not the closed-form design: its decay rate gives
  // ϱ1 ≤ ϱ2Δ², so no certificate.
  notes.clear();
  spec.scenario_path = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml";
  spec.axes.pop_back();
  EXPECT_TRUE(curves_of(spec, &notes).empty());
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
  const auto curves = curves_of(spec, &notes);
  ASSERT_EQ(curves.size(), 1u) << (notes.empty() ? "" : notes[0]);
  CertificateOptions o;
  o.chi = 1.1;
  o.Delta = 1.0;
  const Certificate c = certify(h, o);
  // |w| ≤ 0.1 s (one component); the bound there, within the sampled sup of sin(10t) in Δ.
  EXPECT_NEAR(curves[0].y[1] / certified_ultimate_bound(c, 0.1, 0).x, 1.0, 0.2);
}

TEST(SweepCertificate, CurveAxesAreTheGridAsNumbers) {
  SweepSpec spec;
  spec.axes = {parse_grid("signals.w_scale= 1, 0.1 ,1e-2"),
               parse_grid(R"(simulation.method="euler","rk4")")};
  const auto axes = curve_axes(spec);
  ASSERT_EQ(axes.size(), 2u);
  EXPECT_EQ(axes[0].key, "signals.w_scale");
  EXPECT_EQ(axes[0].values, (std::vector<double>{1, 0.1, 0.01}));
  EXPECT_TRUE(axes[1].values.empty());  // not numbers: no curve against it
  ASSERT_EQ(axes[0].point_value.size(), 6u);
  for (std::int64_t p = 0; p < 6; ++p)
    for (std::size_t a = 0; a < 2; ++a)
      EXPECT_EQ(axes[a].point_value[p], point_coordinates(spec, p)[a]) << p;
}

TEST(SweepCertificate, TheDesignFileTravelsOnTheControllerSpec) {
  const Scenario s = read_scenario_file(kLmi, {}).scenario;
  const Design file = read_design_file(kLmiDesign);
  ASSERT_EQ(s.controllers.size(), 2u);
  for (const ControllerSpec& c : s.controllers) {
    const DesignProvenance& p = c.design;
    EXPECT_TRUE(std::filesystem::equivalent(p.path, kLmiDesign)) << p.path;
    EXPECT_EQ(p.kind, file.kind);
    ASSERT_TRUE(p.T && file.T);
    EXPECT_EQ(*p.T, *file.T);
    EXPECT_EQ(p.rho, file.rho);
    EXPECT_EQ(p.rho1, file.rho1);
    EXPECT_EQ(p.rho2, file.rho2);
    EXPECT_EQ(p.Delta, file.Delta);
    ASSERT_TRUE(p.rho1 && p.Delta);  // what the certificate takes from the file
  }
  // K and P inline: no design file.
  const Scenario inline_ =
      read_scenario_file(std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml", {}).scenario;
  EXPECT_TRUE(inline_.controllers[0].design.path.empty());
  EXPECT_FALSE(inline_.controllers[0].design.rho1);
}

TEST(SweepCertificate, AGridOverTheDesignFileChangesTheController) {
  // Two files with the same K and P but another Δ: the points certify differently.
  const auto dir = testing::fresh_dir("designs");
  const std::string text = testing::read_file(kLmiDesign);
  testing::write_file(dir / "a.json", text);
  testing::write_file(dir / "b.json", testing::replaced(text, "\"Delta\": 1.0", "\"Delta\": 0.9"));
  SweepSpec spec = lmi_sweep("signals.w_scale=0.1,1");
  spec.axes.push_back(parse_grid("controller.delayed-lmi.design=\"" + (dir / "a.json").string() +
                                 "\",\"" + (dir / "b.json").string() + "\""));
  std::vector<std::string> notes;
  EXPECT_TRUE(curves_of(spec, &notes).empty());
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("delayed-lmi\": the grid changes the controller"), std::string::npos)
      << notes[0];
  // One file throughout: its curve.
  spec.axes.back() =
      parse_grid("controller.delayed-lmi.design=\"" + (dir / "b.json").string() + "\"");
  EXPECT_EQ(curves_of(spec).size(), 1u);
}

}  // namespace
}  // namespace dhosmc
