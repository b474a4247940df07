// dhosmc simulate FILE.toml --out DIR [--set key=value]... [--no-figures] [--quiet]
// Loads and validates everything first; only then creates DIR, simulates the closed loops of
// eq. (LS) in lockstep, and writes <name>.csv, metrics.json and the figures of Section 6.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "mat_output.hpp"

namespace dhosmc::cli {
namespace {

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
  if (mat && !mat_available())
    throw InputError("--format mat: this dhosmc was built without libmatio (libmatio-dev)");
  // The figures are drawn from the CSV files: none with --format mat.
  const bool figures = f.output.figures && !o.no_figures && !mat;
  if (figures && find_program("gnuplot").empty())
    throw InputError(
        "gnuplot was not found on PATH; the figures need it (install gnuplot, or pass "
        "--no-figures, or set [output] figures = false)");

  const fs::path dir(o.out);
  std::error_code ec;
  if (o.out.empty()) throw InputError("--out must not be empty");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("--out " + o.out + ": exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out " + o.out + ": cannot create the directory: " + ec.message());

  auto signals = make_signal_generator(s);
  auto controllers = make_controllers(s);
  std::vector<Controller*> loops;
  for (auto& c : controllers) loops.push_back(c.get());
  std::unique_ptr<OutputWriter> writer;
  std::unique_ptr<MatCollector> collector;
  try {
    if (mat)
      collector = std::make_unique<MatCollector>(s, f.output.every, metrics_options(f));
    else
      writer = std::make_unique<OutputWriter>(dir, s, f.output.every, metrics_options(f));
  } catch (const std::runtime_error& e) {
    throw InputError("--out " + o.out + ": " + e.what());
  }
  Simulator simulator(s.simulation, s.x0, *signals, loops);
  std::vector<LoopStatus> status;
  try {
    status = mat ? simulator.run(*collector) : simulator.run(*writer);
  } catch (const std::domain_error& e) {  // δ_n ≠ 0 at a time the trial evaluation missed
    throw InputError(e.what());
  }
  std::vector<RunMetrics> metrics;
  try {
    if (mat) {
      collector->write(dir / "simulation.mat");
      metrics = collector->metrics();
    } else {
      writer->close();
      metrics = writer->metrics();
    }
  } catch (const std::runtime_error& e) {
    throw InputError("--out " + o.out + ": " + e.what());
  }
  write_metrics_json(dir / "metrics.json", s, metrics, status);
  if (figures) write_figures(dir, s, metrics, status);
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
