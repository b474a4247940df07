// The files of a sweep: grid parsing, identity, runs.csv, summary.json and figures.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <toml++/toml.h>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/input_file.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/sweep.hpp"
#include "plot_text.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The most a sweep's runs.csv can hold: 64 KiB a row (a row is a few hundred bytes), one row per
// run and controller and the header; at least kMaxInputFileBytes (docs/limits.md).
std::size_t table_limit(const SweepSpec& spec, const Scenario& s) {
  const double rows =
      static_cast<double>(point_count(spec)) * spec.seeds * s.controllers.size() + 1.0;
  return std::max(kMaxInputFileBytes, static_cast<std::size_t>(std::min(rows * 65536.0, 1e18)));
}

// A sweep's own file read back whole (one read: tables are megabytes), bounded and regular only.
std::string read_text(const fs::path& p, std::size_t limit = kMaxInputFileBytes) {
  return read_input_file(p.string(), "\"" + p.string() + "\"", limit);
}

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// DHOSMC_FAULT_AT=<boundary>[#n]: true the n-th time `boundary` is reached (see sweep.hpp).
bool fault_due(const char* boundary) {
  static const std::pair<std::string, long> target = [] {
    const char* e = std::getenv("DHOSMC_FAULT_AT");
    std::string t = e ? e : "";
    if (t.find(':') != std::string::npos) t.clear();  // <boundary>:<ERRNO> is fault_errno's
    long n = 1;
    if (const auto h = t.rfind('#'); h != std::string::npos) {
      n = std::strtol(t.c_str() + h + 1, nullptr, 10);
      t.resize(h);
    }
    return std::pair<std::string, long>(t, n);
  }();
  static const char* trace = std::getenv("DHOSMC_FAULT_TRACE");
  if (trace && *trace) {
    const int fd = ::open(trace, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const std::string line = std::string(boundary) + "\n";
      [[maybe_unused]] const ssize_t k = ::write(fd, line.data(), line.size());
      ::close(fd);
    }
  }
  if (target.first.empty() || target.first != boundary) return false;
  static std::atomic<long> hits{0};
  return ++hits == target.second;
}

[[noreturn]] void die() {
  ::raise(SIGKILL);
  ::_exit(137);  // not reached
}

void fsync_dir(const fs::path& dir) {
  sync_dir(dir.empty() ? fs::path(".") : dir);
}

// Written to p.tmp, fsynced, renamed over p: p is either the old or the new file, never a part.
void write_atomically(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  const std::string name = p.filename().string();
  try {
    write_file_synced(tmp, text);
  } catch (...) {
    ::unlink(tmp.c_str());  // no partial file left behind
    throw;
  }
  sweep_fault_point((name + ".tmp").c_str());
  if (const int e = fault_errno("rename")) throw io_error("rename " + tmp.string() + " to", p, e);
  if (::rename(tmp.c_str(), p.c_str()) != 0)
    throw io_error("rename " + tmp.string() + " to", p, errno);
  fsync_dir(p.parent_path());
  sweep_fault_point(name.c_str());
}

std::string number_text(double v) {
  char buf[32];
  return std::string(buf,
                     std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr);
}

// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size();) {  // whole runs of plain characters at a time
    if (!quoted) {
      const std::size_t j = line.find_first_of(",\"", i);
      out.back().append(line, i, (j == std::string::npos ? line.size() : j) - i);
      if (j == std::string::npos) break;
      if (line[j] == ',') {
        out.emplace_back();
      } else {
        quoted = true;
      }
      i = j + 1;
    } else {
      const std::size_t j = line.find('"', i);
      out.back().append(line, i, (j == std::string::npos ? line.size() : j) - i);
      if (j == std::string::npos) break;
      if (j + 1 < line.size() && line[j + 1] == '"') {  // "" inside quotes: one "
        out.back() += '"';
        i = j + 2;
      } else {
        quoted = false;
        i = j + 1;
      }
    }
  }
  return out;
}

bool parse_number(const std::string& s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);  // what the tables hold
  if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return true;
  const char* b = s.c_str();  // anything else strtod reads (a leading +, hex, out of range)
  char* end = nullptr;
  v = std::strtod(b, &end);
  return !s.empty() && end == b + s.size();
}

bool parse_int(const std::string& s, std::int64_t& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string table_header(const SweepSpec& spec, const Scenario& s) {
  std::string h = "run,point,seed_index,seed";
  for (const auto& a : spec.axes) h += "," + csv_field(a.key);
  h += ",controller,kind,diverged";
  for (const auto& m : metric_names(s.order)) h += "," + m;
  return h;
}

// A row of runs.csv as read back.
struct Row {
  std::int64_t run = 0;
  std::string controller;
  bool diverged = false;
  std::vector<double> metrics;
  std::string line;
};

// The complete rows of `path` (a torn last line or a malformed row is dropped).
std::vector<Row> read_rows(const fs::path& path, const SweepSpec& spec, const Scenario& s,
                           const std::string& header, bool& header_ok) {
  std::vector<Row> rows;
  const std::string text = read_text(path, table_limit(spec, s));
  std::size_t start = 0, keys = spec.axes.size(), nm = metric_names(s.order).size();
  header_ok = false;
  bool first = true;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;  // torn: no newline
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (first) {
      header_ok = line == header;
      if (!header_ok) return rows;
      first = false;
      continue;
    }
    const auto f = csv_split(line);
    if (f.size() != 4 + keys + 3 + nm) continue;
    Row r;
    std::int64_t diverged = 0;
    if (!parse_int(f[0], r.run) || !parse_int(f[4 + keys + 2], diverged)) continue;
    r.controller = f[4 + keys];
    r.diverged = diverged != 0;
    bool ok = true;
    for (std::size_t m = 0; m < nm && ok; ++m) {
      double v;
      ok = parse_number(f[4 + keys + 3 + m], v);
      r.metrics.push_back(v);
    }
    if (!ok) continue;
    r.line = line;
    rows.push_back(std::move(r));
  }
  return rows;
}

// Rows of the runs whose rows are complete (every controller in order, once), in `order`.
std::vector<Row> complete_runs(std::vector<Row> rows, const Scenario& s, std::int64_t runs) {
  const std::size_t nc = s.controllers.size();
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.run < b.run; });
  std::vector<Row> out;
  for (std::size_t i = 0; i < rows.size();) {
    std::size_t j = i;
    while (j < rows.size() && rows[j].run == rows[i].run) ++j;
    bool ok = j - i == nc && rows[i].run >= 0 && rows[i].run < runs;
    for (std::size_t c = 0; ok && c < nc; ++c) ok = rows[i + c].controller == s.controllers[c].name;
    if (ok)
      for (std::size_t c = 0; c < nc; ++c) out.push_back(std::move(rows[i + c]));
    i = j;
  }
  return out;
}

nlohmann::ordered_json grid_value_json(const std::string& v) {
  double x;
  if (parse_number(trim(v), x)) return x;
  return v;
}

std::string file_name_part(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return out;
}

}  // namespace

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
  auto same_columns = [](const Scenario& a, const Scenario& b) {
    if (a.order != b.order || a.controllers.size() != b.controllers.size()) return false;
    for (std::size_t c = 0; c < a.controllers.size(); ++c)
      if (a.controllers[c].name != b.controllers[c].name ||
          a.controllers[c].kind != b.controllers[c].kind)
        return false;
    return true;
  };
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

void sweep_fault_point(const char* boundary) {
  if (fault_due(boundary)) die();
}

std::string sweep_rows(const SweepSpec& spec, const Scenario& s, const SweepRun& run) {
  std::string prefix = std::to_string(run.index) + "," + std::to_string(run.point) + "," +
                       std::to_string(run.seed_index) + "," + std::to_string(run.seed);
  const auto c = point_coordinates(spec, run.point);
  for (std::size_t i = 0; i < spec.axes.size(); ++i)
    prefix += "," + csv_field(spec.axes[i].values[c[i]]);
  std::string out;
  for (std::size_t j = 0; j < s.controllers.size(); ++j) {
    out += prefix + "," + s.controllers[j].name + "," +
           std::string(to_string(s.controllers[j].kind)) + "," +
           (run.status[j].diverged ? "1" : "0");
    for (double v : metric_values(run.metrics[j])) out += "," + number_text(v);
    out += '\n';
  }
  return out;
}

SweepTable::SweepTable(const fs::path& dir, const SweepSpec& spec, const Scenario& s,
                       const std::vector<SweepSource>& sources)
    : dir_(dir),
      path_(dir / "runs.csv"),
      header_(table_header(spec, s)),
      controllers_(static_cast<int>(s.controllers.size())),
      table_limit_(table_limit(spec, s)) {
  const std::string out = "--out " + dir.string();
  std::error_code ec;
  if (dir.empty()) throw InputError("--out must not be empty");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(out + ": exists and is not a directory");
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw InputError(out + ": cannot create the directory: " + ec.message());
  }
  // The lock comes first: a second sweep must not read, prune or rename anything the first one
  // is writing. It is on the directory (not on runs.csv, which is replaced by renames).
  lock_fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ < 0) throw InputError(out + ": cannot open the directory: " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (err == EWOULDBLOCK)
      throw InputError(out +
                       ": another sweep is running in this directory (it holds the lock); wait "
                       "for it to finish or use another directory (nothing was changed)");
    throw InputError(out + ": cannot lock the directory: " + std::strerror(err));
  }
  try {
    open_table(spec, s, sources);
  } catch (...) {
    if (fd_ >= 0) ::close(fd_);
    ::close(lock_fd_);
    throw;
  }
}

void SweepTable::open_table(const SweepSpec& spec, const Scenario& s,
                            const std::vector<SweepSource>& sources) {
  sweep_fault_point("locked");
  const std::string out = "--out " + dir_.string();
  std::error_code ec;
  const std::string hash = sweep_hash(spec, sources);
  const fs::path manifest = dir_ / "sweep.json";
  const bool has_manifest = fs::exists(manifest, ec), has_table = fs::exists(path_, ec);
  const std::int64_t runs = point_count(spec) * spec.seeds;
  if (has_manifest) {
    std::string other;
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(read_text(manifest));
      other = m.at("hash").get<std::string>();
    } catch (const std::exception&) {
      other = "(unreadable)";
    }
    if (other != hash) {
      // Name what changed when it is a file this sweep reads (an edited design, say).
      std::string why;
      try {
        std::map<std::string, std::string> before;
        for (const auto& f : m.at("files")) before[f.at("path")] = f.at("hash");
        for (const auto& f : sources)
          if (const auto it = before.find(f.path); it != before.end() && it->second != f.hash)
            why += (why.empty() ? "" : ", ") + f.path;
        if (!why.empty()) why = "; changed since it started: " + why;
      } catch (const std::exception&) {
      }
      throw InputError(out + ": holds the table of a different sweep (sweep.json hash " + other +
                       ", this sweep " + hash + why +
                       "); use another directory or remove it (nothing was changed)");
    }
  } else if (has_table) {
    throw InputError(out +
                     ": holds a runs.csv without sweep.json (not this sweep's table); use "
                     "another directory or remove it (nothing was changed)");
  }
  done_.assign(static_cast<std::size_t>(runs), false);
  if (has_table) {
    bool header_ok = false;
    auto rows = read_rows(path_, spec, s, header_, header_ok);
    if (!header_ok)
      throw InputError(out + ": runs.csv does not have this sweep's columns (nothing was changed)");
    const std::size_t kept_before = rows.size();
    const std::string text = read_text(path_, table_limit_);
    rows = complete_runs(std::move(rows), s, runs);
    std::string kept = header_ + "\n";
    for (const Row& r : rows) {
      kept += r.line + "\n";
      if (!done_[r.run]) done_[r.run] = true, ++done_count_;
    }
    if (kept != text || rows.size() != kept_before) write_atomically(path_, kept);
  } else {
    nlohmann::ordered_json m;
    m["hash"] = hash;
    m["scenario"] = spec.scenario_path;
    m["sets"] = spec.sets;
    nlohmann::ordered_json grid = nlohmann::ordered_json::array();
    for (const auto& a : spec.axes) grid.push_back({{"key", a.key}, {"values", a.values}});
    m["grid"] = grid;
    m["seeds"] = spec.seeds;
    m["runs"] = runs;
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (const auto& f : sources) files.push_back({{"path", f.path}, {"hash", f.hash}});
    m["files"] = files;
    // sweep.json first: a kill before runs.csv exists leaves a directory this sweep resumes.
    try {
      write_atomically(dir_ / "sweep.json", m.dump(2) + "\n");
      write_atomically(path_, header_ + "\n");
    } catch (const IoError& e) {
      throw IoError(out + ": " + e.what());
    }
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw InputError(out + ": cannot open runs.csv: " + std::strerror(errno));
}

SweepTable::~SweepTable() {
  if (fd_ >= 0) ::close(fd_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

void SweepTable::append(std::int64_t run, const std::string& rows) {
  if (fault_due("append.torn")) {  // what a kill inside write(2) could leave
    write_all(fd_, rows.data(), rows.size() / 2, path_);
    die();
  }
  write_all(fd_, rows.data(), rows.size(), path_);
  if (!done_[run]) done_[run] = true, ++done_count_;
  sweep_fault_point("append");
}

void SweepTable::finish() {
  std::vector<std::pair<std::int64_t, std::string_view>> lines;  // views into text
  const std::string text = read_text(path_, table_limit_);
  std::size_t start = text.find('\n') + 1;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    const std::string_view line(text.data() + start, end + 1 - start);  // with its newline
    std::int64_t run = 0;
    std::from_chars(line.data(), line.data() + line.size(), run);
    lines.emplace_back(run, line);
    start = end + 1;
  }
  std::stable_sort(lines.begin(), lines.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out = header_ + "\n";
  out.reserve(text.size() + 1);
  for (const auto& l : lines) out += l.second;
  ::close(fd_);  // the directory's lock stays
  fd_ = -1;
  write_atomically(path_, out);
}

void write_sweep_summary(const fs::path& dir, const SweepSpec& spec, const Scenario& s,
                         const std::string& hash) {
  using nlohmann::ordered_json;
  bool header_ok = false;
  const auto rows = read_rows(dir / "runs.csv", spec, s, table_header(spec, s), header_ok);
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
  for (const Row& r : rows) {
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
      e["kind"] = std::string(to_string(s.controllers[k].kind));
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
  write_atomically(dir / "summary.json", j.dump(2) + "\n");
}

namespace {

// The `design` file of each controller of the scenario as read with the sets (empty: none): the
// file's [[controller]] tables, then "controller.<index|name>.design=..." sets in order.
std::vector<std::string> controller_design_files(const SweepSpec& spec, const Scenario& base) {
  std::vector<std::string> files(base.controllers.size());
  const fs::path dir = fs::path(spec.scenario_path).parent_path();
  auto resolve = [&](const std::string& rel) {
    fs::path p(rel);
    return (p.is_relative() ? dir / p : p).string();
  };
  try {
    const toml::table root = toml::parse_file(spec.scenario_path);
    if (const toml::array* a = root["controller"].as_array())
      for (std::size_t i = 0; i < a->size() && i < files.size(); ++i)
        if (const toml::table* t = (*a)[i].as_table())
          if (auto d = (*t)["design"].value<std::string>()) files[i] = resolve(*d);
  } catch (const std::exception&) {
    return files;  // the scenario was read before: not reached in practice
  }
  for (const std::string& set : spec.sets) {
    const auto eq = set.find('=');
    const std::string key = trim(set.substr(0, eq));
    if (eq == std::string::npos || key.rfind("controller.", 0) != 0) continue;
    const auto dot = key.find('.', 11);
    if (dot == std::string::npos) continue;
    const std::string sel = key.substr(11, dot - 11), field = key.substr(dot + 1);
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (sel != std::to_string(i) && sel != base.controllers[i].name) continue;
      if (field == "K" || field == "P") files[i].clear();
      if (field != "design") continue;
      try {
        const toml::table t = toml::parse("v = " + set.substr(eq + 1));
        if (auto d = t["v"].value<std::string>()) files[i] = resolve(*d);
      } catch (const std::exception&) {
      }
    }
  }
  return files;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool same_controller(const ControllerSpec& a, const ControllerSpec& b) {
  return a.kind == b.kind && a.K == b.K && a.P == b.P && a.chi == b.chi && a.eta == b.eta;
}

}  // namespace

std::vector<ReferenceCurve> certificate_curves(const SweepSpec& spec,
                                               const std::vector<SweepPoint>& points,
                                               std::vector<std::string>* notes) {
  std::vector<ReferenceCurve> curves;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  std::vector<std::size_t> axes;
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    if (spec.axes[a].key == "signals.w_scale" || spec.axes[a].key == "signals.delta_scale")
      axes.push_back(a);
  if (axes.empty() || points.empty()) return curves;
  const Scenario& base = points.front().scenario;
  const int n = base.order;

  // sup |w|, |δ|, |d| per point, replaying the simulator's calls of the signal generator.
  const int seeds = std::min(spec.seeds, 8);
  std::vector<double> w_sup(points.size(), 0.0), delta_sup(points.size(), 0.0);
  double d_sup = 0;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const Scenario& sc = points[p].scenario;
    const SimulationSpec& sim = sc.simulation;
    SignalGenerator g(sc.signals, n, sim.seed);
    const std::int64_t steps = step_count(sim);
    const int stages = sim.method == Method::kRk4 ? 2 * sim.substeps + 1 : sim.substeps;
    const double dt =
        sim.method == Method::kRk4 ? 0.5 * sim.step / sim.substeps : sim.step / sim.substeps;
    StateVector delta(n), w(n);
    double d = 0;
    for (int si = 0; si < seeds; ++si) {
      g.reseed(run_seed(sim.seed, si));
      for (std::int64_t k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) * sim.step;
        g.disturbances(t, d, delta);
        g.noise(w);
        w_sup[p] = std::max(w_sup[p], w.norm());
        delta_sup[p] = std::max(delta_sup[p], delta.norm());
        d_sup = std::max(d_sup, std::abs(d));
        if (k == steps) break;
        for (int i = 1; i < stages; ++i) {
          g.disturbances(t + i * dt, d, delta);
          delta_sup[p] = std::max(delta_sup[p], delta.norm());
          d_sup = std::max(d_sup, std::abs(d));
        }
      }
    }
  }

  const auto files = controller_design_files(spec, base);
  for (std::size_t c = 0; c < base.controllers.size(); ++c) {
    const ControllerSpec& cs = base.controllers[c];
    if (cs.kind != ControllerKind::kDelayedHosmc) continue;
    const std::string who = "controller \"" + cs.name + "\"";
    bool fixed = true;
    for (const SweepPoint& p : points)
      fixed = fixed && same_controller(p.scenario.controllers[c], cs);
    if (!fixed) {
      note("no Theorem 3 curve for " + who + ": the grid changes the controller");
      continue;
    }
    Design d;
    bool from_file = false;
    if (!files[c].empty()) {
      try {
        d = read_design_file(files[c], n);
        from_file = d.K == cs.K && d.P == cs.P;
      } catch (const InputError&) {
      }
    }
    if (!from_file) {
      d = Design{};
      d.kind = "inline";
      d.n = n;
      d.K = cs.K;
      d.P = cs.P;
      const double rate = decay_rate(d);
      if (rate > 0) d.rho = rate;
    }
    CertificateOptions o;
    o.chi = cs.chi;
    o.Delta = d.Delta && *d.Delta >= d_sup ? *d.Delta : std::max(d_sup, 1e-12);
    Certificate cert;
    try {
      cert = certify(d, o);
    } catch (const std::exception& e) {
      note("no Theorem 3 curve for " + who + ": certify: " + e.what());
      continue;
    }
    if (!cert.theorem3 || !cert.gains) {
      note("no Theorem 3 curve for " + who + ": its design does not meet Theorem 3's conditions " +
           "(dhosmc certify with --chi " + short_number(cs.chi) + ")");
      continue;
    }
    for (std::size_t a : axes) {
      const GridAxis& axis = spec.axes[a];
      std::vector<double> x(axis.values.size()), y(axis.values.size(), 0.0);
      bool numeric = true;
      for (std::size_t v = 0; v < x.size(); ++v)
        numeric = numeric && parse_number(trim(axis.values[v]), x[v]);
      if (!numeric) continue;
      for (std::size_t p = 0; p < points.size(); ++p) {
        const int v = point_coordinates(spec, static_cast<std::int64_t>(p))[a];
        y[v] = std::max(y[v], certified_ultimate_bound(cert, w_sup[p], delta_sup[p]).x);
      }
      std::vector<std::size_t> order(x.size());
      for (std::size_t v = 0; v < x.size(); ++v) order[v] = v;
      std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return x[i] < x[j]; });
      ReferenceCurve r{
          axis.key, "ultimate_bound", "Theorem 3 certificate (" + cs.name + ")", {}, {}};
      for (std::size_t v : order)
        if (std::isfinite(y[v])) r.x.push_back(x[v]), r.y.push_back(y[v]);
      curves.push_back(std::move(r));
    }
  }
  if (curves.empty())
    note(
        "no Theorem 3 certificate curve: no delayed-hosmc controller with a design that meets "
        "Theorem 3");
  return curves;
}

namespace {

// The swept key in words and symbols, as a reader of the paper names it.
std::string key_label(const std::string& key, const Scenario& s) {
  static const std::map<std::string, std::string> plain = {
      {"signals.w_scale", "noise scale (w → scale·w)"},
      {"signals.delta_scale", "δ scale (δ → scale·δ)"},
      {"signals.d_scale", "d scale (d → scale·d)"},
      {"simulation.step", "step h [s]"},
      {"simulation.duration", "duration T [s]"},
      {"simulation.seed", "seed"},
      {"simulation.substeps", "substeps per step h"},
      {"simulation.method", "integration method"},
      {"simulation.divergence_limit", "divergence limit"},
      {"plant.order", "order n"},
      {"plant.x0", "x₀"},
      {"output.settle_radius", "settling radius r"},
      {"output.hf_cutoff", "cutoff f_c [Hz]"},
      {"output.every", "every k-th sample"}};
  if (const auto it = plain.find(key); it != plain.end()) return it->second;
  const auto dot = key.find('.', 11);
  if (key.rfind("controller.", 0) != 0 || dot == std::string::npos) return key;
  const std::string sel = key.substr(11, dot - 11), field = key.substr(dot + 1);
  std::string name = sel;
  if (!sel.empty() &&
      std::all_of(sel.begin(), sel.end(), [](unsigned char c) { return std::isdigit(c); })) {
    const auto i = std::strtoul(sel.c_str(), nullptr, 10);
    if (i < s.controllers.size()) name = s.controllers[i].name;
  }
  static const std::map<std::string, std::string> params = {
      {"chi", "χ"},
      {"eta", "η [s]"},
      {"v_min", "V_min"},
      {"v_max", "V_max"},
      {"alpha", "α"},
      {"k1", "k₁"},
      {"k2", "k₂"},
      {"r1", "r₁"},
      {"r2", "r₂"},
      {"observer.L", "L of the differentiator"},
      {"observer.order", "differentiator order"}};
  const auto p = params.find(field);
  return (p != params.end() ? p->second : field) + " of " + name;
}

// Which controllers a controller.<index|name>.* key changes.
std::vector<bool> swept_controllers(const SweepSpec& spec, const Scenario& s) {
  std::vector<bool> out(s.controllers.size(), false);
  for (const auto& a : spec.axes) {
    const auto dot = a.key.find('.', 11);
    if (a.key.rfind("controller.", 0) != 0 || dot == std::string::npos) continue;
    const std::string sel = a.key.substr(11, dot - 11);
    for (std::size_t i = 0; i < s.controllers.size(); ++i)
      if (sel == std::to_string(i) || sel == s.controllers[i].name) out[i] = true;
  }
  return out;
}

std::string metric_label(const std::string& m) {
  static const std::map<std::string, std::string> labels = {
      {"final_norm", "final |x(T)|"},
      {"ultimate_bound", "ultimate bound: max |x(t)|, t ≥ T/2"},
      {"settle_time", "settling time [s]"},
      {"max_abs_u", "max |u|"},
      {"u_l1", "‖u‖₁ = ∫|u| dt"},
      {"u_l2", "‖u‖₂ = √(∫u² dt)"},
      {"chattering", "chattering: total variation of u per second, t ≥ T/2"},
      {"rms_u_plus_d", "rms(u + d), t ≥ T/2"},
      {"hf_share", "high-frequency share of the energy of u"},
      {"exp_rate", "exponential rate λ [1/s] (ln|x| ≈ a − λt)"},
      {"exp_r2", "R² of the exponential fit"},
      {"hyperexp_rate", "hyperexponential rate β [1/s] (ln(−ln|x|) ≈ a + βt)"},
      {"hyperexp_r2", "R² of the hyperexponential fit"}};
  if (const auto it = labels.find(m); it != labels.end()) return it->second;
  if (m.rfind("ultimate_x", 0) == 0)
    return "max |x" + plot::subscript(std::atoi(m.c_str() + 10)) + "(t)|, t ≥ T/2";
  return m;
}

std::string value_label(const std::string& v) {
  double x;
  const std::string t = trim(v);
  if (parse_number(t, x)) return plot::number(x);
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front())
    return t.substr(1, t.size() - 2);
  return t;
}

std::string nan_text(double y) {
  return std::isfinite(y) ? number_text(y) : std::string("nan");
}

// Viridis (perceptually uniform, readable in grey), for the heat maps.
const char* kViridis =
    "set palette defined (0 '#440154', 1 '#482878', 2 '#3e4989', 3 '#31688e', 4 '#26828e', "
    "5 '#1f9e89', 6 '#35b779', 7 '#6ece58', 8 '#b5de2b', 9 '#fde725')\n";

}  // namespace

void write_sweep_figures(const fs::path& dir, const SweepSpec& spec, const Scenario& s,
                         const std::vector<ReferenceCurve>& references) {
  if (spec.axes.empty()) return;
  bool header_ok = false;
  const auto rows = read_rows(dir / "runs.csv", spec, s, table_header(spec, s), header_ok);
  const auto names = metric_names(s.order);
  const std::size_t nc = s.controllers.size(), nm = names.size(), na = spec.axes.size();
  const fs::path fig = dir / "figures";
  fs::create_directories(fig);
  std::map<std::string, std::size_t> index;
  for (std::size_t c = 0; c < nc; ++c) index[s.controllers[c].name] = c;
  const auto swept = swept_controllers(spec, s);
  std::vector<std::string> who(nc);  // the controllers as the paper names them
  for (std::size_t c = 0; c < nc; ++c) who[c] = plot::controller_label(s.controllers[c], !swept[c]);
  const std::string seeds =
      std::to_string(spec.seeds) + (spec.seeds == 1 ? " seed" : " seeds") + " per point";

  // The numeric value of each grid value (else its index: a categorical axis).
  std::vector<std::vector<double>> xs(na);
  std::vector<bool> numeric(na, true);
  for (std::size_t a = 0; a < na; ++a) {
    const GridAxis& axis = spec.axes[a];
    xs[a].resize(axis.values.size());
    for (std::size_t v = 0; v < axis.values.size(); ++v)
      numeric[a] = numeric[a] && parse_number(trim(axis.values[v]), xs[a][v]);
    if (!numeric[a])
      for (std::size_t v = 0; v < axis.values.size(); ++v) xs[a][v] = static_cast<double>(v);
  }

  std::ostringstream head, body;  // body: the plots, drawn once per format
  head << plot::script_prelude("Sweep figures (dhosmc sweep)") << "set tmargin 6.5\n";
  std::vector<std::string> keys;
  for (const auto& a : spec.axes) keys.push_back(a.key);
  const std::string scenario = plot::scenario_label(s, keys);
  // The legend below the plot: two columns when the labels fit (about 6.5 px a character).
  std::size_t longest = 0;
  for (const auto& w : who) longest = std::max(longest, plot::width(w));
  for (const auto& r : references) longest = std::max(longest, plot::width(r.title));
  const int key_cols = longest * 6.5 + 60 < 430 ? 2 : 1;
  int blocks = 0;  // reference curves as datablocks (inline data cannot sit in a loop)

  if (na != 2) {
    // One axis (or three and more: pooled over the others): median and min–max per controller.
    for (std::size_t a = 0; a < na; ++a) {
      const GridAxis& axis = spec.axes[a];
      const std::size_t nv = axis.values.size();
      const auto& x = xs[a];
      std::vector<std::size_t> order(nv);
      for (std::size_t v = 0; v < nv; ++v) order[v] = v;
      std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return x[i] < x[j]; });
      // pooled[c][v][m]: the values at value v of this axis, over the other axes and the seeds
      std::vector<std::vector<std::vector<std::vector<double>>>> pooled(
          nc,
          std::vector<std::vector<std::vector<double>>>(nv, std::vector<std::vector<double>>(nm)));
      for (const Row& r : rows) {
        const int v = point_coordinates(spec, r.run / spec.seeds)[a];
        const auto c = index.at(r.controller);
        for (std::size_t m = 0; m < nm; ++m) pooled[c][v][m].push_back(r.metrics[m]);
      }
      const std::string key = file_name_part(axis.key);
      std::vector<std::vector<Spread>> sp(nc * nv);
      for (std::size_t c = 0; c < nc; ++c) {
        std::ostringstream dat;
        dat << "# " << axis.key << ", then min median max of each metric (" << s.controllers[c].name
            << ")\n";
        for (std::size_t v : order) {
          dat << number_text(x[v]);
          for (std::size_t m = 0; m < nm; ++m) {
            const Spread q = spread(pooled[c][v][m]);
            sp[c * nv + v].push_back(q);
            for (double y : {q.min, q.median, q.max}) dat << ' ' << nan_text(y);
          }
          dat << '\n';
        }
        write_atomically(fig / (key + "__" + s.controllers[c].name + ".dat"), dat.str());
      }
      std::string others;
      for (std::size_t b = 0; b < na; ++b)
        if (b != a) others += (others.empty() ? "" : ", ") + key_label(spec.axes[b].key, s);
      const std::string sub = "median (line) and min–max (band) over " +
                              (others.empty() ? seeds : seeds + ", pooled over " + others);
      const bool logx =
          numeric[a] && x[order.front()] > 0 && x[order.back()] >= 10 * x[order.front()];
      // x: the grid values themselves as tics when there are few.
      std::string xtics = "set xtics autofreq\nset mxtics default\n";
      if (!numeric[a] || nv <= 12) {
        xtics = "set xtics (";
        for (std::size_t k = 0; k < nv; ++k)
          xtics += (k ? ", " : "") + plot::quoted(value_label(axis.values[order[k]])) + " " +
                   number_text(x[order[k]]);
        xtics += ")\nset mxtics 1\n";
      } else if (logx) {
        xtics = plot::log_tics("x", x[order.front()], x[order.back()]);
      }
      plot::Range xr = plot::padded(x[order.front()], x[order.back()], 0.04);
      if (logx) xr = {x[order.front()] / 1.2, x[order.back()] * 1.2};
      for (std::size_t m = 0; m < nm; ++m) {
        double lo = INFINITY, hi = -INFINITY;
        std::vector<bool> drawn(nc, false);  // a controller with no finite value is left out
        for (std::size_t c = 0; c < nc; ++c)
          for (std::size_t v = 0; v < nv; ++v)
            for (double y : {sp[c * nv + v][m].min, sp[c * nv + v][m].max})
              if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y), drawn[c] = true;
        if (!(lo <= hi)) continue;  // nothing defined (e.g. never settled): no figure
        auto applies = [&](const ReferenceCurve& ref) {
          return ref.key == axis.key && ref.metric == names[m] && !ref.x.empty();
        };
        for (const auto& ref : references)
          if (applies(ref))
            for (std::size_t i = 0; i < ref.x.size() && i < ref.y.size(); ++i)
              if (std::isfinite(ref.y[i]) && (ref.y[i] > 0 || lo <= 0))
                lo = std::min(lo, ref.y[i]), hi = std::max(hi, ref.y[i]);
        const bool logy = lo > 0 && hi >= 10 * lo;
        const std::string out = names[m] + "_vs_" + key;
        body << "eval terminal(ext, 900, 640)\nset output " << plot::quoted(out + ".") << ".ext\n"
             << plot::titles(metric_label(names[m]) + " against " + key_label(axis.key, s), sub,
                             640, scenario)
             << "set xlabel " << plot::quoted(key_label(axis.key, s)) << "\nset ylabel "
             << plot::quoted(metric_label(names[m])) << "\n"
             << (logx ? "set logscale x\n" : "unset logscale x\n") << xtics << plot::range("x", xr);
        if (logy) {
          const plot::Range yr = plot::decades(lo, hi);
          body << "set logscale y\n" << plot::range("y", yr) << plot::log_tics("y", yr.lo, yr.hi);
        } else {
          body << "unset logscale y\nset yrange [*:*]\nset ytics autofreq\nset mytics default\n";
        }
        std::vector<std::string> plots;
        for (std::size_t c = 0; c < nc; ++c) {
          if (!drawn[c]) continue;
          const std::string dat = plot::quoted(key + "__" + s.controllers[c].name + ".dat");
          const std::string color = std::string("rgb '") + plot::color(c) + "'";
          std::ostringstream band, median;
          band << dat << " using 1:" << 2 + 3 * m << ":" << 4 + 3 * m << " with filledcurves fc "
               << color << " fs transparent solid 0.2 noborder notitle";
          median << dat << " using 1:" << 3 + 3 * m << " with linespoints lw 2 pt 7 ps 0.7 lc "
                 << color << " title " << plot::quoted(who[c]);
          plots.push_back(band.str());
          plots.push_back(median.str());
        }
        int nref = 0;
        for (const auto& ref : references)
          if (applies(ref)) {
            std::string data;
            for (std::size_t i = 0; i < ref.x.size() && i < ref.y.size(); ++i)
              if (std::isfinite(ref.x[i]) && std::isfinite(ref.y[i]) && (!logy || ref.y[i] > 0) &&
                  (!logx || ref.x[i] > 0))
                data += number_text(ref.x[i]) + ' ' + number_text(ref.y[i]) + '\n';
            if (data.empty()) continue;
            const std::string block = "$reference" + std::to_string(blocks++);
            head << block << " << EOD\n" << data << "EOD\n";
            plots.push_back(block + " using 1:2 with linespoints dt " +
                            std::to_string(2 + nref++ % 4) + " lw 2 pt 6 lc rgb 'black' title " +
                            plot::quoted(ref.title));
          }
        // Room below the x label for the legend's rows (gnuplot's own estimate overlaps them).
        const std::size_t key_rows =
            (std::count(drawn.begin(), drawn.end(), true) + nref + key_cols - 1) / key_cols;
        body << "set key below horizontal maxcols " << key_cols
             << " reverse Left samplen 3\nset bmargin " << 4.5 + 1.5 * key_rows << "\nplot ";
        for (std::size_t i = 0; i < plots.size(); ++i) body << (i ? ", " : "") << plots[i];
        body << "\nunset label\n";
      }
    }
  } else {
    // Two axes: a heat map of the median per metric and controller (x: the first key, y: the
    // second), in cells of equal size whatever the spacing of the values; the colour range of a
    // metric is shared by the controllers so that their maps compare.
    const GridAxis &ax = spec.axes[0], &ay = spec.axes[1];
    const std::size_t nx = ax.values.size(), ny = ay.values.size();
    std::vector<std::vector<std::vector<std::vector<double>>>> at(
        nc, std::vector<std::vector<std::vector<double>>>(nx * ny,
                                                          std::vector<std::vector<double>>(nm)));
    for (const Row& r : rows) {
      const auto pc = point_coordinates(spec, r.run / spec.seeds);
      const auto c = index.at(r.controller);
      for (std::size_t m = 0; m < nm; ++m) at[c][pc[0] * ny + pc[1]][m].push_back(r.metrics[m]);
    }
    // Cells in the order of the values (a sorted numeric axis reads left to right, bottom up).
    auto sorted = [&](std::size_t a) {
      std::vector<std::size_t> o(spec.axes[a].values.size());
      for (std::size_t v = 0; v < o.size(); ++v) o[v] = v;
      std::stable_sort(o.begin(), o.end(), [&](auto i, auto j) { return xs[a][i] < xs[a][j]; });
      return o;
    };
    const auto ox = sorted(0), oy = sorted(1);
    const std::string base = file_name_part(ax.key) + "_and_" + file_name_part(ay.key);
    std::vector<std::vector<Spread>> sp(nc * nx * ny);
    for (std::size_t c = 0; c < nc; ++c) {
      std::ostringstream dat;
      dat << "# cell i j (in sorted order), " << ax.key << ", " << ay.key
          << ", then min median max of each metric (" << s.controllers[c].name << ")\n";
      for (std::size_t i = 0; i < nx; ++i) {
        for (std::size_t j = 0; j < ny; ++j) {
          const std::size_t p = ox[i] * ny + oy[j];
          dat << i << ' ' << j << ' ' << number_text(xs[0][ox[i]]) << ' '
              << number_text(xs[1][oy[j]]);
          for (std::size_t m = 0; m < nm; ++m) {
            const Spread q = spread(at[c][p][m]);
            sp[c * nx * ny + p].push_back(q);
            for (double y : {q.min, q.median, q.max}) dat << ' ' << nan_text(y);
          }
          dat << '\n';
        }
        dat << '\n';
      }
      write_atomically(fig / (base + "__" + s.controllers[c].name + ".dat"), dat.str());
    }
    auto tics = [&](const char* axis, std::size_t a, const std::vector<std::size_t>& o) {
      std::string t = std::string("set ") + axis + "tics (";
      for (std::size_t k = 0; k < o.size(); ++k)
        t += (k ? ", " : "") + plot::quoted(value_label(spec.axes[a].values[o[k]])) + " " +
             std::to_string(k);
      return t + ")\nset m" + axis + "tics 1\n";
    };
    head << kViridis
         << "# A cell's label: 0.724, 7790, 2.5·10⁻⁴ (noenhanced text: Unicode superscripts).\n"
         << "sup1(c) = c eq '-' ? '⁻' : c eq '0' ? '⁰' : c eq '1' ? '¹' : c eq '2' ? '²' : "
            "c eq '3' ? '³' : c eq '4' ? '⁴' : c eq '5' ? '⁵' : c eq '6' ? '⁶' : c eq '7' ? '⁷' "
            ": c eq '8' ? '⁸' : '⁹'\n"
         << "sup(s) = strlen(s) == 0 ? '' : sup1(s[1:1]) . sup(s[2:])\n"
         << "e10(v) = floor(log10(abs(v)) + 1e-12)\n"
         << "cell(v) = v != v ? 'n/a' : abs(v) >= 1e4 || (abs(v) < 1e-2 && v != 0) ? "
            "sprintf('%.3g', v / 10.0**e10(v)) . '·10' . sup(sprintf('%d', e10(v))) : "
            "abs(v) >= 1e3 ? sprintf('%.0f', v) : sprintf('%.3g', v)\n";
    body << "unset logscale x\nunset logscale y\n"
         << "set style fill solid 1.0 noborder\n";
    const std::string sub = "median over " + seeds + " (n/a: undefined)";
    for (std::size_t m = 0; m < nm; ++m) {
      double lo = INFINITY, hi = -INFINITY, pos = INFINITY;
      for (std::size_t c = 0; c < nc; ++c)
        for (std::size_t p = 0; p < nx * ny; ++p) {
          const double y = sp[c * nx * ny + p][m].median;
          if (!std::isfinite(y)) continue;
          lo = std::min(lo, y), hi = std::max(hi, y);
          if (y > 0) pos = std::min(pos, y);
        }
      if (!(lo <= hi)) continue;
      const bool logc = lo > 0 && hi >= 10 * lo;
      const plot::Range cr = logc ? plot::Range{lo, hi} : plot::padded(lo, hi, 0.0);
      const double mid = logc ? std::sqrt(cr.lo * cr.hi) : 0.5 * (cr.lo + cr.hi);
      for (std::size_t c = 0; c < nc; ++c) {
        bool any = false;
        for (std::size_t p = 0; p < nx * ny; ++p)
          any = any || std::isfinite(sp[c * nx * ny + p][m].median);
        if (!any) continue;
        const std::string out = names[m] + "_vs_" + base + "__" + s.controllers[c].name;
        const std::string dat = plot::quoted(base + "__" + s.controllers[c].name + ".dat");
        const std::string col = "column(" + std::to_string(6 + 3 * m) + ")";
        body << "eval terminal(ext, 860, 660)\nset output " << plot::quoted(out + ".") << ".ext\n"
             << plot::titles(metric_label(names[m]) + " — " + who[c], sub, 660, scenario)
             << "unset grid\nset bmargin 4\n"
             << "set xrange [-0.5:" << nx - 0.5 << "]\nset yrange [-0.5:" << ny - 0.5 << "]\n"
             << tics("x", 0, ox) << tics("y", 1, oy) << "set xlabel "
             << plot::quoted(key_label(ax.key, s)) << "\nset ylabel "
             << plot::quoted(key_label(ay.key, s)) << "\nset cblabel "
             << plot::quoted(metric_label(names[m])) << "\n"
             << plot::range("cb", cr);
        if (logc)
          body << "set logscale cb\n" << plot::log_tics("cb", cr.lo, cr.hi);
        else
          body << "unset logscale cb\nset cbtics autofreq\nset mcbtics default\n";
        // Grey behind the cells: a cell without a defined median stays grey, labelled n/a.
        body << "set object 1 rectangle from graph 0,0 to graph 1,1 behind fc rgb '#d0d0d0' "
                "fs solid noborder\n"
             << "unset key\n"
             << "plot " << dat << " using 1:2:(0.5):(0.5):(" << col
             << ") with boxxyerror fc palette, " << dat << " using 1:2:(" << col << " == " << col
             << " ? cell(" << col << ") : 'n/a'):(" << col << " == " << col << " && " << col
             << " > " << number_text(mid)
             << " ? 0 : 0xffffff) with labels tc rgb variable font ',10'\n"
             << "unset object 1\nunset label\nset grid\n";
      }
    }
  }
  std::string script = head.str();
  script += "do for [ext in formats] {\n" + body.str() + "}\nunset output\n";
  const fs::path path = fig / "sweep.gp";
  write_atomically(path, script);
  run_gnuplot(path);
}

}  // namespace dhosmc
