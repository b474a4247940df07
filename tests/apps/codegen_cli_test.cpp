// `dhosmc codegen` from the command line: the three files or, on bad input, a message naming
// the argument, exit 2 and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "../io/test_util.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/io/design_file.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_file;
using testing::run_cli;
using testing::write_file;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("cli.", 0) != 0)  // run_cli's own output
      names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> paper_args(const std::string& design, const std::string& out) {
  return {"codegen", design,   "--controller", "delayed-hosmc", "--chi", "1.1",   "--eta",
          "0.1",     "--step", "5e-3",         "--scalar",      "float", "--out", out};
}

/// args with the value of `option` replaced (or the option appended when absent).
std::vector<std::string> with(std::vector<std::string> args, const std::string& option,
                              const std::string& value) {
  const auto it = std::find(args.begin(), args.end(), option);
  if (it == args.end()) {
    args.insert(args.end(), {option, value});
  } else {
    *(it + 1) = value;
  }
  return args;
}

std::vector<std::string> without(std::vector<std::string> args, const std::string& option) {
  const auto it = std::find(args.begin(), args.end(), option);
  if (it != args.end()) args.erase(it, it + 2);
  return args;
}

class CodegenCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("");
    write_file(dir_ / "d.json", design_to_json_string(to_design(design_homogeneous(3, 2.0))));
  }
  fs::path dir_;
};

TEST_F(CodegenCli, WritesTheThreeFilesAndNothingElse) {
  auto r =
      run_cli(paper_args("d.json", "gen"), dir_, "cd " + testing::sh_quote(dir_.string()) + " &&");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(listing(dir_ / "gen"),
            (std::vector<std::string>{"dhosmc_ctrl.c", "dhosmc_ctrl.h", "dhosmc_ctrl_vectors.h"}));
  // --name; an existing folder keeps its other files.
  write_file(dir_ / "gen" / "notes.txt", "mine");
  r = run_cli(with(paper_args("d.json", "gen"), "--name", "pitch"), dir_,
              "cd " + testing::sh_quote(dir_.string()) + " &&");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(listing(dir_ / "gen"),
            (std::vector<std::string>{"dhosmc_ctrl.c", "dhosmc_ctrl.h", "dhosmc_ctrl_vectors.h",
                                      "notes.txt", "pitch.c", "pitch.h", "pitch_vectors.h"}));
  EXPECT_NE(read_file(dir_ / "gen" / "pitch.h").find("unsigned pitch_step(pitch_state* st"),
            std::string::npos);
  // hosmc with its own options.
  std::vector<std::string> h = without(without(paper_args("d.json", "h"), "--chi"), "--eta");
  h = with(with(with(h, "--controller", "hosmc"), "--v-min", "0.1"), "--scalar", "double");
  r = run_cli(h, dir_, "cd " + testing::sh_quote(dir_.string()) + " &&");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(read_file(dir_ / "h" / "dhosmc_ctrl.c").find("dhosmc_ctrl_k_hosmc_step"),
            std::string::npos);
}

struct Bad {
  const char* name;
  std::vector<std::string> args;
  const char* names;  // what the message must name
};

std::vector<Bad> bad_inputs() {
  const auto base = paper_args("d.json", "out");
  return {
      {"MissingDesign", paper_args("missing.json", "out"), "missing.json"},
      {"MalformedDesign", paper_args("bad.json", "out"), "bad.json"},
      {"WrongOrderDesign", paper_args("order.json", "out"), "order.json"},  // K of 3, 4×4 P
      {"DesignNotANorm", paper_args("notpd.json", "out"), "notpd.json"},
      {"UnknownController", with(base, "--controller", "delayed-hosm"), "--controller"},
      {"ChiOne", with(base, "--chi", "1"), "--chi"},
      {"ChiBelowOne", with(base, "--chi", "0.5"), "--chi"},
      {"ChiOneInFloat", with(base, "--chi", "1.00000001"), "--chi"},
      {"ChiNaN", with(base, "--chi", "nan"), "--chi"},
      {"EtaNotMultiple", with(base, "--eta", "0.0123"), "--eta"},
      {"EtaZero", with(base, "--eta", "0"), "--eta"},
      {"EtaNegative", with(base, "--eta", "-0.1"), "--eta"},
      {"EtaBelowStep", with(base, "--eta", "0.001"), "--eta"},
      {"EtaWindowTooLong", with(base, "--eta", "1e5"), "--eta"},
      {"EtaMissing", without(base, "--eta"), "--eta"},
      {"StepZero", with(base, "--step", "0"), "--step"},
      {"StepNotANumber", with(base, "--step", "abc"), "--step"},
      {"PsiMinNegative", with(base, "--psi-min", "-1"), "--psi-min"},
      {"UMaxZero", with(base, "--u-max", "0"), "--u-max"},
      {"DiscretizationConsistent", with(base, "--discretization", "consistent"),
       "--discretization consistent"},
      {"DiscretizationUnknown", with(base, "--discretization", "implicit"), "--discretization"},
      {"DiscretizationContradicted",
       [&] {
         auto a = with(base, "--discretization", "explicit");
         a.push_back("--semi-implicit");
         return a;
       }(),
       "--discretization"},
      {"VMinForDelayed", with(base, "--v-min", "0.1"), "--v-min"},
      {"ChiForHosmc", with(base, "--controller", "hosmc"), "--chi"},
      {"UnknownScalar", with(base, "--scalar", "half"), "--scalar"},
      {"UnknownOnNonfinite", with(base, "--on-nonfinite", "nan"), "--on-nonfinite"},
      {"NameNotAnIdentifier", with(base, "--name", "../x"), "--name"},
      {"NoVectors", with(base, "--vectors", "0"), "--vectors"},
      {"OutIsAFile", with(base, "--out", "file"), "--out file"},
      {"OutUnderAFile", with(base, "--out", "file/sub"), "--out file/sub"},
      {"BadInputKeepsAnExistingFolder", with(with(base, "--chi", "1"), "--out", "kept"), "--chi"},
  };
}

class CodegenBadInput : public ::testing::TestWithParam<Bad> {};

TEST_P(CodegenBadInput, NamesTheArgumentExitsTwoAndWritesNothing) {
  const Bad& c = GetParam();
  const fs::path dir = fresh_dir(c.name);
  write_file(dir / "d.json", design_to_json_string(to_design(design_homogeneous(3, 2.0))));
  write_file(dir / "bad.json", "{ \"kind\": \"lmi\", \"n\": 3 ");
  write_file(dir / "order.json",
             R"({"kind": "lmi", "n": 4, "K": [-1, -2, -3],
                 "P": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})");
  write_file(dir / "notpd.json",
             R"({"kind": "lmi", "n": 2, "K": [-1, -2], "P": [[1, 2], [2, 1]]})");
  write_file(dir / "file", "x");
  // An existing output folder with a file of its own: left exactly as it was.
  fs::create_directories(dir / "kept");
  write_file(dir / "kept" / "old.txt", "old");
  const auto before = listing(dir);
  const auto r = run_cli(c.args, dir, "cd " + testing::sh_quote(dir.string()) + " &&");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
  // One line (CLI11 adds a hint line to its own parse errors).
  std::string msg = r.err;
  const std::string hint = "Run with --help for more information.\n";
  if (msg.size() > hint.size() && msg.compare(msg.size() - hint.size(), hint.size(), hint) == 0)
    msg.erase(msg.size() - hint.size());
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_EQ(listing(dir), before);
  EXPECT_EQ(listing(dir / "kept"), std::vector<std::string>{"old.txt"});
  EXPECT_EQ(read_file(dir / "kept" / "old.txt"), "old");
}

INSTANTIATE_TEST_SUITE_P(Cases, CodegenBadInput, ::testing::ValuesIn(bad_inputs()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST_F(CodegenCli, AFailedWriteLeavesNothing) {
  // The second file's write fails (no space): none of the three appears.
  const auto r =
      run_cli(paper_args("d.json", "out"), dir_,
              "cd " + testing::sh_quote(dir_.string()) + " && DHOSMC_FAULT_AT=write#2:ENOSPC");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(listing(dir_), std::vector<std::string>{"d.json"});
}

}  // namespace
}  // namespace dhosmc
