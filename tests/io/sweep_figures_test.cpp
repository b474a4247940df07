// Sweep figures of a 2-D grid: what a decision needs (the spread in each cell, no map of a
// controller the grid does not touch, Theorem 3 beside the measurement) and design.* labels.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using namespace dhosmc::testing;  // fresh_dir, read_file, run_cli

bool has_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

// χ × η touch the delayed HOSMC only: the ILF HOSMC runs once per seed, so its map would be one
// colour; it gets none and its median is quoted under the delayed law's title.
TEST(SweepFigures, TwoKeysOfOneControllerMapThatControllerAndQuoteTheOther) {
  if (!has_gnuplot()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("chi_eta");
  const auto r =
      run_cli({"sweep", example("paper.toml"), "--grid", "controller.delayed.chi=1.02,1.5",
               "--grid", "controller.delayed.eta=0.02,0.5", "--seeds", "3", "--set",
               "simulation.duration=1", "--out", (dir / "out").string()},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path fig = dir / "out" / "figures";
  const std::string base = "chattering_vs_controller.delayed.chi_and_controller.delayed.eta__";
  EXPECT_GT(fs::file_size(fig / (base + "delayed.png")), 1000u);
  EXPECT_FALSE(fs::exists(fig / (base + "hosmc.png")));
  const std::string gp = read_file(fig / "sweep.gp");
  EXPECT_NE(gp.find("ILF HOSMC (V_min = 0.1) (not on the grid): "), std::string::npos);
  // The min–max over the seeds under each median (columns 5 + 3m and 7 + 3m of the .dat).
  EXPECT_NE(gp.find("cell: median and [min, max] over 3 seeds per point"), std::string::npos);
  EXPECT_NE(gp.find("'[' . cell(column("), std::string::npos);
  // The quoted median is the hosmc chattering median of summary.json (the same at every point).
  const auto at = gp.find("set output '" + base + "delayed.'");
  ASSERT_NE(at, std::string::npos);
  const std::string tag = "(not on the grid): ";
  const auto q = gp.find(tag, at);
  ASSERT_NE(q, std::string::npos);
  const double quoted = std::stod(gp.substr(q + tag.size()));
  const auto summary = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  for (const auto& point : summary.at("points")) {
    const double median =
        point.at("controllers").at("hosmc").at("metrics").at("chattering").at("median");
    EXPECT_NEAR(quoted, median, 1e-5 * median);
  }
}

// A noise-scale axis with Theorem 3's curve (paper_lmi: a certified design): beside the maps, the
// metric against that key with one median line per value of the other key and the certificate.
TEST(SweepFigures, TwoKeysWithANoiseScaleDrawTheCertificateBesideTheMeasurement) {
  if (!has_gnuplot()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("cert");
  const auto r = run_cli({"sweep", example("paper_lmi.toml"), "--grid", "signals.w_scale=0.1,1",
                          "--grid", "signals.d_scale=0.5,1", "--seeds", "2", "--set",
                          "simulation.duration=1", "--out", (dir / "out").string()},
                         dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path fig = dir / "out" / "figures";
  EXPECT_GT(fs::file_size(fig / "ultimate_bound_vs_signals.w_scale__certified.png"), 1000u);
  EXPECT_FALSE(fs::exists(fig / "ultimate_bound_vs_signals.d_scale__certified.png"));  // no curve
  const std::string gp = read_file(fig / "sweep.gp");
  EXPECT_NE(gp.find("title 'Theorem 3 certificate (delayed-lmi)'"), std::string::npos);
  EXPECT_NE(gp.find("d scale (d → scale·d) = 0.5'"), std::string::npos);
  EXPECT_NE(gp.find("d scale (d → scale·d) = 1'"), std::string::npos);
  // The log scales of that figure do not leak into the heat maps drawn after it.
  const auto at = gp.find("ultimate_bound_vs_signals.w_scale__certified.");
  ASSERT_NE(at, std::string::npos);
  const auto next = gp.find("set output", at + 1);
  if (next != std::string::npos) {
    const std::string between = gp.substr(at, next - at);
    EXPECT_NE(between.find("unset logscale x\nunset logscale y\n"), std::string::npos);
  }
}

// design.rho as an axis: labelled as the paper writes it; both controllers use the inline design.
TEST(SweepFigures, DesignRhoAxisIsLabelled) {
  if (!has_gnuplot()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("rho");
  const auto r =
      run_cli({"sweep", example("paper_inline.toml"), "--grid", "design.rho=1,2", "--seeds", "1",
               "--set", "simulation.duration=1", "--out", (dir / "out").string()},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string gp = read_file(dir / "out" / "figures" / "sweep.gp");
  EXPECT_NE(gp.find("set xlabel 'ρ of the design (dV/dt = −ρ)'"), std::string::npos);
  // Their own keys are not on the grid: the legend keeps them.
  EXPECT_NE(gp.find("title 'delayed HOSMC (χ = 1.1, η = 0.1 s)'"), std::string::npos);
  EXPECT_NE(gp.find("title 'ILF HOSMC (V_min = 0.1)'"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc
