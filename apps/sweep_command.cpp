// dhosmc sweep FILE.toml --grid key=v1,v2,... [--grid ...] --seeds N --out DIR [--threads k]
//                        [--set key=value]... [--no-figures] [--quiet]
// Runs every controller of the scenario at each grid point × seed (one Simulator per run, all
// controllers in lockstep on one realization), appends DIR/runs.csv run by run, and once complete
// writes it in canonical order with DIR/summary.json and DIR/figures/. A rerun of the same
// command skips the runs already in the table. DIR is locked from before its first read to the
// end, so a second sweep into it is refused (exit 2). Under mpirun (built with DHOSMC_WITH_MPI) the
// points are split over the ranks (point p on rank p mod size); rank 0 writes every file.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/sweep_figures.hpp"
#include "dhosmc/io/sweep_grid.hpp"
#include "dhosmc/io/sweep_summary.hpp"
#include "dhosmc/io/sweep_table.hpp"
#include "mpi_world.hpp"

namespace dhosmc::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) {
  g_stop = true;
}

struct SweepOptions {
  std::string file, out;
  std::vector<std::string> grids, sets;
  std::string seeds, threads;  // text, parsed by parse_integer: no octal "010", no wrapping
  bool no_figures = false, quiet = false;
  bool numeric_certificate = false;  // also draw numeric_certificate_curves (seconds per point)
  std::string numeric_analysis;      // "" (design) | "design" | "optimize": their level sets
};

// Progress on stderr, counted as runs.csv counts (a run = one controller on one realization):
// one updated line on a terminal, else a line every 10 % (at most one a second). A rate and the
// time left are shown only once measured (a second of work), never as "0 runs/s".
class Progress {
 public:
  // total and already count realizations; each holds `controllers` runs.
  Progress(std::int64_t total, std::int64_t already, int controllers, bool quiet)
      : total_(total),
        start_done_(already),
        per_(controllers),
        quiet_(quiet),
        tty_(::isatty(2) != 0),
        t0_(std::chrono::steady_clock::now()),
        last_(t0_) {}
  void update(std::int64_t done, bool final = false) {
    if (quiet_ || total_ == 0 || (final && done == last_done_)) return;
    const auto now = std::chrono::steady_clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    const int decile = static_cast<int>(10 * done / total_);
    if (!final) {
      if (tty_ && since_last < 0.2) return;
      if (!tty_ && (decile == last_decile_ || since_last < 1) && since_last < 10) return;
    }
    last_ = now;
    last_decile_ = decile;
    last_done_ = done;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const std::int64_t ran = (done - start_done_) * per_;
    const long long runs = static_cast<long long>(done * per_),
                    all = static_cast<long long>(total_ * per_);
    char rate[80] = "";
    if (final) {
      std::snprintf(rate, sizeof rate, ", %lld run%s in %.1f s", static_cast<long long>(ran),
                    ran == 1 ? "" : "s", el);
    } else if (el >= 1 && ran > 0) {
      const double r = static_cast<double>(ran) / el;
      std::snprintf(rate, sizeof rate, ", %.3g runs/s, %.0f s left", r,
                    std::ceil(static_cast<double>(all - runs) / r));
    }
    const int pct = static_cast<int>(100 * done / total_);
    char line[240];
    if (tty_) {
      const int w = 30, fill = static_cast<int>(w * done / total_);
      std::snprintf(line, sizeof line, "\r[%s%s] %lld/%lld runs (%d %%)%s\033[K",
                    std::string(fill, '#').c_str(), std::string(w - fill, '.').c_str(), runs, all,
                    pct, rate);
      std::fputs(line, stderr);
      if (final) std::fputc('\n', stderr);
    } else {
      std::snprintf(line, sizeof line, "sweep: %lld/%lld runs (%d %%)%s\n", runs, all, pct, rate);
      std::fputs(line, stderr);
    }
  }

 private:
  std::int64_t total_, start_done_;
  int per_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point t0_, last_;
  int last_decile_ = -1;
  std::int64_t last_done_ = -1;
};

constexpr int kTagRun = 1, kTagDone = 2, kTagRefusal = 3;  // a peer's mid-run refusal

// Rank 0's verdict on the output directory (0 ok, else exit code) and its message; then the
// done flags of every run.
void broadcast_status(const World& world, int& code, std::string& message,
                      std::vector<char>& done) {
  std::string flags(done.begin(), done.end());
  broadcast(world, code);
  broadcast(world, message);
  broadcast(world, flags);
  done.assign(flags.begin(), flags.end());
}

int sweep(const SweepOptions& o, const World& world) {
  namespace fs = std::filesystem;
  SweepSpec spec;
  spec.scenario_path = o.file;
  spec.sets = o.sets;
  // Ranges: --seeds >= 1 (load_sweep_points bounds the runs), --threads 0 (all cores) … the limit.
  constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
  spec.seeds = static_cast<int>(parse_integer(o.seeds, "--seeds", 1, kIntMax));
  const std::int64_t threads_in =
      o.threads.empty() ? 0 : parse_integer(o.threads, "--threads", 0, kIntMax);
  AnalysisNorm analysis = AnalysisNorm::kDesign;
  if (!o.numeric_analysis.empty()) {
    if (!o.numeric_certificate) throw InputError("--numeric-analysis needs --numeric-certificate");
    if (o.numeric_analysis == "optimize")
      analysis = AnalysisNorm::kOptimized;
    else if (o.numeric_analysis != "design")
      throw InputError("--numeric-analysis must be design or optimize, got \"" +
                       o.numeric_analysis + "\"");
  }
  for (const auto& g : o.grids) spec.axes.push_back(parse_grid(g));
  OutputSpec output;
  std::vector<SweepSource> sources;
  const auto points = load_sweep_points(spec, &output, &sources);  // validates everything
  const Scenario& base = points.front().scenario;
  const bool figures = output.figures && !o.no_figures && !spec.axes.empty();
  if (figures && find_program("gnuplot").empty())
    throw InputError(
        "gnuplot was not found on PATH; the figures need it (install gnuplot, or pass "
        "--no-figures, or set [output] figures = false)");
  if (threads_in > kMaxSweepThreads)
    throw InputError("--threads " + std::to_string(threads_in) + " exceeds the limit of " +
                     std::to_string(kMaxSweepThreads) + " (docs/limits.md)");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads =
      threads_in > 0 ? static_cast<int>(threads_in) : std::max(1, cores / world.local_size);
  const std::int64_t runs = point_count(spec) * spec.seeds;
  const std::string hash = sweep_hash(spec, sources);

  // Rank 0 owns the directory; the others learn what is done.
  std::unique_ptr<SweepTable> table;
  std::vector<char> done(static_cast<std::size_t>(runs), 0);
  if (world.rank == 0) {
    int code = 0;
    std::string message;
    try {
      table = std::make_unique<SweepTable>(fs::path(o.out), spec, base, sources);
      for (std::int64_t r = 0; r < runs; ++r) done[r] = table->done()[r];
    } catch (const InputError& e) {
      code = 2, message = e.what();
    }
    if (world.mpi) broadcast_status(world, code, message, done);
    if (code) throw InputError(message);
  } else {
    int code = 0;
    std::string message;
    broadcast_status(world, code, message, done);
    if (code) return code;  // rank 0 reports it
  }

  std::vector<std::int64_t> tasks;
  for (std::int64_t r = 0; r < runs; ++r)
    if (!done[r] && (r / spec.seeds) % world.size == world.rank) tasks.push_back(r);
  std::int64_t finished =
      table ? table->done_count() : 0;  // on rank 0: runs in the table, all ranks
  const int controllers = static_cast<int>(base.controllers.size());
  Progress progress(runs, finished, controllers, o.quiet || world.rank != 0);
  if (world.rank == 0 && !o.quiet && finished > 0)
    std::fprintf(stderr, "sweep: %lld of %lld runs already in %s, resuming\n",
                 static_cast<long long>(finished * controllers),
                 static_cast<long long>(runs * controllers), table->path().c_str());

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  int peers_running = world.size - 1;  // rank 0: ranks that have not reported done
  std::string peer_refusal;            // rank 0: the first mid-run refusal a peer reported
  auto poll_peers = [&] {
    if (!world.mpi || world.rank != 0) return;
    for (Message m; poll_message(world, m);) {
      if (m.tag == kTagDone) {
        --peers_running;
        continue;
      }
      if (m.tag == kTagRefusal) {  // stop here too; the peers' finished runs still arrive
        if (peer_refusal.empty()) peer_refusal = m.bytes;
        g_stop = true;
        continue;
      }
      const auto nl = m.bytes.find('\n');  // "<run>\n<rows>"
      table->append(std::stoll(m.bytes.substr(0, nl)), m.bytes.substr(nl + 1));
      ++finished;
    }
  };
  auto on_run = [&](SweepRun&& r) {
    const std::string rows = sweep_rows(spec, points[r.point].scenario, r);
    if (world.rank == 0) {
      table->append(r.index, rows);
      ++finished;
      progress.update(finished);
      return;
    }
    send_to_root(world, kTagRun, std::to_string(r.index) + "\n" + rows);
  };
  auto idle = [&] {
    poll_peers();
    progress.update(finished);
  };
  // Rank 0 drains the peers often: a full shared-memory queue makes their MPI_Send spin.
  // A refusal first noticed mid-run names the point; the runs finished before it stay in the
  // table (a rerun resumes them).
  auto kept = [&] {
    return "; the " + std::to_string(finished * controllers) + " runs finished are kept in " +
           table->path().string() + " (a rerun resumes them)";
  };
  // Under MPI every rank, refused or not, reports done and rank 0 drains all the peers' runs
  // before it reports the refusal: nothing finished is lost and no rank waits for ever.
  std::string refusal;
  try {
    // Controllers the grid does not touch run once per seed (on each rank), their rows written at
    // every point.
    run_sweep(points, spec.seeds, tasks, threads, g_stop, on_run, idle, world.mpi ? 0.002 : 0.1,
              shared_controllers(spec, base));
  } catch (const SweepInputError& e) {
    std::string where;
    const auto c = point_coordinates(spec, e.point);
    for (std::size_t i = 0; i < spec.axes.size(); ++i)
      where += (i ? ", " : "") + spec.axes[i].key + "=" + spec.axes[i].values[c[i]];
    refusal = (where.empty() ? "" : "--grid: the point " + where + ": ") + e.what();
  } catch (const InputError& e) {  // a thread that cannot be started
    refusal = "--threads " + std::to_string(threads) + ": " + e.what();
  }

  if (world.mpi) {
    if (world.rank != 0) {
      if (!refusal.empty()) send_to_root(world, kTagRefusal, refusal);
      send_to_root(world, kTagDone, "");
      if (!refusal.empty()) throw InputError(refusal);  // (rank 0 reports it)
    } else {
      while (peers_running > 0) {
        poll_peers();
        progress.update(finished);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  }
  if (world.rank != 0) return 0;
  if (refusal.empty()) refusal = peer_refusal;
  if (!refusal.empty()) throw InputError(refusal + kept());
  progress.update(finished, true);
  if (finished < runs) {
    std::fprintf(stderr,
                 "sweep: interrupted with %lld of %lld runs in %s; rerun the same command to "
                 "continue\n",
                 static_cast<long long>(finished * controllers),
                 static_cast<long long>(runs * controllers), table->path().c_str());
    return 130;
  }
  table->finish();
  write_sweep_summary(o.out, spec, base, hash);
  if (figures) {
    std::vector<std::string> notes;
    auto references = certificate_curves(points, spec.seeds, curve_axes(spec), &notes);
    if (o.numeric_certificate)
      for (auto& r :
           numeric_certificate_curves(points, spec.seeds, curve_axes(spec), &notes, analysis))
        references.push_back(std::move(r));
    if (!o.quiet)
      for (const auto& line : notes) std::fprintf(stderr, "sweep: %s\n", line.c_str());
    write_sweep_figures(o.out, spec, base, references);
  }
  if (!o.quiet)
    std::fprintf(stderr, "sweep: %lld runs (%zu points x %d seeds x %d controllers) in %s\n",
                 static_cast<long long>(runs * controllers), points.size(), spec.seeds, controllers,
                 o.out.c_str());
  return 0;
}

}  // namespace

void register_sweep(CLI::App& app, Action& run) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Monte-Carlo sweep: every controller at each grid point x seed; writes runs.csv, "
      "summary.json and figures (resumable; splits over MPI ranks under mpirun)");
  cmd->add_option("FILE", o->file, "scenario file (TOML)")->required();
  cmd->add_option("--grid", o->grids,
                  "key=v1,v2,... with a scenario key as in --set and TOML values, e.g. "
                  "signals.w_scale=0.5,1,2 (repeatable: the cartesian product)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--seeds", o->seeds, "number of seeds (realizations) per point, >= 1")
      ->type_name("INT")
      ->required();
  cmd->add_option("--out", o->out, "output directory (created if needed)")->required();
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->type_name("INT");
  cmd->add_option("--set", o->sets, "override key=value at every point (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_flag("--no-figures", o->no_figures, "do not run gnuplot");
  cmd->add_flag("--numeric-certificate", o->numeric_certificate,
                "the figures against a noise scale also draw the numeric ISS certificate of each "
                "hosmc/delayed-hosmc controller (certify --numeric per point: seconds each)");
  cmd->add_option("--numeric-analysis", o->numeric_analysis,
                  "with --numeric-certificate: design (V's level sets, default) or optimize (an "
                  "analysis norm W chosen by NLopt, as certify --analysis optimize: minutes per "
                  "point)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o, &run] {
    run = [o] {
      const World world = init_world();
      return run_in_world(world, [&] { return sweep(*o, world); });
    };
  });
}

}  // namespace dhosmc::cli
