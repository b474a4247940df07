// `dhosmc design spec …` and `dhosmc design homogeneous|lmi … --plant SCENARIO.toml`: exit codes,
// messages naming the argument, nothing written on failure, and the JSON's spec block usable by
// read_design_file and by a scenario's design = "file.json".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../io/test_util.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace dhosmc::testing;  // fresh_dir, read_file, run_cli, sh_quote, …

std::vector<std::string> spec_args(const std::string& box, const std::string& u,
                                   const std::string& T, const std::string& out) {
  return {"design",   "spec", "--order",  "3", "--u-max", u,
          "--settle", T,      "--x0-box", box, "--out",   out};
}

TEST(DesignSpecCli, WritesTheSpecAndTheDesignIsUsable) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  auto r = run_cli(spec_args("x1=-1:1,x2=-2:2,x3=-0.5:0.5", "200", "3", "s.json"), dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("binding: settle"), std::string::npos) << r.err;
  const json j = json::parse(read_file(dir / "s.json"));
  const json& s = j["spec"];
  EXPECT_EQ(s["binding"], "settle");
  EXPECT_EQ(s["u_max"].get<double>(), 200);
  EXPECT_EQ(s["x0_box"]["x2"][0].get<double>(), -2);
  const Design d = read_design_file((dir / "s.json").string(), 3);
  EXPECT_EQ(*d.rho, s["rho"].get<double>());
  // The achieved values recomputed from the file's K and P.
  EXPECT_EQ(ilf_control_bound(d.P, d.K), s["control_bound"].get<double>());
  EXPECT_LE(s["control_bound"].get<double>(), 200);
  const HomogeneousNorm V(d.P);
  double vmax = 0;
  for (int i = 0; i < 8; ++i) {
    Vector x(3);
    x << (i & 1 ? 1 : -1), (i & 2 ? 2 : -2), (i & 4 ? 0.5 : -0.5);
    vmax = std::max(vmax, V(x));
  }
  EXPECT_EQ(vmax, s["V_max"].get<double>());
  EXPECT_LE(vmax / *d.rho, 3.0);
  // Usable by a scenario, from the box's worst vertex: |x| is small at T = 3.
  const json v = s["V_max_vertex"];
  write_file(dir / "sc.toml", "[plant]\norder = 3\nx0 = [" + v[0].dump() + ", " + v[1].dump() +
                                  ", " + v[2].dump() +
                                  "]\n[signals]\nw = [\"0\", \"0\", \"0\"]\n[simulation]\n"
                                  "step = 1e-4\nduration = 3\nmethod = \"rk4\"\n[output]\n"
                                  "figures = false\n[[controller]]\nkind = \"hosmc\"\n"
                                  "name = \"ilf\"\ndesign = \"s.json\"\n");
  r = run_cli({"simulate", "sc.toml", "--out", "run"}, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(read_file(dir / "run" / "metrics.json"))["controllers"]["ilf"];
  EXPECT_LE(m["final_norm"].get<double>(), 1e-2) << m.dump();
  const auto rows = testing::read_csv(dir / "run" / "ilf.csv");
  ASSERT_EQ(rows[0][7], "u");
  double max_u = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    max_u = std::max(max_u, std::abs(std::strtod(rows[i][7].c_str(), nullptr)));
  EXPECT_LE(max_u, s["control_bound"].get<double>() * (1 + 1e-9));
  EXPECT_GT(max_u, 0.3 * s["control_bound"].get<double>());  // the bound is not vacuous
}

TEST(DesignSpecCli, PreferSpeedBindsTheControlBound) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  auto a = spec_args("x1=-1:1,x2=-1:1,x3=-1:1", "100", "1000", "f.json");
  a.insert(a.end(), {"--prefer", "speed"});
  const auto r = run_cli(a, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = json::parse(read_file(dir / "f.json"))["spec"];
  EXPECT_EQ(s["binding"], "control");
  EXPECT_GE(s["control_bound"].get<double>(), 99);
  EXPECT_LE(s["control_bound"].get<double>(), 100);
}

TEST(DesignSpecCli, InfeasibleExitsThreeWithTheNumbers) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  const auto r = run_cli(spec_args("x1=-1:1,x2=-1:1,x3=-1:1", "10", "0.5", "i.json"), dir, cd);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("infeasible"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exceeds --u-max 10 by"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "i.json"));
}

TEST(DesignSpecCli, BadArgumentsExitTwoNamingThem) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::string ok = "x1=-1:1,x2=-1:1,x3=-1:1";
  std::vector<Case> cases = {
      {spec_args("x1=-1:1,x2=-1:1", "10", "1", "o.json"), "x3 is missing"},
      {spec_args("x1=-1:1,x2=-1:1,x4=-1:1", "10", "1", "o.json"), "\"x4\" is not a state"},
      {spec_args("x1=-1:1,x2=-1:1,y3=-1:1", "10", "1", "o.json"), "\"y3\" is not a state"},
      {spec_args("x1=-1:1,x2=1:1,x3=-1:1", "10", "1", "o.json"), "--x0-box x2: lo < hi"},
      {spec_args("x1=-1:1,x2=2:1,x3=-1:1", "10", "1", "o.json"), "--x0-box x2: lo < hi"},
      {spec_args("x1=-1:1,x1=-1:1,x3=-1:1", "10", "1", "o.json"), "x1 is given twice"},
      {spec_args("x1=-1,x2=-1:1,x3=-1:1", "10", "1", "o.json"), "xK=lo:hi"},
      {spec_args("x1=a:1,x2=-1:1,x3=-1:1", "10", "1", "o.json"), "--x0-box x1 lo"},
      {spec_args("x1=-1:nan,x2=-1:1,x3=-1:1", "10", "1", "o.json"), "--x0-box x1 hi"},
      {spec_args(ok, "0", "1", "o.json"), "--u-max"},
      {spec_args(ok, "-3", "1", "o.json"), "--u-max"},
      {spec_args(ok, "10", "0", "o.json"), "--settle"},
  };
  auto with = [&](std::vector<std::string> a, std::vector<std::string> extra) {
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  cases.push_back(
      {with(spec_args(ok, "10", "1", "o.json"), {"--delta", "1"}), "--delta needs --method lmi"});
  cases.push_back({with(spec_args(ok, "10", "1", "o.json"), {"--method", "lmi"}), "--delta"});
  cases.push_back({with(spec_args(ok, "10", "1", "o.json"), {"--method", "lqr"}), "--method"});
  cases.push_back({with(spec_args(ok, "10", "1", "o.json"), {"--prefer", "fast"}), "--prefer"});
  cases.push_back({{"design", "spec", "--order", "13", "--u-max", "1", "--settle", "1", "--x0-box",
                    "x1=-1:1", "--out", "o.json"},
                   "--order must be in 1..12 for design spec"});
  for (const Case& c : cases) {
    const auto r = run_cli(c.args, dir, cd);
    EXPECT_EQ(r.code, 2) << c.expect << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o.json")) << c.expect;
  }
}

// --plant reads only the [plant] table: a scenario whose controller names a design file that
// does not exist yet (the one being made) is fine; a linear plant gives what --A/--b give.
TEST(DesignPlantCli, ReadsOnlyThePlantTable) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  write_file(dir / "motor.toml",
             "[plant]\nkind = \"linear\"\norder = 2\nA = [[0, 1], [0, -20]]\nb = [0, 40]\n"
             "x0 = [0.1, 0]\n[[controller]]\nkind = \"hosmc\"\ndesign = \"not_yet.json\"\n");
  auto r = run_cli(
      {"design", "homogeneous", "--rho", "2", "--plant", "motor.toml", "--out", "p.json"}, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"design", "homogeneous", "--rho", "2", "--A", "[[0, 1], [0, -20]]", "--b", "[0, 40]",
               "--out", "q.json"},
              dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "p.json"), read_file(dir / "q.json"));
  EXPECT_TRUE(json::parse(read_file(dir / "p.json")).contains("plant"));
  // --u-max applies to the plant's u.
  r = run_cli({"design", "lmi", "--rho1", "1", "--rho2", "0.5", "--delta", "1", "--plant",
               "motor.toml", "--u-max", "1e-3", "--out", "l.json"},
              dir, cd);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("ILF part of u"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "l.json"));

  // A chain (and the paper's scenario) gives the design of --order.
  write_file(dir / "chain.toml", "[plant]\norder = 3\nx0 = [1, 0, 0]\n");
  r = run_cli({"design", "homogeneous", "--rho", "2", "--plant", "chain.toml", "--out", "c.json"},
              dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"design", "homogeneous", "--rho", "2", "--order", "3", "--out", "o.json"}, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "c.json"), read_file(dir / "o.json"));
}

TEST(DesignPlantCli, BadPlantExitsTwoNamingPlantAndTheKey) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  write_file(dir / "bad.toml",
             "[plant]\nkind = \"linear\"\norder = 2\nA = [[0, 1, 2], [0, -20, 1]]\n"
             "b = [0, 40]\n");
  write_file(dir / "unc.toml",
             "[plant]\nkind = \"linear\"\norder = 2\nA = [[1, 0], [0, 2]]\nb = [0, 1]\n");
  write_file(dir / "typo.toml", "[plant]\norder = 2\nAA = 1\n");
  write_file(dir / "ok.toml", "[plant]\norder = 2\n");
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"design", "homogeneous", "--rho", "1", "--plant", "bad.toml", "--out", "o.json"},
       "--plant bad.toml: plant.A"},
      {{"design", "homogeneous", "--rho", "1", "--plant", "unc.toml", "--out", "o.json"},
       "--plant unc.toml: plant."},
      {{"design", "homogeneous", "--rho", "1", "--plant", "typo.toml", "--out", "o.json"},
       "--plant typo.toml: "},
      {{"design", "homogeneous", "--rho", "1", "--plant", "missing.toml", "--out", "o.json"},
       "--plant missing.toml"},
      {{"design", "homogeneous", "--rho", "1", "--plant", "ok.toml", "--order", "3", "--out",
        "o.json"},
       "does not match the order 2 of --plant ok.toml"},
      {{"design", "homogeneous", "--rho", "1", "--plant", "ok.toml", "--A", "[[0]]", "--b", "[1]",
        "--out", "o.json"},
       "--plant excludes --A"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args, dir, cd);
    EXPECT_EQ(r.code, 2) << c.expect << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o.json")) << c.expect;
  }
}

}  // namespace
}  // namespace dhosmc
