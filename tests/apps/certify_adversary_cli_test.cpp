// dhosmc certify DESIGN --numeric --adversary: bad input exits 2 naming the option and writes
// nothing; a certified run adds the greedy adversary's max V, below r*, and the ratio; an
// adversary above r* exits 3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../io/test_util.hpp"
#include "dhosmc/analysis/adversarial_perturbation.hpp"
#include "dhosmc/io/design_file.hpp"

namespace dhosmc {
namespace {

using namespace dhosmc::testing;  // fresh_dir, homogeneous_design_file, read_file, run_cli

TEST(CertifyAdversaryCli, BadInputExits2NamingTheOptionAndWritesNothing) {
  const auto dir = fresh_dir("certify_adversary_bad");
  const std::string d = homogeneous_design_file(dir);
  const auto out = (dir / "cert.json").string();
  const std::vector<std::string> base = {"certify",     d,      "--out",   out,   "--w-sup", "0.01",
                                         "--delta-sup", "0.01", "--d-sup", "0.01"};
  const std::vector<std::string> hosmc = {"--numeric", "--controller", "hosmc", "--adversary"};
  const std::vector<std::string> delayed = {"--numeric", "--controller", "delayed", "--chi",
                                            "1.1",       "--eta",        "0.1",     "--adversary"};
  struct Case {
    std::vector<std::string> loop, extra;
    std::string names;
  } cases[] = {
      {hosmc, {"--adversary-step", "0"}, "--adversary-step"},
      {hosmc, {"--adversary-step", "nan"}, "--adversary-step"},
      {hosmc, {"--adversary-duration", "-1"}, "--adversary-duration"},
      {hosmc, {"--adversary-duration", "1e-4", "--adversary-step", "1e-4"}, "--adversary-duration"},
      {hosmc, {"--adversary-levels", "0.1,-2"}, "--adversary-levels"},
      {hosmc, {"--adversary-levels", "inf"}, "--adversary-levels"},
      {hosmc, {"--step", "1e-3"}, "--adversary"},                   // the sampled loop
      {delayed, {"--adversary-step", "3e-4"}, "--adversary-step"},  // η/h not an integer
      {{"--numeric", "--controller", "hosmc"}, {"--adversary-step", "1e-3"}, "--adversary"},
      {{"--chi", "1.1"}, {"--adversary"}, "--adversary"},  // without --numeric
      {{"--chi", "1.1"}, {"--adversary-levels", "1"}, "--adversary"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), c.loop.begin(), c.loop.end());
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, 2) << c.names << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.names;
  }
}

// The ILF loop of the runs below: n = 2 (ρ = 1), V_min = 0.01, small sups (r* = 0.442).
std::vector<std::string> certify_args(const std::string& design, const std::string& out,
                                      const std::vector<std::string>& extra) {
  std::vector<std::string> a = {"certify", design,    "--numeric", "--controller", "hosmc",
                                "--v-min", "0.01",    "--w-sup",   "0.01",         "--delta-sup",
                                "0.01,0",  "--d-sup", "0.05",      "--out",        out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// certify with --adversary, RK4 at step h for `duration` s from V = 0.05 and 1e6 (capped at r*),
// in a fresh folder with the n = 2 design.
struct AdversaryRun {
  std::string design;
  std::filesystem::path out;
  RunResult r;
};
AdversaryRun run_adversary(const std::string& name, const std::string& h,
                           const std::string& duration) {
  const auto dir = fresh_dir(name);
  AdversaryRun a{homogeneous_design_file(dir), dir / "cert.json", {}};
  a.r = run_cli(certify_args(a.design, a.out.string(),
                             {"--adversary", "--adversary-step", h, "--adversary-duration",
                              duration, "--adversary-levels", "0.05,1e6"}),
                dir);
  return a;
}

TEST(CertifyAdversaryCli, CertifiedRunReportsTheAdversaryBelowRStar) {
  const auto [d, out, r] = run_adversary("certify_adversary_ok", "1e-3", "2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(out));
  const double r_star = j["r_star"].get<double>(), adv = j["adversarial_max_V"].get<double>();
  EXPECT_GT(adv, 0.0);
  EXPECT_LE(adv, r_star);
  EXPECT_DOUBLE_EQ(j["certified_over_adversarial"].get<double>(), r_star / adv);
  EXPECT_GT(j["adversarial_max_x_norm"].get<double>(), 0.0);
  // The level above r* was started on {V = r*} instead (the certificate's invariant set).
  ASSERT_EQ(j["adversary"]["levels"].size(), 2u);
  EXPECT_EQ(j["adversary"]["levels"][1].get<double>(), r_star);
  EXPECT_GE(j["adversary"]["steps"].get<long>(), 2 * 2 * 2000);  // + the worst equilibrium
  EXPECT_EQ(j["adversarial_max_V"].get<double>(),
            std::max(j["adversarial_greedy_max_V"].get<double>(),
                     j["adversarial_equilibrium_V"].get<double>()));
  EXPECT_NE(r.out.find("adversary: max V"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("certified r* / adversarial max V"), std::string::npos) << r.out;
}

// The refutation path: RK4 at h = 0.8, longer than the 0.44 s the loop takes from V = r* to 0
// (dV/dt = −ρ = −1 unperturbed), is no longer the loop's trajectory and ends above r*: exit 3
// with both numbers, nothing written. The V in the message is the library's adversary run with
// the CLI's settings (levels capped at r*, the analysis norm), and its r* the certificate's
// without --adversary, bit for bit.
TEST(CertifyAdversaryCli, AnAdversaryAboveRStarExits3WithBothNumbersAndWritesNothing) {
  const auto [d, out, r] = run_adversary("certify_adversary_refuted", "0.8", "3.2");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(r.out, "");
  const std::string head = "a realizable perturbation reaches V = ", mid = "certified r* = ";
  const std::size_t a = r.err.find(head), b = r.err.find(mid);
  ASSERT_NE(a, std::string::npos) << r.err;
  ASSERT_NE(b, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing written"), std::string::npos) << r.err;
  const double V = std::strtod(r.err.c_str() + a + head.size(), nullptr);
  const double r_star = std::strtod(r.err.c_str() + b + mid.size(), nullptr);
  EXPECT_GT(V, r_star);

  const auto ok = run_cli(certify_args(d, out.string(), {}), out.parent_path());
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto j = nlohmann::json::parse(read_file(out));
  EXPECT_EQ(j["r_star"].get<double>(), r_star);
  NumericCertificateOptions loop;
  loop.controller = NumericController::kHosmc;
  loop.v_min = 0.01;
  loop.w_sup = Vector::Constant(2, 0.01);
  loop.delta_sup = Vector(2);
  loop.delta_sup << 0.01, 0.0;
  loop.d_sup = 0.05;
  AdversaryOptions o;
  o.step = 0.8;
  o.duration = 3.2;
  o.levels = {0.05, r_star};
  o.P_a = Matrix(2, 2);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) o.P_a(i, k) = j["P_a"][i][k].get<double>();
  const Design design = read_design_file(d);
  const AdversarialResult adv = adversarial_perturbation(design.K, design.P, loop, o);
  EXPECT_EQ(adv.max_W, V);
  // The rest points are below r*: the message blames the step (RK4's error), not the certificate.
  EXPECT_LE(adv.equilibrium_W, r_star);
  EXPECT_NE(r.err.find("greedy runs (RK4 at --adversary-step 0.8)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the step is too coarse for this loop"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dhosmc
