#include "dhosmc/io/sweep_summary.hpp"

#include <map>
#include <nlohmann/json.hpp>

#include "csv.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/sweep_table.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;

// A grid value as JSON: a number when it reads as one, else its TOML text.
nlohmann::ordered_json grid_value_json(const std::string& v) {
  double x;
  if (csv::read_number(trim(v), x)) return x;
  return v;
}

}  // namespace

void write_sweep_summary(const fs::path& dir, const SweepSpec& spec, const Scenario& s,
                         const std::string& hash) {
  using nlohmann::ordered_json;
  const auto rows = read_sweep_rows(dir, spec, s);
  const auto names = metric_names(s.order);
  const std::int64_t points = point_count(spec);
  const std::size_t nc = s.controllers.size();
  // values[point][controller][metric]
  std::vector<std::vector<std::vector<std::vector<double>>>> values(
      points, std::vector<std::vector<std::vector<double>>>(
                  nc, std::vector<std::vector<double>>(names.size())));
  std::vector<std::vector<int>> runs(points, std::vector<int>(nc)), diverged = runs;
  std::map<std::string, std::size_t> index;
  for (std::size_t c = 0; c < nc; ++c) index[s.controllers[c].name] = c;
  for (const SweepRow& r : rows) {
    const auto p = r.run / spec.seeds;
    const auto c = index.at(r.controller);
    ++runs[p][c];
    diverged[p][c] += r.diverged;
    for (std::size_t m = 0; m < names.size(); ++m) values[p][c][m].push_back(r.metrics[m]);
  }
  ordered_json j;
  j["hash"] = hash;
  j["seeds"] = spec.seeds;
  ordered_json grid = ordered_json::object();
  for (const auto& a : spec.axes) {
    ordered_json v = ordered_json::array();
    for (const auto& x : a.values) v.push_back(grid_value_json(x));
    grid[a.key] = v;
  }
  j["grid"] = grid;
  ordered_json pts = ordered_json::array();
  for (std::int64_t p = 0; p < points; ++p) {
    ordered_json pt;
    pt["point"] = p;
    const auto c = point_coordinates(spec, p);
    ordered_json vals = ordered_json::object();
    for (std::size_t i = 0; i < spec.axes.size(); ++i)
      vals[spec.axes[i].key] = grid_value_json(spec.axes[i].values[c[i]]);
    pt["values"] = vals;
    ordered_json ctl = ordered_json::object();
    for (std::size_t k = 0; k < nc; ++k) {
      ordered_json e;
      e["kind"] = kind_name(s.controllers[k]);
      e["runs"] = runs[p][k];
      e["diverged"] = diverged[p][k];
      ordered_json ms = ordered_json::object();
      for (std::size_t m = 0; m < names.size(); ++m) {
        const Spread sp = spread(values[p][k][m]);
        ms[names[m]] = {{"min", sp.min}, {"median", sp.median}, {"max", sp.max}};
      }
      e["metrics"] = ms;
      ctl[s.controllers[k].name] = e;
    }
    pt["controllers"] = ctl;
    pts.push_back(pt);
  }
  j["points"] = pts;
  write_sweep_file(dir / "summary.json", j.dump(2) + "\n");
}

}  // namespace dhosmc
