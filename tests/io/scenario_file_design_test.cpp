// The [design] table: a design computed at load, used by the controllers with design = "inline",
// addressed by --set/--grid design.KEY.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "../io/test_util.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::testing;  // fresh_dir, paper_toml, read_csv, read_file, …

const std::string kPaperKP =
    "K = [-310.4, -91.7333, -12.0]\nP = [[60.2035, 14.0373, 1.1637], "
    "[14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]\n";

// The paper's scenario with both controllers' K, P replaced by `design = <value>` and `table`
// (e.g. a [design] table) before the controllers.
std::string with_design(const std::string& value, const std::string& table) {
  std::string text = replaced(paper_toml(), kPaperKP, "design = " + value + "\n");
  text = replaced(text, kPaperKP, "design = " + value + "\n");
  return replaced(text, "[[controller]]", table + "\n[[controller]]");
}

std::string inline_paper(const std::string& rho = "2.0") {
  return with_design("\"inline\"", "[design]\nmethod = \"homogeneous\"\nrho = " + rho + "\n");
}

// The message of the InputError that reading `text` with `sets` throws ("" if none).
std::string input_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    read_scenario_text(text, "s.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

// Through a file written by the CLI vs inline: the same K and P, bit for bit, for several ρ, and
// for ρ = 2 the paper's printed (rounded) K and P.
TEST(ScenarioDesign, InlineHomogeneousIsTheDesignCommandsFile) {
  const auto dir = fresh_dir("hom");
  for (const char* rho : {"0.5", "2", "3.7"}) {
    const auto file = dir / (std::string("d") + rho + ".json");
    const auto r = run_cli(
        {"design", "homogeneous", "--order", "3", "--rho", rho, "--out", file.string()}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    write_file(dir / "file.toml", with_design("\"" + file.filename().string() + "\"", ""));
    const Scenario from_file = read_scenario_file((dir / "file.toml").string(), {}).scenario;
    const ScenarioFile in = read_scenario_text(inline_paper(rho), (dir / "s.toml").string(), {});
    for (int c = 0; c < 2; ++c) {
      const ControllerSpec& a = from_file.controllers[c];
      const ControllerSpec& b = in.scenario.controllers[c];
      EXPECT_TRUE(same_bits(a.K, b.K)) << rho << "\n" << a.K.transpose() << "\n" << b.K.transpose();
      EXPECT_TRUE(same_bits(a.P, b.P)) << rho;
      EXPECT_EQ(b.design.kind, "homogeneous");
      ASSERT_TRUE(b.design.rho.has_value());
      EXPECT_EQ(*b.design.rho, std::stod(rho));
      EXPECT_EQ(b.design.path, std::string("[design] homogeneous rho=") + rho);
      EXPECT_TRUE(uses_inline_design(b));
      EXPECT_FALSE(uses_inline_design(a));
    }
    // The provenance is a source (sweep.json "files"), its bytes the design file's JSON.
    ASSERT_EQ(in.sources.size(), 1u);
    EXPECT_EQ(in.sources[0].first, std::string("[design] homogeneous rho=") + rho);
    EXPECT_EQ(in.sources[0].second, read_file(file));
  }
  // ρ = 2: Section 6's K and P (printed to 4-5 digits).
  const Scenario s = read_scenario_text(inline_paper(), "s.toml", {}).scenario;
  const double K[] = {-310.4, -91.7333, -12.0};
  const double P[3][3] = {
      {60.2035, 14.0373, 1.1637}, {14.0373, 3.4227, 0.3023}, {1.1637, 0.3023, 0.0302}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.controllers[0].K[i], K[i], 1e-3 * std::abs(K[i]));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(s.controllers[1].P(i, j), P[i][j], 6e-4) << i << j;
  }
}

// A linear plant (the cart-pole, n = 4): its design file was written by `design homogeneous
// --rho 0.5 --A … --b …`; [design] rho = 0.5 gives the same K and P (the chain form's design).
TEST(ScenarioDesign, LinearPlantInlineIsItsDesignFile) {
  const std::string path = std::string(DHOSMC_SOURCE_DIR) + "/examples/cart_pole.toml";
  const Scenario file = read_scenario_file(path, {}).scenario;
  std::string text = read_file(path);
  for (int i = 0; i < 2; ++i)
    text = replaced(text, "design = \"cart_pole_design.json\"", "design = \"inline\"");
  text = replaced(text, "[[controller]]",
                  "[design]\nmethod = \"homogeneous\"\nrho = 0.5\n[[controller]]");
  const Scenario in = read_scenario_text(text, path, {}).scenario;
  ASSERT_EQ(in.controllers.size(), file.controllers.size());
  int designed = 0;
  for (std::size_t c = 0; c < in.controllers.size(); ++c) {
    if (!uses_inline_design(in.controllers[c])) continue;
    ++designed;
    EXPECT_TRUE(same_bits(in.controllers[c].K, file.controllers[c].K)) << c;
    EXPECT_TRUE(same_bits(in.controllers[c].P, file.controllers[c].P)) << c;
  }
  EXPECT_EQ(designed, 2);
}

// best.toml of `dhosmc tune --vary design.rho`: the text keeps design = "inline" (not a file
// path) and reads back to the same design; the design keys are read as numbers.
TEST(ScenarioDesign, ScenarioTomlKeepsTheInlineDesign) {
  const std::string path = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_inline.toml";
  const std::string text = scenario_toml(path, {"design.rho=1.5"});
  EXPECT_NE(text.find("design = 'inline'"), std::string::npos) << text;
  const Scenario back = read_scenario_text(text, "/elsewhere/best.toml", {}).scenario;
  const Scenario direct = read_scenario_file(path, {"design.rho=1.5"}).scenario;
  EXPECT_TRUE(same_bits(back.controllers[0].K, direct.controllers[0].K));
  EXPECT_TRUE(same_bits(back.controllers[1].P, direct.controllers[1].P));
  EXPECT_EQ(scenario_number(path, {"design.rho=1.5"}, "design.rho"), 1.5);
  const std::string own = with_design("{method = \"homogeneous\", rho = 2}", "");
  const auto dir = fresh_dir("toml");
  write_file(dir / "own.toml", own);
  EXPECT_EQ(scenario_number((dir / "own.toml").string(), {"controller.hosmc.design.rho=3"},
                            "controller.hosmc.design.rho"),
            3.0);
}

TEST(ScenarioDesign, InlineLmiIsTheDesignCommandsFile) {
  const auto dir = fresh_dir("lmi");
  const auto file = dir / "lmi.json";
  const auto r = run_cli({"design", "lmi", "--order", "3", "--rho1", "1", "--rho2", "0.5",
                          "--delta", "1", "--objective", "trace", "--out", file.string()},
                         dir);
  ASSERT_EQ(r.code, 0) << r.err;
  write_file(dir / "file.toml", with_design("\"lmi.json\"", ""));
  const Scenario from_file = read_scenario_file((dir / "file.toml").string(), {}).scenario;
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario in =
      read_scenario_text(with_design("\"inline\"",
                                     "[design]\nmethod = \"lmi\"\nrho1 = 1\nrho2 = 0.5\ndelta = "
                                     "1\nobjective = \"trace\"\n"),
                         "s.toml", {})
          .scenario;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("inline LMI design at load: %.3f s\n", seconds);
  for (int c = 0; c < 2; ++c) {
    EXPECT_TRUE(same_bits(from_file.controllers[c].K, in.controllers[c].K));
    EXPECT_TRUE(same_bits(from_file.controllers[c].P, in.controllers[c].P));
    EXPECT_EQ(in.controllers[c].design.kind, "lmi");
    ASSERT_TRUE(in.controllers[c].design.T.has_value());  // the certificate's coordinates
    EXPECT_TRUE(same_bits(*from_file.controllers[c].design.T, *in.controllers[c].design.T));
    EXPECT_EQ(in.controllers[c].design.rho2, 0.5);
  }
}

// --set design.KEY reaches the table; a grid over design.rho moves both controllers, the untouched
// keys of the controllers stay, and a controller with its own K, P is shared.
TEST(ScenarioDesign, SetAndGridOverDesignRho) {
  const auto base = read_scenario_text(inline_paper(), "s.toml", {}).scenario;
  const auto one = read_scenario_text(inline_paper(), "s.toml", {"design.rho=1"}).scenario;
  const auto one_file = read_scenario_text(inline_paper("1"), "s.toml", {}).scenario;
  EXPECT_FALSE(same_bits(base.controllers[0].K, one.controllers[0].K));
  EXPECT_TRUE(same_bits(one.controllers[0].K, one_file.controllers[0].K));
  EXPECT_TRUE(same_bits(one.controllers[1].P, one_file.controllers[1].P));
  // Slower decay, smaller gains: |K_1| falls with ρ (ρ = 1 vs 2).
  EXPECT_LT(std::abs(one.controllers[0].K[0]), std::abs(base.controllers[0].K[0]));

  const auto dir = fresh_dir("grid");
  write_file(dir / "s.toml", inline_paper());
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.axes = {{"design.rho", {"0.5", "2", "0.5"}}, {"controller.delayed.chi", {"1.1", "1.5"}}};
  const auto points = load_sweep_points(spec);
  ASSERT_EQ(points.size(), 6u);
  for (const auto& p : points) {  // one design for both controllers at every point
    EXPECT_TRUE(same_bits(p.scenario.controllers[0].K, p.scenario.controllers[1].K));
    EXPECT_TRUE(same_bits(p.scenario.controllers[0].P, p.scenario.controllers[1].P));
  }
  EXPECT_TRUE(same_bits(points[0].scenario.controllers[0].K, points[4].scenario.controllers[0].K));
  EXPECT_FALSE(same_bits(points[0].scenario.controllers[0].K, points[2].scenario.controllers[0].K));
  EXPECT_TRUE(same_bits(points[2].scenario.controllers[0].K, base.controllers[0].K));
  EXPECT_EQ(points[1].scenario.controllers[0].chi, 1.5);

  // Shared: design.* touches the controllers with design = "inline" only.
  const Scenario file = read_scenario_file(spec.scenario_path, {}).scenario;
  EXPECT_EQ(shared_controllers(spec, file), (std::vector<char>{0, 0}));
  SweepSpec rho_only = spec;
  rho_only.axes = {{"design.rho", {"1", "2"}}};
  EXPECT_EQ(shared_controllers(rho_only, file), (std::vector<char>{0, 0}));
  // hosmc with its own K, P: a design.rho axis leaves it shared.
  std::string mixed = replaced(inline_paper(), "design = \"inline\"\nv_min", kPaperKP + "v_min");
  write_file(dir / "mixed.toml", mixed);
  rho_only.scenario_path = (dir / "mixed.toml").string();
  const Scenario m = read_scenario_file(rho_only.scenario_path, {}).scenario;
  ASSERT_TRUE(uses_inline_design(m.controllers[0]));
  ASSERT_FALSE(uses_inline_design(m.controllers[1]));
  EXPECT_EQ(shared_controllers(rho_only, m), (std::vector<char>{0, 1}));
  const auto mp = load_sweep_points(rho_only);
  EXPECT_FALSE(same_bits(mp[0].scenario.controllers[0].K, mp[1].scenario.controllers[0].K));
  EXPECT_TRUE(same_bits(mp[0].scenario.controllers[1].K, mp[1].scenario.controllers[1].K));
  // A grid value that breaks the design is named with its axis.
  rho_only.axes = {{"design.rho", {"1", "-2"}}};
  try {
    load_sweep_points(rho_only);
    FAIL() << "design.rho = -2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--grid design.rho: value -2"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("design.rho must be"), std::string::npos) << e.what();
  }
}

TEST(ScenarioDesign, BadKeysAreNamed) {
  const std::string ok = inline_paper();
  EXPECT_EQ(input_error(ok), "");
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string m = input_error(ok, {"design.foo=1"});
  EXPECT_TRUE(has(m, "unknown key 'design.foo'")) << m;
  m = input_error(replaced(ok, "rho = 2.0", "rho = 2.0\nfoo = 1"));
  EXPECT_TRUE(has(m, "unknown key 'design.foo'")) << m;
  m = input_error(ok, {"design.rho1=1"});  // a key of the other method
  EXPECT_TRUE(has(m, "design.rho1 needs design.method = \"lmi\"")) << m;
  m = input_error(ok, {"design.method=\"lmi\""});  // lmi without its keys; rho is not lmi's
  EXPECT_TRUE(has(m, "design.rho needs design.method = \"homogeneous\"")) << m;
  m = input_error(ok,
                  {"design.method=\"lmi\"", "design.rho1=1", "design.rho2=1", "design.delta=1"});
  EXPECT_TRUE(has(m, "design.rho")) << m;  // rho still there
  // The whole table as one value switches the method.
  m = input_error(ok, {R"(design={method="lmi", rho1=1, rho2=0.5, delta=1})"});
  EXPECT_EQ(m, "");
  m = input_error(ok, {"design=2"});
  EXPECT_TRUE(has(m, "design must be a table ([design]), got an integer (2)")) << m;
  m = input_error(replaced(ok, "rho = 2.0\n", ""));
  EXPECT_TRUE(has(m, "design.rho is required for design.method = \"homogeneous\"")) << m;
  m = input_error(replaced(ok, "method = \"homogeneous\"\n", ""));
  EXPECT_TRUE(has(m, "design.method is required")) << m;
  m = input_error(ok, {"design.method=\"hom\""});
  EXPECT_TRUE(has(m, "design.method = \"hom\" is not one of")) << m;
  m = input_error(ok, {"design.rho=0"});
  EXPECT_TRUE(has(m, "design.rho must be")) << m;
  m = input_error(ok, {"design.rho=\"2\""});
  EXPECT_TRUE(has(m, "design.rho must be a number")) << m;
  m = input_error(ok, {"design.rho=nan"});
  EXPECT_TRUE(has(m, "design.rho")) << m;
  const std::string lmi =
      with_design("\"inline\"", "[design]\nmethod = \"lmi\"\nrho1 = 0.5\nrho2 = 0.5\ndelta = 1\n");
  m = input_error(lmi);  // ϱ1 ≤ ϱ2Δ²
  EXPECT_TRUE(has(m, "design.rho1 = 0.5 must exceed design.rho2*design.delta^2 = 0.5")) << m;
  m = input_error(lmi, {"design.rho1=2", "design.objective=\"best\""});
  EXPECT_TRUE(has(m, "design.objective = \"best\" is not one of")) << m;
  m = input_error(lmi, {"design.rho1=2", "design.time_limit=0"});
  EXPECT_TRUE(has(m, "design.time_limit must be")) << m;
  // design = "inline" with no table; a table no controller uses (its keys would do nothing).
  m = input_error(with_design("\"inline\"", ""));
  EXPECT_TRUE(has(m, "controller[0] \"delayed\": design = \"inline\" needs a [design] table")) << m;
  m = input_error(paper_toml(), {"design.method=\"homogeneous\"", "design.rho=1"});
  EXPECT_TRUE(has(m, "the [design] table is used by no controller")) << m;
  m = input_error(paper_toml(), {"design.rho=1"});
  EXPECT_TRUE(has(m, "design.method is required")) << m;
  m = input_error("design = 3\n" + with_design("\"inline\"", ""));
  EXPECT_TRUE(has(m, "design must be a table ([design]), got an integer (3)")) << m;
  m = input_error(with_design("3", ""));
  EXPECT_TRUE(has(m, "controller[0] \"delayed\": design must be a design file, \"inline\"")) << m;
  m = input_error(replaced(ok, "design = \"inline\"\nchi", kPaperKP + "design = \"inline\"\nchi"));
  EXPECT_TRUE(has(m, "design and K/P are exclusive")) << m;
  // A design the closed form refuses (n = 12, ρ = 1: P not positive definite in double) is a
  // numerical failure naming the table.
  std::string x0;
  for (int i = 0; i < 12; ++i) x0 += (i ? ", " : "") + std::string("0.1");
  const std::string big =
      "[plant]\norder = 12\nx0 = [" + x0 +
      "]\n[design]\nmethod = \"homogeneous\"\nrho = 1\n[[controller]]\nkind = \"hosmc\"\n"
      "design = \"inline\"\n";
  try {
    read_scenario_text(big, "s.toml", {});
    FAIL() << "n = 12, rho = 1 accepted";
  } catch (const NumericalError& e) {
    EXPECT_TRUE(has(e.what(), "design ([design] homogeneous rho=1)")) << e.what();
  }
}

// design = {method = …} in one controller: its own design, addressed as controller.X.design.KEY.
TEST(ScenarioDesign, PerControllerTable) {
  const std::string own =
      with_design("{method = \"homogeneous\", rho = 2}", "");  // both controllers, ρ = 2
  const auto s = read_scenario_text(own, "s.toml", {}).scenario;
  const auto ref = read_scenario_text(inline_paper(), "s.toml", {}).scenario;
  for (int c = 0; c < 2; ++c) {
    EXPECT_TRUE(same_bits(s.controllers[c].K, ref.controllers[c].K));
    EXPECT_TRUE(same_bits(s.controllers[c].P, ref.controllers[c].P));
    EXPECT_EQ(s.controllers[c].design.path, "controller design table: homogeneous rho=2");
    EXPECT_FALSE(uses_inline_design(s.controllers[c]));  // design.* axes do not touch it
  }
  const auto one = read_scenario_text(own, "s.toml", {"controller.delayed.design.rho=1"}).scenario;
  const auto ref1 = read_scenario_text(inline_paper("1"), "s.toml", {}).scenario;
  EXPECT_TRUE(same_bits(one.controllers[0].K, ref1.controllers[0].K));
  EXPECT_TRUE(same_bits(one.controllers[1].K, ref.controllers[1].K));  // hosmc keeps ρ = 2
  // A whole table as one --set value.
  const auto whole = read_scenario_text(
      inline_paper(), "s.toml", {R"(controller.hosmc.design={method="homogeneous", rho=1})"});
  EXPECT_TRUE(same_bits(whole.scenario.controllers[1].K, ref1.controllers[1].K));
  EXPECT_TRUE(same_bits(whole.scenario.controllers[0].K, ref.controllers[0].K));
  auto msg = input_error(own, {"controller.delayed.design.rho1=1"});
  EXPECT_NE(msg.find("controller[0] \"delayed\": design.rho1 needs design.method = \"lmi\""),
            std::string::npos)
      << msg;
  msg = input_error(own, {"controller.hosmc.design.rho=-1"});
  EXPECT_NE(msg.find("controller[1] \"hosmc\": design.rho must be"), std::string::npos) << msg;
  msg = input_error(own, {"controller.hosmc.design.foo=1"});
  EXPECT_NE(msg.find("unknown key 'controller.hosmc.design.foo'"), std::string::npos) << msg;
  msg = input_error(inline_paper(), {"controller.hosmc.design.rho=1"});  // design is a string
  EXPECT_NE(msg.find("controller.hosmc.design is not a table"), std::string::npos) << msg;
  // Shared: controller.delayed.design.* touches delayed only.
  const auto dir = fresh_dir("own");
  write_file(dir / "s.toml", own);
  SweepSpec spec;
  spec.scenario_path = (dir / "s.toml").string();
  spec.axes = {{"controller.delayed.design.rho", {"1", "2"}}};
  EXPECT_EQ(shared_controllers(spec, s), (std::vector<char>{0, 1}));
  const auto points = load_sweep_points(spec);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_TRUE(same_bits(points[0].scenario.controllers[0].K, ref1.controllers[0].K));
  EXPECT_TRUE(same_bits(points[1].scenario.controllers[0].K, ref.controllers[0].K));
  EXPECT_TRUE(same_bits(points[0].scenario.controllers[1].K, ref.controllers[1].K));
}

// The CLI: bad design keys exit 2 naming the key, nothing written; a sweep over design.rho moves
// both loops' metrics.
TEST(ScenarioDesign, Cli) {
  const auto dir = fresh_dir("cli");
  const std::string example = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_inline.toml";
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"design.foo=1"}, {"design.rho1=1"}, {"design.rho=-1"}}) {
    const auto out = dir / "out";
    const auto r = run_cli({"simulate", example, "--out", out.string(), "--set", sets[0]}, dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(sets[0].substr(0, sets[0].find('='))), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  const auto sweep = dir / "sweep";
  const auto r =
      run_cli({"sweep", example, "--grid", "design.rho=1,2", "--set", "simulation.duration=2",
               "--seeds", "1", "--no-figures", "--out", sweep.string()},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(sweep / "runs.csv");
  ASSERT_GE(rows.size(), 5u);  // header + 2 points × 2 controllers
  const auto& h = rows[0];
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  const std::size_t u = col("max_abs_u"), ctl = col("controller"), key = col("design.rho");
  ASSERT_LT(u, h.size());
  ASSERT_LT(ctl, h.size());
  ASSERT_LT(key, h.size());
  std::map<std::string, std::map<std::string, std::string>> max_u;  // controller → ρ → max|u|
  for (std::size_t i = 1; i < rows.size(); ++i) max_u[rows[i][ctl]][rows[i][key]] = rows[i][u];
  ASSERT_EQ(max_u.size(), 2u);
  for (const auto& [name, by_rho] : max_u) {
    ASSERT_EQ(by_rho.size(), 2u) << name;
    EXPECT_NE(by_rho.at("1"), by_rho.at("2")) << name;
  }
  const std::string manifest = read_file(sweep / "sweep.json");
  EXPECT_NE(manifest.find("[design] homogeneous rho=1"), std::string::npos);
  EXPECT_NE(manifest.find("[design] homogeneous rho=2"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc
