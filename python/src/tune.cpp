// dhosmc.tune: the tune of `dhosmc tune` (io/tune_run.hpp) from Python; this file only marshals.
#include <atomic>
#include <thread>

#include "bindings.hpp"
#include "dhosmc/io/tune_run.hpp"

namespace dhosmc::python {
namespace {

using namespace pybind11::literals;

py::dict tune(const std::string& path, const std::vector<std::string>& vary,
              const std::vector<std::string>& minimize, const std::vector<std::string>& subject_to,
              int seeds, int evaluations, int global, const std::string& controller,
              const std::string& aggregate, const std::vector<std::string>& sets, int threads,
              const std::string& out, bool figures) {
  TuneSpec spec;
  spec.scenario_path = path;
  spec.sets = sets;
  for (const auto& v : vary) spec.axes.push_back(parse_vary(v));
  spec.minimize = minimize;
  spec.subject_to = subject_to;
  spec.seeds = seeds;
  spec.evaluations = evaluations;
  spec.global = global;
  spec.controller = controller;
  if (aggregate == "mean")
    spec.aggregate = TuneAggregate::kMean;
  else if (aggregate == "median")
    spec.aggregate = TuneAggregate::kMedian;
  else if (aggregate == "max")
    spec.aggregate = TuneAggregate::kMax;
  else
    throw InputError("aggregate '" + aggregate + "': expected mean, median or max");
  if (evaluations < 2) throw InputError("evaluations must be >= 2");
  if (global < 0 || (global > 0 && global >= evaluations))
    throw InputError("global must be 0 (half the budget) or below evaluations");
  spec.threads =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const TuneSession session(spec);
  TuneReport report;
  {
    py::gil_scoped_release release;
    const std::atomic<bool> stop{false};
    std::unique_ptr<TuneJournal> journal;
    if (!out.empty()) journal = std::make_unique<TuneJournal>(out, session);
    report = run_tune_session(session, journal.get(), stop);
    if (journal) write_tune_outputs(out, session, report, figures, stop);
  }
  const auto& ev = report.result.evaluations;
  const auto& names = session.metric_names();
  const std::size_t E = ev.size(), D = spec.axes.size(), M = names.size();
  std::vector<double> x(E * D), m(E * M);
  py::list stages, feasible, violation, keys;
  for (std::size_t i = 0; i < E; ++i) {
    std::copy(ev[i].x.begin(), ev[i].x.end(), x.begin() + i * D);
    std::copy(ev[i].metrics.begin(), ev[i].metrics.end(), m.begin() + i * M);
    stages.append(to_string(ev[i].stage));
    feasible.append(ev[i].feasible);
    violation.append(ev[i].violation);
  }
  for (const auto& a : session.problem().axes) keys.append(a.key);
  const py::object none = py::none();
  return py::dict(
      "keys"_a = keys, "metrics"_a = names, "controller"_a = session.spec().controller,
      "x"_a = to_numpy(std::move(x), {static_cast<py::ssize_t>(E), static_cast<py::ssize_t>(D)}),
      "values"_a =
          to_numpy(std::move(m), {static_cast<py::ssize_t>(E), static_cast<py::ssize_t>(M)}),
      "stage"_a = stages, "feasible"_a = feasible, "violation"_a = violation,
      "best"_a = report.result.best >= 0 ? py::object(py::int_(report.result.best)) : none,
      "best_violation"_a = report.result.best_violation >= 0
                               ? py::object(py::int_(report.result.best_violation))
                               : none,
      "pareto"_a = report.front, "local_algorithm"_a = report.result.local_algorithm,
      "local_result"_a = report.result.local_result, "from_journal"_a = report.reused,
      "run_seeds"_a = session.seeds());
}

}  // namespace

void bind_tune(py::module_& m) {
  m.def("_tune", &tune, "path"_a, "vary"_a, "minimize"_a, "subject_to"_a, "seeds"_a,
        "evaluations"_a, "global_points"_a, "controller"_a, "aggregate"_a, "sets"_a, "threads"_a,
        "out"_a, "figures"_a, "See dhosmc.tune.");
}

}  // namespace dhosmc::python
