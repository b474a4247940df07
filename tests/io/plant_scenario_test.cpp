// [plant] kind = "linear" | "normal-form" in scenario files: the keys, their checks, and runs
// through the same code as the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

using testing::paper_toml;
using testing::replaced;

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    read_scenario_text(text, "s.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kPendulum = R"toml([plant]
order = 2
x0 = [0.5, 0.0]
kind = "normal-form"
f = "9.81*sin(x1) - 0.1*x2"
g = "2"
g_nominal = "2.4"
[simulation]
step = 1e-3
duration = 2.0
[[controller]]
kind = "linear"
K = [-25, -10]
)toml";

TEST(PlantScenario, NormalFormKeysAreRead) {
  const ScenarioFile f = read_scenario_text(kPendulum, "s.toml", {});
  const PlantSpec& p = f.scenario.plant;
  EXPECT_EQ(p.kind, PlantKind::kNormalForm);
  EXPECT_EQ(p.f, "9.81*sin(x1) - 0.1*x2");
  EXPECT_EQ(p.g, "2");
  EXPECT_EQ(p.f_nominal, "");  // the true f
  EXPECT_EQ(p.g_nominal, "2.4");
  // --set reaches the new keys.
  const ScenarioFile g = read_scenario_text(kPendulum, "s.toml", {R"(plant.f_nominal="9.81*x1")"});
  EXPECT_EQ(g.scenario.plant.f_nominal, "9.81*x1");
}

TEST(PlantScenario, NormalFormRunReportsTheModelErrorAsD) {
  // ĝ = 1.2 g, f̂ = f: d_eff = (g/ĝ − 1)(v − f) = −(v − f)/6, with v = K x (no noise).
  const ScenarioFile f = read_scenario_text(kPendulum, "s.toml", {});
  struct Rec : Observer {
    std::vector<double> d, want;
    void on_sample(int, const Sample& s) override {
      const double fx = 9.81 * std::sin(s.x[0]) - 0.1 * s.x[1];
      d.push_back(s.d);
      want.push_back((2.0 / 2.4 - 1.0) * (s.v - fx));
      EXPECT_DOUBLE_EQ(s.v, -25 * s.x[0] - 10 * s.x[1]);
    }
  } rec;
  const RunResult r = run_scenario(f.scenario, {}, rec);
  EXPECT_TRUE(r.divergence.empty()) << r.divergence;
  ASSERT_EQ(rec.d.size(), 2001u);
  for (std::size_t k = 0; k < rec.d.size(); ++k)
    EXPECT_NEAR(rec.d[k], rec.want[k], 1e-12 * (1 + std::abs(rec.want[k]))) << k;
  EXPECT_GT(std::abs(rec.d[0]), 1.0);  // a real model error: (25·0.5 + 9.81 sin 0.5)/6 ≈ 2.8
  EXPECT_LT(r.metrics[0].final_norm, 1e-2);
}

TEST(PlantScenario, BadPlantInputNamesTheKey) {
  const std::string paper = paper_toml();
  EXPECT_EQ(error_of(paper, {R"(plant.kind="nonlinear")"}),
            "plant.kind = \"nonlinear\" is not one of chain | linear | normal-form — did you mean "
            "\"linear\"?");
  EXPECT_NE(error_of(paper, {R"(plant.kind="normalform")"}).find("did you mean \"normal-form\"?"),
            std::string::npos);
  EXPECT_EQ(error_of(paper, {"plant.A=[[0,1],[0,-20]]"}), "plant.A needs plant.kind = \"linear\"");
  EXPECT_EQ(error_of(paper, {R"(plant.f="x1")"}), "plant.f needs plant.kind = \"normal-form\"");
  EXPECT_EQ(error_of(paper, {R"(plant.kind="linear")"}),
            "plant.A is required for plant.kind = \"linear\"");
  EXPECT_EQ(error_of(paper, {R"(plant.kind="linear")", "plant.A=[[0,1,0],[0,0,1]]"}),
            "plant.A must be square: it has 2 rows but row 0 has 3 entries");
  EXPECT_EQ(error_of(paper, {R"(plant.kind="normal-form")"}),
            "plant.f is required for plant.kind = \"normal-form\"");
  EXPECT_EQ(error_of(kPendulum, {R"(plant.f="x3")"}),
            "plant.f = \"x3\" uses x3 but the plant has order 2");
  EXPECT_EQ(error_of(kPendulum, {R"(plant.g="x2")"}),
            "plant.g is 0 at plant.x0 and t = 0: the input must act");
  EXPECT_NE(error_of(kPendulum, {R"(plant.g_nominal="2*")"}).find("plant.g_nominal = \"2*\""),
            std::string::npos);
  EXPECT_NE(error_of(kPendulum, {R"(plant.f="theta")"}).find("unknown name theta"),
            std::string::npos);
}

}  // namespace
}  // namespace dhosmc
