// examples/compare.toml through the CLI: every loop runs to the end, the output-feedback loop
// writes its estimates x̂ (xhat1..xhat3) and they follow x.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_csv;
using testing::read_file;
using testing::run_cli;

TEST(CompareExample, RunsAndWritesTheEstimatesOfTheOutputFeedbackLoop) {
  const auto dir = fresh_dir("");
  const auto r = run_cli({"simulate", std::string(DHOSMC_SOURCE_DIR) + "/examples/compare.toml",
                          "--out", (dir / "out").string(), "--no-figures", "--quiet"},
                         dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  for (const char* name :
       {"delayed", "hosmc", "super-twisting", "quasi-continuous", "delayed-output"}) {
    ASSERT_TRUE(m["controllers"].contains(name)) << name;
    EXPECT_FALSE(m["controllers"][name]["diverged"].get<bool>()) << name;
    EXPECT_LT(m["controllers"][name]["final_norm"].get<double>(), 3.0) << name;
  }
  const auto rows = read_csv(dir / "out" / "delayed-output.csv");
  ASSERT_GT(rows.size(), 1000u);
  ASSERT_EQ(rows[0].size(), 14u);
  EXPECT_EQ(rows[0][11], "xhat1");
  EXPECT_EQ(rows[0][13], "xhat3");
  // x̂_1 tracks x_1 to the noise level 0.1 over the second half (t ≥ 5).
  double e1 = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (std::stod(rows[i][0]) >= 5.0)
      e1 = std::max(e1, std::abs(std::stod(rows[i][11]) - std::stod(rows[i][1])));
  EXPECT_LT(e1, 0.15);
  EXPECT_EQ(read_csv(dir / "out" / "delayed.csv")[0].size(), 11u);  // state feedback: no x̂
}

}  // namespace
}  // namespace dhosmc
