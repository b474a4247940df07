#include "dhosmc/io/tune_run.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "csv.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/sweep_grid.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite_number(const std::string& s, double& v) {
  return csv::read_number(trim(s), v) && std::isfinite(v);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// "--set 'k=v': msg" → "msg": the caller names its own argument.
std::string without_set_prefix(const std::string& msg, const std::string& set) {
  const std::string prefix = "--set '" + set + "': ";
  return msg.rfind(prefix, 0) == 0 ? msg.substr(prefix.size()) : msg;
}

}  // namespace

std::string exact_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

TuneAxis parse_vary(const std::string& arg) {
  const std::string where = "--vary '" + arg + "'";
  for (unsigned char c : arg)
    if (c < 0x20 || c == 0x7f) throw InputError(where + ": control characters are not allowed");
  const auto eq = arg.find('=');
  if (eq == std::string::npos) throw InputError(where + ": expected key=lo:hi or key=lo:hi:log");
  TuneAxis a;
  a.key = trim(arg.substr(0, eq));
  if (a.key.empty()) throw InputError(where + ": the key is empty");
  std::vector<std::string> parts;
  std::string rest = arg.substr(eq + 1);
  for (std::size_t start = 0;;) {
    const auto colon = rest.find(':', start);
    parts.push_back(trim(rest.substr(start, colon - start)));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() == 3 && parts[2] == "log")
    a.log = true;
  else if (parts.size() != 2)
    throw InputError(where + ": expected " + a.key + "=lo:hi or " + a.key + "=lo:hi:log");
  if (!finite_number(parts[0], a.lo))
    throw InputError(where + ": the lower bound '" + parts[0] + "' is not a finite number");
  if (!finite_number(parts[1], a.hi))
    throw InputError(where + ": the upper bound '" + parts[1] + "' is not a finite number");
  if (!(a.lo < a.hi))
    throw InputError(where + ": the range is empty or reversed (lo = " + exact_number(a.lo) +
                     " must be below hi = " + exact_number(a.hi) + ")");
  if (a.log && a.lo <= 0)
    throw InputError(where + ": a log axis needs lo > 0, got " + exact_number(a.lo));
  return a;
}

TuneConstraint parse_subject_to(const std::string& arg, const std::vector<std::string>& metrics) {
  const std::string where = "--subject-to '" + arg + "'";
  TuneConstraint c;
  auto op = arg.find("<=");
  if (op == std::string::npos) {
    op = arg.find(">=");
    c.upper = false;
  }
  if (op == std::string::npos)
    throw InputError(where + ": expected METRIC<=VALUE or METRIC>=VALUE");
  const std::string name = trim(arg.substr(0, op)), value = trim(arg.substr(op + 2));
  const auto it = std::find(metrics.begin(), metrics.end(), name);
  if (it == metrics.end()) {
    const std::string best = nearest_name(name, metrics);
    throw InputError(where + ": '" + name + "' is not a metric" +
                     (best.empty() ? "" : " — did you mean '" + best + "'?") +
                     " (metrics: " + join(metrics) + ")");
  }
  c.metric = static_cast<int>(it - metrics.begin());
  if (!finite_number(value, c.bound))
    throw InputError(where + ": the bound '" + value + "' is not a finite number");
  return c;
}

// ---- the session
// ---------------------------------------------------------------------------------

TuneSession::TuneSession(const TuneSpec& spec) : spec_(spec) {
  if (spec_.seeds < 1) throw InputError("--seeds must be >= 1, got " + std::to_string(spec_.seeds));
  if (spec_.axes.empty()) throw InputError("--vary: nothing to tune (give --vary KEY=LO:HI)");
  if (spec_.minimize.empty()) throw InputError("--minimize: no objective given");
  base_ = read_scenario_file(spec_.scenario_path, spec_.sets);
  const Scenario& s = base_.scenario;
  names_ = dhosmc::metric_names(s.order);
  names_.push_back("diverged");  // per seed 1 or 0; a diverged seed's metrics are NaN
  const std::vector<std::string> metrics(names_.begin(), names_.end() - 1);
  for (const auto& m : spec_.minimize) {
    const auto it = std::find(metrics.begin(), metrics.end(), trim(m));
    if (it == metrics.end()) {
      const std::string best = nearest_name(trim(m), metrics);
      throw InputError("--minimize '" + m + "': not a metric" +
                       (best.empty() ? "" : " — did you mean '" + best + "'?") +
                       " (metrics: " + join(metrics) + ")");
    }
    const int index = static_cast<int>(it - metrics.begin());
    if (std::count(problem_.objectives.begin(), problem_.objectives.end(), index))
      throw InputError("--minimize '" + m + "': given twice");
    problem_.objectives.push_back(index);
  }
  for (const auto& c : spec_.subject_to)
    problem_.constraints.push_back(parse_subject_to(c, metrics));

  for (std::size_t i = 0; i < spec_.axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (spec_.axes[i].key == spec_.axes[j].key)
        throw InputError("--vary " + spec_.axes[i].key + ": the key is varied twice");
  // Each axis at its bounds and midpoint alone: a key that is not a number (or an integer, or
  // out of its range there) is refused before anything runs, naming its --vary argument.
  // η of the delayed HOSMC is a whole number of steps: its axis takes the multiples of h.
  for (TuneAxis& a : spec_.axes) {
    const auto dot = a.key.rfind('.');
    if (a.key.rfind("controller.", 0) != 0 || a.key.substr(dot + 1) != "eta") continue;
    for (const TuneAxis& b : spec_.axes)
      if (b.key == "simulation.step")
        throw InputError("--vary " + a.key +
                         ": eta must be a multiple of the step h, which is "
                         "varied too; vary one of them");
    a.quantum = s.simulation.step;
    if (std::ceil(a.lo / a.quantum - 1e-9) > std::floor(a.hi / a.quantum + 1e-9))
      throw InputError("--vary " + a.key + "=" + exact_number(a.lo) + ":" + exact_number(a.hi) +
                       ": no multiple of the step h = " + exact_number(a.quantum) +
                       " lies in the range (eta is a whole number of steps)");
  }
  for (const TuneAxis& a : spec_.axes) {
    const std::string where = "--vary " + a.key + "=" + exact_number(a.lo) + ":" +
                              exact_number(a.hi) + (a.log ? ":log" : "");
    if (!(a.lo < a.hi) || (a.log && a.lo <= 0))
      throw InputError(where + ": the range is empty or reversed");
    for (double v : {axis_value(a, 0), axis_value(a, 0.5), axis_value(a, 1)}) {
      auto sets = spec_.sets;
      sets.push_back(a.key + "=" + exact_number(v));
      ScenarioFile f;
      try {
        f = read_scenario_file(spec_.scenario_path, sets);
      } catch (const InputError& e) {
        throw InputError(where + ": at " + exact_number(v) + ": " +
                         without_set_prefix(e.what(), sets.back()));
      }
      if (!same_columns(s, f.scenario))
        throw InputError(where + ": changes the controllers or plant.order; tune another key");
    }
  }

  // The controller: named, or the only one the keys touch.
  SweepSpec grid;
  for (const TuneAxis& a : spec_.axes) grid.axes.push_back({a.key, {"0"}});
  std::vector<char> shared = shared_controllers(grid, s);
  if (shared.empty()) shared.assign(s.controllers.size(), 0);
  std::vector<std::string> touched, all;
  for (std::size_t c = 0; c < s.controllers.size(); ++c) {
    all.push_back(s.controllers[c].name);
    if (!shared[c]) touched.push_back(s.controllers[c].name);
  }
  if (spec_.controller.empty()) {
    if (touched.size() != 1)
      throw InputError("--controller: the varied keys change " + std::to_string(touched.size()) +
                       " controllers (" + join(touched) + "); name the one to tune");
    spec_.controller = touched.front();
  }
  const auto it = std::find(all.begin(), all.end(), spec_.controller);
  if (it == all.end()) {
    const std::string best = nearest_name(spec_.controller, all);
    throw InputError("--controller '" + spec_.controller + "': no such controller" +
                     (best.empty() ? "" : " — did you mean '" + best + "'?") +
                     " (controllers: " + join(all) + ")");
  }
  controller_ = static_cast<int>(it - all.begin());
  if (shared[controller_])
    throw InputError("--controller '" + spec_.controller +
                     "': none of the varied keys changes it (they change " + join(touched) + ")");

  original_.assign(spec_.axes.size(), kNaN);
  bool known = true;
  for (std::size_t i = 0; i < spec_.axes.size(); ++i) {
    const auto v = scenario_number(spec_.scenario_path, spec_.sets, spec_.axes[i].key);
    if (v) original_[i] = *v;
    known = known && v.has_value();
  }
  problem_.axes = spec_.axes;
  problem_.evaluations = spec_.evaluations;
  problem_.global = spec_.global;
  if (known) problem_.original = original_;

  std::string text = "dhosmc tune 1";
  for (const auto& [path, bytes] : base_.sources) text += '\0' + ("file " + fnv1a(bytes));
  for (const auto& set : spec_.sets) text += '\0' + ("set " + set);
  for (const auto& a : spec_.axes) text += '\0' + ("vary " + a.key);
  text += '\0' + ("seeds " + std::to_string(spec_.seeds));
  text += '\0' + ("controller " + spec_.controller);
  hash_ = fnv1a(text);
}

std::vector<std::uint64_t> TuneSession::seeds() const {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < spec_.seeds; ++i) out.push_back(run_seed(base_.scenario.simulation.seed, i));
  return out;
}

std::vector<std::string> TuneSession::point_sets(const std::vector<double>& x) const {
  auto sets = spec_.sets;
  for (std::size_t i = 0; i < spec_.axes.size(); ++i)
    sets.push_back(spec_.axes[i].key + "=" + exact_number(x.at(i)));
  return sets;
}

SweepPoint TuneSession::point(const std::vector<double>& x) const {
  ScenarioFile f;
  const auto sets = point_sets(x);
  try {
    f = read_scenario_file(spec_.scenario_path, sets);
  } catch (const InputError& e) {
    std::string where;
    for (std::size_t i = 0; i < spec_.axes.size(); ++i)
      where += (i ? ", " : "") + sets[spec_.sets.size() + i];
    throw InputError("--vary: the point " + where + ": " + e.what());
  }
  // Only the tuned controller runs: the loops of one realization do not interact, so its
  // metrics are those it has beside the others.
  ControllerSpec c = f.scenario.controllers.at(static_cast<std::size_t>(controller_));
  f.scenario.controllers.clear();
  f.scenario.controllers.push_back(std::move(c));
  return SweepPoint{f.scenario, metrics_options(f)};
}

std::vector<SweepPoint> TuneSession::points(const std::vector<std::vector<double>>& xs) const {
  std::vector<SweepPoint> out;
  for (const auto& x : xs) out.push_back(point(x));
  return out;
}

std::vector<double> TuneSession::seed_metrics(const SweepRun& r) {
  std::vector<double> v = metric_values(r.metrics.at(0));
  const bool diverged = r.status.at(0).diverged;
  if (diverged) std::fill(v.begin(), v.end(), kNaN);
  v.push_back(diverged ? 1.0 : 0.0);
  return v;
}

void TuneSession::run_seeds(const std::vector<SweepPoint>& points,
                            const std::vector<std::int64_t>& tasks, const std::atomic<bool>& stop,
                            const std::function<void(std::int64_t, std::vector<double>&&)>& on_seed,
                            const std::function<void()>& idle, double idle_seconds) const {
  run_sweep(
      points, spec_.seeds, tasks, spec_.threads, stop,
      [&](SweepRun&& r) { on_seed(r.index, seed_metrics(r)); }, idle, idle_seconds);
}

std::vector<TuneSession::PointRuns> TuneSession::run_points(
    const std::vector<std::vector<double>>& xs, const std::atomic<bool>& stop,
    const std::function<void(std::size_t, const PointRuns&)>& on_point) const {
  const auto batch = points(xs);
  const int seeds = spec_.seeds;
  std::vector<PointRuns> out(xs.size(), PointRuns(static_cast<std::size_t>(seeds)));
  std::vector<int> left(xs.size(), seeds);
  std::vector<std::int64_t> tasks;
  for (std::int64_t r = 0; r < static_cast<std::int64_t>(xs.size()) * seeds; ++r)
    tasks.push_back(r);
  std::size_t complete = 0;
  run_seeds(batch, tasks, stop, [&](std::int64_t t, std::vector<double>&& v) {
    const auto p = static_cast<std::size_t>(t / seeds);
    out[p][static_cast<std::size_t>(t % seeds)] = std::move(v);
    if (--left[p] == 0) {
      ++complete;
      if (on_point) on_point(p, out[p]);
    }
  });
  if (complete < xs.size()) throw TuneInterrupted();
  return out;
}

// ---- the journal
// ---------------------------------------------------------------------------------

TuneJournal::TuneJournal(const fs::path& dir, const TuneSession& session)
    : dir_(dir),
      path_(dir / "journal.csv"),
      metrics_(session.metric_names().size()),
      seeds_(session.spec().seeds),
      axes_(static_cast<int>(session.spec().axes.size())) {
  lock_fd_ = lock_output_directory(dir,
                                   ": another tune or sweep is running in this directory (it "
                                   "holds the lock); wait for it or use another directory");
  const std::string out = "--out " + dir.string();
  std::error_code ec;
  const std::string header = "dhosmc tune journal," + session.hash() + "," + std::to_string(axes_) +
                             "," + std::to_string(seeds_) + "," + std::to_string(metrics_) + "\n";
  try {
    std::string text;
    bool rewrite = true;
    if (fs::exists(path_, ec)) {
      std::ifstream in(path_, std::ios::binary);
      std::ostringstream ss;
      ss << in.rdbuf();
      text = ss.str();
      if (text.rfind(header, 0) != 0)
        throw InputError(out +
                         ": journal.csv belongs to another tune (the scenario, --set, the "
                         "--vary keys, --seeds or --controller differ); use another --out "
                         "or remove " +
                         path_.string());
      // Whole lines only: a kill mid-append leaves a torn last line, dropped (and rewritten).
      std::size_t pos = header.size();
      const std::size_t fields = static_cast<std::size_t>(axes_) + seeds_ * metrics_ + 1;
      rewrite = false;
      while (pos < text.size()) {
        const auto nl = text.find('\n', pos);
        if (nl == std::string::npos) {
          rewrite = true;
          break;
        }
        const auto f = csv::split(text.substr(pos, nl - pos));
        pos = nl + 1;
        if (f.size() != fields || f.back() != "end") {
          rewrite = true;
          continue;
        }
        std::vector<double> x(static_cast<std::size_t>(axes_));
        TuneSession::PointRuns runs(static_cast<std::size_t>(seeds_),
                                    std::vector<double>(metrics_));
        bool ok = true;
        for (int i = 0; i < axes_; ++i) ok = ok && csv::read_number(f[i], x[i]);
        for (int s = 0; s < seeds_; ++s)
          for (std::size_t m = 0; m < metrics_; ++m)
            ok = ok && csv::read_number(f[axes_ + s * metrics_ + m], runs[s][m]);
        if (!ok) {
          rewrite = true;
          continue;
        }
        entries_.emplace(std::move(x), std::move(runs));
      }
    }
    if (rewrite) {
      // The kept entries re-encoded (their text round-trips).
      std::string good = header;
      for (const auto& [x, runs] : entries_) {
        std::string line;
        for (double v : x) line += exact_number(v) + ",";
        for (const auto& seed : runs)
          for (double v : seed) line += exact_number(v) + ",";
        good += line + "end\n";
      }
      AtomicWrite how;
      how.tmp_suffix = ".tmp";
      write_file_atomically(path_.string(), good, how);
    }
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw io_error("open", path_, errno);
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
}

TuneJournal::~TuneJournal() {
  if (fd_ >= 0) ::close(fd_);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

const TuneSession::PointRuns* TuneJournal::find(const std::vector<double>& x) const {
  const auto it = entries_.find(x);
  return it == entries_.end() ? nullptr : &it->second;
}

void TuneJournal::append(const std::vector<double>& x, const TuneSession::PointRuns& runs) {
  std::string line;
  for (double v : x) line += exact_number(v) + ",";
  for (const auto& seed : runs)
    for (double v : seed) line += exact_number(v) + ",";
  line += "end\n";
  // One write(2): a kill leaves whole lines and at most a torn last one. Not synced: a killed
  // process loses nothing the kernel has; a power loss may lose the last points (recomputed).
  write_all(fd_, line.data(), line.size(), path_);
  entries_.emplace(x, runs);
}

TuneReport run_tune_session(const TuneSession& session, TuneJournal* journal,
                            const std::atomic<bool>& stop,
                            const std::function<void(std::size_t)>& progress,
                            const TuneBatchRunner& runner) {
  TuneReport report;
  auto evaluate = [&](const std::vector<std::vector<double>>& xs) {
    if (stop) throw TuneInterrupted();
    std::vector<TuneSession::PointRuns> runs(xs.size());
    std::vector<std::size_t> missing;
    std::vector<std::vector<double>> todo;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (const auto* r = journal ? journal->find(xs[i]) : nullptr) {
        runs[i] = *r;
        ++report.reused;
      } else {
        missing.push_back(i);
        todo.push_back(xs[i]);
      }
    }
    if (!todo.empty()) {
      auto on_point = [&](std::size_t k, const TuneSession::PointRuns& r) {
        if (journal) journal->append(todo[k], r);
      };
      auto got = runner ? runner(todo, stop, on_point) : session.run_points(todo, stop, on_point);
      for (std::size_t k = 0; k < todo.size(); ++k) runs[missing[k]] = std::move(got[k]);
    }
    std::vector<std::vector<double>> out;
    const std::size_t metrics = session.metric_names().size();
    for (auto& r : runs) {
      std::vector<double> agg(metrics), v(r.size());
      for (std::size_t m = 0; m < metrics; ++m) {
        for (std::size_t s = 0; s < r.size(); ++s) v[s] = r[s][m];
        agg[m] = aggregate(v, session.spec().aggregate);
      }
      out.push_back(std::move(agg));
      report.runs.push_back(std::move(r));
    }
    if (progress) progress(report.runs.size());
    return out;
  };
  report.result = run_tune(session.problem(), evaluate);
  report.front = pareto_front(session.problem(), report.result.evaluations);
  return report;
}

}  // namespace dhosmc
