// No partial output, ever (issue 14): simulate writes into a temporary sibling of --out and moves
// it into place only when complete, so a refusal mid-run, a full disk (injected, and a real
// RLIMIT_FSIZE write failure) or a kill leaves an existing --out byte for byte as it was; I/O
// failures are exit 4; sweeps keep their finished runs; --threads, --format mat and the free space
// are bounded before anything is written.
#include <gtest/gtest.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "../io/test_util.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::paper_toml;
using testing::read_csv;
using testing::read_file;
using testing::run_cli;
using testing::sh_quote;
using testing::write_file;

// δₙ ≠ 0 only for 5 < t < 6: the trial evaluation (t = 0, 0.12, 1, 2.7, 10, 123) misses it; the
// run first sees it at t = 5.005.
const std::string kLateDelta = R"x(signals.delta=["0","0","(t>5)*(t<6)"])x";

// Every file under a directory (relative name → bytes), directories as "<name>/".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    files[e.is_directory() ? name + "/" : name] = e.is_regular_file() ? read_file(e.path()) : "";
  }
  return files;
}

// Entries of `dir` left by an output directory: .<name>.tmp-<pid>, .<name>.old-<pid>.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name.find(".old-") != std::string::npos)
      out.push_back(fs::relative(e.path(), dir).string());
  }
  return out;
}

std::vector<std::string> simulate_args(const fs::path& toml, const fs::path& out,
                                       std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"simulate", toml.string(), "--out", out.string(), "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

fs::path paper_file(const fs::path& dir) {
  write_file(dir / "paper.toml", paper_toml());
  return dir / "paper.toml";
}

// A finished run into dir/out (figures too when gnuplot is there), to be kept.
std::map<std::string, std::string> existing_out(const fs::path& dir, const fs::path& toml) {
  const auto r = run_cli(simulate_args(toml, dir / "out", {"--set", "simulation.duration=1"}), dir);
  EXPECT_EQ(r.code, 0) << r.err;
  write_file(dir / "out" / "notes.txt", "the user's own file\n");
  return snapshot(dir / "out");
}

std::string fault(const std::string& at) {
  return "DHOSMC_FAULT_AT=" + sh_quote(at);
}

TEST(AtomicOutput, MidRunRefusalLeavesAnExistingOutByteIdenticalAndNoTemporaryDirectory) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto before = existing_out(dir, toml);
  ASSERT_TRUE(before.count("delayed.csv"));
  for (const auto& extra : std::vector<std::vector<std::string>>{
           {"--set", kLateDelta}, {"--set", kLateDelta, "--no-figures"}}) {
    const auto r = run_cli(simulate_args(toml, dir / "out", extra), dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("signals.delta[2] = \"(t>5)*(t<6)\" is not zero (at t = 5.005"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_EQ(snapshot(dir / "out"), before);
    EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
  }
  // A fresh --out (and its missing parents) is not created at all.
  const auto r =
      run_cli(simulate_args(toml, dir / "new" / "deeper" / "out", {"--set", kLateDelta}), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "new"));
}

TEST(AtomicOutput, InjectedFullDiskAtEveryWriteBoundaryIsExitFourWithNothingPartial) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto before = existing_out(dir, toml);
  // write#1..3: the CSV buffers and metrics.json; fsync#1,3: the CSV files' and another's;
  // rename#1: the move into place.
  for (const std::string at : {"write#1:ENOSPC", "write#2:ENOSPC", "write#3:EIO", "fsync#1:EIO",
                               "fsync#3:ENOSPC", "rename#1:EIO", "write#2:EDQUOT"}) {
    const auto r = run_cli(simulate_args(toml, dir / "out", {"--no-figures"}), dir, fault(at));
    EXPECT_EQ(r.code, 4) << at << ": " << r.err;
    EXPECT_EQ(r.err.rfind("dhosmc: I/O error: --out " + (dir / "out").string() + ": ", 0), 0u)
        << at << ": " << r.err;
    const std::string reason = at.find("ENOSPC") != std::string::npos   ? "No space left on device"
                               : at.find("EDQUOT") != std::string::npos ? "Disk quota exceeded"
                                                                        : "Input/output error";
    EXPECT_NE(r.err.find(reason), std::string::npos) << at << ": " << r.err;
    EXPECT_NE(r.err.find("nothing was written"), std::string::npos) << at << ": " << r.err;
    EXPECT_EQ(r.err.find(".tmp-"), std::string::npos) << "names the temporary directory: " << r.err;
    EXPECT_EQ(snapshot(dir / "out"), before) << at;
    EXPECT_EQ(leftovers(dir), std::vector<std::string>{}) << at;
    const auto fresh =
        run_cli(simulate_args(toml, dir / "fresh", {"--no-figures"}), dir, fault(at));
    EXPECT_EQ(fresh.code, 4) << at << ": " << fresh.err;
    EXPECT_FALSE(fs::exists(dir / "fresh")) << at;
  }
  // Without a fault the same command replaces it.
  ASSERT_EQ(run_cli(simulate_args(toml, dir / "out", {"--no-figures"}), dir).code, 0);
  EXPECT_NE(read_file(dir / "out" / "delayed.csv"), before.at("delayed.csv"));
}

TEST(AtomicOutput, RealWriteFailureFromTheSystemIsExitFour) {
  // RLIMIT_FSIZE with SIGXFSZ ignored: write(2) fails with EFBIG past 64 blocks (32–64 KiB),
  // a genuine failure of the operating system, as a full disk is.
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto before = existing_out(dir, toml);
  const std::string limit = "trap '' XFSZ; ulimit -f 64;";
  const auto r = run_cli(simulate_args(toml, dir / "out", {"--no-figures"}), dir, limit);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--out " + (dir / "out").string()), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir / "out"), before);
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
  // A small run fits under the same limit: the limit, not the code, made it fail.
  const auto small = run_cli(
      simulate_args(toml, dir / "small", {"--no-figures", "--set", "simulation.duration=0.05"}),
      dir, limit);
  EXPECT_EQ(small.code, 0) << small.err;
  EXPECT_TRUE(fs::exists(dir / "small" / "metrics.json"));
}

TEST(AtomicOutput, AKilledRunLeavesOutIntactAndTheNextRunRemovesItsTemporaryDirectory) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto before = existing_out(dir, toml);
  // Long enough to be killed while it writes (every 1000th sample: small files).
  const auto k = run_cli(simulate_args(toml, dir / "out",
                                       {"--no-figures", "--set", "simulation.duration=100000",
                                        "--set", "output.every=1000"}),
                         dir, "timeout -s KILL 1");
  ASSERT_NE(k.code, 0);
  EXPECT_EQ(snapshot(dir / "out"), before);
  const auto left = leftovers(dir);
  ASSERT_EQ(left.size(), 1u) << "the killed run's temporary directory";
  EXPECT_EQ(left[0].rfind(".out.tmp-", 0), 0u) << left[0];
  // A temporary directory whose owner is alive (this test) is not touched.
  const fs::path alive = dir / (".out.tmp-" + std::to_string(::getpid()));
  fs::create_directories(alive);
  const auto r = run_cli(simulate_args(toml, dir / "out", {"--no-figures"}), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{alive.filename().string()});
  EXPECT_EQ(read_file(dir / "out" / "notes.txt"), "the user's own file\n");  // kept
  EXPECT_EQ(read_csv(dir / "out" / "delayed.csv").size(), 1u + 2001u);       // replaced
  fs::remove_all(alive);
}

TEST(AtomicOutput, AKillBetweenTheRenamesOfAReplacementIsUndoneByTheNextRun) {
  // Where RENAME_EXCHANGE is missing, the old --out is renamed aside first: a kill then leaves
  // .out.old-<pid> and no out. The next run puts the old results back before it starts.
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto before = existing_out(dir, toml);
  const pid_t dead = [] {  // a pid that has exited
    const pid_t p = ::fork();
    if (p == 0) ::_exit(0);
    ::waitpid(p, nullptr, 0);
    return p;
  }();
  fs::rename(dir / "out", dir / (".out.old-" + std::to_string(dead)));
  const auto r = run_cli(simulate_args(toml, dir / "out", {"--set", kLateDelta}), dir);
  EXPECT_EQ(r.code, 2) << r.err;  // refused mid-run: the restored results stay
  EXPECT_EQ(snapshot(dir / "out"), before);
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
}

TEST(AtomicOutput, ADirectoryWithSubdirectoriesOrTheWorkingDirectoryIsUpdatedFileByFile) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  existing_out(dir, toml);
  fs::create_directories(dir / "out" / "sub");
  write_file(dir / "out" / "sub" / "kept.txt", "kept");
  const auto old_csv = read_file(dir / "out" / "delayed.csv");
  auto r = run_cli(simulate_args(toml, dir / "out", {"--no-figures"}), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "out" / "sub" / "kept.txt"), "kept");
  EXPECT_EQ(read_file(dir / "out" / "notes.txt"), "the user's own file\n");
  EXPECT_NE(read_file(dir / "out" / "delayed.csv"), old_csv);
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
  // --out . : the folder the shell stands in is never swapped away under it.
  fs::create_directories(dir / "here");
  write_file(dir / "here" / "mine.txt", "mine");
  r = run_cli({"simulate", toml.string(), "--out", ".", "--quiet", "--no-figures", "--set",
               "simulation.duration=0.05"},
              dir / "here", "cd " + sh_quote((dir / "here").string()) + " &&");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "here" / "mine.txt"), "mine");
  EXPECT_TRUE(fs::exists(dir / "here" / "delayed.csv"));
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
  // A mid-run refusal there too changes nothing.
  const auto snap = snapshot(dir / "here");
  r = run_cli({"simulate", toml.string(), "--out", ".", "--quiet", "--set", kLateDelta},
              dir / "here", "cd " + sh_quote((dir / "here").string()) + " &&");
  EXPECT_EQ(r.code, 2) << r.err;
  auto now = snapshot(dir / "here");
  now.erase("cli.stdout"), now.erase("cli.stderr");
  auto was = snap;
  was.erase("cli.stdout"), was.erase("cli.stderr");
  EXPECT_EQ(now, was);
}

TEST(AtomicOutput, MatAboveItsMemoryLimitIsRefusedBeforeAnyWork) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  // 2·10⁶ + 1 rows × 11 columns × 8 bytes × 2 controllers = 335.7 MiB > 256 MiB.
  const auto r = run_cli(
      simulate_args(toml, dir / "out", {"--format", "mat", "--set", "simulation.duration=10000"}),
      dir);
  EXPECT_EQ(r.code, 2) << r.err;
  const double mib = (2e6 + 1) * 11 * 8 * 2 / (1 << 20);
  char expect[64];
  std::snprintf(expect, sizeof expect, "would collect %.1f MiB in memory", mib);
  for (const std::string e :
       {std::string("--format mat"), std::string(expect), std::string("output.every"),
        std::string("2000001 rows"), std::string("limit of 256.0 MiB")})
    EXPECT_NE(r.err.find(e), std::string::npos) << e << " not in " << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(AtomicOutput, MatWriteFailureIsExitFourNothingWritten) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const auto probe = run_cli(
      simulate_args(toml, dir / "probe", {"--format", "mat", "--set", "simulation.duration=0.05"}),
      dir);
  if (probe.code == 2 && probe.err.find("without libmatio") != std::string::npos)
    GTEST_SKIP() << "built without libmatio";
  ASSERT_EQ(probe.code, 0) << probe.err;
  // The file holds every double: 11 rows × 11 columns × 2 controllers.
  EXPECT_GE(fs::file_size(dir / "probe" / "simulation.mat"), 11u * 11 * 2 * 8);
  const auto before = snapshot(dir / "probe");
  const auto r = run_cli(
      simulate_args(toml, dir / "probe", {"--format", "mat", "--set", "simulation.duration=0.5"}),
      dir, fault("mat#1:ENOSPC"));
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("simulation.mat: libmatio failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir / "probe"), before);
  EXPECT_EQ(leftovers(dir), std::vector<std::string>{});
}

TEST(AtomicOutput, OutputsBeyondTheFreeSpaceAreRefusedWithTheProjection) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  struct statvfs v {};
  ASSERT_EQ(::statvfs(dir.c_str(), &v), 0);
  const double free = static_cast<double>(v.f_bavail) * v.f_frsize;
  // Two controllers × 11 columns × 25 bytes a row: the duration that projects 1.5 × free.
  const double step = 5e-3, per_row = 2 * 11 * 25.0;
  const double duration = std::ceil(1.5 * free / per_row * step);
  if (duration / step > 1e9) GTEST_SKIP() << "more free space than the sample limit can fill";
  char d[32];
  std::snprintf(d, sizeof d, "%.17g", duration);
  const auto r = run_cli(
      simulate_args(toml, dir / "out", {"--set", std::string("simulation.duration=") + d}), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  const auto rows = static_cast<std::uint64_t>(std::llround(duration / step)) + 1;
  char projected[64];
  std::snprintf(projected, sizeof projected, "would take up to %.1f MiB (%llu rows",
                static_cast<double>(rows) * per_row / (1 << 20),
                static_cast<unsigned long long>(rows));
  for (const std::string e : {"--out " + (dir / "out").string(), std::string(projected),
                              std::string("more than 90 % of the"),
                              std::string("free on its file system"), std::string("output.every")})
    EXPECT_NE(r.err.find(e), std::string::npos) << e << " not in " << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// ---- sweeps ----------------------------------------------------------------------------------

std::vector<std::string> sweep_args(const fs::path& toml, const fs::path& out,
                                    std::vector<std::string> extra, int threads = 1) {
  std::vector<std::string> a{"sweep",     toml.string(),          "--seeds", "2",
                             "--out",     out.string(),           "--quiet", "--no-figures",
                             "--threads", std::to_string(threads)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(AtomicOutput, SweepMidRunRefusalIsExitTwoNamingTheKeyAndKeepsFinishedRuns) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  // Point 0 runs to the end; point 1 is refused at t = 5.005.
  const std::vector<std::string> grid{"--grid",
                                      R"x(signals.delta=["0","0","0"],["0","0","(t>5)*(t<6)"])x",
                                      "--set", "simulation.duration=6"};
  const auto r = run_cli(sweep_args(toml, dir / "sw", grid), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  for (const std::string e :
       {std::string(R"x(--grid: the point signals.delta=["0","0","(t>5)*(t<6)"]: )x"),
        std::string(R"x(signals.delta[2] = "(t>5)*(t<6)" is not zero (at t = 5.005)x"),
        std::string("the 4 runs finished are kept in")})
    EXPECT_NE(r.err.find(e), std::string::npos) << e << " not in " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  const auto rows = read_csv(dir / "sw" / "runs.csv");
  ASSERT_EQ(rows.size(), 1u + 4u);  // point 0: 2 seeds × 2 controllers
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(rows[i][1], "0");
  const std::string table = read_file(dir / "sw" / "runs.csv");
  // The rerun resumes (nothing lost, nothing redone) and is refused the same way.
  const auto again = run_cli(sweep_args(toml, dir / "sw", grid), dir);
  EXPECT_EQ(again.code, 2) << again.err;
  EXPECT_EQ(read_file(dir / "sw" / "runs.csv"), table);
  EXPECT_FALSE(fs::exists(dir / "sw" / "summary.json"));
  // In the scenario itself (no grid): the key alone.
  const auto plain = run_cli(sweep_args(toml, dir / "plain", {"--set", kLateDelta}), dir);
  EXPECT_EQ(plain.code, 2) << plain.err;
  EXPECT_EQ(plain.err.rfind("dhosmc: error: signals.delta[2] = ", 0), 0u) << plain.err;
  EXPECT_EQ(plain.err.find("internal error"), std::string::npos) << plain.err;
}

TEST(AtomicOutput, SweepFullDiskIsExitFourAndResumesToTheSameBytes) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const std::vector<std::string> grid{"--grid", "signals.w_scale=0.5,2", "--set",
                                      "simulation.duration=0.2"};
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "ref", grid), dir).code, 0);
  // write#1, #2: sweep.json and the header; #3–#6: the four appends; #7: runs.csv in canonical
  // order; #8: summary.json. fsync#2 and rename#3: the header's and the canonical table's.
  int trial = 0;
  for (const std::string at : {"write#1:ENOSPC", "write#3:ENOSPC", "write#4:EIO", "write#7:ENOSPC",
                               "write#8:EIO", "fsync#2:EIO", "rename#3:ENOSPC"}) {
    const fs::path out = dir / ("sw_" + std::to_string(trial++));
    fs::remove_all(out);
    const auto r = run_cli(sweep_args(toml, out, grid), dir, fault(at));
    EXPECT_EQ(r.code, 4) << at << ": " << r.err;
    EXPECT_EQ(r.err.rfind("dhosmc: I/O error: ", 0), 0u) << at << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << at << ": " << r.err;
    const auto resumed = run_cli(sweep_args(toml, out, grid), dir);
    ASSERT_EQ(resumed.code, 0) << at << ": " << resumed.err;
    EXPECT_EQ(read_file(out / "runs.csv"), read_file(dir / "ref" / "runs.csv")) << at;
    EXPECT_EQ(read_file(out / "summary.json"), read_file(dir / "ref" / "summary.json")) << at;
  }
}

TEST(AtomicOutput, SweepThreadsAboveTheLimitAreRefusedBeforeAnything) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const int limit = 1024;  // docs/limits.md
  for (const int n : {1000000, limit + 1}) {
    const auto r =
        run_cli(sweep_args(toml, dir / "sw", {"--set", "simulation.duration=0.2"}, n), dir);
    EXPECT_EQ(r.code, 2) << n << ": " << r.err;
    EXPECT_NE(r.err.find("--threads " + std::to_string(n) + " exceeds the limit of " +
                         std::to_string(limit)),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "sw"));
  }
  const auto r =
      run_cli(sweep_args(toml, dir / "sw", {"--set", "simulation.duration=0.2"}, limit), dir);
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(AtomicOutput, SweepThreadThatCannotStartIsACleanErrorKeepingFinishedRuns) {
  const auto dir = fresh_dir("");
  const auto toml = paper_file(dir);
  const std::vector<std::string> grid{"--grid", "signals.w_scale=0.5,1,2,4", "--set",
                                      "simulation.duration=0.2"};
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "ref", grid), dir).code, 0);
  const auto args = sweep_args(toml, dir / "sw", grid, 3);
  const auto r = run_cli(args, dir, fault("thread#2:EAGAIN"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--threads 3: cannot start thread 2 of 3 (Resource temporarily "
                       "unavailable); use fewer threads"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  // The one thread started ran until it saw the error: its runs are in the table.
  const auto kept = read_csv(dir / "sw" / "runs.csv");
  EXPECT_NE(r.err.find("the " + std::to_string(kept.size() - 1) + " runs finished are kept"),
            std::string::npos)
      << r.err;
  const auto resumed = run_cli(args, dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(read_file(dir / "sw" / "runs.csv"), read_file(dir / "ref" / "runs.csv"));
}

// ---- design, certify -------------------------------------------------------------------------

TEST(AtomicOutput, DesignAndCertifyFullDiskIsExitFourLeavingTheOldFile) {
  const auto dir = fresh_dir("");
  const std::vector<std::string> design{
      "design", "homogeneous", "--order", "3", "--rho", "2", "--out", (dir / "d.json").string()};
  ASSERT_EQ(run_cli(design, dir).code, 0);
  const std::string old = read_file(dir / "d.json");
  const std::vector<std::string> certify{"certify", (dir / "d.json").string(), "--chi", "1.1",
                                         "--out",   (dir / "c.json").string()};
  ASSERT_EQ(run_cli(certify, dir).code, 0);
  const std::string cert = read_file(dir / "c.json");
  for (const std::string at : {"write#1:ENOSPC", "fsync#1:EIO", "rename#1:ENOSPC"}) {
    auto other = design;
    other[5] = "0.5";  // another design: a partial or replaced file would show
    auto r = run_cli(other, dir, fault(at));
    EXPECT_EQ(r.code, 4) << at << ": " << r.err;
    EXPECT_EQ(r.err.rfind("dhosmc: I/O error: ", 0), 0u) << r.err;
    EXPECT_EQ(read_file(dir / "d.json"), old) << at;
    r = run_cli(certify, dir, fault(at));
    EXPECT_EQ(r.code, 4) << at << ": " << r.err;
    EXPECT_EQ(read_file(dir / "c.json"), cert) << at;
    EXPECT_EQ(leftovers(dir), std::vector<std::string>{}) << at;
  }
}

}  // namespace
}  // namespace dhosmc
