#include "dhosmc/io/sweep_table.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>

#include "csv.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/files.hpp"
#include "dhosmc/io/input_file.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;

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

// DHOSMC_FAULT_AT=<boundary>[#n]: true the n-th time `boundary` is reached (see sweep_table.hpp).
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

}  // namespace

void write_sweep_file(const fs::path& p, const std::string& text) {
  // The sweep holds the folder's lock: one fixed temporary name; the folder is the sweep's own.
  write_file_atomically(
      p.string(), text,
      AtomicWrite{
          .tmp_suffix = ".tmp", .folder_is_argument = false, .boundary = &sweep_fault_point});
}

namespace {

std::string table_header(const SweepSpec& spec, const Scenario& s) {
  std::string h = "run,point,seed_index,seed";
  for (const auto& a : spec.axes) h += ',' + csv::field(a.key);
  h += ",controller,kind,diverged";
  for (const auto& m : metric_names(s.order)) h += "," + m;
  return h;
}

// The complete rows of `path` (a torn last line or a malformed row is dropped).
std::vector<SweepRow> read_rows(const fs::path& path, const SweepSpec& spec, const Scenario& s,
                                const std::string& header, bool& header_ok) {
  std::vector<SweepRow> rows;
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
    const auto f = csv::split(line);
    if (f.size() != 4 + keys + 3 + nm) continue;
    SweepRow r;
    std::int64_t diverged = 0;
    if (!csv::read_integer(f[0], r.run) || !csv::read_integer(f[4 + keys + 2], diverged)) continue;
    r.controller = f[4 + keys];
    r.diverged = diverged != 0;
    bool ok = true;
    for (std::size_t m = 0; m < nm && ok; ++m) {
      double v;
      ok = csv::read_number(f[4 + keys + 3 + m], v);
      r.metrics.push_back(v);
    }
    if (!ok) continue;
    r.line = line;
    rows.push_back(std::move(r));
  }
  return rows;
}

// SweepRows of the runs whose rows are complete (every controller in order, once), in `order`.
std::vector<SweepRow> complete_runs(std::vector<SweepRow> rows, const Scenario& s,
                                    std::int64_t runs) {
  const std::size_t nc = s.controllers.size();
  std::stable_sort(rows.begin(), rows.end(),
                   [](const SweepRow& a, const SweepRow& b) { return a.run < b.run; });
  std::vector<SweepRow> out;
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

}  // namespace

std::vector<SweepRow> read_sweep_rows(const fs::path& dir, const SweepSpec& spec,
                                      const Scenario& s) {
  bool header_ok = false;
  return read_rows(dir / "runs.csv", spec, s, table_header(spec, s), header_ok);
}

void sweep_fault_point(const char* boundary) {
  if (fault_due(boundary)) die();
}

std::string sweep_rows(const SweepSpec& spec, const Scenario& s, const SweepRun& run) {
  std::string prefix = std::to_string(run.index) + "," + std::to_string(run.point) + "," +
                       std::to_string(run.seed_index) + "," + std::to_string(run.seed);
  const auto c = point_coordinates(spec, run.point);
  for (std::size_t i = 0; i < spec.axes.size(); ++i)
    prefix += ',' + csv::field(spec.axes[i].values[c[i]]);
  std::string out;
  for (std::size_t j = 0; j < s.controllers.size(); ++j) {
    out += prefix + "," + s.controllers[j].name + "," + kind_name(s.controllers[j]) + "," +
           (run.status[j].diverged ? "1" : "0");
    for (double v : metric_values(run.metrics[j])) out += ',' + csv::number_text(v);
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
  if (dir.empty()) throw InputError("--out must not be empty");
  // The lock comes first: a second sweep must not read, prune or rename anything the first one
  // is writing.
  lock_fd_ = lock_output_directory(dir,
                                   ": another sweep is running in this directory (it holds the "
                                   "lock); wait for it to finish or use another directory "
                                   "(nothing was changed)");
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
    for (const SweepRow& r : rows) {
      kept += r.line + "\n";
      if (!done_[r.run]) done_[r.run] = true, ++done_count_;
    }
    if (kept != text || rows.size() != kept_before) write_sweep_file(path_, kept);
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
      write_sweep_file(dir_ / "sweep.json", m.dump(2) + "\n");
      write_sweep_file(path_, header_ + "\n");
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
  write_sweep_file(path_, out);
}

}  // namespace dhosmc
