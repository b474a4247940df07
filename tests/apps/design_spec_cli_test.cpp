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

// design spec --plant: a linear plant's design in its coordinates (T, cond(T), K_x = K T,
// P_x = Tᵀ P T, the box's worst vertex in x); a chain scenario gives the file of --order byte
// for byte, a linear plant already in chain form the same K, P and rho.
TEST(DesignSpecCli, PlantScenarioInTheUsersCoordinates) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  write_file(dir / "lin.toml",
             "[plant]\nkind = \"linear\"\norder = 3\nA = [[-1, 2, 0], [0.5, -3, 1], [0, 1, 0.5]]\n"
             "b = [1, 0, 1]\nx0 = [1, 0, 0]\n");
  write_file(dir / "chain.toml", "[plant]\norder = 3\nx0 = [1, 0, 0]\n");
  write_file(dir / "shift.toml",
             "[plant]\nkind = \"linear\"\norder = 3\nA = [[0, 1, 0], [0, 0, 1], [0, 0, 0]]\n"
             "b = [0, 0, 1]\nx0 = [1, 0, 0]\n");
  const std::vector<std::string> box = {"--u-max", "50",       "--settle",
                                        "4",       "--x0-box", "x1=-1:1,x2=-0.5:0.5,x3=-2:2"};
  auto args = [&](std::vector<std::string> head, const std::string& out) {
    head.insert(head.begin(), {"design", "spec"});
    head.insert(head.end(), box.begin(), box.end());
    head.insert(head.end(), {"--out", out});
    return head;
  };
  auto r = run_cli(args({"--plant", "lin.toml"}, "lin.json"), dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cond(T) = "), std::string::npos) << r.err;
  const json j = json::parse(read_file(dir / "lin.json"));
  const json& p = j["plant"];
  Matrix T(3, 3), Px(3, 3);
  Vector Kx(3);
  for (int i = 0; i < 3; ++i) {
    Kx(i) = p["K_x"][i].get<double>();
    for (int k = 0; k < 3; ++k) {
      T(i, k) = p["T"][i][k].get<double>();
      Px(i, k) = p["P_x"][i][k].get<double>();
    }
  }
  const Design d = read_design_file((dir / "lin.json").string(), 3);
  EXPECT_GT(p["cond_T"].get<double>(), 5);
  EXPECT_NEAR((Kx - T.transpose() * d.K).norm(), 0, 1e-12 * Kx.norm());
  EXPECT_NEAR((Px - T.transpose() * d.P * T).norm(), 0, 1e-12 * Px.norm());
  // The worst vertex is in x: V(T v) there is V_max, and no other vertex exceeds it.
  const HomogeneousNorm V(d.P);
  Vector v(3);
  for (int i = 0; i < 3; ++i) v(i) = j["spec"]["V_max_vertex"][i].get<double>();
  EXPECT_EQ(V(Vector(T * v)), j["spec"]["V_max"].get<double>());
  EXPECT_LE(j["spec"]["control_bound"].get<double>(), 50);
  EXPECT_NEAR(j["spec"]["control_bound"].get<double>(),
              j["spec"]["v_bound"].get<double>() / std::abs(p["beta"].get<double>()) +
                  j["spec"]["u_plant"].get<double>(),
              1e-12 * 50);
  r = run_cli(args({"--plant", "chain.toml"}, "c.json"), dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli(args({"--order", "3"}, "o.json"), dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "c.json"), read_file(dir / "o.json"));
  r = run_cli(args({"--plant", "shift.toml"}, "s.json"), dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(read_file(dir / "s.json")), b = json::parse(read_file(dir / "o.json"));
  EXPECT_EQ(a["K"], b["K"]);
  EXPECT_EQ(a["P"], b["P"]);
  EXPECT_EQ(a["spec"]["rho"], b["spec"]["rho"]);
  EXPECT_EQ(a["spec"]["control_bound"], b["spec"]["control_bound"]);
  EXPECT_EQ(a["plant"]["cond_T"].get<double>(), 1.0);
  // Bad plants and a mismatched order: exit 2, naming --plant and the key; nothing written.
  write_file(dir / "unc.toml",
             "[plant]\nkind = \"linear\"\norder = 2\nA = [[1, 0], [0, 2]]\nb = [0, 1]\n");
  for (const auto& [a2, expect] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--plant", "unc.toml"}, "--plant unc.toml: plant."},
           {{"--plant", "missing.toml"}, "--plant missing.toml"},
           {{"--plant", "lin.toml", "--order", "2"}, "does not match the order 3"}}) {
    r = run_cli(args(a2, "bad.json"), dir, cd);
    EXPECT_EQ(r.code, 2) << expect << ": " << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "bad.json"));
  }
}

// --w-sup: the design carries Theorem 3's certified ultimate bound, the same `dhosmc certify`
// computes from the written file; --ultimate binds (exit 0) or is infeasible by how much (exit 3,
// nothing written); bad values exit 2 naming the option.
TEST(DesignSpecCli, NoiseCertifiedUltimateBoundAndCertifyAgrees) {
  const fs::path dir = fresh_dir("");
  const std::string cd = "cd " + sh_quote(dir.string()) + " &&";
  auto a = spec_args("x1=-1:1,x2=-2:2,x3=-0.5:0.5", "200", "30", "n.json");
  a.insert(a.end(), {"--w-sup", "0.01", "--ultimate", "5000"});
  auto r = run_cli(a, dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("<= --ultimate 5000  binding"), std::string::npos) << r.err;
  const json s = json::parse(read_file(dir / "n.json"))["spec"];
  EXPECT_EQ(s["binding"], "ultimate");
  const json& z = s["noise"];
  EXPECT_TRUE(z["certified"].get<bool>());
  EXPECT_LE(z["ultimate_x"].get<double>(), 5000);
  EXPECT_EQ(z["certificate"]["Delta"].get<double>(), 1e-9);
  r = run_cli({"certify", "n.json", "--chi", "1.1", "--delta", "1e-9", "--w-sup", "0.01", "--out",
               "c.json"},
              dir, cd);
  ASSERT_EQ(r.code, 0) << r.err;
  const json c = json::parse(read_file(dir / "c.json"));
  EXPECT_EQ(c["ultimate_bound"]["x"], z["ultimate_x"]);
  EXPECT_EQ(c["ultimate_bound"]["V"], z["ultimate_V"]);
  // The window that meets T = 3 cannot reach 5000.
  a = spec_args("x1=-1:1,x2=-2:2,x3=-0.5:0.5", "200", "3", "i.json");
  a.insert(a.end(), {"--w-sup", "0.01", "--ultimate", "5000"});
  r = run_cli(a, dir, cd);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("> --ultimate 5000 (by"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "i.json"));
  const std::string ok = "x1=-1:1,x2=-1:1,x3=-1:1";
  for (const auto& [extra, expect] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--ultimate", "1"}, "--ultimate needs --w-sup"},
           {{"--chi", "2"}, "--chi needs --w-sup"},
           {{"--w-sup", "-1"}, "--w-sup"},
           {{"--w-sup", "nan"}, "--w-sup"},
           {{"--w-sup", "0.1", "--chi", "1"}, "--chi"},
           {{"--w-sup", "0.1", "--ultimate", "0"}, "--ultimate"}}) {
    a = spec_args(ok, "100", "5", "o.json");
    a.insert(a.end(), extra.begin(), extra.end());
    r = run_cli(a, dir, cd);
    EXPECT_EQ(r.code, 2) << expect << ": " << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o.json"));
  }
}

}  // namespace
}  // namespace dhosmc
