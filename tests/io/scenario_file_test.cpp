// Scenario files: the paper's file, overrides, suggestions, design files.
#include "dhosmc/io/scenario_file.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "../io/test_util.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/input_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

using testing::fresh_dir;
using testing::paper_toml;
using testing::replaced;
using testing::write_file;

const std::string kPaperKP =
    "K = [-310.4, -91.7333, -12.0]\nP = [[60.2035, 14.0373, 1.1637], "
    "[14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]\nchi";

std::string paper_path() {
  return std::string(DHOSMC_SOURCE_DIR) + "/examples/paper.toml";
}

void expect_paper(const ScenarioFile& f) {
  const Scenario& s = f.scenario;
  EXPECT_EQ(s.order, 3);
  ASSERT_EQ(s.x0.size(), 3);
  EXPECT_EQ(s.x0[0], 0.1);
  EXPECT_EQ(s.x0[1], 1.0);
  EXPECT_EQ(s.x0[2], 3.0);
  EXPECT_EQ(s.signals.d, "sin(10*t)");
  EXPECT_EQ(s.signals.delta, (std::vector<std::string>{"0.03*sin(3*t)", "0.05*cos(5*t)", "0"}));
  EXPECT_EQ(s.signals.w, (std::vector<std::string>(3, "0.1*rand()")));
  EXPECT_EQ(s.simulation.step, 5e-3);
  EXPECT_EQ(s.simulation.duration, 10.0);
  EXPECT_EQ(s.simulation.method, Method::kEuler);
  EXPECT_EQ(s.simulation.seed, 1u);
  EXPECT_EQ(f.output.every, 1);
  EXPECT_TRUE(f.output.figures);
  ASSERT_EQ(s.controllers.size(), 2u);
  const ControllerSpec& d = s.controllers[0];
  const ControllerSpec& h = s.controllers[1];
  EXPECT_EQ(d.name, "delayed");
  EXPECT_EQ(d.kind, ControllerKind::kDelayedHosmc);
  EXPECT_EQ(h.name, "hosmc");
  EXPECT_EQ(h.kind, ControllerKind::kHosmc);
  for (const ControllerSpec* c : {&d, &h}) {
    ASSERT_EQ(c->K.size(), 3);
    EXPECT_EQ(c->K[0], -310.4);
    EXPECT_EQ(c->K[1], -91.7333);
    EXPECT_EQ(c->K[2], -12.0);
    ASSERT_EQ(c->P.rows(), 3);
    ASSERT_EQ(c->P.cols(), 3);
    EXPECT_EQ(c->P(0, 0), 60.2035);
    EXPECT_EQ(c->P(0, 1), 14.0373);
    EXPECT_EQ(c->P(1, 2), 0.3023);
    EXPECT_EQ(c->P(2, 0), 1.1637);
    EXPECT_EQ(c->P(2, 2), 0.0302);
    EXPECT_EQ(c->norm.method, NormMethod::kNewton);
  }
  EXPECT_EQ(d.chi, 1.1);
  EXPECT_EQ(d.eta, 0.1);
  EXPECT_EQ(h.v_min, 0.1);
  EXPECT_EQ(h.v_max, std::numeric_limits<double>::infinity());
}

TEST(ScenarioFile, PaperExampleLoads) {
  expect_paper(read_scenario_file(paper_path(), {}));
}

TEST(ScenarioFile, PaperTextOfTheBriefLoads) {
  const auto dir = fresh_dir("");
  write_file(dir / "paper.toml", paper_toml());
  expect_paper(read_scenario_file((dir / "paper.toml").string(), {}));
  EXPECT_EQ(load_scenario((dir / "paper.toml").string(), {}).controllers.size(), 2u);
}

TEST(ScenarioFile, OverridesNumbersArraysStringsAndControllers) {
  const ScenarioFile f = read_scenario_file(
      paper_path(),
      {"simulation.step=1e-3", "simulation.duration=2", "simulation.seed=7",
       R"(signals.w=["0","0","0"])", R"~(signals.d="cos(t)")~", R"(simulation.method="rk4")",
       "simulation.substeps=2", "plant.x0=[1, 2, 3]", "controller.0.chi=1.2",
       "controller.delayed.eta=0.05", "controller.hosmc.v_min=0.2",
       R"(controller.1.norm="bisection")", "controller.1.bisection_max_steps=30", "output.every=10",
       "output.figures=false", R"~(signals.let=["r = rand()"])~"});
  const Scenario& s = f.scenario;
  EXPECT_EQ(s.simulation.step, 1e-3);
  EXPECT_EQ(s.simulation.duration, 2.0);  // an integer where a float is expected
  EXPECT_EQ(s.simulation.seed, 7u);
  EXPECT_EQ(s.simulation.method, Method::kRk4);
  EXPECT_EQ(s.simulation.substeps, 2);
  EXPECT_EQ(s.signals.w, (std::vector<std::string>(3, "0")));
  EXPECT_EQ(s.signals.d, "cos(t)");
  EXPECT_EQ(s.signals.let, (std::vector<std::string>{"r = rand()"}));
  EXPECT_EQ(s.x0[1], 2.0);
  EXPECT_EQ(s.controllers[0].chi, 1.2);
  EXPECT_EQ(s.controllers[0].eta, 0.05);
  EXPECT_EQ(s.controllers[1].v_min, 0.2);
  EXPECT_EQ(s.controllers[1].norm.method, NormMethod::kBisection);
  EXPECT_EQ(s.controllers[1].norm.bisection_max_steps, 30);
  EXPECT_EQ(f.output.every, 10);
  EXPECT_FALSE(f.output.figures);
}

TEST(ScenarioFile, OverridesApplyInOrderAndFollowRenames) {
  const Scenario s =
      load_scenario(paper_path(), {"controller.0.chi=1.3", "controller.0.chi=1.4",
                                   R"(controller.0.name="dly")", "controller.dly.eta=0.2"});
  EXPECT_EQ(s.controllers[0].chi, 1.4);
  EXPECT_EQ(s.controllers[0].name, "dly");
  EXPECT_EQ(s.controllers[0].eta, 0.2);
}

TEST(ScenarioFile, ExpressionsMayBeNumbers) {
  const Scenario s = load_scenario(paper_path(), {"signals.d=0.5", "signals.w=[0, 0, 0.25]"});
  EXPECT_EQ(s.signals.d, "0.5");
  EXPECT_EQ(s.signals.w[2], "0.25");
}

std::string message_of(const std::vector<std::string>& overrides) {
  try {
    load_scenario(paper_path(), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioFile, SuggestsNearestNames) {
  EXPECT_EQ(nearest_name("stepp", {"step", "duration", "seed"}), "step");
  EXPECT_EQ(nearest_name("delayed-hosm", {"hosmc", "delayed-hosmc", "linear"}), "delayed-hosmc");
  EXPECT_EQ(nearest_name("zzzzzzzz", {"step", "duration"}), "");
  EXPECT_EQ(message_of({"simulation.stepp=1"}),
            "--set 'simulation.stepp=1': unknown key 'simulation.stepp' — did you mean "
            "'simulation.step'?");
  EXPECT_NE(
      message_of({"controller.delayed.chii=2"}).find("did you mean 'controller.delayed.chi'?"),
      std::string::npos);
  EXPECT_NE(message_of({R"(controller.0.kind="delayed-hosm")"})
                .find(R"(unknown kind "delayed-hosm" — did you mean "delayed-hosmc"?)"),
            std::string::npos);
  EXPECT_NE(message_of({"controller.hosm.v_min=1"}).find("did you mean 'hosmc'?"),
            std::string::npos);
  EXPECT_NE(message_of({R"(simulation.method="eulr")"}).find(R"(did you mean "euler"?)"),
            std::string::npos);
}

TEST(ScenarioFile, ControllerErrorsNameTheTable) {
  EXPECT_EQ(message_of({"controller.0.chi=1"}), R"(controller[0] "delayed": chi must be > 1)");
  EXPECT_EQ(message_of({"controller.1.K=[1, 2]"}),
            R"(controller[1] "hosmc": K has 2 entries, expected 3 (plant.order))");
}

TEST(ScenarioFile, DesignFileSuppliesKAndP) {
  const auto dir = fresh_dir("");
  write_file(dir / "gains.json",
             R"({"kind": "homogeneous", "n": 3, "K": [-310.4, -91.7333, -12.0],
                 "P": [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023],
                       [1.1637, 0.3023, 0.0302]], "rho": 2})");
  std::string text = paper_toml();
  text = replaced(text,
                  "K = [-310.4, -91.7333, -12.0]\nP = [[60.2035, 14.0373, 1.1637], "
                  "[14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]\nchi",
                  "design = \"gains.json\"\nchi");
  write_file(dir / "s.toml", text);
  const Scenario s = load_scenario((dir / "s.toml").string(), {});
  EXPECT_EQ(s.controllers[0].K[1], -91.7333);
  EXPECT_EQ(s.controllers[0].P(1, 1), 3.4227);

  write_file(dir / "bad.json",
             R"({"kind": "homogeneous", "n": 2, "K": [1, 2], "P": [[1, 0], [0, 1]]})");
  try {
    load_scenario((dir / "s.toml").string(), {R"(controller.0.design="bad.json")"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected order 3"), std::string::npos) << e.what();
  }
}

// ---- range checks where the numbers are read (issue #14) -------------------------------------

TEST(ScenarioRanges, NonFiniteNumbersAreRefusedNamingTheKey) {
  const std::string smc = "[[controller]]\nname = \"s\"\nkind = \"smc\"\nc = [1, 1, 1]\nk = inf\n";
  const auto dir = fresh_dir("");
  write_file(dir / "s.toml", paper_toml() + smc);
  try {
    load_scenario((dir / "s.toml").string(), {});
    FAIL() << "k = inf accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "controller[2] \"s\": k must be a finite number of magnitude <= 1e150, got inf");
  }
  // Every kind of number: plain keys, array entries, matrix entries, observer keys, NaN too.
  EXPECT_EQ(message_of({"plant.x0=[nan, 1, 2]"}),
            "plant.x0[0] must be a finite number of magnitude <= 1e150, got nan");
  EXPECT_EQ(message_of({"controller.0.K=[-310.4, -inf, -12]"}),
            "controller[0] \"delayed\": K[1] must be a finite number of magnitude <= 1e150, got "
            "-inf");
  EXPECT_EQ(message_of({"controller.1.P=[[1e308, 0, 0], [0, 1, 0], [0, 0, 1]]"}),
            "controller[1] \"hosmc\": P[0][0] must be a finite number of magnitude <= 1e150, got "
            "1e308");
  EXPECT_EQ(
      message_of({"controller.0.chi=inf"}),
      "controller[0] \"delayed\": chi must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(
      message_of({"controller.0.eta=nan"}),
      "controller[0] \"delayed\": eta must be a finite number of magnitude <= 1e150, got nan");
  EXPECT_EQ(message_of({"signals.w_scale=inf"}),
            "signals.w_scale must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(message_of({"simulation.step=inf"}),
            "simulation.step must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(message_of({"simulation.divergence_limit=inf"}),
            "simulation.divergence_limit must be a finite number > 0 and <= 1e150, got inf");
  EXPECT_EQ(message_of({"signals.d=inf"}),
            "signals.d must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(message_of({"controller.delayed.observer={kind=\"levant\", L=inf}"}),
            "controller[0] \"delayed\": observer.L must be a finite number > 0 and <= 1e150, got "
            "inf");
  EXPECT_EQ(message_of({"controller.delayed.observer={kind=\"levant\", lambda=[1, 2, nan]}"}),
            "controller[0] \"delayed\": observer.lambda[2] must be a finite number of magnitude <= "
            "1e150, got nan");
  EXPECT_EQ(message_of({"output.hf_cutoff=inf"}),
            "output.hf_cutoff must be a finite number > 0 and <= 1e150, got inf");
  // v_max = inf is its default (no upper limit): accepted, -inf and nan are not.
  EXPECT_EQ(load_scenario(paper_path(), {"controller.1.v_max=inf"}).controllers[1].v_max,
            std::numeric_limits<double>::infinity());
  EXPECT_NE(message_of({"controller.1.v_max=nan"}).find("v_max must be"), std::string::npos);
}

TEST(ScenarioRanges, EveryControllerKindsNumbersAreBounded) {
  const auto dir = fresh_dir("");
  const std::string order2 = "[plant]\norder = 2\nx0 = [1, 0]\n[[controller]]\n";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"kind = \"super-twisting\"\nc = [1, 1]\nk1 = inf\n", "k1 must be"},
      {"kind = \"super-twisting\"\nc = [1, 1]\nk2 = 1e200\n", "k2 must be"},
      {"kind = \"super-twisting\"\nc = [inf, 1]\n", "c[0] must be"},
      {"kind = \"twisting\"\nr1 = inf\n", "r1 must be"},
      {"kind = \"quasi-continuous\"\nalpha = inf\n", "alpha must be"},
      {"kind = \"quasi-continuous\"\nalpha = 1\nbetas = [nan]\n", "betas[0] must be"},
      {"kind = \"hosmc\"\nK = [-1, -2]\nP = [[2, 0], [0, 1]]\nv_min = -inf\n", "v_min must be"},
      {"kind = \"hosmc\"\nK = [-1, -2]\nP = [[2, 0], [0, 1]]\nbisection_tolerance = inf\n",
       "bisection_tolerance must be"},
      {"kind = \"hosmc\"\nK = [-1, -2]\nP = [[2, 0], [0, 1]]\nbisection_max_steps = 4294967299\n",
       "bisection_max_steps must be an integer >= 0 and <= 10000, got 4294967299"},
      {"kind = \"linear\"\nK = [-1, -2]\nobserver = {kind = \"levant\", order = 4294967299}\n",
       "observer.order must be an integer >= 1 and <= 20, got 4294967299"},
  };
  for (const auto& [table, expected] : cases) {
    write_file(dir / "s.toml", order2 + table);
    try {
      load_scenario((dir / "s.toml").string(), {});
      ADD_FAILURE() << "accepted: " << table;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioRanges, IntegersAreCheckedBeforeNarrowing) {
  // 2^32 + 3 would be 3 as an int.
  EXPECT_EQ(message_of({"plant.order=4294967299"}),
            "plant.order must be an integer >= 1 and <= 20, got 4294967299");
  EXPECT_EQ(message_of({"simulation.substeps=4294967297"}),
            "simulation.substeps must be an integer >= 1 and <= 10000, got 4294967297");
  EXPECT_EQ(message_of({"output.every=4294967297"}),
            "output.every must be an integer >= 1 and <= 1000000000, got 4294967297");
  EXPECT_EQ(message_of({"simulation.seed=-1"}), "simulation.seed must be an integer >= 0, got -1");
}

TEST(ScenarioRanges, TheWorkLimitCountsSubstepsAndStages) {
  // 2·10⁵ samples × 10⁴ substeps = 2·10⁹ right-hand sides: refused, though the samples are few.
  const std::string msg = message_of({"simulation.substeps=10000", "simulation.duration=1000"});
  EXPECT_NE(msg.find("(1000 / 0.005) x 10000 x 1 = 2e+09 right-hand-side evaluations exceed the "
                     "limit of 1e+09"),
            std::string::npos)
      << msg;
  // rk4 costs four right-hand sides per substep: 5·10⁸ substeps pass with euler, not with rk4.
  EXPECT_NO_THROW(
      load_scenario(paper_path(), {"simulation.substeps=2500", "simulation.duration=1000"}));
  EXPECT_NE(message_of({"simulation.substeps=2500", "simulation.duration=1000",
                        "simulation.method=\"rk4\""})
                .find("x 2500 x 4 = 2e+09 right-hand-side evaluations"),
            std::string::npos);
  // Samples alone still count (substeps = 1): 2·10⁹ samples.
  EXPECT_NE(message_of({"simulation.step=1e-9", "simulation.duration=2"}).find("exceed the limit"),
            std::string::npos);
  // The bound itself is accepted, one more substep of work is not.
  SimulationSpec s;
  s.step = 1;
  s.duration = kMaxRhsEvaluations / 4;
  s.method = Method::kRk4;
  EXPECT_NO_THROW(validate(s));
  s.duration = kMaxRhsEvaluations / 4 + 1;
  EXPECT_THROW(validate(s), dhosmc::InputError);
}

TEST(ScenarioRanges, DesignAndScenarioFilesAreBoundedReads) {
  const auto dir = fresh_dir("");
  std::string text = replaced(paper_toml(), kPaperKP, "design = \"/dev/zero\"\nchi");
  write_file(dir / "s.toml", text);
  try {
    load_scenario((dir / "s.toml").string(), {});
    FAIL() << "/dev/zero accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "controller[0] \"delayed\": design: design file \"/dev/zero\" is not a regular file "
              "(but a device, FIFO, socket or directory); inputs must be regular files of at most "
              "16 MiB (16777216 bytes)");
  }
  write_file(dir / "big.json", std::string(kMaxInputFileBytes + 1, ' '));
  text = replaced(paper_toml(), kPaperKP, "design = \"big.json\"\nchi");
  write_file(dir / "s.toml", text);
  try {
    load_scenario((dir / "s.toml").string(), {});
    FAIL() << "a 16 MiB + 1 design file accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.json\" has 16777217 bytes, more than the limit"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load_scenario("/dev/zero", {}), InputError);
  write_file(dir / "big.toml", paper_toml() + std::string(kMaxInputFileBytes, '#'));
  EXPECT_THROW(load_scenario((dir / "big.toml").string(), {}), InputError);
}

}  // namespace
}  // namespace dhosmc
