// `dhosmc simulate` on the plants of issue 17, as a subprocess: what the outputs say about
// tracking (metrics of e = x − x_ref, x_ref in the CSV, |e| in the figures), the kind lqr, and
// the matched/mismatched split of a linear plant's signals, each against a hand computation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "dhosmc/io/outputs.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using namespace dhosmc::testing;  // fresh_dir, run_cli, read_csv, …

testing::RunResult simulate_file(const fs::path& dir, const std::string& file,
                                 std::vector<std::string> extra) {
  std::vector<std::string> args{"simulate", file, "--out", (dir / "out").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_cli(args, dir);
}

// The DC motor tracks r = 0.5 sin 2t with T = I, γ = 1: x_ref = (r, ṙ) = (0.5 sin 2t, cos 2t).
TEST(SimulatePlant, TrackingOutputsSayTheyAreOfTheError) {
  const auto dir = fresh_dir("");
  const auto r = simulate_file(dir, example("dc_motor.toml"),
                               {"--set", "simulation.duration=0.5", "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("state metrics of the tracking error e = x − x_ref", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("|e(T)|"), std::string::npos);
  EXPECT_EQ(r.out.find("|x(T)|"), std::string::npos);
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  EXPECT_EQ(m["of"], kTrackingErrorText);
  const auto rows = read_csv(dir / "out" / "delayed.csv");
  ASSERT_EQ(rows.size(), 1u + 501u);
  ASSERT_EQ(rows[0].size(), 11u);  // t, x1 x2, y1 y2, u d V Psi, xref1 xref2
  EXPECT_EQ(rows[0][9], "xref1");
  EXPECT_EQ(rows[0][10], "xref2");
  double e_last = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double t = std::strtod(rows[k][0].c_str(), nullptr);
    EXPECT_NEAR(std::strtod(rows[k][9].c_str(), nullptr), 0.5 * std::sin(2 * t), 1e-15) << t;
    EXPECT_NEAR(std::strtod(rows[k][10].c_str(), nullptr), std::cos(2 * t), 1e-15) << t;
    const double e1 = std::strtod(rows[k][1].c_str(), nullptr) - 0.5 * std::sin(2 * t);
    const double e2 = std::strtod(rows[k][2].c_str(), nullptr) - std::cos(2 * t);
    e_last = std::hypot(e1, e2);
  }
  // final_norm is |e(T)| of the CSV's last row, not |x(T)| (|x(0.5)| ≈ 0.6 here).
  const double final_norm = m["controllers"]["delayed"]["final_norm"];
  EXPECT_NEAR(final_norm, e_last, 1e-12 * (1 + e_last));
  const double x1 = std::strtod(rows.back()[1].c_str(), nullptr);
  const double x2 = std::strtod(rows.back()[2].c_str(), nullptr);
  EXPECT_GT(std::abs(std::hypot(x1, x2) - final_norm), 0.1);
}

TEST(SimulatePlant, LqrIsReportedAsLqrWithItsWeights) {
  const auto dir = fresh_dir("");
  const auto r = simulate_file(dir, example("dc_motor.toml"), {"--set", "simulation.duration=0.2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  EXPECT_EQ(m["controllers"]["lqr"]["kind"], "lqr");
  EXPECT_EQ(m["controllers"]["delayed"]["kind"], "delayed-hosmc");
  EXPECT_NE(r.out.find("\nlqr" + std::string(14, ' ') + "lqr "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(" linear "), std::string::npos) << r.out;
  const std::string gp = read_file(dir / "out" / "figures.gp");
  EXPECT_NE(gp.find("LQR u = −K x (Q = diag("), std::string::npos);
  EXPECT_NE(gp.find(", R = 1)"), std::string::npos);
  EXPECT_EQ(gp.find("linear feedback"), std::string::npos);
  // The tracking error in the convergence figure (x1 − xref1: CSV columns 2 and 10), labelled.
  const auto conv = gp.find("set output 'convergence.'.ext");
  ASSERT_NE(conv, std::string::npos);
  EXPECT_NE(gp.find("(column(2) - column(10))**2 + (column(3) - column(11))**2", conv),
            std::string::npos);
  EXPECT_NE(gp.find("tracking error e = x − x_ref", conv), std::string::npos);
  EXPECT_NE(gp.find("set ylabel '|e|'", conv), std::string::npos);
  // x_ref dotted in each state panel.
  EXPECT_NE(gp.find("plot 'delayed.csv' using 1:2 with lines"), std::string::npos);
  EXPECT_NE(gp.find("'delayed.csv' using 1:10 with lines lw 1.2 dt 3"), std::string::npos);
}

// A sweep reports the kind as simulate does: "lqr" in runs.csv and summary.json, every other
// kind by its own name.
TEST(SimulatePlant, SweepReportsLqrAsLqr) {
  const auto dir = fresh_dir("");
  const auto r = run_cli(
      {"sweep", example("dc_motor.toml"), "--seeds", "1", "--set", "simulation.duration=0.1",
       "--out", (dir / "sw").string(), "--quiet", "--no-figures"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(dir / "sw" / "runs.csv");
  ASSERT_EQ(rows.size(), 1u + 4u);
  std::size_t name = 0, kind = 0;
  for (std::size_t i = 0; i < rows[0].size(); ++i) {
    if (rows[0][i] == "controller") name = i;
    if (rows[0][i] == "kind") kind = i;
  }
  ASSERT_GT(kind, 0u);
  const std::map<std::string, std::string> want{{"delayed", "delayed-hosmc"},
                                                {"hosmc", "hosmc"},
                                                {"super-twisting", "super-twisting"},
                                                {"lqr", "lqr"}};
  for (std::size_t k = 1; k < rows.size(); ++k)
    EXPECT_EQ(rows[k][kind], want.at(rows[k][name])) << rows[k][name];
  const auto j = nlohmann::json::parse(read_file(dir / "sw" / "summary.json"));
  ASSERT_EQ(j["points"].size(), 1u);
  for (const auto& [c, k] : want) EXPECT_EQ(j["points"][0]["controllers"][c]["kind"], k) << c;
}

// A linear plant already in Brunovsky form (T = I, β = b_2 = 2 exactly) with δ in both
// channels: β d = 2·0.5 = 1 is matched, δ_2 = 0.2 is matched, δ_1 = 0.1 mismatched.
TEST(SimulatePlant, LinearPlantReportsTheMatchedAndMismatchedSplit) {
  const auto dir = fresh_dir("");
  write_file(dir / "s.toml", R"toml([plant]
order = 2
x0 = [1.0, 0.0]
kind = "linear"
A = [[0, 1], [-2, -3]]
b = [0, 2]

[signals]
d = "0.5"
delta = ["0.1", "0.2*(t < 0.3)"]

[simulation]
step = 1e-2
duration = 1.0

[[controller]]
name = "lin"
kind = "linear"
K = [-4, -4]
)toml");
  const auto r = simulate_file(dir, (dir / "s.toml").string(), {"--no-figures"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  const auto& sp = m["controllers"]["lin"]["signal_split"];
  EXPECT_EQ(sp["coordinates"], "z = T x");
  EXPECT_EQ(sp["matched_beta_d"], 1.0);
  EXPECT_EQ(sp["matched_T_delta_n"], 0.2);
  ASSERT_EQ(sp["mismatched_T_delta"].size(), 1u);
  EXPECT_EQ(sp["mismatched_T_delta"][0], 0.1);
  EXPECT_EQ(sp["samples"], 101);
  EXPECT_FALSE(m.contains("of"));  // no reference
  EXPECT_NE(r.out.find("\nlin" + std::string(14, ' ') + "matched 1 + 0.2, mismatched [0.1]\n"),
            std::string::npos)
      << r.out;
}

// The paper's chain: none of the new fields (its outputs stay those of before).
TEST(SimulatePlant, ChainOutputsCarryNoneOfIt) {
  const auto dir = fresh_dir("");
  write_file(dir / "s.toml", paper_toml());
  const auto r = simulate_file(dir, (dir / "s.toml").string(),
                               {"--set", "simulation.duration=0.1", "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("controller ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("|x(T)|"), std::string::npos);
  EXPECT_EQ(r.out.find("matched"), std::string::npos);
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  EXPECT_FALSE(m.contains("of"));
  EXPECT_FALSE(m["controllers"]["delayed"].contains("signal_split"));
  EXPECT_EQ(read_csv(dir / "out" / "delayed.csv")[0].size(), 11u);
}

}  // namespace
}  // namespace dhosmc
