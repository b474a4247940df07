// dhosmc simulate FILE.toml --out DIR [--set key=value]... [--no-figures] [--quiet]
// Loads and validates everything first (the projected output size included; the run objects are
// built once, by ScenarioRun); then simulates the closed loops of eq. (LS) in lockstep into a
// temporary sibling of DIR, writes <name>.csv, metrics.json and the figures of Section 6 there,
// and moves them into place only once complete: a refusal mid-run, a full disk or a kill leaves
// an existing DIR as it was.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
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
  const ScenarioFile f = read_scenario_file(o.file, o.sets, ScenarioChecks::kData);
  const Scenario& s = f.scenario;
  ScenarioRun run(s, metrics_options(f));  // builds (and so validates) every run object, once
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
    throw InputError(
        "--format mat: the run would collect " + mib(mat_collected_bytes(s, every)) +
        " in memory (simulation.duration / simulation.step / output.every = " +
        std::to_string(rows) +
        " rows × (2·plant.order + 5, + plant.order with an observer, + plant.order with a "
        "[reference]) columns × 8 "
        "bytes × " +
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

  // Everything goes into a temporary sibling of --out, moved into place only once complete.
  OutputDirectory out(o.out, "--out " + o.out);
  const fs::path dir = out.path();
  RunResult result;
  // A linear plant's samples carry the split of d and δ in chain coordinates: recorded on the way.
  const bool split = s.plant.kind == PlantKind::kLinear;
  std::vector<SignalSplit> splits;
  try {
    auto simulate_into = [&](Observer& sink) {
      try {
        if (split) {
          SignalSplitSink splitter(s, &sink);
          RunResult r = run.run(splitter);
          splits = splitter.splits();
          return r;
        }
        return run.run(sink);
      } catch (const InputError& e) {  // δ_n ≠ 0 at a time the trial evaluation missed
        throw InputError(std::string(e.what()) + " (nothing was written to --out " + o.out + ")");
      }
    };
    if (mat) {
      TraceRecorder recorder(s, every);
      result = simulate_into(recorder);
      write_simulation_mat(dir / "simulation.mat", s, recorder);
    } else {
      OutputWriter writer(dir, s, every);
      result = simulate_into(writer);
      writer.close();
    }
    write_metrics_json(dir / "metrics.json", s, result.metrics, result.status,
                       split ? &splits : nullptr);
    if (figures) write_figures(dir, s, result.metrics, result.status);
    out.commit();
  } catch (const IoError& e) {
    // Only a failure of the system is relabelled as --out's: InputError, NumericalError and any
    // other exception pass with their own exit codes (nothing is moved into place). The files
    // are named as the user will look for them: out/delayed.csv, not the temporary directory.
    std::string msg = e.what();
    const std::string tmp = dir.string();
    for (std::size_t i; (i = msg.find(tmp)) != std::string::npos;)
      msg.replace(i, tmp.size(), o.out);
    throw IoError("--out " + o.out + ": " + msg +
                  (out.target_changed() ? " (some of its files are new, the others old)"
                                        : " (nothing was written to --out " + o.out + ")"));
  }
  if (!o.quiet) {
    std::fputs(metrics_table(s, result.metrics, result.status).c_str(), stdout);
    std::fputs(signal_split_text(s, splits).c_str(), stdout);
  }
  if (!result.divergence.empty()) throw NumericalError(result.divergence);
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
