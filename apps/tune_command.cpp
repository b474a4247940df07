// dhosmc tune FILE.toml --vary KEY=LO:HI[:log]... --minimize METRIC... [--subject-to 'M<=V']...
//                       --seeds N [--evaluations E] [--global G] [--controller NAME] [--aggregate
//                       mean|median|max]
//                       --out DIR [--threads k] [--set key=value]... [--no-figures] [--quiet]
// Tunes one controller's keys (docs/tune.md): a Halton design of the box, then NLopt's BOBYQA
// (COBYLA with constraints) from its best point, every point run over the same seeds. Each
// evaluated point goes to DIR/journal.csv at once, so that a rerun of an interrupted tune reuses
// it; the outputs are written, each atomically, once the tune is finished. Under mpirun (built
// with DHOSMC_WITH_MPI) rank 0 runs the search, the journal and the outputs; each batch of points
// it needs is broadcast and its (point, seed) runs are split over all the ranks.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/tune_run.hpp"
#include "mpi_world.hpp"

namespace dhosmc::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_tune_signal(int) {
  g_stop = true;
}

struct TuneOptions {
  std::string file, out, seeds, evaluations = "200", global, controller, aggregate = "mean",
                                threads;
  std::vector<std::string> vary, minimize, subject_to, sets;
  bool no_figures = false, quiet = false;
};

// ---- under MPI: rank 0 broadcasts each batch (the points' exact values), every rank runs the
// tasks t = point·seeds + seed with t mod size = rank and sends their metric vectors to rank 0;
// an empty batch ends the workers. A run's result depends on its point and seed only, so the
// outputs do not depend on the ranks.
constexpr int kTagSeed = 11, kTagBatchDone = 12;  // a task's metrics; a rank's batch finished

std::string encode_doubles(std::int64_t head, const std::vector<double>& v) {
  std::string b(sizeof head + v.size() * sizeof(double), '\0');
  std::memcpy(b.data(), &head, sizeof head);
  if (!v.empty()) std::memcpy(b.data() + sizeof head, v.data(), v.size() * sizeof(double));
  return b;
}

std::vector<double> decode_doubles(const std::string& b, std::int64_t& head) {
  std::memcpy(&head, b.data(), sizeof head);
  std::vector<double> v((b.size() - sizeof head) / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), b.data() + sizeof head, v.size() * sizeof(double));
  return v;
}

// The batch as bytes: the number of coordinates, then the values, point after point.
std::string encode_batch(const std::vector<std::vector<double>>& xs) {
  std::vector<double> flat;
  for (const auto& x : xs) flat.insert(flat.end(), x.begin(), x.end());
  return encode_doubles(xs.empty() ? 0 : static_cast<std::int64_t>(xs[0].size()), flat);
}

std::vector<std::vector<double>> decode_batch(const std::string& b) {
  std::int64_t d = 0;
  const auto flat = decode_doubles(b, d);
  std::vector<std::vector<double>> xs;
  for (std::size_t i = 0; d > 0 && i < flat.size(); i += static_cast<std::size_t>(d))
    xs.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                    flat.begin() + static_cast<std::ptrdiff_t>(i + d));
  return xs;
}

std::vector<std::int64_t> share(std::size_t points, int seeds, const World& w) {
  std::vector<std::int64_t> tasks;
  for (std::int64_t t = w.rank; t < static_cast<std::int64_t>(points) * seeds; t += w.size)
    tasks.push_back(t);
  return tasks;
}

// A rank other than 0: runs its share of every batch until the empty one.
void serve_batches(const TuneSession& session, const World& world) {
  for (;;) {
    std::string batch;
    broadcast(world, batch, /*sleeping=*/true);  // rank 0 may search for a while
    if (batch.empty()) return;
    const auto xs = decode_batch(batch);
    std::string refusal;  // a signal refused mid-run: rank 0 reports it
    try {
      session.run_seeds(session.points(xs), share(xs.size(), session.spec().seeds, world), g_stop,
                        [&](std::int64_t t, std::vector<double>&& v) {
                          send_to_root(world, kTagSeed, encode_doubles(t, v));
                        });
    } catch (const InputError& e) {
      refusal = *e.what() ? e.what() : "refused";
    }
    send_to_root(world, kTagBatchDone, refusal);  // (fewer seeds than its share: stopped)
  }
}

// Rank 0's batch runner: the contract of TuneSession::run_points, its share run here while it
// collects the others' runs.
std::vector<TuneSession::PointRuns> run_batch_on_ranks(
    const TuneSession& session, const World& world, const std::vector<std::vector<double>>& xs,
    const std::atomic<bool>& stop,
    const std::function<void(std::size_t, const TuneSession::PointRuns&)>& on_point) {
  const auto points = session.points(xs);  // refuses a point before any rank runs it
  std::string batch = encode_batch(xs);
  broadcast(world, batch);
  const int seeds = session.spec().seeds;
  std::vector<TuneSession::PointRuns> out(xs.size(),
                                          TuneSession::PointRuns(static_cast<std::size_t>(seeds)));
  std::vector<int> left(xs.size(), seeds);
  std::size_t complete = 0;
  auto take = [&](std::int64_t t, std::vector<double>&& v) {
    const auto p = static_cast<std::size_t>(t / seeds);
    out[p][static_cast<std::size_t>(t % seeds)] = std::move(v);
    if (--left[p] == 0) {
      ++complete;
      if (on_point) on_point(p, out[p]);
    }
  };
  int running = world.size - 1;
  std::string refusal;
  auto poll = [&] {
    for (Message m; poll_message(world, m);) {
      if (m.tag == kTagBatchDone) {
        --running;
        if (refusal.empty()) refusal = m.bytes;
      } else {
        std::int64_t t = 0;
        auto v = decode_doubles(m.bytes, t);
        take(t, std::move(v));
      }
    }
  };
  // Every rank reports its batch done, refused or not: nothing finished is lost, no rank waits
  // for ever. Rank 0 drains the peers often (a full shared-memory queue makes MPI_Send spin).
  std::exception_ptr own;
  try {
    session.run_seeds(points, share(xs.size(), seeds, world), stop, take, poll, 0.002);
  } catch (const InputError&) {
    own = std::current_exception();
  }
  while (running > 0) {
    poll();
    if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (own) std::rethrow_exception(own);
  if (!refusal.empty()) throw SweepInputError(refusal, -1, -1);
  if (complete < xs.size()) throw TuneInterrupted();
  return out;
}

// Rank 0 ends the workers' loop once (an empty batch), however the search ends.
struct ReleaseWorkers {
  const World& world;
  bool released = false;
  void operator()() {
    if (released || !world.mpi || world.rank != 0) return;
    released = true;
    std::string none;
    broadcast(world, none);
  }
  ~ReleaseWorkers() { (*this)(); }
};

int tune(const TuneOptions& o, const World& world) {
  TuneSpec spec;
  spec.scenario_path = o.file;
  spec.sets = o.sets;
  constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
  spec.seeds = static_cast<int>(parse_integer(o.seeds, "--seeds", 1, 100000));
  spec.evaluations = static_cast<int>(parse_integer(o.evaluations, "--evaluations", 2, 1000000));
  if (!o.global.empty())
    spec.global = static_cast<int>(
        parse_integer(o.global, "--global", 1, std::max<std::int64_t>(1, spec.evaluations - 1)));
  const std::int64_t threads_in =
      o.threads.empty() ? 0 : parse_integer(o.threads, "--threads", 0, kIntMax);
  if (threads_in > kMaxSweepThreads)
    throw InputError("--threads " + std::to_string(threads_in) + " exceeds the limit of " +
                     std::to_string(kMaxSweepThreads) + " (docs/limits.md)");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  spec.threads =
      threads_in > 0 ? static_cast<int>(threads_in) : std::max(1, cores / world.local_size);
  if (o.aggregate == "mean")
    spec.aggregate = TuneAggregate::kMean;
  else if (o.aggregate == "median")
    spec.aggregate = TuneAggregate::kMedian;
  else if (o.aggregate == "max")
    spec.aggregate = TuneAggregate::kMax;
  else
    throw InputError("--aggregate '" + o.aggregate + "': expected mean, median or max");
  for (const auto& v : o.vary) spec.axes.push_back(parse_vary(v));
  spec.minimize = o.minimize;
  spec.subject_to = o.subject_to;
  spec.controller = o.controller;
  const TuneSession session(spec);  // validates everything; nothing written before
  const bool figures = !o.no_figures;
  if (figures && find_program("gnuplot").empty())
    throw InputError(
        "gnuplot was not found on PATH; pareto.png needs it (install gnuplot, or "
        "pass --no-figures)");

  // Rank 0 owns the directory (lock, journal, outputs); the others learn its verdict and serve.
  std::signal(SIGINT, on_tune_signal);
  std::signal(SIGTERM, on_tune_signal);
  if (world.rank != 0) {
    int code = 0;
    std::string message;
    broadcast(world, code);
    broadcast(world, message);
    if (code) return code;  // rank 0 reports it
    serve_batches(session, world);
    return 0;
  }
  std::unique_ptr<TuneJournal> opened;
  {
    int code = 0;
    std::string message;
    try {
      opened = std::make_unique<TuneJournal>(o.out, session);
    } catch (const InputError& e) {
      code = 2, message = e.what();
    }
    broadcast(world, code);
    broadcast(world, message);
    if (code) throw InputError(message);
  }
  TuneJournal& journal = *opened;
  const std::size_t journaled = journal.size();
  if (!o.quiet && journaled > 0)
    std::fprintf(stderr, "tune: %zu evaluated points in %s, reusing them\n", journaled,
                 journal.path().c_str());

  TuneReport report;
  const auto t0 = std::chrono::steady_clock::now();
  int last_decile = -1;
  auto progress = [&](std::size_t done) {
    const int decile = static_cast<int>(10 * done / spec.evaluations);
    if (o.quiet || decile == last_decile) return;
    last_decile = decile;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "tune: %zu/%d evaluations, %.1f s\n", done, spec.evaluations, el);
  };
  ReleaseWorkers release{world};
  TuneBatchRunner runner;
  if (world.mpi)
    runner = [&](const auto& xs, const std::atomic<bool>& stop, const auto& on_point) {
      return run_batch_on_ranks(session, world, xs, stop, on_point);
    };
  try {
    report = run_tune_session(session, &journal, g_stop, progress, runner);
    release();  // best.toml's check runs here alone
  } catch (const TuneInterrupted&) {
    std::fprintf(stderr,
                 "tune: interrupted with %zu evaluated points in %s; rerun the same command to "
                 "continue\n",
                 journal.size(), journal.path().c_str());
    return 130;
  } catch (const SweepInputError& e) {
    throw InputError(std::string(e.what()) + "; the points evaluated so far are kept in " +
                     journal.path().string() + " (a rerun reuses them)");
  }
  try {
    write_tune_outputs(o.out, session, report, figures, g_stop);
  } catch (const TuneInterrupted&) {
    std::fprintf(stderr, "tune: interrupted while checking best.toml; rerun to finish\n");
    return 130;
  }
  const auto& ev = report.result.evaluations;
  const auto& names = session.metric_names();
  const int obj = session.problem().objectives[0];
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report.result.best < 0) {
    std::string msg = "--subject-to: no evaluated point meets";
    for (const auto& c : spec.subject_to) msg += " '" + c + "'";
    const int v = report.result.best_violation;
    if (v >= 0) {
      msg += "; the least violation (relative " + exact_number(ev[v].violation) + ") is at";
      for (std::size_t i = 0; i < spec.axes.size(); ++i)
        msg +=
            std::string(i ? "," : "") + " " + spec.axes[i].key + " = " + exact_number(ev[v].x[i]);
      for (const auto& c : session.problem().constraints)
        msg += ", " + names[c.metric] + " = " + exact_number(ev[v].metrics[c.metric]);
    }
    msg += "; no best.toml written (evaluations.csv and tune.json hold the " +
           std::to_string(ev.size()) + " evaluations)";
    throw NumericalError(msg);
  }
  if (!o.quiet) {
    const auto& b = ev[report.result.best];
    std::string line = "tune: chosen";
    for (std::size_t i = 0; i < spec.axes.size(); ++i)
      line += std::string(i ? "," : "") + " " + spec.axes[i].key + " = " + exact_number(b.x[i]);
    std::fprintf(stderr,
                 "%s: %s %s = %.6g (%zu evaluations, %zu on the Pareto front, %.1f s) in %s\n",
                 line.c_str(), o.aggregate.c_str(), names[obj].c_str(), b.metrics[obj], ev.size(),
                 report.front.size(), el, o.out.c_str());
  }
  return 0;
}

}  // namespace

void register_tune(CLI::App& app, Action& run) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Tune a controller's keys for the noise: a Halton design of the box, then NLopt's BOBYQA "
      "(COBYLA with --subject-to) over the same seeds at every point; writes evaluations.csv, "
      "pareto.csv, best.toml, tune.json, pareto.png (resumable; splits the runs over MPI ranks "
      "under mpirun)");
  cmd->add_option("FILE", o->file, "scenario file (TOML)")->required();
  cmd->add_option("--vary", o->vary,
                  "KEY=LO:HI or KEY=LO:HI:log, a numeric scenario key as in --set, e.g. "
                  "controller.delayed.chi=1.001:3 (repeatable)")
      ->required()
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--minimize", o->minimize,
                  "a metric (e.g. chattering); several give a Pareto front, the first is optimized")
      ->required()
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--subject-to", o->subject_to, "'METRIC<=VALUE' or 'METRIC>=VALUE' (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--seeds", o->seeds, "seeds (realizations) per point, >= 1")
      ->type_name("INT")
      ->required();
  cmd->add_option("--evaluations", o->evaluations, "total points evaluated (default 200)")
      ->type_name("INT");
  cmd->add_option("--global", o->global,
                  "points of the global (Halton) stage, < --evaluations (default: half the budget)")
      ->type_name("INT");
  cmd->add_option("--controller", o->controller,
                  "the controller tuned (default: the only one the varied keys change)");
  cmd->add_option("--aggregate", o->aggregate, "mean (default), median or max over the seeds");
  cmd->add_option("--out", o->out, "output directory (created if needed)")->required();
  cmd->add_option("--threads", o->threads, "worker threads (default: all cores)")->type_name("INT");
  cmd->add_option("--set", o->sets, "override key=value (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_flag("--no-figures", o->no_figures, "do not draw pareto.png");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o, &run] {
    run = [o] {
      const World world = init_world();
      return run_in_world(world, [&] { return tune(*o, world); });
    };
  });
}

}  // namespace dhosmc::cli
