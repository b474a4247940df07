// What the program says about itself and where it says it: --version, certify's streams.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

using testing::fresh_dir;
using testing::read_file;
using testing::run_cli;

TEST(CliInfo, VersionIsTheProjectVersion) {
  const auto dir = fresh_dir("version");
  const auto r = run_cli({"--version"}, dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "dhosmc " DHOSMC_VERSION "\n");
}

TEST(CliInfo, CertifyPutsTheJsonAloneOnStdoutOrInOut) {
  const auto dir = fresh_dir("certify_streams");
  const std::string design = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi_design.json";
  const auto piped = run_cli({"certify", design, "--chi", "1.1"}, dir);
  ASSERT_EQ(piped.code, 0) << piped.err;
  auto json = nlohmann::json::parse(piped.out);  // stdout is the JSON and nothing else
  EXPECT_TRUE(json.contains("chi"));
  EXPECT_NE(piped.err.find("chi"), std::string::npos);  // the summary, beside it
  const auto file = dir / "cert.json";
  const auto written = run_cli({"certify", design, "--chi", "1.1", "--out", file.string()}, dir);
  ASSERT_EQ(written.code, 0) << written.err;
  auto json_file = nlohmann::json::parse(read_file(file));
  json.erase("solver");  // holds the solver's time
  json_file.erase("solver");
  EXPECT_EQ(json_file, json);
  EXPECT_EQ(written.out, piped.err);  // with --out, the summary on stdout
  EXPECT_EQ(written.err, "");
}

}  // namespace
}  // namespace dhosmc
