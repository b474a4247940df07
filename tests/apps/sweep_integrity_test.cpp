// `dhosmc sweep` integrity: the lock on --out, a kill at every write/rename boundary (the
// DHOSMC_FAULT_AT hook) resumes to the bytes of an uninterrupted run, the identity covers every
// file read, and input that would corrupt the table is refused before anything is written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::paper_toml;
using testing::read_file;
using testing::replaced;
using testing::run_cli;
using testing::sh_quote;
using testing::write_file;

// 2 noise amplitudes × 2 seeds × 2 controllers: 4 appends, a few milliseconds of work.
std::vector<std::string> small_sweep(const fs::path& toml, const fs::path& out, int threads = 2) {
  return {"sweep",   toml.string(), "--grid",    "signals.w_scale=0.5,2",
          "--seeds", "2",           "--set",     "simulation.duration=0.2",
          "--out",   out.string(),  "--threads", std::to_string(threads),
          "--quiet", "--no-figures"};
}

fs::path paper_file(const fs::path& dir) {
  write_file(dir / "paper.toml", paper_toml());
  return dir / "paper.toml";
}

// Every file of a directory (name → bytes).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return files;
}

bool has_tmp_files(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") return true;
  return false;
}

// The boundaries (name#n) a run reaches, from DHOSMC_FAULT_TRACE.
std::vector<std::string> boundaries(const fs::path& trace) {
  std::vector<std::string> out;
  std::map<std::string, int> seen;
  std::stringstream ss(read_file(trace));
  for (std::string l; std::getline(ss, l);) out.push_back(l + "#" + std::to_string(++seen[l]));
  return out;
}

std::string fault_env(const std::string& at) {
  return "DHOSMC_FAULT_AT=" + sh_quote(at);
}

bool killed(int code) {  // SIGKILL: the shell reports 137, or the status is a signal
  return code == 137 || code == -1;
}

TEST(SweepIntegrity, KilledAtEveryBoundaryAResumeGivesTheBytesOfAnUninterruptedRun) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto dir = fresh_dir("crash");
  const auto toml = paper_file(dir);
  const fs::path trace = dir / "trace.txt";
  auto r = run_cli(small_sweep(toml, dir / "ref"), dir,
                   "DHOSMC_FAULT_TRACE=" + sh_quote(trace.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string table = read_file(dir / "ref" / "runs.csv");
  const std::string summary = read_file(dir / "ref" / "summary.json");
  const auto fresh = boundaries(trace);
  for (const char* b :
       {"locked#1", "sweep.json.tmp#1", "sweep.json#1", "runs.csv.tmp#1", "runs.csv#1", "append#4",
        "append.torn#4", "runs.csv.tmp#2", "runs.csv#2", "summary.json.tmp#1", "summary.json#1"})
    EXPECT_NE(std::find(fresh.begin(), fresh.end(), b), fresh.end()) << b << " never reached";

  // A kill at the boundary, then a plain rerun (and a second kill in that rerun: resuming must
  // itself survive kills at each of its own boundaries).
  int trials = 0;
  auto check = [&](const fs::path& out, const std::string& what) {
    const auto rr = run_cli(small_sweep(toml, out), dir);
    ASSERT_EQ(rr.code, 0) << what << ": " << rr.err;
    EXPECT_EQ(read_file(out / "runs.csv"), table) << what;
    EXPECT_EQ(read_file(out / "summary.json"), summary) << what;
    EXPECT_FALSE(has_tmp_files(out)) << what;
  };
  for (const auto& at : fresh) {
    const fs::path out = dir / ("kill_" + std::to_string(trials++));
    const auto k = run_cli(small_sweep(toml, out), dir, fault_env(at));
    ASSERT_TRUE(killed(k.code)) << at << ": exit " << k.code << " " << k.err;
    check(out, at);
  }
  // The resume of a torn table (half a run's rows written) prunes it: kill at its boundaries.
  const fs::path torn = dir / "torn";
  ASSERT_TRUE(killed(run_cli(small_sweep(toml, torn), dir, fault_env("append.torn#2")).code));
  const fs::path torn_trace = dir / "torn_trace.txt";
  fs::copy(torn, dir / "torn_traced", fs::copy_options::recursive);
  r = run_cli(small_sweep(toml, dir / "torn_traced"), dir,
              "DHOSMC_FAULT_TRACE=" + sh_quote(torn_trace.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "torn_traced" / "runs.csv"), table);
  const auto resumed = boundaries(torn_trace);
  EXPECT_NE(std::find(resumed.begin(), resumed.end(), "runs.csv.tmp#1"), resumed.end());
  for (const auto& at : resumed) {
    const fs::path out = dir / ("torn_" + std::to_string(trials++));
    fs::copy(torn, out, fs::copy_options::recursive);
    ASSERT_TRUE(killed(run_cli(small_sweep(toml, out), dir, fault_env(at)).code)) << at;
    check(out, "resume, then " + at);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[          ] %d kill trials (%zu boundaries of a fresh run, %zu of a resume) "
      "in %.1f s\n",
      trials, fresh.size(), resumed.size(), seconds);
}

TEST(SweepIntegrity, AKillAfterEveryRunStillEndsWithTheSameBytes) {
  const auto dir = fresh_dir("repeated");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(small_sweep(toml, dir / "ref", 1), dir).code, 0);
  int kills = 0, code = -1;
  for (int i = 0; i < 10 && code != 0; ++i) {  // 4 runs: at most 4 kills, then exit 0
    code = run_cli(small_sweep(toml, dir / "out", 1), dir, fault_env("append#1")).code;
    if (code == 0) break;
    ASSERT_TRUE(killed(code)) << code;
    ++kills;
  }
  EXPECT_EQ(code, 0);
  EXPECT_EQ(kills, 4);
  EXPECT_EQ(read_file(dir / "out" / "runs.csv"), read_file(dir / "ref" / "runs.csv"));
  EXPECT_EQ(read_file(dir / "out" / "summary.json"), read_file(dir / "ref" / "summary.json"));
}

TEST(SweepIntegrity, ALockedDirectoryIsRefusedAndLeftAlone) {
  const auto dir = fresh_dir("locked");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(small_sweep(toml, dir / "ref"), dir).code, 0);
  // An interrupted table, locked as a running sweep holds it.
  ASSERT_TRUE(killed(run_cli(small_sweep(toml, dir / "out"), dir, fault_env("append#2")).code));
  const auto before = snapshot(dir / "out");
  const int fd = ::open((dir / "out").c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const auto r = run_cli(small_sweep(toml, dir / "out"), dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out " + (dir / "out").string() + ": another sweep is running"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(snapshot(dir / "out"), before);  // not pruned, not renamed, not appended to
  ::close(fd);
  ASSERT_EQ(run_cli(small_sweep(toml, dir / "out"), dir).code, 0);
  EXPECT_EQ(read_file(dir / "out" / "runs.csv"), read_file(dir / "ref" / "runs.csv"));
}

TEST(SweepIntegrity, ASecondIdenticalSweepWhileTheFirstRunsIsRefused) {
  const auto dir = fresh_dir("concurrent");
  // 8 points × 200 seeds of 4 s: long enough for the second to start while the first runs.
  std::vector<std::string> args{"sweep",     paper_file(dir).string(),
                                "--grid",    "signals.w_scale=0.125,0.25,0.5,1,2,4,8,16",
                                "--seeds",   "200",
                                "--set",     "simulation.duration=4",
                                "--out",     (dir / "out").string(),
                                "--threads", "1",
                                "--quiet",   "--no-figures"};
  std::string cmd = sh_quote(DHOSMC_CLI);
  for (const auto& a : args) cmd += " " + sh_quote(a);
  const std::string table = sh_quote((dir / "out" / "runs.csv").string());
  // The first in the background; the second once the first's table holds a few runs.
  const std::string script =
      cmd + " 2>" + sh_quote((dir / "first.err").string()) +
      " & pid=$!; i=0; while [ \"$(wc -l 2>/dev/null < " + table +
      " 2>/dev/null || echo 0)\" -lt 5 ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; " +
      cmd + " 2>" + sh_quote((dir / "second.err").string()) +
      "; second=$?; kill -0 $pid 2>/dev/null; running=$?; wait $pid; first=$?; "
      "echo $first $second $running > " +
      sh_quote((dir / "codes").string());
  ASSERT_EQ(std::system(("sh -c " + sh_quote(script)).c_str()), 0);
  std::stringstream codes(read_file(dir / "codes"));
  int first = -1, second = -1, running = -1;
  codes >> first >> second >> running;
  ASSERT_EQ(running, 0) << "the first sweep ended before the second started: make it longer";
  EXPECT_EQ(first, 0) << read_file(dir / "first.err");
  EXPECT_EQ(second, 2);
  EXPECT_NE(read_file(dir / "second.err").find("another sweep is running"), std::string::npos)
      << read_file(dir / "second.err");
  // The first wrote every row and counted them all.
  const auto rows = testing::read_csv(dir / "out" / "runs.csv");
  EXPECT_EQ(rows.size(), 1u + 8 * 200 * 2);
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  for (const auto& p : j["points"])
    for (const auto& [name, c] : p["controllers"].items()) EXPECT_EQ(c["runs"], 200) << name;
}

// The delayed controller's K and P from a design file (the paper's, as printed).
constexpr const char* kDesign = R"({"kind": "lmi", "n": 3, "K": [-310.4, -91.7333, -12.0],
  "P": [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, 0.0302]]})";

TEST(SweepIntegrity, AnEditedDesignFileIsAnotherSweep) {
  const auto dir = fresh_dir("design");
  std::string toml = paper_toml();
  toml = replaced(toml,
                  "K = [-310.4, -91.7333, -12.0]\n"
                  "P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023], [1.1637, 0.3023, "
                  "0.0302]]\nchi",
                  "design = \"d.json\"\nchi");
  write_file(dir / "s.toml", toml);
  write_file(dir / "d.json", kDesign);
  write_file(dir / "e.json", kDesign);
  auto args = small_sweep(dir / "s.toml", dir / "ref");
  ASSERT_EQ(run_cli(args, dir).code, 0);
  const std::string table = read_file(dir / "ref" / "runs.csv");
  args = small_sweep(dir / "s.toml", dir / "out");
  ASSERT_TRUE(killed(run_cli(args, dir, fault_env("append#2")).code));
  const auto before = snapshot(dir / "out");
  // Edited between the interrupt and the resume: refused, naming the file; nothing touched.
  write_file(dir / "d.json", replaced(kDesign, "-12.0", "-11.0"));
  auto r = run_cli(args, dir);
  EXPECT_EQ(r.code, 2);
  for (const std::string& e : std::vector<std::string>{
           "--out", "different sweep", "changed since it started: " + (dir / "d.json").string()})
    EXPECT_NE(r.err.find(e), std::string::npos) << e << " not in " << r.err;
  EXPECT_EQ(snapshot(dir / "out"), before);
  // Restored: the resume completes the table of the first design.
  write_file(dir / "d.json", kDesign);
  r = run_cli(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "out" / "runs.csv"), table);

  // A design file named by a grid value is part of the identity too.
  auto grid = small_sweep(dir / "s.toml", dir / "grid");
  grid.insert(grid.begin() + 2, {"--grid", R"(controller.delayed.design="d.json","e.json")"});
  ASSERT_TRUE(killed(run_cli(grid, dir, fault_env("append#2")).code));
  write_file(dir / "e.json", replaced(kDesign, "-12.0", "-11.0"));
  r = run_cli(grid, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("changed since it started: " + (dir / "e.json").string()), std::string::npos)
      << r.err;
  // So is the scenario file.
  write_file(dir / "e.json", kDesign);
  write_file(dir / "s.toml", replaced(toml, "seed = 1", "seed = 2"));
  r = run_cli(grid, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("changed since it started: " + (dir / "s.toml").string()), std::string::npos)
      << r.err;
}

TEST(SweepIntegrity, TableCorruptingGridsAreRefusedBeforeAnyRun) {
  const auto dir = fresh_dir("grids");
  const auto toml = paper_file(dir);
  struct Case {
    const char* name;
    std::string grid;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases{
      {"LineBreak",
       "plant.x0=[0.1,\n1,3],[1,1,1]",
       {"--grid 'plant.x0=[0.1,\\n1,3],[1,1,1]'", "control characters"}},
      {"CarriageReturn", "signals.w_scale=1,\r2", {"--grid", "control characters"}},
      {"RenamesAController",
       R"(controller.0.name="a","b")",
       {"--grid controller.0.name: value \"a\" changes the controllers"}},
      {"ChangesAKind",
       R"(controller.delayed.kind="delayed-hosmc","hosmc")",
       {"--grid controller.delayed.kind: value \"hosmc\""}},
  };
  for (const auto& c : cases) {
    const fs::path out = dir / c.name;
    const auto r = run_cli({"sweep", toml.string(), "--grid", c.grid, "--seeds", "1", "--set",
                            "simulation.duration=0.2", "--out", out.string(), "--no-figures"},
                           dir);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    for (const auto& e : c.expect)
      EXPECT_NE(r.err.find(e), std::string::npos) << c.name << ": '" << e << "' not in " << r.err;
    EXPECT_EQ(r.err.find('\r'), std::string::npos) << c.name;
    EXPECT_FALSE(fs::exists(out)) << c.name << ": the output directory was created";
  }
  // A value that is TOML on one line round-trips through runs.csv and summary.json.
  const auto r = run_cli(
      {"sweep", toml.string(), "--grid", "plant.x0=[0.1, 1, 3],[1, 1, 1]", "--seeds", "2", "--set",
       "simulation.duration=0.2", "--out", (dir / "x0").string(), "--no-figures", "--quiet"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "x0" / "summary.json"));
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][1]["values"]["plant.x0"], "[1, 1, 1]");
  for (const auto& p : j["points"])
    for (const auto& [name, c] : p["controllers"].items()) EXPECT_EQ(c["runs"], 2) << name;
  const auto again =
      run_cli({"sweep", toml.string(), "--grid", "plant.x0=[0.1, 1, 3],[1, 1, 1]", "--seeds", "2",
               "--set", "simulation.duration=0.2", "--out", (dir / "x0").string(), "--no-figures"},
              dir);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("sweep: 8 of 8 runs already in"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace dhosmc
