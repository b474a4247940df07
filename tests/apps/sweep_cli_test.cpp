// `dhosmc sweep` as a subprocess: bad input (exit 2, the argument named, nothing overwritten),
// tables independent of threads and MPI ranks, resuming an interrupted sweep, figures.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../io/test_util.hpp"
#include "dhosmc/io/outputs.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::paper_toml;
using testing::read_csv;
using testing::read_file;
using testing::run_cli;
using testing::write_file;

// A short sweep of the paper's scenario: 2 noise amplitudes × 2 steps × 3 seeds.
std::vector<std::string> sweep_args(const fs::path& toml, const fs::path& out, int threads) {
  return {"sweep",       toml.string(),
          "--grid",      "signals.w_scale=0.5,2",
          "--grid",      "simulation.step=5e-3,1e-2",
          "--seeds",     "3",
          "--set",       "simulation.duration=0.4",
          "--out",       out.string(),
          "--threads",   std::to_string(threads),
          "--no-figures"};
}

fs::path paper_file(const fs::path& dir) {
  write_file(dir / "paper.toml", paper_toml());
  return dir / "paper.toml";
}

TEST(SweepCli, WritesOneRowPerPointSeedAndController) {
  const auto dir = fresh_dir("rows");
  const auto r = run_cli(sweep_args(paper_file(dir), dir / "out", 2), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(dir / "out" / "runs.csv");
  ASSERT_EQ(rows.size(), 1u + 4 * 3 * 2);
  // The progress counts what runs.csv counts, and shows no rate it has not measured.
  EXPECT_NE(r.err.find("sweep: 24/24 runs (100 %), 24 runs in "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sweep: 24 runs (4 points x 3 seeds x 2 controllers)"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find(" 0 runs/s"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("0.0 s left"), std::string::npos) << r.err;
  EXPECT_EQ(rows[0][4], "signals.w_scale");
  EXPECT_EQ(rows[0][5], "simulation.step");
  // Canonical order; the two controllers of a run share its seed.
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], std::to_string((i - 1) / 2));
    EXPECT_EQ(rows[i][6], i % 2 ? "delayed" : "hosmc");
  }
  EXPECT_EQ(rows[1][3], rows[2][3]);
  EXPECT_NE(rows[1][3], rows[3][3]);
  // summary.json: the median of 3 seeds is the middle value of the table.
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "summary.json"));
  ASSERT_EQ(j["points"].size(), 4u);
  const auto& m = j["points"][1]["controllers"]["hosmc"]["metrics"]["chattering"];
  std::vector<double> v;
  const std::size_t col = 9 + 6;  // chattering
  ASSERT_EQ(rows[0][col], "chattering");
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i][1] == "1" && rows[i][6] == "hosmc") v.push_back(std::stod(rows[i][col]));
  ASSERT_EQ(v.size(), 3u);
  std::sort(v.begin(), v.end());
  EXPECT_EQ(m["min"].get<double>(), v[0]);
  EXPECT_EQ(m["median"].get<double>(), v[1]);
  EXPECT_EQ(m["max"].get<double>(), v[2]);
  EXPECT_EQ(j["points"][1]["values"]["simulation.step"].get<double>(), 1e-2);
}

TEST(SweepCli, TablesDoNotDependOnTheThreadCount) {
  const auto dir = fresh_dir("threads");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "one", 1), dir).code, 0);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "three", 3), dir).code, 0);
  EXPECT_EQ(read_file(dir / "one" / "runs.csv"), read_file(dir / "three" / "runs.csv"));
  EXPECT_EQ(read_file(dir / "one" / "summary.json"), read_file(dir / "three" / "summary.json"));
}

TEST(SweepCli, MpiRanksWriteTheSameTables) {
  // scripts/setup.sh installs openmpi-bin: a missing mpirun is a broken setup, not a skip.
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  const auto dir = fresh_dir("mpi");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "single", 2), dir).code, 0);
  const auto r = run_cli(sweep_args(toml, dir / "mpi", 1), dir,
                         // OpenMPI's own allocations look leaked to LeakSanitizer (sanitizer build)
                         "ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe "
                         "-x ASAN_OPTIONS -np 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "single" / "runs.csv"), read_file(dir / "mpi" / "runs.csv"));
  EXPECT_EQ(read_file(dir / "single" / "summary.json"), read_file(dir / "mpi" / "summary.json"));
}

TEST(SweepCli, MpiRefusalOnAnyRankIsExitTwoAndKeepsThePeersRuns) {
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  // Point 1 (rank 1) or point 0 (rank 0) is refused mid-run (δ_n ≠ 0 first at t = 0.505); the
  // other point's 2 seeds × 2 controllers finish on the other rank and must reach runs.csv.
  // (A refusal on a peer used to leave rank 0 waiting for ever: `timeout` bounds the test.)
  const std::string good = R"(["0","0","0"])", bad = R"x(["0","0","(t>0.5)*(t<0.6)"])x";
  for (const bool bad_first : {false, true}) {
    const auto dir = fresh_dir(bad_first ? "mpi_refusal0" : "mpi_refusal1");
    const auto toml = paper_file(dir);
    const std::vector<std::string> args{
        "sweep",        toml.string(),
        "--grid",       "signals.delta=" + (bad_first ? bad + "," + good : good + "," + bad),
        "--seeds",      "2",
        "--set",        "simulation.duration=1",
        "--out",        (dir / "out").string(),
        "--no-figures", "--quiet"};
    const auto r = run_cli(args, dir,
                           "ASAN_OPTIONS=detect_leaks=0 timeout 120 mpirun --allow-run-as-root "
                           "--oversubscribe -x ASAN_OPTIONS -np 2");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--grid: the point signals.delta=" + bad + ": signals.delta[2]"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("the 4 runs finished are kept"), std::string::npos) << r.err;
    std::stringstream ss(read_file(dir / "out" / "runs.csv"));
    int lines = 0;
    for (std::string l; std::getline(ss, l);) ++lines;
    EXPECT_EQ(lines, 1 + 4) << "header and the good point's 4 rows";
  }
}

TEST(SweepCli, ATableThatIsNotARegularFileIsRefusedNotReadForEver) {
  const auto dir = fresh_dir("devzero");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "out", 2), dir).code, 0);
  fs::remove(dir / "out" / "runs.csv");
  fs::create_symlink("/dev/zero", dir / "out" / "runs.csv");
  const auto r = run_cli(sweep_args(toml, dir / "out", 2), dir, "timeout 60");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("runs.csv\" is not a regular file"), std::string::npos) << r.err;
}

TEST(SweepCli, ResumesAnInterruptedTable) {
  const auto dir = fresh_dir("resume");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "full", 2), dir).code, 0);
  const std::string full = read_file(dir / "full" / "runs.csv");
  // An interrupted table: rows of runs 0–2 out of order, half a run (one controller) and a torn
  // line, as a kill between two writes could leave.
  fs::create_directories(dir / "part");
  fs::copy_file(dir / "full" / "sweep.json", dir / "part" / "sweep.json");
  std::vector<std::string> lines;
  std::stringstream ss(full);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  write_file(dir / "part" / "runs.csv", lines[0] + "\n" + lines[5] + "\n" + lines[6] + "\n" +
                                            lines[1] + "\n" + lines[2] + "\n" + lines[3] + "\n" +
                                            lines[7] + "\n" + lines[8].substr(0, 20));
  const auto r = run_cli(sweep_args(toml, dir / "part", 2), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("4 of 24 runs already in"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(dir / "part" / "runs.csv"), full);
  // A rerun of a complete sweep changes nothing.
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "full", 2), dir).code, 0);
  EXPECT_EQ(read_file(dir / "full" / "runs.csv"), full);
}

TEST(SweepCli, SigintLeavesAValidTableThatARerunCompletes) {
  const auto dir = fresh_dir("sigint");
  auto args = sweep_args(paper_file(dir), dir / "ref", 2);
  args[3] = "signals.w_scale=0.25,0.5,1,2";  // 8 points × 300 seeds of 4 s: about 1 s of work
  args[7] = "300";
  args[9] = "simulation.duration=4";
  ASSERT_EQ(run_cli(args, dir).code, 0);
  auto cut = args;
  cut[11] = (dir / "cut").string();
  // SIGINT once the table holds a few runs (whatever the build's speed), then the exit code.
  std::string cmd = testing::sh_quote(DHOSMC_CLI);
  for (const auto& a : cut) cmd += " " + testing::sh_quote(a);
  const std::string table = testing::sh_quote((dir / "cut" / "runs.csv").string());
  const std::string script =
      cmd + " 2>/dev/null & pid=$!; i=0; while [ \"$(wc -l 2>/dev/null < " + table +
      " 2>/dev/null || echo 0)\" -lt 5 ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done; "
      "kill -INT $pid; wait $pid; exit $?";
  const int status = std::system(("sh -c " + testing::sh_quote(script)).c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 130);
  const auto rows = read_csv(dir / "cut" / "runs.csv");
  ASSERT_GE(rows.size(), 1u);
  for (const auto& row : rows) EXPECT_EQ(row.size(), rows[0].size());
  EXPECT_EQ((rows.size() - 1) % 2, 0u);  // whole runs only
  ASSERT_EQ(run_cli(cut, dir).code, 0);
  EXPECT_EQ(read_file(dir / "cut" / "runs.csv"), read_file(dir / "ref" / "runs.csv"));
}

TEST(SweepCli, SimulateWritesTheNewMetricsAndChecksTheirKeys) {
  const auto dir = fresh_dir("simulate");
  const auto toml = paper_file(dir);
  auto r = run_cli({"simulate", toml.string(), "--out", (dir / "out").string(), "--no-figures",
                    "--quiet", "--set", "simulation.duration=2", "--set", "output.settle_radius=50",
                    "--set", "output.hf_cutoff=20"},
                   dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = nlohmann::json::parse(read_file(dir / "out" / "metrics.json"));
  for (const char* name : {"delayed", "hosmc"}) {
    const auto& c = m["controllers"][name];
    EXPECT_EQ(c["settle_time"].get<double>(), 0.0) << name;  // |x| < 50 throughout
    EXPECT_GT(c["u_l1"].get<double>(), 0.0);
    EXPECT_GE(c["u_l2"].get<double>() * c["u_l2"].get<double>(),
              c["u_l1"].get<double>() * c["u_l1"].get<double>() / 2.0 * 0.999);  // Cauchy–Schwarz
    EXPECT_EQ(c["u_linf"], c["max_abs_u"]);
    EXPECT_GE(c["hf_share"].get<double>(), 0.0);
    EXPECT_LE(c["hf_share"].get<double>(), 1.0);
    EXPECT_GE(c["ultimate_bound"].get<double>(), c["ultimate"][2].get<double>());
  }
  r = run_cli(
      {"simulate", toml.string(), "--out", (dir / "bad").string(), "--set", "output.hf_cutoff=0"},
      dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("output.hf_cutoff must be"), std::string::npos) << r.err;
}

struct BadSweep {
  const char* name;
  std::vector<std::string> args;  // replacing sweep_args' grid and seeds
  std::vector<std::string> expect;
};

TEST(SweepCli, BadInputExitsTwoNamingTheArgument) {
  const std::vector<BadSweep> cases{
      {"UnknownKey",
       {"--grid", "signals.w_scal=1,2", "--seeds", "2"},
       {"--grid signals.w_scal", "unknown key", "did you mean 'signals.w_scale'?"}},
      {"WrongType",
       {"--grid", "signals.w_scale=1,\"big\"", "--seeds", "2"},
       {"--grid signals.w_scale: value \"big\"", "signals.w_scale"}},
      {"NotToml",
       {"--grid", "simulation.step=1e-3,fast", "--seeds", "2"},
       {"--grid simulation.step: value fast", "not a TOML value"}},
      {"InvalidValue",
       {"--grid", "simulation.step=1e-3,-1", "--seeds", "2"},
       {"--grid simulation.step: value -1", "simulation.step must be"}},
      {"EmptyGrid",
       {"--grid", "signals.w_scale=", "--seeds", "2"},
       {"--grid 'signals.w_scale='", "no values"}},
      {"NoEquals", {"--grid", "signals.w_scale", "--seeds", "2"}, {"--grid", "key=v1,v2"}},
      {"TwiceTheSameKey",
       {"--grid", "signals.w_scale=1", "--grid", "signals.w_scale=2", "--seeds", "2"},
       {"--grid signals.w_scale", "swept twice"}},
      {"ZeroSeeds", {"--grid", "signals.w_scale=1", "--seeds", "0"}, {"--seeds", ">= 1"}},
      {"NegativeSeeds", {"--grid", "signals.w_scale=1", "--seeds", "-3"}, {"--seeds"}},
      {"AnalysisWithoutCurve",
       {"--grid", "signals.w_scale=1", "--seeds", "1", "--numeric-analysis", "optimize"},
       {"--numeric-analysis needs --numeric-certificate"}},
      {"UnknownAnalysis",
       {"--grid", "signals.w_scale=1", "--seeds", "1", "--numeric-certificate",
        "--numeric-analysis", "best"},
       {"--numeric-analysis must be design or optimize", "\"best\""}},
  };
  const auto dir = fresh_dir("bad");
  const auto toml = paper_file(dir);
  for (const auto& c : cases) {
    std::vector<std::string> args{"sweep", toml.string(), "--out", (dir / c.name).string(),
                                  "--no-figures"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(args, dir);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    for (const auto& e : c.expect)
      EXPECT_NE(r.err.find(e), std::string::npos) << c.name << ": '" << e << "' not in " << r.err;
    EXPECT_FALSE(fs::exists(dir / c.name)) << c.name << ": the output directory was created";
  }
}

TEST(SweepCli, ADirectoryOfAnotherSweepIsAnErrorAndLeftAlone) {
  const auto dir = fresh_dir("other");
  const auto toml = paper_file(dir);
  ASSERT_EQ(run_cli(sweep_args(toml, dir / "out", 2), dir).code, 0);
  const std::string table = read_file(dir / "out" / "runs.csv");
  const std::string summary = read_file(dir / "out" / "summary.json");
  auto other = sweep_args(toml, dir / "out", 2);
  other[7] = "4";  // --seeds 4: another sweep
  const auto r = run_cli(other, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("different sweep"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(dir / "out" / "runs.csv"), table);
  EXPECT_EQ(read_file(dir / "out" / "summary.json"), summary);
  // A runs.csv of unknown origin (no sweep.json) is not overwritten either.
  fs::create_directories(dir / "foreign");
  write_file(dir / "foreign" / "runs.csv", "a,b\n1,2\n");
  const auto f = run_cli(sweep_args(toml, dir / "foreign", 2), dir);
  EXPECT_EQ(f.code, 2);
  EXPECT_EQ(read_file(dir / "foreign" / "runs.csv"), "a,b\n1,2\n");
}

TEST(SweepCli, TwoKeysDrawAHeatMapPerMetricAndController) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("figures");
  auto args = sweep_args(paper_file(dir), dir / "out", 2);
  args.pop_back();  // figures on
  const auto r = run_cli(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const fs::path fig = dir / "out" / "figures";
  for (const char* c : {"delayed", "hosmc"})
    for (const char* m : {"ultimate_bound", "chattering"})
      for (const char* ext : {".png", ".svg", ".pdf"}) {
        const std::string f =
            std::string(m) + "_vs_signals.w_scale_and_simulation.step__" + c + ext;
        EXPECT_GT(fs::file_size(fig / f), 1000u) << f;
      }
  // Instead of 1-D plots pooled over the other key.
  EXPECT_FALSE(fs::exists(fig / "ultimate_bound_vs_signals.w_scale.png"));
  const std::string gp = read_file(fig / "sweep.gp");
  EXPECT_EQ(gp.find("cd '"), std::string::npos);
  for (const char* text : {"set xlabel 'noise scale (w → scale·w)'", "set ylabel 'step h [s]'",
                           "with boxxyerror fc palette", "with labels tc rgb variable",
                           "'ultimate bound: max |x(t)|, t ≥ T/2 — delayed HOSMC (χ = 1.1, "
                           "η = 0.1 s)'"})
    EXPECT_NE(gp.find(text), std::string::npos) << text;
  // One colour range per metric, shared by the controllers.
  auto cbrange = [&](const std::string& out) {
    const auto at = gp.find("set output '" + out + ".'.ext");
    EXPECT_NE(at, std::string::npos) << out;
    const auto r = gp.find("set cbrange", at);
    return gp.substr(r, gp.find('\n', r) - r);
  };
  const std::string base = "ultimate_bound_vs_signals.w_scale_and_simulation.step__";
  EXPECT_EQ(cbrange(base + "delayed"), cbrange(base + "hosmc"));
}

TEST(SweepCli, OneKeyDrawsLabelledLinesAndTheFolderRedrawsElsewhere) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("one");
  const auto r = run_cli(
      {"sweep", paper_file(dir).string(), "--grid", "controller.delayed.eta=0.05,0.1", "--seeds",
       "2", "--set", "simulation.duration=0.4", "--out", (dir / "out").string(), "--quiet"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const fs::path fig = dir / "out" / "figures";
  for (const char* ext : {".png", ".svg", ".pdf"})
    EXPECT_GT(fs::file_size(fig / (std::string("chattering_vs_controller.delayed.eta") + ext)),
              1000u)
        << ext;
  const std::string gp = read_file(fig / "sweep.gp");
  // η of the swept controller as a symbol; its legend drops the parameters the grid changes.
  EXPECT_NE(gp.find("set xlabel 'η [s] of delayed'"), std::string::npos);
  EXPECT_NE(gp.find("title 'delayed HOSMC'"), std::string::npos);
  EXPECT_NE(gp.find("title 'ILF HOSMC (V_min = 0.1)'"), std::string::npos);
  EXPECT_NE(gp.find("set xtics ('0.05' 0.05"), std::string::npos);  // the grid values as tics
  EXPECT_NE(gp.find("set key below"), std::string::npos);           // not over the data
  // The folder copied elsewhere redraws there (relative paths), run from another directory.
  fs::copy(fig, dir / "copy", fs::copy_options::recursive);
  fs::remove_all(dir / "out");
  for (const auto& e : fs::directory_iterator(dir / "copy"))
    if (e.path().extension() == ".png") fs::remove(e.path());
  const std::string cmd = "cd / && gnuplot -e \"formats='png'\" " +
                          testing::sh_quote((dir / "copy" / "sweep.gp").string()) + " 2>" +
                          testing::sh_quote((dir / "gnuplot.err").string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir / "gnuplot.err");
  EXPECT_TRUE(fs::exists(dir / "copy" / "chattering_vs_controller.delayed.eta.png"));
}

TEST(SweepCli, DrawsTheTheorem3CertificateWithoutChangingTheTables) {
  if (find_program("gnuplot").empty()) GTEST_SKIP() << "gnuplot is not on PATH";
  const auto dir = fresh_dir("certificate");
  const std::string lmi = std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi.toml";
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"sweep",     lmi,
                                    "--grid",    "signals.w_scale=0.01,0.1,1",
                                    "--seeds",   "2",
                                    "--set",     "simulation.duration=0.5",
                                    "--out",     (dir / out).string(),
                                    "--threads", "2"};
  };
  auto with = args("with"), without = args("without");
  without.push_back("--no-figures");
  const auto r = run_cli(with, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("no Theorem 3"), std::string::npos) << r.err;
  ASSERT_EQ(run_cli(without, dir).code, 0);
  for (const char* f : {"runs.csv", "summary.json"})
    EXPECT_EQ(read_file(dir / "with" / f), read_file(dir / "without" / f)) << f;
  const std::string gp = read_file(dir / "with" / "figures" / "sweep.gp");
  EXPECT_NE(gp.find("'Theorem 3 certificate (delayed-lmi)'"), std::string::npos);
  // Log y axis on that figure: the certificate is far above the measured bound.
  const auto at = gp.find("set output 'ultimate_bound_vs_signals.w_scale.'.ext");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(gp.find("set logscale y", at), std::string::npos);
  EXPECT_LT(gp.find("set logscale y", at), gp.find("plot ", at));
  // The paper's scenario (printed P): no curve, one line on stderr saying why, exit 0.
  const auto p =
      run_cli({"sweep", paper_file(dir).string(), "--grid", "signals.w_scale=0.1,1", "--seeds", "1",
               "--set", "simulation.duration=0.2", "--out", (dir / "paper").string()},
              dir);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.err.find("sweep: no Theorem 3 curve for controller \"delayed\""), std::string::npos)
      << p.err;
  EXPECT_EQ(read_file(dir / "paper" / "figures" / "sweep.gp").find("Theorem 3"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc
