// dhosmc tune FILE.toml --vary KEY=LO:HI[:log]... --minimize METRIC... [--subject-to 'M<=V']...
//                       --seeds N [--evaluations E] [--global G] [--controller NAME] [--aggregate
//                       mean|median|max]
//                       --out DIR [--threads k] [--set key=value]... [--no-figures] [--quiet]
// Tunes one controller's keys (docs/tune.md): a Halton design of the box, then NLopt's BOBYQA
// (COBYLA with constraints) from its best point, every point run over the same seeds. Each
// evaluated point goes to DIR/journal.csv at once, so that a rerun of an interrupted tune reuses
// it; the outputs are written, each atomically, once the tune is finished.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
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

int tune(const TuneOptions& o) {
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
  spec.threads = threads_in > 0 ? static_cast<int>(threads_in) : cores;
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

  TuneJournal journal(o.out, session);
  const std::size_t journaled = journal.size();
  if (!o.quiet && journaled > 0)
    std::fprintf(stderr, "tune: %zu evaluated points in %s, reusing them\n", journaled,
                 journal.path().c_str());
  std::signal(SIGINT, on_tune_signal);
  std::signal(SIGTERM, on_tune_signal);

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
  try {
    report = run_tune_session(session, &journal, g_stop, progress);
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
      "pareto.csv, best.toml, tune.json, pareto.png (resumable)");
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
  cmd->callback([o, &run] { run = [o] { return tune(*o); }; });
}

}  // namespace dhosmc::cli
