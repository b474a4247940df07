// The files of a finished tune: evaluations.csv, pareto.csv, best.toml, tune.json, pareto.png.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csv.hpp"
#include "dhosmc/analysis/certificate_curves.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/tune_run.hpp"
#include "plot_text.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const char* aggregate_name(TuneAggregate a) {
  return a == TuneAggregate::kMean ? "mean" : a == TuneAggregate::kMedian ? "median" : "max";
}

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// The metrics the tables show: the objectives, then the constraints' metrics not among them.
std::vector<int> shown_metrics(const TuneProblem& p) {
  std::vector<int> m = p.objectives;
  for (const auto& c : p.constraints)
    if (std::find(m.begin(), m.end(), c.metric) == m.end()) m.push_back(c.metric);
  return m;
}

std::string table(const TuneSession& s, const TuneReport& rep, const std::vector<int>& rows) {
  const TuneProblem& p = s.problem();
  const auto shown = shown_metrics(p);
  const auto& names = s.metric_names();
  const std::string agg = aggregate_name(s.spec().aggregate);
  std::string out = "index,stage";
  for (const auto& a : p.axes) out += "," + csv::field(a.key);
  for (int m : shown) out += "," + names[m] + "_" + agg;
  out += ",diverged_seeds,violation,feasible,pareto,chosen\n";
  std::vector<char> front(rep.result.evaluations.size(), 0);
  for (int i : rep.front) front[i] = 1;
  for (int i : rows) {
    const TuneEvaluation& e = rep.result.evaluations[i];
    out += std::to_string(i);
    out += ',';
    out += to_string(e.stage);
    for (double v : e.x) (out += ',') += exact_number(v);
    for (int m : shown) (out += ',') += exact_number(e.metrics[m]);
    double diverged = 0;
    for (const auto& seed : rep.runs[i]) diverged += seed.back();
    out += "," + exact_number(diverged) + "," + exact_number(e.violation) + "," +
           (e.feasible ? "1" : "0") + "," + (front[i] ? "1" : "0") + "," +
           (i == rep.result.best ? "1" : "0") + "\n";
  }
  return out;
}

json point_json(const TuneSession& s, const TuneEvaluation& e, const TuneSession::PointRuns& runs) {
  json j;
  j["values"] = json::object();
  for (std::size_t i = 0; i < e.x.size(); ++i) j["values"][s.problem().axes[i].key] = e.x[i];
  j["metrics"] = json::object();
  const auto& names = s.metric_names();
  for (std::size_t m = 0; m + 1 < names.size(); ++m) j["metrics"][names[m]] = number(e.metrics[m]);
  double worst = 0;
  for (const auto& seed : runs) worst = std::max(worst, seed[1]);  // ultimate_bound, every seed
  j["ultimate_bound_max_over_seeds"] = number(worst);
  j["violation"] = number(e.violation);
  j["feasible"] = e.feasible;
  return j;
}

// Theorem 3's certified ultimate bound at x (certificate_curves on the one point, as a sweep's
// figures draw it), beside the bound measured over the seeds.
json certificate_json(const TuneSession& s, const std::vector<double>& x,
                      const TuneSession::PointRuns& runs) {
  json j;
  const SweepPoint p = s.point(x);
  const ControllerSpec& c = p.scenario.controllers.front();
  double measured = 0;
  for (const auto& seed : runs) measured = std::max(measured, seed[1]);
  j["measured_ultimate_bound_max"] = number(measured);
  if (c.kind != ControllerKind::kDelayedHosmc) {
    j["certified_ultimate_bound"] = nullptr;
    j["note"] = "Theorem 3 certifies the delayed HOSMC only; controller \"" + c.name +
                "\" is of kind " + std::string(to_string(c.kind));
    return j;
  }
  std::vector<std::string> notes;
  const CurveAxis axis{"signals.w_scale", {1.0}, {0}};
  const auto curves = certificate_curves({p}, s.spec().seeds, {axis}, &notes);
  if (!curves.empty() && !curves.front().y.empty()) {
    j["certified_ultimate_bound"] = curves.front().y.front();
    j["note"] =
        "limsup |x| <= certified bound (Theorem 3, certify with chi = " + exact_number(c.chi) +
        ", sup |w|, sup |delta| measured over the first min(seeds, 8) realizations)";
  } else {
    j["certified_ultimate_bound"] = nullptr;
    std::string n;
    for (const auto& line : notes) n += (n.empty() ? "" : "; ") + line;
    j["note"] = n;
  }
  return j;
}

void check_best(const fs::path& dir, const std::string& text, const TuneSession& s,
                const TuneSession::PointRuns& expected, const std::atomic<bool>& stop) {
  const ScenarioFile f = read_scenario_text(text, (dir / "best.toml").string(), {});
  SweepPoint p{f.scenario, metrics_options(f)};
  const ControllerSpec c = p.scenario.controllers.at(static_cast<std::size_t>(s.controller()));
  p.scenario.controllers = {c};
  const int seeds = s.spec().seeds;
  std::vector<std::int64_t> tasks;
  for (int i = 0; i < seeds; ++i) tasks.push_back(i);
  bool same = true;
  int done = 0;
  run_sweep(
      {p}, seeds, tasks, s.spec().threads, stop,
      [&](SweepRun&& r) {
        const std::vector<double> v = TuneSession::seed_metrics(r);
        const auto& e = expected.at(static_cast<std::size_t>(r.seed_index));
        same = same && v.size() == e.size() &&
               std::memcmp(v.data(), e.data(), v.size() * sizeof(double)) == 0;
        ++done;
      },
      [] {});
  if (done < seeds) throw TuneInterrupted();
  if (!same)
    throw NumericalError(
        "best.toml does not reproduce the tuned metrics bit for bit (read back "
        "and rerun over the " +
        std::to_string(seeds) + " seeds); not written");
}

std::string gp_data(const TuneReport& rep, const std::vector<int>& rows, int xm, int ym,
                    int xaxis) {
  std::string out;
  for (int i : rows) {
    const auto& e = rep.result.evaluations[i];
    const double x = xaxis >= 0 ? e.x[xaxis] : e.metrics[xm], y = e.metrics[ym];
    if (std::isfinite(x) && std::isfinite(y)) out += exact_number(x) + " " + exact_number(y) + "\n";
  }
  return out;
}

void write_figure(const fs::path& dir, const TuneSession& s, const TuneReport& rep) {
  const TuneProblem& p = s.problem();
  const auto& names = s.metric_names();
  const std::string agg = aggregate_name(s.spec().aggregate);
  // x: the second objective, else the first constraint's metric, else the first parameter; y: the
  // first objective.
  const int ym = p.objectives[0];
  int xm = -1, xaxis = -1;
  if (p.objectives.size() > 1)
    xm = p.objectives[1];
  else if (!p.constraints.empty())
    xm = p.constraints[0].metric;
  else
    xaxis = 0;
  const auto& ev = rep.result.evaluations;
  std::vector<int> feasible, infeasible, original;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    (ev[i].feasible ? feasible : infeasible).push_back(static_cast<int>(i));
    if (ev[i].stage == TuneStage::kOriginal) original.push_back(static_cast<int>(i));
  }
  std::vector<int> front = rep.front;
  auto xval = [&](int i) { return xaxis >= 0 ? ev[i].x[xaxis] : ev[i].metrics[xm]; };
  std::stable_sort(front.begin(), front.end(), [&](int a, int b) { return xval(a) < xval(b); });
  const fs::path tmp = dir / ".pareto.tmp";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw io_error("create", tmp, ec.value());
  struct Series {
    std::string file, style, title;
    std::vector<int> rows;
  };
  auto label = [&](int i) {
    std::string t;
    for (std::size_t k = 0; k < p.axes.size(); ++k) {
      const std::string leaf = p.axes[k].key.substr(p.axes[k].key.rfind('.') + 1);
      t += (k ? ", " : "") +
           (leaf == "chi"   ? "χ"
            : leaf == "eta" ? "η"
                            : leaf) +
           " = " + plot::number(ev[i].x[k]);
    }
    return t;
  };
  std::vector<Series> series{
      {"feasible.dat", "w p pt 7 ps 0.45 lc rgb '#a0a0a0'", "evaluated", feasible},
      {"infeasible.dat", "w p pt 2 ps 0.5 lc rgb '#e69f00'", "violates --subject-to", infeasible},
      {"front.dat", "w lp pt 7 ps 0.8 lw 1.5 lc rgb '#0072b2'", "Pareto front", front}};
  if (rep.result.best >= 0)
    series.push_back({"chosen.dat",
                      "w p pt 3 ps 3.5 lw 2 lc rgb '#d55e00'",
                      "chosen: " + label(rep.result.best),
                      {rep.result.best}});
  if (!original.empty())
    series.push_back({"original.dat", "w p pt 12 ps 3.5 lw 2 lc rgb '#009e73'",
                      "original: " + label(original[0]), original});
  std::string plots;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const auto& se : series) {
    const std::string data = gp_data(rep, se.rows, xm, ym, xaxis);
    if (data.empty()) continue;
    std::istringstream in(data);
    for (double a, b; in >> a >> b;)
      lo[0] = std::min(lo[0], a), hi[0] = std::max(hi[0], a), lo[1] = std::min(lo[1], b),
      hi[1] = std::max(hi[1], b);
    write_file_synced(tmp / se.file, data);
    plots += (plots.empty() ? "plot " : ", \\\n     ") + plot::quoted(se.file) + " u 1:2 " +
             se.style + " t " + plot::quoted(se.title);
  }
  if (plots.empty()) return;
  std::string script = plot::script_prelude("Pareto front (dhosmc tune)");
  script += "formats = 'png'\neval terminal('png', 1100, 640)\nset output 'pareto.png'\n";
  const std::string xlabel = xaxis >= 0 ? p.axes[xaxis].key : names[xm] + " (" + agg + ")";
  script += "set xlabel " + plot::quoted(xlabel) + "\nset ylabel " +
            plot::quoted(names[ym] + " (" + agg + ")") + "\n";
  const char* axis[2] = {"x", "y"};
  for (int k = 0; k < 2; ++k) {
    const bool log = lo[k] > 0 && hi[k] / lo[k] > 30;
    if (log) {
      script += "set logscale " + std::string(axis[k]) + "\n";
      const plot::Range r = plot::decades(lo[k], hi[k]);
      script += plot::log_tics(axis[k], r.lo, r.hi) + "\n" + plot::range(axis[k], r) + "\n";
    } else {
      script += plot::range(axis[k], plot::padded(lo[k], hi[k])) + "\n";
    }
  }
  const std::string title =
      "dhosmc tune: " +
      plot::controller_label(s.point(ev[0].x).scenario.controllers.front(), false) + ", " +
      std::to_string(ev.size()) + " evaluations, " + agg + " over " +
      std::to_string(s.spec().seeds) + " seeds";
  script += "set title " + plot::quoted(title) + " font ',13'\n";
  script += "set key outside right top vertical box\n" + plots + "\nunset output\n";
  write_file_synced(tmp / "pareto.gp", script);
  run_gnuplot(tmp / "pareto.gp");
  fs::rename(tmp / "pareto.png", dir / "pareto.png", ec);
  if (ec) throw io_error("rename", dir / "pareto.png", ec.value());
  sync_dir(dir);
  fs::remove_all(tmp, ec);
}

}  // namespace

void write_tune_outputs(const fs::path& dir, const TuneSession& s, const TuneReport& rep,
                        bool figures, const std::atomic<bool>& stop) {
  AtomicWrite how;
  how.tmp_suffix = ".tmp";  // the folder is locked by the journal
  const auto& ev = rep.result.evaluations;
  const TuneProblem& p = s.problem();
  std::vector<int> all(ev.size());
  for (std::size_t i = 0; i < ev.size(); ++i) all[i] = static_cast<int>(i);
  write_file_atomically((dir / "evaluations.csv").string(), table(s, rep, all), how);

  json j;
  const TuneSpec& spec = s.spec();
  j["version"] = 1;
  j["scenario"] = spec.scenario_path;
  j["hash"] = s.hash();
  json a;
  a["vary"] = json::array();
  for (const auto& ax : p.axes)
    a["vary"].push_back(
        {{"key", ax.key}, {"lo", ax.lo}, {"hi", ax.hi}, {"scale", ax.log ? "log" : "linear"}});
  a["minimize"] = spec.minimize;
  a["subject_to"] = spec.subject_to;
  a["set"] = spec.sets;
  a["seeds"] = spec.seeds;
  a["evaluations"] = spec.evaluations;
  if (spec.global > 0) a["global"] = spec.global;
  a["controller"] = spec.controller;
  a["aggregate"] = aggregate_name(spec.aggregate);
  j["arguments"] = a;
  j["objective"] = std::string(aggregate_name(spec.aggregate)) + " over the " +
                   std::to_string(spec.seeds) +
                   " seeds, the same run seeds at every point (common random numbers)";
  j["run_seeds"] = s.seeds();
  j["global_stage"] = "Halton points of the box (bases 2, 3, 5, ...), one batch";
  j["local_stage"] = rep.result.local_algorithm + " (NLopt) from the best point so far" +
                     (p.constraints.empty() ? "" : ", constraints (value - bound)/|bound| <= 0");
  j["local_result"] = rep.result.local_result;
  int counts[3] = {0, 0, 0};
  for (const auto& e : ev) ++counts[static_cast<int>(e.stage)];
  j["evaluations"] = {{"total", ev.size()},
                      {"original", counts[0]},
                      {"global", counts[1]},
                      {"local", counts[2]},
                      {"from_journal", rep.reused}};
  j["pareto_points"] = rep.front.size();
  int original = -1;
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (ev[i].stage == TuneStage::kOriginal) original = static_cast<int>(i);
  if (original >= 0) {
    j["original"] = point_json(s, ev[original], rep.runs[original]);
    j["original"]["certificate"] = certificate_json(s, ev[original].x, rep.runs[original]);
  } else {
    j["original"] = nullptr;
    j["original_note"] = "a varied key is not set in the scenario file (its default applies)";
  }
  const int b = rep.result.best;
  std::error_code ec;
  if (b < 0) {
    j["status"] = "infeasible";
    const int v = rep.result.best_violation;
    if (v >= 0) j["best_violation"] = point_json(s, ev[v], rep.runs[v]);
    write_file_atomically((dir / "tune.json").string(), j.dump(2) + "\n", how);
    for (const char* f : {"best.toml", "pareto.csv", "pareto.png"}) fs::remove(dir / f, ec);
    return;
  }
  j["status"] = "ok";
  j["chosen"] = point_json(s, ev[b], rep.runs[b]);
  j["chosen"]["index"] = b;
  j["chosen"]["rule"] = "least " + s.metric_names()[p.objectives[0]] +
                        " among the evaluations that meet every --subject-to";
  j["chosen"]["certificate"] = certificate_json(s, ev[b].x, rep.runs[b]);
  // A chosen value on the edge of its range: the optimum may lie beyond it.
  j["chosen"]["at_range_edge"] = json::array();
  for (std::size_t i = 0; i < p.axes.size(); ++i)
    if (ev[b].x[i] == axis_value(p.axes[i], 0) || ev[b].x[i] == axis_value(p.axes[i], 1))
      j["chosen"]["at_range_edge"].push_back(p.axes[i].key);

  // best.toml: checked before it is written.
  std::string head = "# dhosmc tune: " + spec.scenario_path + " with";
  for (std::size_t i = 0; i < p.axes.size(); ++i)
    head += std::string(i ? "," : "") + " " + p.axes[i].key + " = " + exact_number(ev[b].x[i]);
  head += "\n# " + std::string(aggregate_name(spec.aggregate)) + " " +
          s.metric_names()[p.objectives[0]] + " = " + exact_number(ev[b].metrics[p.objectives[0]]) +
          " over " + std::to_string(spec.seeds) + " seeds of controller \"" + spec.controller +
          "\": `dhosmc sweep best.toml --seeds " + std::to_string(spec.seeds) +
          "` reproduces it.\n";
  const std::string text = head + scenario_toml(spec.scenario_path, s.point_sets(ev[b].x));
  check_best(dir, text, s, rep.runs[b], stop);
  j["best_toml_check"] = "read back and rerun over the seeds: the same metrics bit for bit";

  std::vector<int> front = rep.front;
  std::stable_sort(front.begin(), front.end(), [&](int x, int y) {
    return ev[x].metrics[p.objectives[0]] < ev[y].metrics[p.objectives[0]];
  });
  write_file_atomically((dir / "pareto.csv").string(), table(s, rep, front), how);
  write_file_atomically((dir / "best.toml").string(), text, how);
  if (figures)
    write_figure(dir, s, rep);
  else
    fs::remove(dir / "pareto.png", ec);
  write_file_atomically((dir / "tune.json").string(), j.dump(2) + "\n", how);
}

}  // namespace dhosmc
