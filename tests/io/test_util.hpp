// Helpers of the io and CLI tests: temporary directories, files, running the CLI.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dhosmc::testing {

/// The path of examples/<name> in the source tree.
inline std::string example(const char* name) {
  return std::string(DHOSMC_SOURCE_DIR) + "/examples/" + name;
}

/// The Section 6 scenario exactly as given in the brief of examples/paper.toml.
inline std::string paper_toml() {
  return R"toml([plant]
order = 3
x0 = [0.1, 1.0, 3.0]
[signals]
d = "sin(10*t)"
delta = ["0.03*sin(3*t)", "0.05*cos(5*t)", "0"]
w = ["0.1*rand()", "0.1*rand()", "0.1*rand()"]
[simulation]
step = 5e-3
duration = 10.0
method = "euler"
seed = 1
[[controller]]
name = "delayed"
kind = "delayed-hosmc"
K = [-310.4, -91.7333, -12.0]
P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]
chi = 1.1
eta = 0.1
[[controller]]
name = "hosmc"
kind = "hosmc"
K = [-310.4, -91.7333, -12.0]
P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]
v_min = 0.1
)toml";
}

/// `text` with the first occurrence of `from` replaced by `to` (fails the test if absent).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' not in the text";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// A fresh, empty directory for one test.
inline std::filesystem::path fresh_dir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name() + "_" + tag;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  const auto dir =
      std::filesystem::temp_directory_path() / ("dhosmc_io_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Single-quoted for /bin/sh.
inline std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct RunResult {
  int code = -1;
  std::string out, err;
};

/// Runs the dhosmc CLI with `args` (each quoted), optionally behind a shell prefix such as
/// "/usr/bin/env PATH=/nonexistent".
inline RunResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& work,
                         const std::string& prefix = "") {
  std::string cmd = prefix + (prefix.empty() ? "" : " ") + sh_quote(DHOSMC_CLI);
  for (const auto& a : args) cmd += " " + sh_quote(a);
  const auto out = work / "cli.stdout", err = work / "cli.stderr";
  cmd += " >" + sh_quote(out.string()) + " 2>" + sh_quote(err.string());
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

/// `dhosmc design homogeneous --order n --rho rho` written to dir/design.json (a fast design to
/// certify); its path.
inline std::string homogeneous_design_file(const std::filesystem::path& dir, int n = 2,
                                           double rho = 1.0) {
  const auto file = dir / "design.json";
  std::ostringstream r;
  r << rho;
  const RunResult res = run_cli({"design", "homogeneous", "--order", std::to_string(n), "--rho",
                                 r.str(), "--out", file.string()},
                                dir);
  EXPECT_EQ(res.code, 0) << res.err;
  return file.string();
}

/// Rows of a CSV file split into fields (the header included).
inline std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

}  // namespace dhosmc::testing
