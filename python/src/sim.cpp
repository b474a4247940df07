// dhosmc/sim (with io): simulate a scenario (ScenarioRun) and return every sample as numpy arrays
// plus the metrics of metrics.json. The samples are recorded (TraceRecorder) with the GIL released
// and handed to numpy without a copy.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bindings.hpp"
#include "dhosmc/analysis/metrics.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/analysis/sweep.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/io/sweep_grid.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc::python {
namespace {

using namespace pybind11::literals;

py::object finite_or_none(double v) {
  if (std::isfinite(v)) return py::float_(v);
  return py::none();
}

/// The "controllers" entries of metrics.json for one loop (null where undefined or infinite).
py::dict metrics_dict(const ControllerSpec& c, const RunMetrics& m, const LoopStatus& st, int n) {
  py::dict out;
  out["kind"] = kind_name(c);
  const auto names = metric_names(n);
  const auto values = metric_values(m);
  for (std::size_t i = 0; i < names.size(); ++i) out[names[i].c_str()] = finite_or_none(values[i]);
  out["ultimate"] = py::cast(m.ultimate);
  out["samples"] = m.samples;
  out["diverged"] = st.diverged;
  if (st.diverged) {
    out["diverged_at"] = st.time;
    out["reason"] = st.reason;
  }
  return out;
}

py::dict simulate(const std::string& source, bool is_text, const std::vector<std::string>& sets,
                  std::optional<int> every_arg, bool allow_divergence) {
  // Everything from reading the file to the last sample runs without the GIL.
  std::optional<ScenarioFile> file;
  std::optional<TraceRecorder> recorder;
  RunResult run;
  int every = 1;
  {
    py::gil_scoped_release release;
    file = is_text ? read_scenario_text(source, "<dict>", sets, ScenarioChecks::kData)
                   : read_scenario_file(source, sets, ScenarioChecks::kData);
    ScenarioRun scenario_run(file->scenario, metrics_options(*file));  // validates, builds once
    every = every_arg.value_or(file->output.every);
    if (every < 1) throw InputError("every must be >= 1");
    recorder.emplace(file->scenario, every);
    run = scenario_run.run(*recorder);  // InputError if δ_n ≠ 0 at some time
  }
  const Scenario& s = file->scenario;
  const int n = s.order;
  py::dict result, runs, metric_table;
  result["order"] = n;
  result["seed"] = s.simulation.seed;
  result["step"] = s.simulation.step;
  result["duration"] = s.simulation.duration;
  result["every"] = every;
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    Trace& tr = recorder->traces()[i];
    const auto rows = static_cast<py::ssize_t>(tr.t.size());
    py::dict r;
    r["kind"] = kind_name(s.controllers[i]);
    r["t"] = to_numpy(std::move(tr.t), {rows});
    r["x"] = to_numpy(std::move(tr.x), {rows, n});
    r["y"] = to_numpy(std::move(tr.y), {rows, n});
    r["u"] = to_numpy(std::move(tr.u), {rows});
    r["d"] = to_numpy(std::move(tr.d), {rows});
    r["V"] = to_numpy(std::move(tr.V), {rows});
    r["psi"] = to_numpy(std::move(tr.psi), {rows});
    if (tr.has_observer) r["xhat"] = to_numpy(std::move(tr.xhat), {rows, n});
    if (tr.has_reference) r["x_ref"] = to_numpy(std::move(tr.x_ref), {rows, n});
    r["metrics"] = metrics_dict(s.controllers[i], run.metrics[i], run.status[i], n);
    metric_table[s.controllers[i].name.c_str()] = r["metrics"];
    runs[s.controllers[i].name.c_str()] = r;
  }
  result["controllers"] = runs;
  result["metrics"] = metric_table;
  result["table"] = metrics_table(s, run.metrics, run.status);
  if (!run.divergence.empty() && !allow_divergence) {
    // NumericalError with the CLI's message; the results are its attribute `result`.
    py::object type = numerical_error_type();
    py::object error = type(run.divergence);
    error.attr("result") = result;
    PyErr_SetObject(type.ptr(), error.ptr());
    throw py::error_already_set();
  }
  return result;
}

/// A Monte-Carlo sweep in memory (no files): every metric of every run as one array of shape
/// (points, seeds, controllers, metrics), with the same runs as `dhosmc sweep` (same seeds).
py::dict sweep(const std::string& path,
               const std::vector<std::pair<std::string, std::vector<std::string>>>& grid, int seeds,
               const std::vector<std::string>& sets, int threads) {
  SweepSpec spec;
  spec.scenario_path = path;
  spec.sets = sets;
  spec.seeds = seeds;
  for (const auto& [key, values] : grid) spec.axes.push_back(GridAxis{key, values});
  const std::vector<SweepPoint> points = load_sweep_points(spec);
  const Scenario& s0 = points.front().scenario;
  const auto names = metric_names(s0.order);
  const auto P = static_cast<std::size_t>(points.size()), C = s0.controllers.size(),
             M = names.size();
  std::vector<double> values(P * seeds * C * M, std::nan(""));
  std::vector<std::int64_t> tasks(P * seeds);
  for (std::size_t i = 0; i < tasks.size(); ++i) tasks[i] = static_cast<std::int64_t>(i);
  {
    py::gil_scoped_release release;
    const std::atomic<bool> stop{false};
    const int n_threads =
        threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    run_sweep(
        points, seeds, tasks, n_threads, stop,
        [&](SweepRun&& r) {
          for (std::size_t c = 0; c < C; ++c) {
            const auto v = metric_values(r.metrics[c]);
            std::copy(v.begin(), v.end(), values.begin() + (r.index * C + c) * M);
          }
        },
        [] {}, 0.1, shared_controllers(spec, s0));
  }
  py::list controllers, point_values;
  for (const auto& c : s0.controllers) controllers.append(c.name);
  for (std::size_t p = 0; p < P; ++p) {
    py::dict d;
    const auto coords = point_coordinates(spec, static_cast<std::int64_t>(p));
    for (std::size_t a = 0; a < spec.axes.size(); ++a)
      d[py::str(spec.axes[a].key)] = spec.axes[a].values[coords[a]];
    point_values.append(d);
  }
  return py::dict("points"_a = point_values, "controllers"_a = controllers, "metrics"_a = names,
                  "values"_a = to_numpy(std::move(values), {static_cast<py::ssize_t>(P), seeds,
                                                            static_cast<py::ssize_t>(C),
                                                            static_cast<py::ssize_t>(M)}));
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def("_simulate", &simulate, "source"_a, "is_text"_a, "overrides"_a, "every"_a,
        "allow_divergence"_a, "See dhosmc.simulate.");
  m.def("_sweep", &sweep, "path"_a, "grid"_a, "seeds"_a, "sets"_a, "threads"_a,
        "See dhosmc.sweep.");
}

}  // namespace dhosmc::python
