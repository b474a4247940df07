// dhosmc certify DESIGN --numeric: bad input exits 2 naming the option, a loop that cannot be
// certified exits 3, and nothing is written then; a certified run writes the JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::testing;  // fresh_dir, homogeneous_design_file, read_file, run_cli

TEST(CertifyNumericCli, BadInputExits2NamingTheOptionAndWritesNothing) {
  const auto dir = fresh_dir("certify_numeric_bad");
  const std::string d = homogeneous_design_file(dir);
  const auto out = (dir / "cert.json").string();
  const std::vector<std::string> ok = {"certify", d,         "--numeric", "--out",
                                       out,       "--w-sup", "0.01",      "--delta-sup",
                                       "0.01",    "--d-sup", "0.01"};
  struct Case {
    std::vector<std::string> extra;
    std::string names;
  } cases[] = {
      {{"--controller", "pid"}, "--controller"},
      {{"--controller", "delayed", "--chi", "1.0", "--eta", "0.1"}, "--chi"},
      {{"--controller", "delayed", "--chi", "1.1", "--eta", "0"}, "--eta"},
      {{"--controller", "delayed", "--eta", "0.1"}, "--chi"},
      {{"--controller", "hosmc", "--v-min", "-1"}, "--v-min"},
      {{"--controller", "hosmc", "--w-sup", "0.1,0.1,0.1"}, "--w-sup"},
      {{"--controller", "hosmc", "--d-sup", "-0.5"}, "--d-sup"},
      {{"--controller", "hosmc", "--analysis", "lyapunov"}, "--analysis"},
      {{"--controller", "hosmc", "--box-budget", "0"}, "--box-budget"},
      {{"--controller", "hosmc", "--box-budget", "1e5"}, "--box-budget"},
      {{"--controller", "hosmc", "--box-budget", "4294967299"}, "--box-budget"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = ok;
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, 2) << c.names << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.names;
  }
  // A missing sup.
  const auto r = run_cli({"certify", d, "--numeric", "--controller", "hosmc", "--w-sup", "0.1",
                          "--delta-sup", "0.1", "--out", out},
                         dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--d-sup"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // --analysis is the numeric certificate's.
  const auto a =
      run_cli({"certify", d, "--chi", "1.1", "--analysis", "optimize", "--out", out}, dir);
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("--analysis"), std::string::npos) << a.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CertifyNumericCli, NotCertifiableExits3AndWritesNothing) {
  const auto dir = fresh_dir("certify_numeric_3");
  const std::string d = homogeneous_design_file(dir);
  const auto out = (dir / "cert.json").string();
  const auto r = run_cli({"certify", d, "--numeric", "--controller", "hosmc", "--w-sup", "0.01",
                          "--delta-sup", "0", "--d-sup", "100", "--out", out},
                         dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("not ISS-certified at that size"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CertifyNumericCli, CertifiedRunWritesTheJson) {
  const auto dir = fresh_dir("certify_numeric_ok");
  const std::string d = homogeneous_design_file(dir);
  const auto out = dir / "cert.json";
  const auto r =
      run_cli({"certify", d, "--numeric", "--controller", "hosmc", "--v-min", "0.01", "--w-sup",
               "0.01", "--delta-sup", "0.01,0", "--d-sup", "0.05", "--out", out.string()},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(out));
  EXPECT_GT(j["r_star"].get<double>(), 0.0);
  EXPECT_LE(j["r_lower"].get<double>(), j["r_star"].get<double>());
  EXPECT_LT(j["N_upper"].get<double>(), 0.0);
  EXPECT_EQ(j["x_max"].size(), 2u);
  EXPECT_EQ(j["analysis"], "design");  // P_a = P by default, reported
  EXPECT_EQ(j["P_a"].size(), 2u);
  EXPECT_NE(r.out.find("numeric certificate"), std::string::npos);
  // The same loop with one box per branch and bound: no level can be decided, exit 3.
  std::filesystem::remove(out);
  const auto b = run_cli(
      {"certify", d, "--numeric", "--controller", "hosmc", "--v-min", "0.01", "--w-sup", "0.01",
       "--delta-sup", "0.01,0", "--d-sup", "0.05", "--box-budget", "1", "--out", out.string()},
      dir);
  EXPECT_EQ(b.code, 3) << b.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace dhosmc
