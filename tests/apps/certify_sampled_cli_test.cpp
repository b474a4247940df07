// dhosmc certify DESIGN --numeric --step h (the sampled-data certificate): bad input exits 2
// naming the option, nothing written; a run that certifies writes r*_h ≥ the continuous r*.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::testing;  // fresh_dir, read_file, run_cli

TEST(CertifySampledCli, BadStepExits2AndACertifiedStepWritesTheBound) {
  const auto dir = fresh_dir("certify_sampled");
  const auto d = homogeneous_design_file(dir);
  const auto out = (dir / "cert.json").string();
  const std::vector<std::string> ok = {"certify", d,         "--numeric",   "--out", out,
                                       "--w-sup", "0.001",   "--delta-sup", "0",     "--d-sup",
                                       "0.05",    "--r-max", "1e9"};
  struct Case {
    std::vector<std::string> extra;
    std::string names;
  } cases[] = {
      {{"--controller", "hosmc", "--v-min", "0.1", "--step", "0"}, "--step"},
      {{"--controller", "hosmc", "--v-min", "0.1", "--step", "-1e-3"}, "--step"},
      {{"--controller", "hosmc", "--v-min", "0.1", "--step", "nan"}, "--step"},
      {{"--controller", "delayed", "--chi", "1.1", "--eta", "0.1", "--step", "1e-3"}, "--step"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = ok;
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, 2) << c.names << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.names;
  }
  // --step without --numeric.
  auto r = run_cli({"certify", d, "--chi", "1.1", "--step", "1e-3"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--step"), std::string::npos) << r.err;
  std::vector<std::string> args = ok;
  // A tiny step: the first level tried (the continuous r*) is certified, one outer run.
  for (const char* a : {"--controller", "hosmc", "--v-min", "0.1", "--step", "1e-9"})
    args.push_back(a);
  r = run_cli(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(out));
  EXPECT_EQ(j["step"].get<double>(), 1e-9);
  EXPECT_GE(j["r_star"].get<double>(), j["r_star_continuous"].get<double>());
  EXPECT_GT(j["d_extra"].get<double>(), 0.0);
  EXPECT_GE(j["x_norm_max"].get<double>(), j["x_max"][0].get<double>());
}

// The paper's design at h = 0.2 (the Euler loop with K₁ = −310.4 is far beyond its step): the
// sampled certificate must refuse, exit 3 with the reason, not claim a bound; nothing written.
TEST(CertifySampledCli, LargeStepIsRefusedWithTheReason) {
  const auto dir = fresh_dir("certify_sampled_large_step");
  const auto d = (dir / "paper.json").string();
  {
    std::ofstream f(d);
    f << R"({"kind": "homogeneous", "n": 3, "K": [-310.4, -91.7333, -12.0], "P": [[60.2035, )"
         R"(14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]})";
  }
  const auto out = (dir / "cert.json").string();
  const auto r = run_cli(
      {"certify", d, "--numeric", "--controller", "hosmc", "--v-min", "0.1", "--w-sup", "0.001",
       "--delta-sup", "0.0003,0.0005,0", "--d-sup", "0.1", "--step", "0.2", "--out", out},
      dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("--step 0.2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not ISS-certified at that size"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace dhosmc
