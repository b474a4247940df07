// `dhosmc tune` as a subprocess: the chosen point and the Pareto set against brute force over
// evaluations.csv, best.toml reproduced by `dhosmc sweep`, thread-count independence, resuming
// from a journal cut by a kill, bad input (exit 2, nothing written), infeasible constraints (3).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "../io/test_util.hpp"
#include "dhosmc/io/outputs.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using namespace dhosmc::testing;  // fresh_dir, paper_toml, read_csv, read_file, …

fs::path short_paper(const fs::path& dir) {
  write_file(dir / "paper.toml", replaced(paper_toml(), "duration = 10.0", "duration = 2.0"));
  return dir / "paper.toml";
}

std::vector<std::string> tune_args(const fs::path& toml, const fs::path& out, int threads,
                                   std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"tune",          toml.string(),
                             "--vary",        "controller.delayed.chi=1.001:3",
                             "--vary",        "controller.delayed.eta=0.005:1:log",
                             "--minimize",    "chattering",
                             "--minimize",    "ultimate_bound",
                             "--seeds",       "3",
                             "--evaluations", "24",
                             "--threads",     std::to_string(threads),
                             "--out",         out.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

struct Row {
  std::map<std::string, std::string> f;
  double num(const std::string& k) const { return std::stod(f.at(k)); }
};

std::vector<Row> rows(const fs::path& csv) {
  const auto t = read_csv(csv);
  std::vector<Row> out;
  for (std::size_t i = 1; i < t.size(); ++i) {
    Row r;
    for (std::size_t k = 0; k < t[0].size(); ++k) r.f[t[0][k]] = t[i].at(k);
    out.push_back(r);
  }
  return out;
}

TEST(TuneCli, ChoosesTheBestFeasiblePointAndItsParetoSet) {
  const auto dir = fresh_dir("best");
  const auto toml = short_paper(dir);
  const auto r = run_cli(tune_args(toml, dir / "out", 2), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml", "tune.json", "pareto.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const auto ev = rows(dir / "out" / "evaluations.csv");
  ASSERT_EQ(ev.size(), 24u);
  EXPECT_EQ(ev[0].f.at("stage"), "original");
  EXPECT_EQ(ev[0].num("controller.delayed.chi"), 1.1);
  EXPECT_EQ(ev[0].num("controller.delayed.eta"), 0.1);
  // The chosen row: the least mean chattering (all rows are feasible without --subject-to).
  std::size_t best = 0;
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (ev[i].num("chattering_mean") < ev[best].num("chattering_mean")) best = i;
  for (std::size_t i = 0; i < ev.size(); ++i)
    EXPECT_EQ(ev[i].f.at("chosen"), i == best ? "1" : "0") << i;
  // pareto.csv = the non-dominated rows, by brute force.
  std::set<std::string> front;
  for (const auto& p : rows(dir / "out" / "pareto.csv")) front.insert(p.f.at("index"));
  for (const auto& a : ev) {
    bool dominated = false;
    for (const auto& b : ev) {
      const double ca = a.num("chattering_mean"), cb = b.num("chattering_mean"),
                   ua = a.num("ultimate_bound_mean"), ub = b.num("ultimate_bound_mean");
      dominated = dominated || (cb <= ca && ub <= ua && (cb < ca || ub < ua));
    }
    EXPECT_EQ(front.count(a.f.at("index")) == 1, !dominated) << a.f.at("index");
    EXPECT_EQ(a.f.at("pareto"), dominated ? "0" : "1");
  }
  // tune.json agrees with the table; the original is the paper's χ = 1.1, η = 0.1.
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "tune.json"));
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["chosen"]["values"]["controller.delayed.chi"].get<double>(),
            ev[best].num("controller.delayed.chi"));
  EXPECT_EQ(j["chosen"]["metrics"]["chattering"].get<double>(), ev[best].num("chattering_mean"));
  EXPECT_EQ(j["original"]["values"]["controller.delayed.eta"].get<double>(), 0.1);
  EXPECT_EQ(j["run_seeds"].size(), 3u);
  EXPECT_TRUE(j["chosen"]["certificate"].contains("note"));

  // best.toml is a scenario `dhosmc sweep` accepts; its delayed rows reproduce the tuned mean
  // chattering bit for bit (the other controller runs beside it without changing it).
  const auto s = run_cli({"sweep", (dir / "out" / "best.toml").string(), "--seeds", "3", "--out",
                          (dir / "sweep").string(), "--no-figures", "--quiet"},
                         dir);
  ASSERT_EQ(s.code, 0) << s.err;
  const auto runs = rows(dir / "sweep" / "runs.csv");
  double sum = 0;
  int n = 0;
  for (const auto& row : runs)
    if (row.f.at("controller") == "delayed") sum += row.num("chattering"), ++n;
  ASSERT_EQ(n, 3);
  EXPECT_EQ(sum / 3, ev[best].num("chattering_mean"));
  // ...and simulate runs it.
  const auto sim = run_cli({"simulate", (dir / "out" / "best.toml").string(), "--out",
                            (dir / "sim").string(), "--no-figures"},
                           dir);
  EXPECT_EQ(sim.code, 0) << sim.err;
}

TEST(TuneCli, OutputsDoNotDependOnTheThreadCountAndResumeAfterAKill) {
  const auto dir = fresh_dir("threads");
  const auto toml = short_paper(dir);
  ASSERT_EQ(run_cli(tune_args(toml, dir / "one", 1, {"--no-figures"}), dir).code, 0);
  ASSERT_EQ(run_cli(tune_args(toml, dir / "two", 2, {"--no-figures"}), dir).code, 0);
  // (journal.csv is in completion order: a work file, not an output.)
  for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml", "tune.json"})
    EXPECT_TRUE(read_file(dir / "one" / f) == read_file(dir / "two" / f)) << f;

  // A kill mid-append leaves whole lines and a torn last one: the journal cut to 10 points and
  // half a line. The rerun reuses the 10 and gives the same files.
  const std::string journal = read_file(dir / "one" / "journal.csv");
  std::size_t pos = 0;
  for (int line = 0; line < 11; ++line) pos = journal.find('\n', pos) + 1;
  const auto next = journal.find('\n', pos);
  fs::create_directories(dir / "cut");
  write_file(dir / "cut" / "journal.csv", journal.substr(0, pos + (next - pos) / 2));
  const auto r = run_cli(tune_args(toml, dir / "cut", 2, {"--no-figures"}), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("tune: 10 evaluated points in"), std::string::npos) << r.err;
  for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml"})
    EXPECT_TRUE(read_file(dir / "one" / f) == read_file(dir / "cut" / f)) << f;
  const auto j = nlohmann::json::parse(read_file(dir / "cut" / "tune.json"));
  EXPECT_EQ(j["evaluations"]["from_journal"].get<int>(), 10);
}

TEST(TuneCli, ResumesAfterSigintAndSigkillWithTheSameFiles) {
  // The full 10 s scenario, long enough to be stopped midway (a quick machine may finish first:
  // then the rerun only rewrites the same files).
  const auto dir = fresh_dir("kill");
  write_file(dir / "paper.toml", paper_toml());
  auto args = [&](const fs::path& out) {
    return std::vector<std::string>{"tune",          (dir / "paper.toml").string(),
                                    "--vary",        "controller.delayed.chi=1.001:3",
                                    "--vary",        "controller.delayed.eta=0.005:1:log",
                                    "--minimize",    "chattering",
                                    "--seeds",       "4",
                                    "--evaluations", "80",
                                    "--threads",     "2",
                                    "--no-figures",  "--out",
                                    out.string()};
  };
  ASSERT_EQ(run_cli(args(dir / "whole"), dir).code, 0);
  // The signal goes once the journal holds a few points (whatever the machine's load: a fixed
  // delay can land before the handler is installed), then the exit code and stderr.
  auto stopped = [&](const fs::path& out, const char* sig) {
    std::string cmd = testing::sh_quote(DHOSMC_CLI);
    for (const auto& a : args(out)) cmd += " " + testing::sh_quote(a);
    const fs::path err = dir / (out.filename().string() + ".err");
    const std::string journal = testing::sh_quote((out / "journal.csv").string());
    const std::string script =
        cmd + " 2>" + testing::sh_quote(err.string()) +
        " & pid=$!; i=0; while [ \"$(wc -l 2>/dev/null < " + journal +
        " 2>/dev/null || echo 0)\" -lt 4 ] && [ $i -lt 6000 ]; do sleep 0.01; i=$((i+1)); "
        "done; kill -" +
        sig + " $pid; wait $pid; exit $?";
    const int status = std::system(("sh -c " + testing::sh_quote(script)).c_str());
    return std::pair<int, std::string>{WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                                       read_file(err)};
  };
  const auto [i_code, i_err] = stopped(dir / "int", "INT");
  EXPECT_TRUE(i_code == 130 || i_code == 0) << i_code << i_err;
  if (i_code == 130) {
    EXPECT_NE(i_err.find("rerun the same command to continue"), std::string::npos) << i_err;
    EXPECT_FALSE(fs::exists(dir / "int" / "best.toml"));
  }
  const auto [k_code, k_err] = stopped(dir / "kill", "KILL");
  EXPECT_NE(k_code, 2) << k_err;
  for (const char* out : {"int", "kill"}) {
    const auto r = run_cli(args(dir / out), dir);
    ASSERT_EQ(r.code, 0) << out << r.err;
    for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml"})
      EXPECT_TRUE(read_file(dir / "whole" / f) == read_file(dir / out / f)) << out << " " << f;
  }
  std::printf("(SIGINT exit %d, SIGKILL exit %d)\n", i_code, k_code);
}

// mpirun as the sweep's MPI tests run it (OpenMPI's allocations look leaked to LeakSanitizer).
std::string mpirun(int ranks) {
  return "ASAN_OPTIONS=detect_leaks=0 timeout 120 mpirun --allow-run-as-root --oversubscribe -x "
         "ASAN_OPTIONS -np " +
         std::to_string(ranks);
}

TEST(TuneCli, MpiRanksAndThreadsWriteTheSameFiles) {
  // scripts/setup.sh installs openmpi-bin: a missing mpirun is a broken setup, not a skip.
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  const auto dir = fresh_dir("mpi");
  const auto toml = short_paper(dir);
  ASSERT_EQ(run_cli(tune_args(toml, dir / "single", 1, {"--no-figures"}), dir).code, 0);
  // 1 rank under mpirun takes the MPI path with no peers; 3 ranks share a local batch of one
  // point's 3 seeds one each.
  for (const auto& [ranks, threads] :
       std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 1}, {2, 2}}) {
    const std::string name = "np" + std::to_string(ranks) + "t" + std::to_string(threads);
    const auto r =
        run_cli(tune_args(toml, dir / name, threads, {"--no-figures"}), dir, mpirun(ranks));
    ASSERT_EQ(r.code, 0) << name << r.err;
    // Rank 0 alone reports.
    std::size_t chosen = 0;
    for (auto pos = r.err.find("tune: chosen"); pos != std::string::npos;
         pos = r.err.find("tune: chosen", pos + 1))
      ++chosen;
    EXPECT_EQ(chosen, 1u) << r.err;
    for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml", "tune.json"})
      EXPECT_TRUE(read_file(dir / "single" / f) == read_file(dir / name / f)) << name << " " << f;
  }
}

TEST(TuneCli, MpiResumesFromAJournalAndAfterRankZeroIsKilled) {
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  const auto dir = fresh_dir("mpi_resume");
  const auto toml = short_paper(dir);
  ASSERT_EQ(run_cli(tune_args(toml, dir / "whole", 2, {"--no-figures"}), dir).code, 0);
  // A journal of 10 points and a torn line, resumed by 2 ranks.
  const std::string journal = read_file(dir / "whole" / "journal.csv");
  std::size_t pos = 0;
  for (int line = 0; line < 11; ++line) pos = journal.find('\n', pos) + 1;
  fs::create_directories(dir / "cut");
  write_file(dir / "cut" / "journal.csv", journal.substr(0, pos + 7));
  const auto r = run_cli(tune_args(toml, dir / "cut", 1, {"--no-figures"}), dir, mpirun(2));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("tune: 10 evaluated points in"), std::string::npos) << r.err;
  for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml"})
    EXPECT_TRUE(read_file(dir / "whole" / f) == read_file(dir / "cut" / f)) << f;

  // SIGKILL of rank 0 (the writer) once its journal holds a few points: mpirun ends the job; a
  // rerun under MPI gives the files of the whole run. The 10 s scenario, 4 seeds, 80 points.
  write_file(dir / "long.toml", paper_toml());
  std::vector<std::string> args{"tune",          (dir / "long.toml").string(),
                                "--vary",        "controller.delayed.chi=1.001:3",
                                "--vary",        "controller.delayed.eta=0.005:1:log",
                                "--minimize",    "chattering",
                                "--seeds",       "4",
                                "--evaluations", "80",
                                "--threads",     "1",
                                "--no-figures"};
  auto with_out = [&](const char* out) {
    auto a = args;
    a.push_back("--out");
    a.push_back((dir / out).string());
    return a;
  };
  ASSERT_EQ(run_cli(with_out("ref"), dir).code, 0);
  std::string cmd = testing::sh_quote(DHOSMC_CLI);
  for (const auto& a : with_out("killed")) cmd += " " + testing::sh_quote(a);
  const std::string pidfile = testing::sh_quote((dir / "rank0.pid").string());
  const std::string table = testing::sh_quote((dir / "killed" / "journal.csv").string());
  // Each rank: rank 0 records its pid, then both exec dhosmc (the same pid).
  const std::string rank = "if [ \"$OMPI_COMM_WORLD_RANK\" = 0 ]; then echo $$ > " + pidfile +
                           "; fi; exec " + cmd + " 2>/dev/null";
  const std::string script = mpirun(2) + " sh -c " + testing::sh_quote(rank) +
                             " & job=$!; i=0; while [ \"$(wc -l 2>/dev/null < " + table +
                             " || echo 0)\" -lt 6 ] && [ $i -lt 3000 ]; do sleep 0.01; "
                             "i=$((i+1)); done; kill -KILL $(cat " +
                             pidfile + "); wait $job; exit $?";
  const int status = std::system(("sh -c " + testing::sh_quote(script) + " 2>/dev/null").c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  EXPECT_NE(code, 0) << "the job was not killed";
  EXPECT_FALSE(fs::exists(dir / "killed" / "best.toml"));
  const auto again = run_cli(with_out("killed"), dir, mpirun(2));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("evaluated points in"), std::string::npos) << again.err;
  for (const char* f : {"evaluations.csv", "pareto.csv", "best.toml"})
    EXPECT_TRUE(read_file(dir / "ref" / f) == read_file(dir / "killed" / f)) << f;
}

TEST(TuneCli, MpiReportsBadInputOnRankZeroOnlyAndRefusesAForeignJournal) {
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  const auto dir = fresh_dir("mpi_bad");
  const auto toml = short_paper(dir);
  auto r = run_cli(tune_args(toml, dir / "out", 1, {"--vary", "controller.delayed.chii=1:2"}), dir,
                   mpirun(2));
  EXPECT_EQ(r.code, 2) << r.err;
  std::size_t said = 0;
  for (auto pos = r.err.find("dhosmc: error:"); pos != std::string::npos;
       pos = r.err.find("dhosmc: error:", pos + 1))
    ++said;
  EXPECT_EQ(said, 1u) << "rank 0 alone reports: " << r.err;
  EXPECT_NE(r.err.find("--vary controller.delayed.chii"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A journal of another tune: rank 0's verdict reaches the peer, which exits too.
  ASSERT_EQ(run_cli(tune_args(toml, dir / "other", 1, {"--no-figures"}), dir).code, 0);
  auto args = tune_args(toml, dir / "other", 1, {"--no-figures"});
  ASSERT_EQ(args[10], "--seeds");
  args[11] = "2";
  r = run_cli(args, dir, mpirun(2));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("journal.csv belongs to another tune"), std::string::npos) << r.err;
}

TEST(TuneCli, MpiRefusalDuringARunIsExitTwoAndNothingFeasibleExitThree) {
  ASSERT_FALSE(find_program("mpirun").empty()) << "mpirun is not on PATH: install openmpi-bin";
  // δ_n ≠ 0 first at t = 0.505, after the load's trial evaluation: refused during the runs of
  // the first batch, on rank 0 and on the peers; no rank may wait for ever (`timeout`).
  const auto dir = fresh_dir("mpi_refusal");
  const auto toml = short_paper(dir);
  for (int ranks : {2, 3}) {
    const auto out = dir / ("np" + std::to_string(ranks));
    const auto r = run_cli(
        tune_args(toml, out, 1,
                  {"--no-figures", "--set", R"x(signals.delta=["0","0","(t>0.5)*(t<0.6)"])x"}),
        dir, mpirun(ranks));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("signals.delta[2]"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the points evaluated so far are kept"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "best.toml"));
  }
  // Nothing feasible: exit 3 from rank 0 after the peers were released (no rank left waiting).
  const auto r = run_cli(tune_args(toml, dir / "infeasible", 1,
                                   {"--no-figures", "--subject-to", "ultimate_bound<=1e-9"}),
                         dir, mpirun(2));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no evaluated point meets"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "infeasible" / "tune.json"));
  EXPECT_FALSE(fs::exists(dir / "infeasible" / "best.toml"));
}

TEST(TuneCli, AThreeParameterVaryWithTheDesignsRho) {
  // ρ of the inline design with χ and η: every controller naming the design moves with ρ, so
  // --controller picks the delayed law; best.toml keeps design = "inline" with the chosen ρ.
  const auto dir = fresh_dir("rho");
  write_file(dir / "inline.toml", replaced(read_file(example("paper_inline.toml")),
                                           "duration = 10.0", "duration = 2.0"));
  const std::vector<std::string> args{"tune",
                                      (dir / "inline.toml").string(),
                                      "--vary",
                                      "design.rho=0.5:5",
                                      "--vary",
                                      "controller.delayed.chi=1.001:3",
                                      "--vary",
                                      "controller.delayed.eta=0.005:1:log",
                                      "--controller",
                                      "delayed",
                                      "--minimize",
                                      "chattering",
                                      "--seeds",
                                      "2",
                                      "--evaluations",
                                      "30",
                                      "--no-figures",
                                      "--out",
                                      (dir / "out").string()};
  const auto r = run_cli(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ev = rows(dir / "out" / "evaluations.csv");
  ASSERT_EQ(ev.size(), 30u);
  EXPECT_EQ(ev[0].f.at("stage"), "original");
  EXPECT_EQ(ev[0].num("design.rho"), 2.0);
  std::set<std::string> rhos;
  std::size_t best = 0;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    rhos.insert(ev[i].f.at("design.rho"));
    EXPECT_GE(ev[i].num("design.rho"), 0.5);
    EXPECT_LE(ev[i].num("design.rho"), 5.0);
    if (ev[i].num("chattering_mean") < ev[best].num("chattering_mean")) best = i;
  }
  EXPECT_GE(rhos.size(), 25u);  // ρ really varies
  EXPECT_EQ(ev[best].f.at("chosen"), "1");
  // best.toml: ρ the chosen one; dhosmc sweep reproduces the tuned mean chattering bit for bit,
  // the ILF law (on the same design) beside it.
  const std::string best_toml = read_file(dir / "out" / "best.toml");
  EXPECT_NE(best_toml.find("inline"), std::string::npos) << best_toml;
  const auto s = run_cli({"sweep", (dir / "out" / "best.toml").string(), "--seeds", "2", "--out",
                          (dir / "sweep").string(), "--no-figures", "--quiet"},
                         dir);
  ASSERT_EQ(s.code, 0) << s.err;
  double sum = 0;
  int n = 0;
  for (const auto& row : rows(dir / "sweep" / "runs.csv"))
    if (row.f.at("controller") == "delayed") sum += row.num("chattering"), ++n;
  ASSERT_EQ(n, 2);
  EXPECT_EQ(sum / 2, ev[best].num("chattering_mean"));
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "tune.json"));
  EXPECT_EQ(j["chosen"]["values"]["design.rho"].get<double>(), ev[best].num("design.rho"));
}

// A first-order plant under u = −k sign(x) from x₀ = 1, no noise, Euler with h = 1e-3: x falls by
// h·k a step and chatters within h·k < r = 0.1 once in, so max |u| = k and the settling time is
// h·⌈0.9/(h·k)⌉ (+∞ for k < 0.9/(5 − 0.5), no dwell of 0.5 s left in the 5 s run). Minimizing
// max |u| subject to settle_time ≤ 3 puts the optimum at k = 0.9/3 = 0.3, the constraint active.
TEST(TuneCli, ALogGainOverSevenDecadesFindsTheOptimumOnAnActiveConstraint) {
  const auto dir = fresh_dir("smc");
  write_file(dir / "smc.toml", R"toml([plant]
order = 1
x0 = [1.0]
[signals]
d = "0"
w = ["0"]
[simulation]
step = 1e-3
duration = 5.0
seed = 1
[output]
settle_radius = 0.1
figures = false
[[controller]]
name = "smc"
kind = "smc"
k = 1.0
c = [1.0]
)toml");
  const auto r =
      run_cli({"tune", (dir / "smc.toml").string(), "--vary", "controller.smc.k=1e-6:10:log",
               "--minimize", "max_abs_u", "--subject-to", "settle_time<=3", "--seeds", "1",
               "--evaluations", "60", "--no-figures", "--out", (dir / "out").string()},
              dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ev = rows(dir / "out" / "evaluations.csv");
  int below = 0, decades[7] = {};
  for (const auto& e : ev) {
    const double k = e.num("controller.smc.k");
    EXPECT_EQ(e.num("max_abs_u_mean"), k);  // |u| = k at every sample
    if (e.f.at("stage") == "global")
      ++decades[std::min(6, static_cast<int>(std::floor(std::log10(k) + 6)))];
    // Never settled below 0.9/4.5 = 0.2: infeasible, the settling time +∞ in the table.
    if (k < 0.199) {
      ++below;
      EXPECT_EQ(e.f.at("feasible"), "0") << k;
    }
  }
  for (int d = 0; d < 7; ++d) EXPECT_GE(decades[d], 2) << "decade 1e" << d - 6;
  EXPECT_GE(below, 10);
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "tune.json"));
  const double k = j["chosen"]["values"]["controller.smc.k"].get<double>();
  EXPECT_GE(k, 0.3 * (1 - 1e-9));
  EXPECT_LT(k, 0.3 * (1 + 2e-3)) << "the optimum is k = 0.3";
  const double settle = j["chosen"]["metrics"]["settle_time"].get<double>();
  EXPECT_LE(settle, 3.0);
  EXPECT_GT(settle, 3.0 - 2e-3);  // active: within two steps of the bound
}

TEST(TuneCli, ABudgetAtOrBelowTheGlobalStageLeavesNoLocalStage) {
  // --evaluations 2: the original and one Halton point; --global 9 of 10: the original and 9
  // Halton points. Neither leaves a local stage; --global 10 of 10 is refused (bad input table).
  const auto dir = fresh_dir("budget");
  const auto toml = short_paper(dir);
  for (const auto& [budget, global] :
       std::vector<std::pair<std::string, std::string>>{{"2", ""}, {"10", "9"}}) {
    std::vector<std::string> extra{"--no-figures"};
    if (!global.empty()) extra.insert(extra.end(), {"--global", global});
    auto args = tune_args(toml, dir / ("e" + budget), 1, extra);
    ASSERT_EQ(args[12], "--evaluations");
    args[13] = budget;
    const auto r = run_cli(args, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto ev = rows(dir / ("e" + budget) / "evaluations.csv");
    ASSERT_EQ(ev.size(), std::stoul(budget));
    EXPECT_EQ(ev[0].f.at("stage"), "original");
    for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_EQ(ev[i].f.at("stage"), "global") << i;
    const auto j = nlohmann::json::parse(read_file(dir / ("e" + budget) / "tune.json"));
    EXPECT_EQ(j["local_result"], "no budget left") << j.dump();
  }
}

TEST(TuneCli, EtaTakesMultiplesOfTheStep) {
  const auto dir = fresh_dir("eta");
  const auto toml = short_paper(dir);
  ASSERT_EQ(run_cli(tune_args(toml, dir / "out", 2, {"--no-figures", "--global", "23"}), dir).code,
            0);
  const auto ev = rows(dir / "out" / "evaluations.csv");
  ASSERT_EQ(ev.size(), 24u);
  for (const auto& r : ev) {
    EXPECT_NE(r.f.at("stage"), "local");  // --global 23: the whole budget is the Halton design
    const double k = r.num("controller.delayed.eta") / 5e-3;
    EXPECT_NEAR(k, std::round(k), 1e-9) << r.f.at("controller.delayed.eta");
  }
}

TEST(TuneCli, AConstraintNoPointMeetsExitsThreeWithoutBestToml) {
  const auto dir = fresh_dir("infeasible");
  const auto toml = short_paper(dir);
  const auto r = run_cli(
      tune_args(toml, dir / "out", 2, {"--subject-to", "ultimate_bound<=1e-9", "--no-figures"}),
      dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("--subject-to: no evaluated point meets 'ultimate_bound<=1e-9'"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("least violation"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "best.toml"));
  EXPECT_TRUE(fs::exists(dir / "out" / "evaluations.csv"));
  const auto j = nlohmann::json::parse(read_file(dir / "out" / "tune.json"));
  EXPECT_EQ(j["status"], "infeasible");
}

TEST(TuneCli, BadInputExitsTwoNamingTheArgumentAndWritesNothing) {
  const auto dir = fresh_dir("bad");
  const auto toml = short_paper(dir);
  auto with = [&](std::vector<std::string> args) {
    std::vector<std::string> a{"tune", toml.string(), "--seeds",
                               "2",    "--out",       (dir / "out").string()};
    a.insert(a.end(), args.begin(), args.end());
    return run_cli(a, dir);
  };
  const std::vector<std::string> chi{"--vary", "controller.delayed.chi=1.01:2"};
  const std::vector<std::string> chat{"--minimize", "chattering"};
  auto cat = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {cat({"--vary", "controller.delayed.chii=1:2"}, chat), "controller.delayed.chii"},
      {cat({"--vary", "simulation.method=1:2"}, chat), "--vary simulation.method"},
      {cat({"--vary", "controller.delayed.chi=3:1.5"}, chat), "reversed"},
      {cat({"--vary", "controller.delayed.chi=2:2"}, chat), "reversed"},
      {cat({"--vary", "controller.delayed.chi=a:2"}, chat), "lower bound 'a'"},
      {cat({"--vary", "controller.delayed.chi=1.1:inf"}, chat), "upper bound 'inf'"},
      {cat({"--vary", "controller.delayed.chi=1.1"}, chat), "--vary"},
      {cat({"--vary", "controller.delayed.eta=0:1:log"}, chat), "lo > 0"},
      {cat({"--vary", "controller.delayed.chi=0.5:2"}, chat), "--vary controller.delayed.chi"},
      {cat(chi, {"--minimize", "chatering"}), "did you mean 'chattering'"},
      {cat(cat(chi, chat), {"--subject-to", "ultimate_bound<0.1"}), "--subject-to"},
      {cat(cat(chi, chat), {"--subject-to", "ultimate<=0.1"}), "not a metric"},
      {cat(cat(chi, chat), {"--subject-to", "ultimate_bound<=x"}), "bound 'x'"},
      {cat(cat(chi, chat), {"--controller", "hosmc"}), "--controller 'hosmc'"},
      {cat(cat(chi, chat), {"--controller", "nope"}), "no such controller"},
      {cat({"--vary", "signals.w_scale=0.5:2"}, chat), "--controller"},
      {cat(cat(chi, chat), {"--evaluations", "1"}), "--evaluations"},
      {cat(cat(chi, chat), {"--aggregate", "mode"}), "--aggregate"},
      {cat(cat(chi, chat), {"--global", "0"}), "--global"},
      // A Halton stage as large as the budget: refused (docs/tune.md, Stages).
      {cat(cat(chi, chat), {"--evaluations", "10", "--global", "10"}), "--global"},
      {cat({"--vary", "controller.delayed.eta=0.001:0.004"}, chat), "no multiple of the step"},
      {cat({"--vary", "controller.delayed.chi=1.1:2", "--vary", "controller.delayed.chi=1.2:3"},
           chat),
       "varied twice"},
  };
  for (const auto& [args, what] : cases) {
    const auto r = with(args);
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << what;
  }
  const auto s =
      run_cli({"tune", toml.string(), "--seeds", "0", "--vary", "controller.delayed.chi=1.01:2",
               "--minimize", "chattering", "--out", (dir / "out").string()},
              dir);
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.err.find("--seeds"), std::string::npos) << s.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace dhosmc
