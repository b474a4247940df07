// The `dhosmc simulate` command, run as a subprocess: bad input (exit 2, the key named, nothing
// written), outputs, reproducibility, divergence (exit 3).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/outputs.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::paper_toml;
using testing::read_csv;
using testing::read_file;
using testing::replaced;
using testing::run_cli;
using testing::sh_quote;
using testing::write_file;

// ---- bad input ---------------------------------------------------------------------------------

struct BadInput {
  const char* name;
  std::string toml;                 // the scenario file
  std::vector<std::string> sets;    // --set arguments
  std::vector<std::string> expect;  // substrings of stderr
};

std::string paper_with(const std::string& from, const std::string& to) {
  return replaced(paper_toml(), from, to);
}

const std::string kP =
    "P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], "
    "[1.1637, 0.3023, 0.0302]]\nchi";

// The paper's scenario with its K, P from a [design] table (examples/paper_inline.toml).
std::string inline_design_paper() {
  const std::string kp = "K = [-310.4, -91.7333, -12.0]\n" + kP.substr(0, kP.size() - 3);
  std::string t = replaced(paper_toml(), kp, "design = \"inline\"\n");
  t = replaced(t, kp, "design = \"inline\"\n");
  return replaced(t, "[[controller]]",
                  "[design]\nmethod = \"homogeneous\"\nrho = 2\n[[controller]]");
}

std::vector<BadInput> bad_inputs() {
  const std::string paper = paper_toml();
  return {
      {"UnknownKeyInFile",
       paper_with("step = 5e-3", "stepp = 5e-3"),
       {},
       {"unknown key 'simulation.stepp' — did you mean 'simulation.step'?"}},
      {"NegativeSettleDwell",
       paper,
       {"output.settle_dwell=-1"},
       {"output.settle_dwell must be a finite number >= 0"}},
      {"UnknownSection",
       paper_with("[simulation]", "[simulaton]"),
       {},
       {"unknown key 'simulaton' — did you mean 'simulation'?"}},
      {"UnknownControllerKey",
       paper_with("chi = 1.1", "chii = 1.1"),
       {},
       {"controller[0] \"delayed\"", "unknown key 'chii' — did you mean 'chi'?"}},
      {"UnknownKind",
       paper_with("\"delayed-hosmc\"", "\"delayed-hosm\""),
       {},
       {"controller[0] \"delayed\"", "did you mean \"delayed-hosmc\"?"}},
      {"MissingKind",
       paper_with("kind = \"hosmc\"\n", ""),
       {},
       {"controller[1]", "kind is required"}},
      {"KeyOfAnotherKind",
       paper,
       {"controller.hosmc.chi=1.2"},
       {"controller[1] \"hosmc\"", "chi does not apply to kind \"hosmc\""}},
      {"StringForNumber",
       paper,
       {R"(simulation.step="abc")"},
       {"simulation.step must be a number"}},
      {"StringForNumberInArray",
       paper_with("x0 = [0.1,", "x0 = [\"a\","),
       {},
       {"plant.x0[0] must be a number"}},
      {"FloatForInteger", paper, {"plant.order=3.5"}, {"plant.order must be an integer"}},
      {"BoolType", paper, {R"(output.figures="yes")"}, {"output.figures must be a boolean"}},
      {"X0Size", paper, {"plant.x0=[1, 2]"}, {"plant.x0 has 2 entries, expected 3"}},
      {"PlantANotSquare",
       paper,
       {R"(plant.kind="linear")", "plant.A=[[0, 1, 0], [0, 0, 1]]", "plant.b=[0, 0, 1]"},
       {"plant.A must be square"}},
      {"PlantUncontrollable",
       paper,
       {R"(plant.kind="linear")", "plant.A=[[-1, 0, 0], [0, -2, 0], [0, 0, -3]]",
        "plant.b=[1, 1, 0]"},
       {"plant."}},
      {"PlantBSize",
       paper,
       {R"(plant.kind="linear")", "plant.A=[[0, 1, 0], [0, 0, 1], [0, 0, 0]]", "plant.b=[0, 1]"},
       {"plant.b"}},
      {"PlantFUsesXBeyondN",
       paper,
       {R"(plant.kind="normal-form")", R"(plant.f="x4")", R"(plant.g="1")"},
       {"plant.f = \"x4\" uses x4 but the plant has order 3"}},
      {"PlantGZeroAtX0",
       paper,
       {R"(plant.kind="normal-form")", R"(plant.f="0")", R"(plant.g="x1 - 0.1")"},
       {"plant.g is 0 at plant.x0"}},
      {"PlantKeyOfAnotherKind", paper, {"plant.b=[0, 0, 1]"}, {"plant.b needs plant.kind"}},
      {"ActuatorUMaxNotPositive", paper, {"actuator.u_max=0"}, {"actuator.u_max"}},
      {"SensorQuantizationSize", paper, {"sensor.quantization=[0.1]"}, {"sensor.quantization"}},
      {"ReferenceDerivativesMissing", paper, {"reference.r=\"sin(t)\""}, {"reference.derivatives"}},
      {"ReferenceDifferentiatorUnknown",
       paper,
       {"reference.r=\"sin(t)\"", R"(reference.differentiator="levnt")"},
       {"reference.differentiator", "did you mean \"levant\"?"}},
      {"ReferenceLinearWithoutC",
       paper,
       {R"(plant.kind="linear")", "plant.A=[[0, 1, 0], [0, 0, 1], [0, 0, 0]]", "plant.b=[0, 0, 1]",
        "reference.r=\"sin(t)\"", R"(reference.differentiator="levant")"},
       {"reference.r", "plant.c"}},
      {"ReferenceOutputRelativeDegree",
       paper,
       {R"(plant.kind="linear")", "plant.A=[[0, 1, 0], [0, 0, 1], [0, 0, 0]]", "plant.b=[0, 0, 1]",
        "plant.c=[0, 1, 0]", "reference.r=\"sin(t)\"", R"(reference.differentiator="levant")"},
       {"plant.c: the output c x must have relative degree n"}},
      {"KSize",
       paper,
       {"controller.0.K=[1, 2, 3, 4]"},
       {"controller[0] \"delayed\": K has 4 entries, expected 3"}},
      {"PRows",
       paper,
       {"controller.1.P=[[1, 0], [0, 1]]"},
       {"controller[1] \"hosmc\": P is 2x2, expected 3x3"}},
      {"PCols",
       paper,
       {"controller.1.P=[[1, 0, 0], [0, 1], [0, 0, 1]]"},
       {"controller[1] \"hosmc\": P must be square", "row 1 has 2 entries"}},
      {"PNotPositiveDefinite",
       paper,
       {"controller.0.P=[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"},
       {"controller[0] \"delayed\": P is not positive definite"}},
      {"ChiAtMostOne",
       paper,
       {"controller.delayed.chi=1.0"},
       {"controller[0] \"delayed\": chi must be > 1"}},
      {"EtaNotPositive",
       paper,
       {"controller.delayed.eta=0"},
       {"controller[0] \"delayed\": eta must be > 0"}},
      {"EtaNotMultipleOfStep",
       paper,
       {"controller.delayed.eta=0.0123"},
       {"controller[0] \"delayed\": eta", "not a multiple of the step"}},
      {"StepNotPositive", paper, {"simulation.step=0"}, {"simulation.step must be"}},
      {"DurationNotPositive", paper, {"simulation.duration=-1"}, {"simulation.duration must be"}},
      {"ExpressionParseError", paper, {R"(signals.d="sin(10*t")"}, {"signals.d", "sin(10*t"}},
      {"UnknownVariable", paper, {R"(signals.w=["0", "q*2", "0"])"}, {"signals.w[1]", "q"}},
      {"DeltaNNotZero",
       paper,
       {R"(signals.delta=["0", "0", "0.1*t"])"},
       {"signals.delta[2]", "bᵀδ = 0"}},
      // First seen at t = 5.005 (the trial evaluation misses it): refused mid-run, nothing written.
      {"DeltaNNotZeroMidRun",
       paper,
       {R"x(signals.delta=["0", "0", "(t>5)*(t<6)"])x"},
       {"signals.delta[2]", "at t = 5.005", "nothing was written"}},
      {"WCount", paper, {R"(signals.w=["0", "0"])"}, {"signals.w has 2 expressions, expected 3"}},
      {"BadLet", paper, {R"(signals.let=["no assignment"])"}, {"signals.let[0]"}},
      {"LetNameOfAConstant",
       paper,
       {R"(signals.let=["_pi = 1"])"},
       {"signals.let[0]", "the name _pi is taken"}},
      {"LetNameOfAFunction", paper, {R"(signals.let=["sin = 1"])"}, {"the name sin is taken"}},
      {"LetNameTwice",
       paper,
       {R"(signals.let=["a = 1", "a = 2"])"},
       {"signals.let[1]", "the name a is taken"}},
      {"ExpressionWithTwoValues",
       paper,
       {R"(signals.d="1, 2")"},
       {"signals.d", "2 comma-separated values"}},
      {"ExpressionAssigns", paper, {R"(signals.d="t = 100")"}, {"signals.d", "'=' assigns"}},
      {"ExpressionAssignsInALet",
       paper,
       {R"x(signals.let=["a = (t = 1)"])x"},
       {"signals.let[0]", "'=' assigns"}},
      {"EmptyD", paper, {R"(signals.d="")"}, {"signals.d is empty"}},
      {"EmptyW", paper, {R"(signals.w=["0", " ", "0"])"}, {"signals.w[1] is empty"}},
      {"MethodUnknown",
       paper,
       {R"(simulation.method="rk5")"},
       {"simulation.method", "did you mean \"rk4\"?"}},
      {"EveryZero", paper, {"output.every=0"}, {"output.every must be an integer >= 1"}},
      // Range checks where the numbers are read (issue #14): the key named, nothing run.
      {"SmcGainInfinite",
       paper + "[[controller]]\nname = \"s\"\nkind = \"smc\"\nc = [1, 1, 1]\nk = inf\n",
       {},
       {"controller[2] \"s\": k must be a finite number of magnitude <= 1e150, got inf"}},
      {"X0NaN",
       paper,
       {"plant.x0=[nan, 1, 2]"},
       {"plant.x0[0] must be a finite number of magnitude <= 1e150, got nan"}},
      {"PHuge",
       paper,
       {"controller.1.P=[[1e308, 0, 0], [0, 1e308, 0], [0, 0, 1e308]]"},
       {"controller[1] \"hosmc\": P[0][0] must be a finite number of magnitude <= 1e150"}},
      {"OrderWraps", paper, {"plant.order=4294967299"}, {"plant.order", "got 4294967299"}},
      {"WorkLimitCountsSubsteps",
       paper,
       {"simulation.substeps=10000", "simulation.duration=1000"},
       {"2e+09 right-hand-side evaluations exceed the limit of 1e+09"}},
      {"DesignNotARegularFile",
       replaced(paper, "K = [-310.4, -91.7333, -12.0]\n" + kP, "design = \"/dev/zero\"\nchi"),
       {},
       {"controller[0] \"delayed\": design: design file \"/dev/zero\" is not a regular file"}},
      {"DuplicateNames",
       paper_with("name = \"hosmc\"", "name = \"delayed\""),
       {},
       {"controller[1] \"delayed\": name \"delayed\" is already used by controller[0]"}},
      {"NameNotAFileName",
       paper,
       {R"(controller.1.name="../x")"},
       {"controller[1] \"../x\": name must be a file name"}},
      {"SetWithoutEquals", paper, {"simulation.step"}, {"--set 'simulation.step'", "key=value"}},
      {"SetUnparsableValue",
       paper,
       {"simulation.method=rk4"},
       {"--set 'simulation.method=rk4'", "not a TOML value"}},
      {"SetUnknownKey",
       paper,
       {"simulation.durration=1"},
       {"unknown key 'simulation.durration' — did you mean 'simulation.duration'?"}},
      {"SetUnknownControllerName",
       paper,
       {"controller.hosmcc.v_min=1"},
       {"no controller 'hosmcc' — did you mean 'hosmc'?"}},
      {"SetControllerIndexOutOfRange", paper, {"controller.2.chi=2"}, {"no controller '2'"}},
      {"SetUnknownControllerKey",
       paper,
       {"controller.0.etaa=1"},
       {"did you mean 'controller.0.eta'?"}},
      {"TomlSyntaxError", paper_with("order = 3", "order = = 3"), {}, {"scenario.toml:2:"}},
      {"MissingDesignFile",
       replaced(paper, "K = [-310.4, -91.7333, -12.0]\n" + kP, "design = \"none.json\"\nchi"),
       {},
       {"controller[0] \"delayed\": design", "none.json"}},
      {"DesignWithK",
       paper,
       {R"(controller.0.design="g.json")"},
       {"controller[0] \"delayed\": design and K/P are exclusive"}},
      // ---- issue 5: observers, baseline controllers, discretizations ----
      {"ObserverOrderBelowNMinusOne",
       paper,
       {R"(controller.delayed.observer={kind="levant", order=1, L=2})"},
       {"controller[0] \"delayed\": observer.order must be ≥ plant.order − 1 = 2"}},
      {"ObserverOrderWithoutCoefficients",
       paper,
       {R"(controller.delayed.observer={kind="levant", order=6, L=2})"},
       {"controller[0] \"delayed\": observer.order must be in 1..5 for the standard"}},
      {"ObserverLNotPositive",
       paper,
       {R"(controller.delayed.observer={kind="levant", L=-1})"},
       {"controller[0] \"delayed\": observer.L must be a finite number > 0"}},
      {"ObserverUnknownKey",
       paper,
       {R"(controller.delayed.observer={kind="levant", ordr=2})"},
       {"controller[0] \"delayed\": unknown key 'observer.ordr' — did you mean 'observer.order'?"}},
      {"ObserverUnknownKind",
       paper,
       {R"(controller.delayed.observer={kind="levnt"})"},
       {"observer.kind = \"levnt\"", "did you mean \"levant\"?"}},
      {"ObserverWithoutKind",
       paper,
       {"controller.delayed.observer.L=2"},
       {"controller[0] \"delayed\": observer.kind is required"}},
      {"ObserverDiscretizationUnknown",
       paper,
       {R"(controller.delayed.observer={kind="levant", discretization="implicit"})"},
       {"observer.discretization = \"implicit\" is not one of explicit | taylor"}},
      {"ObserverOnSuperTwisting",
       paper + "[[controller]]\nname = \"st\"\nkind = \"super-twisting\"\nc = [1, 1, 1]\n"
               "[controller.observer]\nkind = \"levant\"\n",
       {},
       {"controller[2] \"st\": observer does not apply to kind \"super-twisting\""}},
      {"SlidingVectorSize",
       paper + "[[controller]]\nname = \"st\"\nkind = \"super-twisting\"\nc = [1, 1]\n",
       {},
       {"controller[2] \"st\": c has 2 entries, expected 3"}},
      {"SlidingVectorRelativeDegree",
       paper + "[[controller]]\nname = \"st\"\nkind = \"super-twisting\"\nc = [1, 1, 0]\n",
       {},
       {"controller[2] \"st\": c[2] must be nonzero", "relative degree one"}},
      {"SuperTwistingLNotPositive",
       paper + "[[controller]]\nname = \"st\"\nkind = \"super-twisting\"\nc = [1, 1, 1]\nL = 0\n",
       {},
       {"controller[2] \"st\": L must be a finite number > 0"}},
      {"QuasiContinuousWithoutAlpha",
       paper + "[[controller]]\nname = \"qc\"\nkind = \"quasi-continuous\"\n",
       {},
       {"controller[2] \"qc\": alpha (the amplitude, > 0) is required"}},
      {"QuasiContinuousBetasSize",
       paper +
           "[[controller]]\nname = \"qc\"\nkind = \"quasi-continuous\"\nalpha = 5\nbetas = [1]\n",
       {},
       {"controller[2] \"qc\": betas has 1 entries, expected r − 1 = 2"}},
      {"QuasiContinuousOrderTooHigh",
       replaced(replaced(paper, "order = 3\nx0 = [0.1, 1.0, 3.0]",
                         "order = 6\nx0 = [0.1, 1.0, 3.0, 0, 0, 0]"),
                "[[controller]]",
                "[[controller]]\nname = \"qc\"\nkind = \"quasi-continuous\"\n"
                "alpha = 5\n[[controller]]"),
       {R"(signals.delta=["0","0","0","0","0","0"])", R"(signals.w=["0","0","0","0","0","0"])",
        R"(controller.delayed.K=[-1,-1,-1,-1,-1,-1])"},
       {"controller[0] \"qc\": kind quasi-continuous needs plant.order (= r) in 1..5, got 6"}},
      {"TwistingNeedsOrderTwo",
       paper + "[[controller]]\nname = \"tw\"\nkind = \"twisting\"\n",
       {},
       {"controller[2] \"tw\": kind twisting needs plant.order = 2, got 3"}},
      {"TwistingR1NotAboveR2",
       "[plant]\norder = 2\nx0 = [1, 0]\n[[controller]]\nname = \"tw\"\nkind = \"twisting\"\n"
       "r1 = 1\nr2 = 2\n",
       {},
       {"controller[0] \"tw\": r1 must be > r2"}},
      {"DiscretizationUnknown",
       paper,
       {R"(controller.hosmc.discretization="implicit")"},
       {"controller[1] \"hosmc\": discretization = \"implicit\" is not one of explicit | "
        "semi-implicit"}},
      // on_nonfinite (the deploy rule for a lost measurement): a choice of the ILF laws only.
      {"OnNonfiniteUnknown",
       paper,
       {R"(controller.delayed.on_nonfinite="skip")"},
       {"controller[0] \"delayed\": on_nonfinite = \"skip\" is not one of hold | zero"}},
      {"OnNonfiniteNumber",
       paper,
       {"controller.hosmc.on_nonfinite=0"},
       {"controller[1] \"hosmc\": on_nonfinite"}},
      {"OnNonfiniteOnSmc",
       paper + "[[controller]]\nname = \"s\"\nkind = \"smc\"\nc = [1, 1, 1]\n"
               "on_nonfinite = \"zero\"\n",
       {},
       {"controller[2] \"s\": on_nonfinite does not apply to kind \"smc\""}},
      // [design] (design = "inline"): the paper's file with both K, P replaced.
      {"DesignUnknownKey", inline_design_paper(), {"design.foo=1"}, {"unknown key 'design.foo'"}},
      {"DesignKeyOfTheOtherMethod",
       inline_design_paper(),
       {"design.rho1=1"},
       {"design.rho1 needs design.method = \"lmi\""}},
      {"DesignRhoNotPositive", inline_design_paper(), {"design.rho=0"}, {"design.rho must be"}},
      {"DesignLmiRho1AtMostRho2Delta2",
       inline_design_paper(),
       {R"(design={method="lmi", rho1=0.4, rho2=0.5, delta=1})"},
       {"design.rho1 = 0.4 must exceed design.rho2*design.delta^2 = 0.5"}},
      {"DesignInlineWithoutTable",
       replaced(inline_design_paper(), "[design]\nmethod = \"homogeneous\"\nrho = 2\n", ""),
       {},
       {"controller[0] \"delayed\": design = \"inline\" needs a [design] table"}},
      {"DesignTableUnused",
       paper,
       {R"(design={method="homogeneous", rho=2})"},
       {"the [design] table is used by no controller"}},
      {"DiscretizationOnSmc",
       paper + "[[controller]]\nname = \"s\"\nkind = \"smc\"\nc = [1, 1, 1]\n"
               "discretization = \"semi-implicit\"\n",
       {},
       {"controller[2] \"s\": discretization does not apply to kind \"smc\""}},
  };
}

class SimulateBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(SimulateBadInput, ExitsTwoNamesTheKeyWritesNothing) {
  const BadInput& c = GetParam();
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", c.toml);
  std::vector<std::string> args{"simulate", (dir / "scenario.toml").string(), "--out",
                                (dir / "out").string()};
  for (const auto& s : c.sets) args.insert(args.end(), {"--set", s});
  const auto r = run_cli(args, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  for (const auto& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

INSTANTIATE_TEST_SUITE_P(Cases, SimulateBadInput, ::testing::ValuesIn(bad_inputs()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Simulate, MissingScenarioFile) {
  const auto dir = fresh_dir("");
  const auto r =
      run_cli({"simulate", (dir / "nope.toml").string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nope.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Simulate, BadInputLeavesAnExistingDirectoryUntouched) {
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  fs::create_directories(dir / "out");
  write_file(dir / "out" / "keep.txt", "keep");
  const auto r = run_cli({"simulate", (dir / "scenario.toml").string(), "--out",
                          (dir / "out").string(), "--set", "controller.0.chi=0.5"},
                         dir);
  EXPECT_EQ(r.code, 2);
  std::vector<fs::path> entries(fs::directory_iterator(dir / "out"), fs::directory_iterator{});
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(read_file(dir / "out" / "keep.txt"), "keep");
}

TEST(Simulate, OutUnderARegularFile) {
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  write_file(dir / "file", "x");
  for (const auto& out : {dir / "file", dir / "file" / "sub"}) {
    const auto r = run_cli({"simulate", (dir / "scenario.toml").string(), "--out", out.string(),
                            "--no-figures", "--set", "simulation.duration=0.05"},
                           dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_file(dir / "file"), "x");
}

TEST(Simulate, OutNotWritable) {
  if (::geteuid() == 0) GTEST_SKIP() << "root bypasses file permissions";
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const auto r =
      run_cli({"simulate", (dir / "scenario.toml").string(), "--out", (dir / "ro").string(),
               "--no-figures", "--set", "simulation.duration=0.05"},
              dir);
  fs::permissions(dir / "ro", fs::perms::owner_all);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

TEST(Simulate, OutNotWritableEvenAsRoot) {
  // /proc accepts no new files or directories, whoever runs the test.
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  for (const std::string out : {"/proc", "/proc/dhosmc_io_test/out"}) {
    const auto r = run_cli({"simulate", (dir / "scenario.toml").string(), "--out", out,
                            "--no-figures", "--set", "simulation.duration=0.05"},
                           dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--out " + out), std::string::npos) << r.err;
  }
}

TEST(Simulate, MissingGnuplotIsAClearErrorBeforeAnyOutput) {
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  const std::vector<std::string> args{"simulate", (dir / "scenario.toml").string(),
                                      "--out",    (dir / "out").string(),
                                      "--set",    "simulation.duration=0.05"};
  const auto r = run_cli(args, dir, "/usr/bin/env PATH=/nonexistent");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("gnuplot"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  auto no_fig = args;
  no_fig.push_back("--no-figures");
  EXPECT_EQ(run_cli(no_fig, dir, "/usr/bin/env PATH=/nonexistent").code, 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "delayed.csv"));
}

// ---- outputs -----------------------------------------------------------------------------------

testing::RunResult simulate(const fs::path& dir, const std::string& toml,
                            std::vector<std::string> extra) {
  write_file(dir / "scenario.toml", toml);
  std::vector<std::string> args{"simulate", (dir / "scenario.toml").string(), "--out",
                                (dir / "out").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_cli(args, dir);
}

TEST(Simulate, PaperScenarioWritesCsvMetricsAndFigures) {
  const auto dir = fresh_dir("");
  const auto r = simulate(dir, paper_toml(), {"--set", "simulation.duration=0.5"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("delayed"), std::string::npos);  // the metrics table
  EXPECT_NE(r.out.find("hosmc"), std::string::npos);
  for (const char* name : {"delayed", "hosmc"}) {
    const auto rows = read_csv(dir / "out" / (std::string(name) + ".csv"));
    ASSERT_EQ(rows.size(), 1u + 101u);  // header + round(T/h) + 1
    EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "x1", "x2", "x3", "y1", "y2", "y3", "u", "d",
                                                 "V", "Psi"}));
    EXPECT_EQ(std::strtod(rows.back()[0].c_str(), nullptr), 100 * 5e-3);
  }
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  EXPECT_EQ(m["seed"], 1);
  EXPECT_EQ(m["step"], 5e-3);
  EXPECT_EQ(m["duration"], 0.5);
  for (const char* name : {"delayed", "hosmc"}) {
    const auto& c = m["controllers"][name];
    for (const char* key : {"final_norm", "max_abs_u", "chattering", "rms_u_plus_d"})
      EXPECT_TRUE(c[key].is_number()) << name << "." << key;
    ASSERT_TRUE(c["ultimate"].is_array());
    EXPECT_EQ(c["ultimate"].size(), 3u);
    EXPECT_EQ(c["diverged"], false);
    EXPECT_FALSE(c.contains("diverged_at"));
  }
  for (const char* f : {"delayed", "hosmc", "controls"}) {
    const std::string png = read_file(dir / "out" / (std::string(f) + ".png"));
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
    const std::string svg = read_file(dir / "out" / (std::string(f) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f;
  }
}

TEST(Simulate, QuietAndNoFigures) {
  const auto dir = fresh_dir("");
  const auto r =
      simulate(dir, paper_toml(), {"--set", "simulation.duration=0.05", "--quiet", "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::exists(dir / "out" / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "delayed.png"));
  EXPECT_FALSE(fs::exists(dir / "out" / "controls.svg"));
}

TEST(Simulate, FiguresFalseInTheFile) {
  const auto dir = fresh_dir("");
  const auto r = simulate(dir, paper_toml() + "[output]\nfigures = false\nevery = 5\n",
                          {"--set", "simulation.duration=0.05", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "delayed.png"));
  EXPECT_EQ(read_csv(dir / "out" / "delayed.csv").size(), 1u + 3u);  // samples 0, 5, 10
}

TEST(Simulate, SameSeedSameBytesOtherSeedOtherBytes) {
  const auto a = fresh_dir("a"), b = fresh_dir("b"), c = fresh_dir("c");
  const std::vector<std::string> common{"--set", "simulation.duration=0.2", "--quiet",
                                        "--no-figures"};
  auto with_seed = [&](int seed) {
    auto v = common;
    v.insert(v.end(), {"--set", "simulation.seed=" + std::to_string(seed)});
    return v;
  };
  ASSERT_EQ(simulate(a, paper_toml(), with_seed(3)).code, 0);
  ASSERT_EQ(simulate(b, paper_toml(), with_seed(3)).code, 0);
  ASSERT_EQ(simulate(c, paper_toml(), with_seed(4)).code, 0);
  for (const char* f : {"delayed.csv", "hosmc.csv"}) {
    const std::string x = read_file(a / "out" / f);
    EXPECT_EQ(x, read_file(b / "out" / f)) << f;
    EXPECT_NE(x, read_file(c / "out" / f)) << f;
  }
}

TEST(Simulate, DivergingLoopExitsThreeAfterWritingEverything) {
  const auto dir = fresh_dir("");
  const std::string toml = paper_toml() + R"(
[[controller]]
name = "unstable"
kind = "linear"
K = [1, 1, 1]
)";
  const auto r =
      simulate(dir, toml, {"--set", "simulation.duration=10", "--quiet", "--no-figures"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("controller \"unstable\" diverged at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("divergence_limit"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("\"delayed\" diverged"), std::string::npos) << r.err;
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  const auto& u = m["controllers"]["unstable"];
  EXPECT_EQ(u["diverged"], true);
  ASSERT_TRUE(u["diverged_at"].is_number());
  const double t = u["diverged_at"];
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 10.0);
  EXPECT_TRUE(u["reason"].is_string());
  EXPECT_EQ(m["controllers"]["delayed"]["diverged"], false);
  // The core metrics stay numbers (settle_time and the fits may be null: undefined).
  for (const auto& [name, c] : m["controllers"].items())
    for (const char* key : {"final_norm", "max_abs_u", "chattering", "rms_u_plus_d", "u_l1"})
      EXPECT_TRUE(c[key].is_number()) << name << "." << key;
  // The other loops ran to the end; no NaN or inf in the states, outputs, controls, d.
  EXPECT_EQ(read_csv(dir / "out" / "delayed.csv").size(), 1u + 2001u);
  const auto rows = read_csv(dir / "out" / "unstable.csv");
  ASSERT_GT(rows.size(), 2u);
  EXPECT_LT(rows.size(), 2002u);
  for (std::size_t k = 1; k < rows.size(); ++k)
    for (std::size_t j = 0; j < 9; ++j)  // V and Psi are undefined (NaN) for kind linear
      ASSERT_TRUE(std::isfinite(std::strtod(rows[k][j].c_str(), nullptr))) << rows[k][j];
  EXPECT_LE(std::strtod(rows.back()[0].c_str(), nullptr), t);
}

TEST(Simulate, DivergingIlfLoopHasNoNaNAnywhere) {
  const auto dir = fresh_dir("");
  const auto r =
      simulate(dir, paper_toml(),
               {"--set", "controller.hosmc.K=[1, 1, 1]", "--set", "simulation.divergence_limit=100",
                "--set", "simulation.duration=10", "--quiet"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("controller \"hosmc\" diverged at t = "), std::string::npos) << r.err;
  // Psi is undefined for kind hosmc; every other column is finite.
  for (const auto& row : read_csv(dir / "out" / "hosmc.csv"))
    if (row[0] != "t")
      for (std::size_t j = 0; j < 10; ++j)
        ASSERT_TRUE(std::isfinite(std::strtod(row[j].c_str(), nullptr))) << row[j];
  EXPECT_TRUE(fs::exists(dir / "out" / "controls.png"));
}

// ---- figures -----------------------------------------------------------------------------------

int shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The "set yrange [lo:hi]" in force at the first `plot` command that starts with `plot`.
std::pair<double, double> yrange_at(const std::string& gp, const std::string& plot) {
  const auto at = gp.find("\n" + plot);
  if (at == std::string::npos) return {NAN, NAN};
  const auto r = gp.rfind("set yrange [", at);
  if (r == std::string::npos) return {NAN, NAN};
  const char* p = gp.c_str() + r + 12;
  char* end = nullptr;
  const double lo = std::strtod(p, &end);
  return {lo, std::strtod(end + 1, nullptr)};
}

// min and max of a CSV column (0-based).
std::pair<double, double> column_range(const fs::path& csv, std::size_t col) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : read_csv(csv))
    if (row[0] != "t") {
      const double v = std::strtod(row[col].c_str(), nullptr);
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
  return {lo, hi};
}

TEST(SimulateFigures, ScriptIsRelocatableAndDrawsPngSvgPdf) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("");
  const auto r = simulate(dir, paper_toml(), {"--set", "simulation.duration=0.5", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // gnuplot's warnings, if any, are not the user's business
  const std::string gp = read_file(dir / "out" / "figures.gp");
  // No absolute path: the only cd is to the script's own folder, computed from ARG0.
  EXPECT_EQ(gp.find("cd '"), std::string::npos) << gp.substr(0, 2000);
  EXPECT_EQ(gp.find(dir.string()), std::string::npos);
  EXPECT_NE(gp.find("cd script_dir"), std::string::npos);
  const char* figures[] = {"delayed", "hosmc", "controls", "identification", "convergence"};
  for (const char* f : figures) {
    const fs::path base = dir / "out" / f;
    EXPECT_EQ(read_file(base.string() + ".png").substr(0, 8), "\x89PNG\r\n\x1a\n") << f;
    EXPECT_NE(read_file(base.string() + ".svg").find("</svg>"), std::string::npos) << f;
    EXPECT_EQ(read_file(base.string() + ".pdf").substr(0, 5), "%PDF-") << f;
  }
  // A copy of the folder redraws where it is, the original gone: run inside it, from its
  // parent with a relative path, and from / with an absolute one.
  const fs::path copy = dir / "copy";
  fs::copy(dir / "out", copy, fs::copy_options::recursive);
  fs::remove_all(dir / "out");
  auto clear = [&] {
    for (const auto& e : fs::directory_iterator(copy))
      if (e.path().extension() != ".csv" && e.path().extension() != ".gp" &&
          e.path().extension() != ".json")
        fs::remove(e.path());
  };
  const std::string err = sh_quote((dir / "gnuplot.err").string());
  clear();
  ASSERT_EQ(shell("cd " + sh_quote(copy.string()) +
                  " && gnuplot -e \"formats='png'\" figures.gp 2>" + err),
            0)
      << read_file(dir / "gnuplot.err");
  EXPECT_TRUE(fs::exists(copy / "controls.png"));
  EXPECT_FALSE(fs::exists(copy / "controls.pdf"));  // formats='png' draws PNG only
  clear();
  ASSERT_EQ(shell("cd " + sh_quote(dir.string()) + " && gnuplot copy/figures.gp 2>" + err), 0)
      << read_file(dir / "gnuplot.err");
  for (const char* f : figures) EXPECT_TRUE(fs::exists(copy / (std::string(f) + ".pdf"))) << f;
  clear();
  ASSERT_EQ(shell("cd / && gnuplot " + sh_quote((copy / "figures.gp").string()) + " 2>" + err), 0)
      << read_file(dir / "gnuplot.err");
  for (const char* f : figures) EXPECT_TRUE(fs::exists(copy / (std::string(f) + ".png"))) << f;
  EXPECT_FALSE(fs::exists(dir / "controls.png"));
  EXPECT_FALSE(fs::exists(fs::path("/controls.png")));
}

TEST(SimulateFigures, ControllersShareYRangesThatHoldTheData) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("");
  const auto r = simulate(dir, paper_toml(), {"--set", "simulation.duration=2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string gp = read_file(dir / "out" / "figures.gp");
  // x₁, x₂, x₃ (CSV columns 2..4 for gnuplot) and u (column 8): one panel each, same range.
  for (int col : {2, 3, 4, 8}) {
    const std::string using_col = " using 1:" + std::to_string(col) + " ";
    const auto a = yrange_at(gp, "plot 'delayed.csv'" + using_col);
    const auto b = yrange_at(gp, "plot 'hosmc.csv'" + using_col);
    ASSERT_TRUE(std::isfinite(a.first) && std::isfinite(a.second)) << col;
    EXPECT_EQ(a, b) << "column " << col;
    for (const char* name : {"delayed", "hosmc"}) {
      const auto data = column_range(dir / "out" / (std::string(name) + ".csv"), col - 1);
      EXPECT_LE(a.first, data.first) << name << " column " << col;
      EXPECT_GE(a.second, data.second) << name << " column " << col;
    }
  }
  // Labels as the paper writes them, UTF-8 on a noenhanced terminal.
  for (const char* text :
       {"'delayed HOSMC (χ = 1.1, η = 0.1 s)'", "'ILF HOSMC (V_min = 0.1)'", "'t [s]'", "'x₁'",
        "'x₃'", "h = 5·10⁻³ s", "seed 1", "noenhanced", "font = 'FreeSans'"})
    EXPECT_NE(gp.find(text), std::string::npos) << text;
  // |x|, V, Ψ on log axes, zeros skipped (pos), log tics without enhanced text.
  const auto conv = gp.find("set output 'convergence.'.ext");
  ASSERT_NE(conv, std::string::npos);
  EXPECT_NE(gp.find("set logscale y", conv), std::string::npos);
  EXPECT_NE(gp.find("using 1:(pos(sqrt(column(2)**2 + column(3)**2 + column(4)**2)))", conv),
            std::string::npos);
  EXPECT_NE(gp.find("using 1:(pos(column(10)))", conv), std::string::npos);  // V
  EXPECT_NE(gp.find("using 1:(pos(column(11)))", conv), std::string::npos);  // Ψ
  EXPECT_NE(gp.find("set ytics ('10⁻", conv), std::string::npos);
  // u + d on its own figure, with the moving mean.
  EXPECT_NE(gp.find("(column(8) + column(9))"), std::string::npos);
  EXPECT_NE(gp.find("mean(column(8) + column(9))"), std::string::npos);
}

TEST(SimulateFigures, GnuplotsStderrOnlyWhenItFails) {
  const auto dir = fresh_dir("");
  write_file(dir / "scenario.toml", paper_toml());
  fs::create_directories(dir / "bin");
  const std::vector<std::string> args{
      "simulate", (dir / "scenario.toml").string(), "--out",  (dir / "out").string(),
      "--set",    "simulation.duration=0.05",       "--quiet"};
  auto fake = [&](const std::string& body) {
    write_file(dir / "bin" / "gnuplot", "#!/bin/sh\n" + body);
    fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
    return run_cli(args, dir, "/usr/bin/env PATH=" + (dir / "bin").string() + ":/usr/bin:/bin");
  };
  const auto warns = fake("echo 'warning: Skipping data file with no valid points' >&2\nexit 0\n");
  EXPECT_EQ(warns.code, 0) << warns.err;
  EXPECT_EQ(warns.err, "");
  fs::remove_all(dir / "out");
  const auto fails = fake("echo \"figures.gp line 7: something broke in $(pwd -P)\" >&2\nexit 1\n");
  EXPECT_EQ(fails.code, 4);  // an external program failed: the outputs are discarded
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_NE(fails.err.find("gnuplot failed on"), std::string::npos) << fails.err;
  EXPECT_NE(fails.err.find("line 7: something broke"), std::string::npos) << fails.err;
  // gnuplot runs in the output folder (the script's paths are relative to it).
  EXPECT_NE(fails.err.find("something broke in " + (fs::canonical(dir) / "out").string()),
            std::string::npos)
      << fails.err;
  // No gnuplot at all: the figures asked for cannot be drawn (bad input), nothing is written.
  fs::remove(dir / "bin" / "gnuplot");
  const auto missing = run_cli(args, dir, "/usr/bin/env PATH=" + (dir / "bin").string());
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("gnuplot was not found on PATH"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(SimulateFigures, ZeroStatesOneControllerAndADivergedLoop) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  // At the origin with no signals: x, u, V, Ψ are 0 throughout (nothing for a log axis).
  const auto zero = fresh_dir("zero");
  auto r = simulate(zero, paper_toml(),
                    {"--set", "plant.x0=[0, 0, 0]", "--set", R"(signals.w=["0", "0", "0"])",
                     "--set", R"(signals.d="0")", "--set", R"(signals.delta=["0", "0", "0"])",
                     "--set", "simulation.duration=0.2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(fs::exists(zero / "out" / "delayed.png"));
  EXPECT_TRUE(fs::exists(zero / "out" / "identification.pdf"));
  EXPECT_FALSE(fs::exists(zero / "out" / "convergence.png"));  // |x| = 0: no log figure
  // One controller.
  const auto one = fresh_dir("one");
  const std::string paper = paper_toml();
  r = simulate(one, paper.substr(0, paper.find("[[controller]]\nname = \"hosmc\"")),
               {"--set", "simulation.duration=0.2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"delayed.png", "controls.png", "identification.png", "convergence.png"})
    EXPECT_TRUE(fs::exists(one / "out" / f)) << f;
  // A diverged loop: drawn on its own y-scale, the others keep theirs.
  const auto div = fresh_dir("diverged");
  r = simulate(div,
               paper + "[[controller]]\nname = \"unstable\"\nkind = \"linear\"\nK = [1, 1, 1]\n",
               {"--quiet"});
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.err.find("gnuplot"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(div / "out" / "unstable.png"));
  const std::string gp = read_file(div / "out" / "figures.gp");
  EXPECT_NE(gp.find("diverged at t = "), std::string::npos);
  const auto shared = yrange_at(gp, "plot 'delayed.csv' using 1:8 ");
  EXPECT_EQ(shared, yrange_at(gp, "plot 'hosmc.csv' using 1:8 "));
  EXPECT_LT(shared.second, 1000.0);  // not stretched to the diverged loop's 10⁶
  EXPECT_GT(yrange_at(gp, "plot 'unstable.csv' using 1:8 ").second, 1000.0);
}

// ---- docs/errors.md: the catalogue of CLI error messages, checked so it cannot drift -----------

std::string catalogue_row(const std::string& name, const std::string& input, int code,
                          const std::string& err) {
  std::string msg = err.substr(0, err.find('\n'));
  for (const char* pre : {"dhosmc: error: ", "dhosmc: numerical failure: ", "dhosmc: I/O error: "})
    if (msg.rfind(pre, 0) == 0) msg = msg.substr(std::string(pre).size());
  auto cell = [](std::string s) {
    std::string out;
    for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  return "| " + name + " | `" + cell(input) + "` | " + std::to_string(code) + " | " + cell(msg) +
         " |\n";
}

// The catalogue's command lines of the subcommands with many cases: every option a case does not
// name keeps the value of a valid call, so that each row shows the one thing it breaks. An empty
// value leaves the option out.
struct SweepCall {
  std::string grid, seeds = "1", threads;
  std::vector<std::string> sets;
  std::string out = "sw";
  bool quiet = false;
};
struct CodegenCall {
  std::string design = "good.json", controller = "delayed-hosmc", chi = "1.1", eta = "0.1",
              scalar = "float", out = "gen";
};
struct TuneCall {
  std::string vary = "controller.delayed.chi=1.01:2", minimize = "chattering", subject_to,
              seeds = "2";
};
struct DesignSpecCall {
  std::string order = "3", settle = "1", box = "x1=-1:1,x2=-1:1,x3=-1:1", delta, ultimate;
};
struct CertifyNumericCall {
  std::string controller = "hosmc", chi, eta, w_sup = "0.01", d_sup = "0.01", step;
};

// head, then each option with its value, those with an empty value left out.
std::vector<std::string> command(std::vector<std::string> head,
                                 std::initializer_list<std::pair<const char*, std::string>> opts) {
  for (const auto& [name, value] : opts)
    if (!value.empty()) head.insert(head.end(), {name, value});
  return head;
}

std::vector<std::string> args_of(const SweepCall& c) {
  auto a = command({"sweep", "scenario.toml"},
                   {{"--grid", c.grid}, {"--seeds", c.seeds}, {"--threads", c.threads}});
  for (const auto& s : c.sets) a.insert(a.end(), {"--set", s});
  a.insert(a.end(), {"--out", c.out});
  if (c.quiet) a.push_back("--quiet");
  return a;
}
std::vector<std::string> args_of(const CodegenCall& c) {
  return command({"codegen", c.design}, {{"--controller", c.controller},
                                         {"--chi", c.chi},
                                         {"--eta", c.eta},
                                         {"--step", "5e-3"},
                                         {"--scalar", c.scalar},
                                         {"--out", c.out}});
}
std::vector<std::string> args_of(const TuneCall& c) {
  return command({"tune", "scenario.toml"}, {{"--vary", c.vary},
                                             {"--minimize", c.minimize},
                                             {"--subject-to", c.subject_to},
                                             {"--seeds", c.seeds},
                                             {"--out", "tn"}});
}
std::vector<std::string> args_of(const DesignSpecCall& c) {
  return command({"design", "spec"}, {{"--order", c.order},
                                      {"--u-max", "10"},
                                      {"--settle", c.settle},
                                      {"--x0-box", c.box},
                                      {"--delta", c.delta},
                                      {"--ultimate", c.ultimate},
                                      {"--out", "s.json"}});
}
std::vector<std::string> args_of(const CertifyNumericCall& c) {
  return command({"certify", "good.json", "--numeric"}, {{"--controller", c.controller},
                                                         {"--chi", c.chi},
                                                         {"--eta", c.eta},
                                                         {"--w-sup", c.w_sup},
                                                         {"--delta-sup", "0.01"},
                                                         {"--d-sup", c.d_sup},
                                                         {"--step", c.step},
                                                         {"--out", "cert.json"}});
}

// A row of the catalogue beyond simulate's scenario cases: the command line, the fault injected
// (DHOSMC_FAULT_AT, empty: none) and the exit code it must give.
struct CliCase {
  const char* name;
  std::vector<std::string> args;
  std::string fault;
  int code = 2;
};

TEST(ErrorCatalogue, MatchesDocs) {
  std::string doc =
      "# Error messages of the dhosmc program\n\n"
      "Every row was produced by running the program on the input shown (`paper.toml` is\n"
      "`examples/paper.toml`, modified as the case name says where no `--set` is shown).\n"
      "Exit code 2: bad input, nothing written; exit code 4: the system failed a write (no\n"
      "space, an I/O error), nothing partial left (the last section, with the failure injected by\n"
      "`DHOSMC_FAULT_AT`). Generated and checked by the test\n"
      "`ErrorCatalogue.MatchesDocs` (tests/apps/simulate_cli_test.cpp); regenerate with\n"
      "`DHOSMC_UPDATE_DOCS=1 build/dhosmc_tests --gtest_filter=ErrorCatalogue.*`.\n\n"
      "## simulate\n\n| case | input | exit | message |\n|---|---|---|---|\n";
  const auto dir = fresh_dir("");
  const std::string cd = "cd " + testing::sh_quote(dir.string()) + " &&";
  for (const BadInput& c : bad_inputs()) {
    write_file(dir / "scenario.toml", c.toml);
    std::vector<std::string> args{"simulate", "scenario.toml", "--out", "out"};
    std::string shown = "simulate paper.toml --out out";
    for (const auto& s : c.sets) {
      args.insert(args.end(), {"--set", s});
      shown += " --set " + s;
    }
    const auto r = run_cli(args, dir, cd);
    EXPECT_EQ(r.code, 2) << c.name;
    doc += catalogue_row(c.name, shown, r.code, r.err);
  }
  write_file(dir / "scenario.toml", paper_toml());
  write_file(dir / "bad.json", "{ \"kind\": \"lmi\", \"n\": 2 ");
  write_file(dir / "good.json", design_to_json_string(to_design(design_homogeneous(3, 2.0))));
  write_file(
      dir / "n_huge.json",
      R"({"kind": "lmi", "n": 4294967299, "K": [1, 2, 3], "P": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]})");
  write_file(
      dir / "p_huge.json",
      R"({"kind": "lmi", "n": 2, "K": [-1, -2], "P": [[1e308, 0], [0, 1e308]], "rho1": 1, "rho2": 0.5})");
  const std::vector<CliCase> others{
      {"LmiRho1AtMostRho2Delta2",
       {"design", "lmi", "--order", "3", "--rho1", "0.4", "--rho2", "0.5", "--delta", "1"}},
      {"LmiOrderOutOfRange",
       {"design", "lmi", "--order", "21", "--rho1", "1", "--rho2", "0.5", "--delta", "1"}},
      {"HomogeneousRhoNotPositive", {"design", "homogeneous", "--order", "3", "--rho", "0"}},
      {"HomogeneousX0Size", {"design", "homogeneous", "--order", "3", "--rho", "2", "--x0", "1,2"}},
      {"CertifyMissingFile", {"certify", "missing.json", "--chi", "1.1"}},
      {"CertifyMalformedFile", {"certify", "bad.json", "--chi", "1.1"}},
      {"CertifyNegativeNoiseBound", {"certify", "bad.json", "--chi", "1.1", "--w-sup", "-1"}},
      {"HomogeneousX0NaN",
       {"design", "homogeneous", "--order", "3", "--rho", "2", "--x0", "nan,1,2"}},
      {"HomogeneousOrderWraps", {"design", "homogeneous", "--order", "4294967299", "--rho", "2"}},
      {"LmiRho1Infinite",
       {"design", "lmi", "--order", "3", "--rho1", "inf", "--rho2", "0.5", "--delta", "1"}},
      {"CertifyChiHuge", {"certify", "good.json", "--chi", "1e300"}},
      {"CertifyNotARegularFile", {"certify", "/dev/zero", "--chi", "1.1"}},
      {"CertifyOrderWraps", {"certify", "n_huge.json", "--chi", "1.1"}},
      {"CertifyPHuge", {"certify", "p_huge.json", "--chi", "1.1"}},
      {"SweepSeedsOverflow", args_of(SweepCall{.seeds = "4294967299"})},
      {"SweepSeedsNotDecimal", args_of(SweepCall{.seeds = "0x10"})},
      {"SweepThreadsNegative", args_of(SweepCall{.threads = "-2"})},
      {"SweepUnknownGridKey", args_of(SweepCall{.grid = "simulation.stepp=1e-3"})},
      {"SweepEmptyGrid", args_of(SweepCall{.grid = "simulation.step="})},
      {"SweepNoSeeds", args_of(SweepCall{.seeds = "0"})},
      {"SweepTooManyRuns", args_of(SweepCall{.seeds = "200000000"})},
      {"SweepGridLineBreak", args_of(SweepCall{.grid = "plant.x0=[0.1,\n1,3],[1,1,1]"})},
      {"SweepGridRenamesController", args_of(SweepCall{.grid = "controller.0.name=\"a\",\"b\""})},
      {"SimulateMatTooLarge",
       {"simulate", "scenario.toml", "--out", "out", "--format", "mat", "--set",
        "simulation.duration=10000"}},
      {"SweepThreadsAboveLimit", args_of(SweepCall{.threads = "1000000"})},
      {"SweepDeltaNNotZeroMidRun",
       args_of(SweepCall{
           .sets = {R"x(signals.delta=["0", "0", "(t>5)*(t<6)"])x", "simulation.duration=6"},
           .quiet = true})},
      {"UnknownSubcommand", {"simulat", "scenario.toml"}},
      {"DesignPlantUncontrollable",
       {"design", "homogeneous", "--rho", "2", "--A", "[[1, 0], [0, 2]]", "--b", "[1, 0]"}},
      {"DesignPlantBadlyConditioned",
       {"design", "homogeneous", "--rho", "2", "--A", "[[0, 1e-9], [0, 0]]", "--b", "[0, 1]"}},
      {"DesignPlantNotSquare",
       {"design", "lmi", "--rho1", "1", "--rho2", "0.5", "--delta", "1", "--A", "[[0, 1, 0]]",
        "--b", "[1]"}},
      {"DesignUMaxNotPositive",
       {"design", "homogeneous", "--order", "3", "--rho", "2", "--u-max", "-5"}},
      {"CodegenMalformedDesign", args_of(CodegenCall{.design = "bad.json"})},
      {"CodegenUnknownController", args_of(CodegenCall{.controller = "pid", .chi = "", .eta = ""})},
      {"CodegenChiAtMostOne", args_of(CodegenCall{.chi = "1"})},
      {"CodegenEtaNotMultipleOfStep", args_of(CodegenCall{.eta = "0.0123", .scalar = "double"})},
      {"CodegenUnknownScalar", args_of(CodegenCall{.scalar = "half"})},
      {"CodegenOutIsAFile", args_of(CodegenCall{.out = "good.json"})},
      {"TuneUnknownVaryKey", args_of(TuneCall{.vary = "controller.delayed.chii=1:2"})},
      {"TuneReversedRange", args_of(TuneCall{.vary = "controller.delayed.chi=3:1.5"})},
      {"TuneEtaNoMultipleOfStep", args_of(TuneCall{.vary = "controller.delayed.eta=0.001:0.004"})},
      {"TuneUnknownMetric", args_of(TuneCall{.minimize = "chatering"})},
      {"TuneStrictConstraint", args_of(TuneCall{.subject_to = "ultimate_bound<0.1"})},
      {"TuneNoSeeds", args_of(TuneCall{.seeds = "0"})},
      {"DesignSpecBoxMissingState", args_of(DesignSpecCall{.box = "x1=-1:1,x2=-1:1"})},
      {"DesignSpecBoxEmptyInterval", args_of(DesignSpecCall{.box = "x1=-1:1,x2=1:1,x3=-1:1"})},
      {"DesignSpecSettleNotPositive", args_of(DesignSpecCall{.settle = "0"})},
      {"DesignSpecDeltaWithoutLmi", args_of(DesignSpecCall{.delta = "1"})},
      {"DesignSpecOrderTooLarge", args_of(DesignSpecCall{.order = "13", .box = "x1=-1:1"})},
      {"DesignSpecUltimateWithoutNoise", args_of(DesignSpecCall{.ultimate = "0.1"})},
      {"CertifyNumericUnknownController", args_of(CertifyNumericCall{.controller = "pid"})},
      {"CertifyNumericChiAtMostOne",
       args_of(CertifyNumericCall{.controller = "delayed", .chi = "1.0", .eta = "0.1"})},
      {"CertifyNumericWSupSize", args_of(CertifyNumericCall{.w_sup = "0.1,0.1"})},
      {"CertifyNumericMissingDSup", args_of(CertifyNumericCall{.d_sup = ""})},
      {"CertifyNumericStepNotPositive", args_of(CertifyNumericCall{.step = "0"})},
      {"CertifyNumericStepNotDividingEta",
       args_of(CertifyNumericCall{
           .controller = "delayed", .chi = "1.1", .eta = "0.1", .step = "0.03"})},
  };
  // The first write(2) that reaches the disk (a CSV buffer; the sweep's first append).
  const std::vector<CliCase> io{
      {"SimulateDiskFull",
       {"simulate", "scenario.toml", "--out", "out", "--no-figures"},
       "write#1:ENOSPC",
       4},
      {"SweepDiskFull", args_of(SweepCall{.out = "sw2", .quiet = true}), "write#3:ENOSPC", 4},
      {"DesignDiskFull",
       {"design", "homogeneous", "--order", "3", "--rho", "2", "--out", "d.json"},
       "write#1:ENOSPC",
       4},
  };
  const std::pair<const char*, const std::vector<CliCase>*> sections[] = {
      {"design, certify, sweep, codegen, tune", &others}, {"I/O errors", &io}};
  for (const auto& [title, cases] : sections) {
    doc +=
        std::string("\n## ") + title + "\n\n| case | input | exit | message |\n|---|---|---|---|\n";
    for (const CliCase& c : *cases) {
      const std::string fault = c.fault.empty() ? "" : "DHOSMC_FAULT_AT=" + c.fault;
      const auto r = run_cli(c.args, dir, fault.empty() ? cd : cd + " " + fault);
      EXPECT_EQ(r.code, c.code) << c.name << ": " << r.err;
      std::string shown = fault;
      for (const auto& a : c.args) shown += (shown.empty() ? "" : " ") + a;
      for (std::size_t i; (i = shown.find('\n')) != std::string::npos;) shown.replace(i, 1, "\\n");
      doc += catalogue_row(c.name, shown, r.code, r.err);
    }
  }
  const fs::path file = fs::path(DHOSMC_SOURCE_DIR) / "docs" / "errors.md";
  if (std::getenv("DHOSMC_UPDATE_DOCS")) {
    write_file(file, doc);
    GTEST_SKIP() << "wrote " << file;
  }
  EXPECT_EQ(read_file(file), doc)
      << "docs/errors.md is out of date: DHOSMC_UPDATE_DOCS=1 build/dhosmc_tests "
         "--gtest_filter=ErrorCatalogue.*";
}

}  // namespace
}  // namespace dhosmc
