// [plant] kind = "linear" | "normal-form" in scenario files: the keys, their checks, and runs
// through the same code as the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/design/lqr.hpp"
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

namespace dhosmc {
namespace {

struct Keep : Observer {
  std::vector<std::vector<double>> rows;  // per sample: loop, t, x, y, u, d, V, psi
  void on_sample(int loop, const Sample& s) override {
    std::vector<double> r{double(loop), s.t};
    for (int i = 0; i < s.x.size(); ++i) r.push_back(s.x[i]);
    for (int i = 0; i < s.y.size(); ++i) r.push_back(s.y[i]);
    for (double v : {s.u, s.d, s.V, s.psi}) r.push_back(v);
    rows.push_back(std::move(r));
  }
};

TEST(PlantScenario, LinearPlantWithTheChainsOwnAbGivesTheChainsOutputsBitForBit) {
  const std::string paper = testing::paper_toml();
  const ScenarioFile chain = read_scenario_text(paper, "s.toml", {"simulation.duration=2"});
  const ScenarioFile linear =
      read_scenario_text(paper, "s.toml",
                         {"simulation.duration=2", R"(plant.kind="linear")",
                          "plant.A=[[0,1,0],[0,0,1],[0,0,0]]", "plant.b=[0,0,1]"});
  ASSERT_EQ(linear.scenario.plant.kind, PlantKind::kLinear);
  EXPECT_EQ(linear.scenario.plant.form.T, Matrix::Identity(3, 3));
  Keep a, b;
  run_scenario(chain.scenario, {}, a);
  run_scenario(linear.scenario, {}, b);
  ASSERT_EQ(a.rows.size(), 2u * 401u);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    ASSERT_EQ(std::memcmp(a.rows[k].data(), b.rows[k].data(), a.rows[k].size() * sizeof(double)), 0)
        << k;
}

const char* kMotor = R"toml([plant]
order = 2
x0 = [1.0, 0.0]
kind = "linear"
A = [[0, 1], [0, -20]]     # θ̈ = −θ̇/τ + (k/τ) u, τ = 0.05 s, k = 10
b = [0, 200]
[simulation]
step = 1e-3
duration = 1.0
method = "rk4"
[[controller]]
kind = "lqr"
Q = [[100, 0], [0, 1]]
R = 1
)toml";

TEST(PlantScenario, LqrOfTheDoubleIntegratorIsTheHandSolution) {
  // ẍ = u, Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3].
  const std::string text = R"toml([plant]
order = 2
x0 = [1.0, 0.0]
[[controller]]
kind = "lqr"
Q = [[1, 0], [0, 1]]
R = 1
)toml";
  const ScenarioFile f = read_scenario_text(text, "s.toml", {});
  const ControllerSpec& c = f.scenario.controllers[0];
  EXPECT_EQ(c.name, "lqr");
  EXPECT_EQ(c.kind, ControllerKind::kLinear);
  ASSERT_EQ(c.K.size(), 2);
  EXPECT_NEAR(c.K[0], -1.0, 1e-12);
  EXPECT_NEAR(c.K[1], -std::sqrt(3.0), 1e-12);
}

TEST(PlantScenario, LqrOnALinearPlantAppliesMinusKxInThePlantsCoordinates) {
  const ScenarioFile f = read_scenario_text(kMotor, "s.toml", {});
  Matrix A(2, 2), Q(2, 2);
  A << 0, 1, 0, -20;
  Q << 100, 0, 0, 1;
  Vector b(2);
  b << 0, 200;
  const LqrGain g = lqr_gain(A, b, Q, 1.0);
  struct Rec : Observer {
    Vector K;
    double worst = 0;
    void on_sample(int, const Sample& s) override {
      worst = std::max(worst, std::abs(s.u + K.dot(Vector(s.x))) / (1 + std::abs(s.u)));
    }
  } rec;
  rec.K = g.K;
  const RunResult r = run_scenario(f.scenario, {}, rec);
  EXPECT_TRUE(r.divergence.empty());
  EXPECT_LT(rec.worst, 1e-12);
  EXPECT_LT(r.metrics[0].final_norm, 1e-3);
}

TEST(PlantScenario, BadLinearPlantsAndWeightsNameTheKey) {
  EXPECT_NE(error_of(kMotor, {"plant.A=[[-1, 0], [0, -2]]", "plant.b=[1, 0]"}).find("plant."),
            std::string::npos);
  EXPECT_NE(error_of(kMotor, {"plant.A=[[-1, 0], [0, -2]]", "plant.b=[1, 0]"}).find("controllab"),
            std::string::npos)
      << error_of(kMotor, {"plant.A=[[-1, 0], [0, -2]]", "plant.b=[1, 0]"});
  EXPECT_NE(error_of(kMotor, {"plant.b=[0, 200, 1]"}).find("plant.b"), std::string::npos);
  const std::string q = error_of(kMotor, {"controller.lqr.Q=[[1, 0], [0, -1]]"});
  EXPECT_EQ(q.rfind("controller[0] \"lqr\": Q", 0), 0u) << q;
  const std::string r = error_of(kMotor, {"controller.lqr.R=0"});
  EXPECT_EQ(r.rfind("controller[0] \"lqr\": R", 0), 0u) << r;
  EXPECT_NE(error_of(replaced(kMotor, "R = 1\n", ""))
                .find("R (the input weight, > 0) is "
                      "required for kind lqr"),
            std::string::npos);
  EXPECT_NE(error_of(kMotor, {"controller.lqr.chi=1.2"}).find("unknown key 'chi'"),
            std::string::npos);
}

}  // namespace
}  // namespace dhosmc
