#include "dhosmc/io/sweep_grid.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "csv.hpp"
#include "dhosmc/control/controller_parameters.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/outputs.hpp"

namespace dhosmc {

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

GridAxis parse_grid(const std::string& arg) {
  std::string shown;  // control characters as C escapes: the message stays on one line
  bool control = false;
  for (unsigned char c : arg) {
    if (c >= 0x20 && c != 0x7f) {
      shown += static_cast<char>(c);
      continue;
    }
    control = true;
    char buf[8];
    if (c == '\n' || c == '\r' || c == '\t')
      std::snprintf(buf, sizeof buf, "\\%c", c == '\n' ? 'n' : c == '\r' ? 'r' : 't');
    else
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
    shown += buf;
  }
  const std::string where = "--grid '" + shown + "'";
  // A line break would split the rows of runs.csv (read line by line): refused, like all control
  // characters, so that the table round-trips.
  if (control)
    throw InputError(where +
                     ": control characters (line breaks, tabs) are not allowed in a grid; write "
                     "each value on one line");
  const auto eq = arg.find('=');
  if (eq == std::string::npos) throw InputError(where + ": expected key=v1,v2,...");
  GridAxis a;
  a.key = trim(arg.substr(0, eq));
  if (a.key.empty()) throw InputError(where + ": the key is empty");
  const std::string list = arg.substr(eq + 1);
  if (trim(list).empty()) throw InputError(where + ": the grid of " + a.key + " has no values");
  int depth = 0;
  char quote = 0;
  std::string cur;
  auto push = [&] {
    if (trim(cur).empty()) throw InputError(where + ": an empty value in the grid of " + a.key);
    a.values.push_back(trim(cur));
    cur.clear();
  };
  for (char c : list) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      push();
      continue;
    }
    cur += c;
  }
  push();
  return a;
}

std::int64_t point_count(const SweepSpec& spec) {
  std::int64_t n = 1;  // saturates above the limit, so no product can overflow
  for (const auto& a : spec.axes)
    n = std::min<std::int64_t>(n * static_cast<std::int64_t>(a.values.size()), kMaxSweepRuns + 1);
  return n;
}

std::vector<int> point_coordinates(const SweepSpec& spec, std::int64_t point) {
  std::vector<int> c(spec.axes.size());
  for (std::size_t i = spec.axes.size(); i-- > 0;) {
    const auto m = static_cast<std::int64_t>(spec.axes[i].values.size());
    c[i] = static_cast<int>(point % m);
    point /= m;
  }
  return c;
}

bool same_columns(const Scenario& a, const Scenario& b) {
  if (a.order != b.order || a.controllers.size() != b.controllers.size()) return false;
  for (std::size_t c = 0; c < a.controllers.size(); ++c)
    if (a.controllers[c].name != b.controllers[c].name ||
        a.controllers[c].kind != b.controllers[c].kind)
      return false;
  return true;
}

std::vector<SweepPoint> load_sweep_points(const SweepSpec& spec, OutputSpec* output,
                                          std::vector<SweepSource>* sources) {
  if (spec.seeds < 1)
    throw InputError("--seeds must be an integer >= 1, got " + std::to_string(spec.seeds));
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    if (spec.axes[i].values.empty())
      throw InputError("--grid " + spec.axes[i].key + ": the grid has no values");
    for (std::size_t j = 0; j < i; ++j)
      if (spec.axes[j].key == spec.axes[i].key)
        throw InputError("--grid " + spec.axes[i].key + ": the key is swept twice");
  }
  // Documented limits (docs/limits.md): at most 10^5 points and 10^8 runs per sweep.
  if (point_count(spec) > kMaxSweepPoints)
    throw InputError("--grid: " + std::to_string(point_count(spec)) +
                     " points exceed the limit of " + std::to_string(kMaxSweepPoints));
  if (point_count(spec) * static_cast<std::int64_t>(spec.seeds) > kMaxSweepRuns)
    throw InputError("--seeds " + std::to_string(spec.seeds) + ": " +
                     std::to_string(point_count(spec) * spec.seeds) + " runs exceed the limit of " +
                     std::to_string(kMaxSweepRuns));
  // Every file read, each read checked against the first: the identity of the sweep must be
  // the bytes its points were built from.
  std::vector<SweepSource> files;
  std::map<std::string, std::size_t> file_index;
  auto note_sources = [&](const ScenarioFile& f) {
    for (const auto& [path, bytes] : f.sources) {
      const std::string h = fnv1a(bytes);
      const auto [it, added] = file_index.emplace(path, files.size());
      if (added)
        files.push_back({path, h});
      else if (files[it->second].hash != h)
        throw InputError(path + ": changed while the sweep was reading it; rerun once it is saved");
    }
  };
  // The columns of runs.csv and the summary come from the base scenario: a grid value must not
  // rename, reorder or change the kind of a controller, nor change plant.order.
  const std::string columns_msg =
      "changes the controllers (names, kinds) or plant.order, which every point of a sweep "
      "shares (the columns of runs.csv); sweep another key, or run one sweep per value";
  const ScenarioFile base = read_scenario_file(spec.scenario_path, spec.sets);  // as is
  note_sources(base);
  if (output) *output = base.output;
  // Each value alone, so that an error names its --grid argument.
  for (const auto& a : spec.axes)
    for (const auto& v : a.values) {
      const std::string set = a.key + "=" + v;
      auto sets = spec.sets;
      sets.push_back(set);
      ScenarioFile f;
      try {
        f = read_scenario_file(spec.scenario_path, sets);
      } catch (const InputError& e) {
        std::string msg = e.what();
        const std::string prefix = "--set '" + set + "': ";
        if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
        throw InputError("--grid " + a.key + ": value " + v + ": " + msg);
      }
      note_sources(f);
      if (!same_columns(base.scenario, f.scenario))
        throw InputError("--grid " + a.key + ": value " + v + " " + columns_msg);
    }
  const std::int64_t n = point_count(spec);
  if (n > 1000000) throw InputError("--grid: more than 10^6 points");
  std::vector<SweepPoint> points;
  for (std::int64_t p = 0; p < n; ++p) {
    const auto c = point_coordinates(spec, p);
    auto sets = spec.sets;
    std::string where;
    for (std::size_t i = 0; i < spec.axes.size(); ++i) {
      sets.push_back(spec.axes[i].key + "=" + spec.axes[i].values[c[i]]);
      where += (i ? ", " : "") + sets.back();
    }
    ScenarioFile f;
    try {
      f = read_scenario_file(spec.scenario_path, sets);
    } catch (const InputError& e) {
      throw InputError("--grid: the point " + where + ": " + e.what());
    }
    note_sources(f);
    if (!same_columns(base.scenario, f.scenario))
      throw InputError("--grid: the point " + where + " " + columns_msg);
    points.push_back(SweepPoint{f.scenario, metrics_options(f)});
  }
  if (sources) *sources = std::move(files);
  return points;
}

std::vector<char> shared_controllers(const SweepSpec& spec, const Scenario& base) {
  if (spec.axes.empty()) return {};
  std::vector<char> shared(base.controllers.size(), 1);
  for (const GridAxis& a : spec.axes) {
    // controller.<index|name>.key or controller.<sel>.observer.key: that controller only.
    const std::string& k = a.key;
    if (k.rfind("design.", 0) == 0) {  // [design]: the controllers with design = "inline"
      for (std::size_t c = 0; c < base.controllers.size(); ++c)
        if (uses_inline_design(base.controllers[c])) shared[c] = 0;
      continue;
    }
    const std::string prefix = "controller.";
    if (k.rfind(prefix, 0) != 0) return {};
    const auto dot = k.find('.', prefix.size());
    if (dot == std::string::npos) return {};
    const std::string sel = k.substr(prefix.size(), dot - prefix.size());
    const bool digits = !sel.empty() && std::all_of(sel.begin(), sel.end(),
                                                    [](char c) { return c >= '0' && c <= '9'; });
    if (sel == "*") {  // every controller whose kind has the key
      const std::string key = k.substr(dot + 1);
      for (std::size_t c = 0; c < base.controllers.size(); ++c) {
        const auto keys = kind_keys(base.controllers[c].kind);
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) shared[c] = 0;
      }
      continue;
    }
    std::size_t index = base.controllers.size();
    if (digits && sel.size() < 6) {
      index = std::stoul(sel);
    } else {
      for (std::size_t c = 0; c < base.controllers.size(); ++c)
        if (base.controllers[c].name == sel) index = c;
    }
    if (index >= base.controllers.size()) return {};  // (a selector of several: all may change)
    shared[index] = 0;
  }
  return shared;
}

std::string sweep_hash(const SweepSpec& spec, const std::vector<SweepSource>& sources) {
  // Contents, not paths: the same sweep resumes from another working directory.
  std::string text = "dhosmc sweep 2";
  for (const auto& f : sources) text += '\0' + ("file " + f.hash);
  for (const auto& s : spec.sets) text += '\0' + ("set " + s);
  for (const auto& a : spec.axes) {
    text += '\0' + ("grid " + a.key);
    for (const auto& v : a.values) text += '\x1f' + v;
  }
  text += '\0' + ("seeds " + std::to_string(spec.seeds));
  return fnv1a(text);
}

std::vector<CurveAxis> curve_axes(const SweepSpec& spec) {
  std::vector<CurveAxis> out;
  for (const GridAxis& a : spec.axes) {
    CurveAxis c{a.key, std::vector<double>(a.values.size()), {}};
    bool numeric = true;
    for (std::size_t v = 0; v < a.values.size(); ++v)
      numeric = numeric && csv::read_number(trim(a.values[v]), c.values[v]);
    if (!numeric) c.values.clear();
    out.push_back(std::move(c));
  }
  for (std::int64_t p = 0; p < point_count(spec); ++p) {
    const auto coords = point_coordinates(spec, p);
    for (std::size_t a = 0; a < out.size(); ++a) out[a].point_value.push_back(coords[a]);
  }
  return out;
}

}  // namespace dhosmc
