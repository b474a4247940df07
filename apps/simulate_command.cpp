// dhosmc simulate FILE.toml --out DIR [--set key=value]... [--no-figures] [--quiet]
// Loads and validates everything first (the projected output size included); then simulates the
// closed loops of eq. (LS) in lockstep into a temporary sibling of DIR, writes <name>.csv,
// metrics.json and the figures of Section 6 there, and moves them into place only once complete:
// a refusal mid-run, a full disk or a kill leaves an existing DIR as it was.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "mat_output.hpp"

namespace dhosmc::cli {
namespace {

// The outputs may take at most this share of the free space of --out's file system.
constexpr double kMaxFreeSpaceShare = 0.9;

struct SimulateOptions {
  std::string file, out;
  std::vector<std::string> sets;
  std::string format = "csv";
  bool no_figures = false, quiet = false;
};

int simulate(const SimulateOptions& o) {
  namespace fs = std::filesystem;
  const ScenarioFile f = read_scenario_file(o.file, o.sets);  // validates everything
  const Scenario& s = f.scenario;
  if (o.format != "csv" && o.format != "mat")
    throw InputError("--format must be csv or mat, got \"" + o.format + "\"");
  const bool mat = o.format == "mat";
  const int every = f.output.every;
  const auto rows = static_cast<std::uint64_t>(step_count(s.simulation) / std::max(1, every) + 1);
  auto mib = [](std::uint64_t b) {
    char t[32];
    std::snprintf(t, sizeof t, "%.1f MiB", static_cast<double>(b) / (1 << 20));
    return std::string(t);
  };
  // MAT files are written at the end from memory: bounded, refused before any work.
  if (mat && mat_collected_bytes(s, every) > kMaxMatBytes)
    throw InputError("--format mat: the run would collect " + mib(mat_collected_bytes(s, every)) +
                     " in memory (simulation.duration / simulation.step / output.every = " +
                     std::to_string(rows) + " rows × (2·plant.order + 5) columns × 8 bytes × " +
                     std::to_string(s.controllers.size()) + " controllers), above the limit of " +
                     mib(kMaxMatBytes) +
                     "; raise output.every, shorten simulation.duration or use --format csv "
                     "(streamed)");
  if (mat && !mat_available())
    throw InputError("--format mat: this dhosmc was built without libmatio (libmatio-dev)");
  // The figures are drawn from the CSV files: none with --format mat.
  const bool figures = f.output.figures && !o.no_figures && !mat;
  if (figures && find_program("gnuplot").empty())
    throw InputError(
        "gnuplot was not found on PATH; the figures need it (install gnuplot, or pass "
        "--no-figures, or set [output] figures = false)");

  if (o.out.empty()) throw InputError("--out must not be empty");
  {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec))
      throw InputError("--out " + o.out + ": exists and is not a directory");
  }
  // The outputs must fit beside what is there (an existing --out stays until the new one is
  // complete), with a margin: at most 90 % of the free space.
  const std::uint64_t projected =
      mat ? mat_collected_bytes(s, every) : projected_csv_bytes(s, every);
  const std::uint64_t free = free_bytes(o.out);
  if (static_cast<double>(projected) > kMaxFreeSpaceShare * static_cast<double>(free))
    throw InputError("--out " + o.out + ": the outputs would take up to " + mib(projected) + " (" +
                     std::to_string(rows) +
                     " rows per controller: simulation.duration / simulation.step / "
                     "output.every + 1, " +
                     (mat ? "8 bytes" : "at most 25 bytes") + " a value), more than 90 % of the " +
                     mib(free) +
                     " free on its file system; raise output.every, shorten simulation.duration "
                     "or free space");

  auto signals = make_signal_generator(s);
  auto controllers = make_controllers(s);
  std::vector<Controller*> loops;
  for (auto& c : controllers) loops.push_back(c.get());

  // Everything goes into a temporary sibling of --out, moved into place only once complete.
  OutputDirectory out(o.out, "--out " + o.out);
  const fs::path dir = out.path();
  std::vector<LoopStatus> status;
  std::vector<RunMetrics> metrics;
  try {
    std::unique_ptr<OutputWriter> writer;
    std::unique_ptr<MatCollector> collector;
    if (mat)
      collector = std::make_unique<MatCollector>(s, every, metrics_options(f));
    else
      writer = std::make_unique<OutputWriter>(dir, s, every, metrics_options(f));
    Simulator simulator(s.simulation, s.x0, *signals, loops);
    try {
      status = mat ? simulator.run(*collector) : simulator.run(*writer);
    } catch (const InputError& e) {  // δ_n ≠ 0 at a time the trial evaluation missed
      throw InputError(std::string(e.what()) + " (nothing was written to --out " + o.out + ")");
    }
    if (mat) {
      collector->write(dir / "simulation.mat");
      metrics = collector->metrics();
    } else {
      writer->close();
      metrics = writer->metrics();
    }
    write_metrics_json(dir / "metrics.json", s, metrics, status);
    if (figures) write_figures(dir, s, metrics, status);
    out.commit();
  } catch (const IoError& e) {  // (InputError, NumericalError pass: nothing is moved into place)
    // Named as the user will look for them: out/delayed.csv, not the temporary directory.
    std::string msg = e.what();
    const std::string tmp = dir.string();
    for (std::size_t i; (i = msg.find(tmp)) != std::string::npos;)
      msg.replace(i, tmp.size(), o.out);
    throw IoError("--out " + o.out + ": " + msg +
                  (out.target_changed() ? " (some of its files are new, the others old)"
                                        : " (nothing was written to --out " + o.out + ")"));
  }
  if (!o.quiet) std::fputs(metrics_table(s, metrics, status).c_str(), stdout);

  std::string diverged;
  for (std::size_t i = 0; i < status.size(); ++i) {
    if (!status[i].diverged) continue;
    char t[32];
    std::snprintf(t, sizeof t, "%.6g", status[i].time);
    diverged +=
        (diverged.empty() ? "" : "; ") + ("controller \"" + s.controllers[i].name +
                                          "\" diverged at t = " + t + ": " + status[i].reason);
  }
  if (!diverged.empty()) throw NumericalError(diverged);
  return 0;
}

}  // namespace

void register_simulate(CLI::App& app, Action& run) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the controllers of a scenario file (TOML) and write CSV, metrics.json "
      "and figures");
  cmd->add_option("FILE", o->file, "scenario file (TOML)")->required();
  cmd->add_option("--out", o->out, "output directory (created if needed)")->required();
  cmd->add_option("--set", o->sets,
                  "override key=value with a TOML value, e.g. simulation.step=1e-3, "
                  "controller.0.chi=1.2 or controller.delayed.chi=1.2 (repeatable)")
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--format", o->format,
                  "csv (default): <name>.csv per controller; mat: every controller in "
                  "simulation.mat (MATLAB 5; no figures)");
  cmd->add_flag("--no-figures", o->no_figures, "do not run gnuplot");
  cmd->add_flag("--quiet", o->quiet, "do not print the metrics table");
  cmd->callback([o, &run] { run = [o] { return simulate(*o); }; });
}

}  // namespace dhosmc::cli
