// The figures of Section 6 drawn by gnuplot from the CSV files: per controller the states and the
// control (Figs 1–2), all controls with −d (Fig 3), u + d (the identification of d) and |x|, V, Ψ
// on log scales. The y-ranges are computed here from the CSV files so that the figures of one
// scenario share them and can be compared side by side.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dhosmc/io/outputs.hpp"

#include "dhosmc/io/files.hpp"
#include "plot_text.hpp"

extern char** environ;

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using plot::number;
using plot::quoted;
using plot::Range;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMeanWindow = 0.2;  // [s] the moving mean of u + d

struct Stats {
  double lo = kInf, hi = -kInf, pos = kInf;  // pos: the smallest positive value
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v), hi = std::max(hi, v);
    if (v > 0) pos = std::min(pos, v);
  }
  void add(const Stats& o) {
    lo = std::min(lo, o.lo), hi = std::max(hi, o.hi), pos = std::min(pos, o.pos);
  }
  bool any() const { return lo <= hi; }
  bool any_positive() const { return pos < kInf; }
};

// What one CSV holds, column by column, as far as the figures need it.
struct Run {
  std::int64_t rows = 0;
  double t0 = 0, dt = 0;  // the first time and the spacing of the first two rows
  bool estimates = false;
  int xref_col = 0;      // tracking: the 1-based column of xref1 (0: no reference in the CSV)
  std::vector<Stats> x;  // x_i, and x_ref,i with a reference (they share a panel)
  Stats u_and_minus_d, V, psi, d_abs, u_plus_d_late;  // late: t ≥ T/2
  Stats norm;  // |x|, or |e| = |x − x_ref| with a reference (what the metrics are of)
};

bool parse(const char* b, const char* e, double& v) {
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

Run scan_csv(const fs::path& path, int n, double t_half, bool with_d) {
  Run r;
  r.x.resize(n);
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line)) return r;
  r.estimates = line.find(",xhat1") != std::string::npos;
  const std::size_t xref = 2 * n + 5 + (r.estimates ? n : 0);  // 0-based index of xref1
  const bool tracking = line.find(",xref1") != std::string::npos;
  if (tracking) r.xref_col = static_cast<int>(xref) + 1;
  const std::size_t cols = xref + (tracking ? n : 0);
  std::vector<double> v(cols);
  while (std::getline(in, line)) {
    std::size_t k = 0;
    const char* p = line.data();
    const char* end = p + line.size();
    bool ok = true;
    while (ok && k < cols) {
      const char* q = std::find(p, end, ',');
      ok = parse(p, q, v[k++]);
      p = q + (q < end);
      if (q == end) break;
    }
    if (!ok || k != cols) continue;
    const double t = v[0], u = v[2 * n + 1], d = v[2 * n + 2];
    double sq = 0;
    for (int i = 0; i < n; ++i) {
      r.x[i].add(v[1 + i]);
      if (tracking) {
        r.x[i].add(v[xref + i]);
        const double e = v[1 + i] - v[xref + i];
        sq += e * e;
      } else {
        sq += v[1 + i] * v[1 + i];
      }
    }
    r.norm.add(std::sqrt(sq));
    r.u_and_minus_d.add(u);
    if (with_d) r.u_and_minus_d.add(-d);
    r.d_abs.add(std::abs(d));
    r.V.add(v[2 * n + 3]), r.psi.add(v[2 * n + 4]);
    if (t >= t_half) r.u_plus_d_late.add(u + d);
    if (r.rows == 0) r.t0 = t;
    if (r.rows == 1) r.dt = t - r.t0;
    ++r.rows;
  }
  return r;
}

// Panels stacked in a grid, in screen coordinates computed from pixel sizes.
struct Layout {
  int rows = 1, cols = 1, width = 1000, panel = 150, top = 80, bottom = 55, gap = 10;
  int key = 0;  // pixels below the x labels reserved for a key
  int height() const { return top + rows * panel + (rows - 1) * gap + bottom + key; }
  std::string place(int k) const {
    const int r = k / cols, c = k % cols;
    const double h = height();
    const double t = 1 - (top + r * (panel + gap)) / h, b = t - panel / h;
    const double l0 = 0.075, r0 = 0.985, w = (r0 - l0) / cols;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "set lmargin at screen %.4f\nset rmargin at screen %.4f\n"
                  "set tmargin at screen %.4f\nset bmargin at screen %.4f\n",
                  l0 + c * w + (c ? 0.07 : 0), l0 + (c + 1) * w - (c + 1 < cols ? 0.015 : 0), t, b);
    return buf;
  }
  bool bottom_row(int k, int count) const {
    return k / cols == (count - 1) / cols || k + cols >= count;
  }
};

// The context of one script: the scenario, what each CSV holds and the shared ranges.
struct Figures {
  const Scenario& s;
  std::vector<Run> runs;
  std::vector<LoopStatus> status;
  std::vector<std::size_t> drawn;  // controllers with samples
  int n;
  int u_col, d_col, v_col, psi_col;
  // u ≈ −d reads only on the chain: elsewhere u is the plant input and d the chain's d_eff.
  bool with_d = true;
  bool tracking = false;  // a [reference]: the state norm drawn is |e| = |x − x_ref|
  std::string minus_d(std::size_t i) const {
    return with_d ? ", " + csv(i) + " using 1:(-column(" + std::to_string(d_col) +
                        ")) with lines lw 1.5 dt 2 lc rgb 'black' title '−d'"
                  : std::string();
  }

  std::string csv(std::size_t i) const { return quoted(s.controllers[i].name + ".csv"); }
  bool diverged(std::size_t i) const { return i < status.size() && status[i].diverged; }
  std::string label(std::size_t i) const {
    std::string l = plot::controller_label(s.controllers[i]);
    if (diverged(i)) l += " — diverged at t = " + number(status[i].time) + " s, own y-scale";
    return l;
  }
  // The ranges are shared by the controllers that did not diverge (a diverged loop's values
  // would flatten every other curve); a diverged loop gets its own.
  template <class F>
  Stats shared(F get) const {
    Stats all, ok;
    for (std::size_t i : drawn) {
      all.add(get(runs[i]));
      if (!diverged(i)) ok.add(get(runs[i]));
    }
    return ok.any() ? ok : all;
  }
  // A linear y-range with room above the data for a key inside the panel.
  static Range with_key_room(Stats st) {
    const Range r = plot::padded(st.lo, st.hi);
    return {r.lo, r.hi + 0.25 * (r.hi - r.lo)};
  }
};

// A short y label written horizontally, next to the axis.
std::string short_ylabel(const std::string& text) {
  return "set ylabel " + quoted(text) + " norotate offset 1,0\n";
}

const char* kTimeAxis = "set format x '% h'\nset xlabel 't [s]'\n";
const char* kNoTimeAxis = "set format x ''\nunset xlabel\n";

// Figs 1–2: one panel per state (n ≤ 4; else all states in one) and the control with −d.
void controller_figure(std::ostream& gp, const Figures& f, std::size_t i,
                       const std::vector<Range>& x_ranges, Range u_range) {
  const int n = f.n;
  const bool split = n <= 4;
  Layout lay;
  lay.rows = (split ? n : 1) + 1;
  lay.panel = split ? 150 : 300;
  lay.gap = 18;  // the end tics of neighbouring panels do not touch
  const ControllerSpec& c = f.s.controllers[i];
  const std::string color = plot::color(i);
  std::string sub = plot::scenario_label(f.s);
  if (f.runs[i].estimates) sub += "; dashed: x̂ᵢ (differentiator)";
  if (f.runs[i].xref_col) sub += "; dotted: the reference x_ref";
  gp << "eval terminal(ext, " << lay.width << ", " << lay.height() << ")\n"
     << "set output " << quoted(c.name + ".") << ".ext\nset multiplot\n"
     << plot::titles(f.label(i), sub, lay.height());
  const std::string csv = f.csv(i);
  for (int p = 0; p + 1 < lay.rows; ++p) {
    gp << lay.place(p) << kNoTimeAxis << "unset key\n";
    if (split) {
      gp << plot::range("y", f.diverged(i) ? plot::padded(f.runs[i].x[p].lo, f.runs[i].x[p].hi)
                                           : x_ranges[p])
         << short_ylabel('x' + plot::subscript(p + 1)) << "plot " << csv << " using 1:" << 2 + p
         << " with lines lw 1.5 lc rgb '" << color << "' notitle";
      if (f.runs[i].estimates)
        gp << ", " << csv << " using 1:" << 2 * n + 6 + p
           << " with lines lw 1 dt 2 lc rgb '#444444' notitle";
      if (f.runs[i].xref_col)
        gp << ", " << csv << " using 1:" << f.runs[i].xref_col + p
           << " with lines lw 1.2 dt 3 lc rgb 'black' notitle";
      gp << "\n";
    } else {
      gp << "set autoscale y\n" << short_ylabel("x") << "set key top right horizontal\nplot ";
      for (int j = 0; j < n; ++j)
        gp << (j ? ", " : "") << csv << " using 1:" << 2 + j << " with lines lw 1.2 lc rgb '"
           << plot::color(j) << "' title " << quoted('x' + plot::subscript(j + 1));
      gp << "\n";
    }
    if (p == 0) gp << "unset label\n";
  }
  const Range ur = f.diverged(i) ? Figures::with_key_room(f.runs[i].u_and_minus_d) : u_range;
  gp << lay.place(lay.rows - 1) << kTimeAxis << plot::range("y", ur) << short_ylabel("u")
     << "set key inside top right horizontal samplen 3\n"
     << "plot " << csv << " using 1:" << f.u_col << " with lines lw 1 lc rgb '" << color
     << "' title 'u'" << f.minus_d(i) << "\n"
     << "unset multiplot\n";
}

Layout panel_grid(std::size_t count, int panel) {
  Layout lay;
  lay.cols = count > 6 ? 2 : 1;
  lay.rows = static_cast<int>((count + lay.cols - 1) / lay.cols);
  lay.panel = panel;
  lay.gap = 34;  // room for each panel's title
  lay.top = 104;
  return lay;
}

// Fig 3: one panel per controller (shared y-range), u with −d.
void controls_figure(std::ostream& gp, const Figures& f, Range u_range) {
  const Layout lay = panel_grid(f.drawn.size(), 130);
  gp << "eval terminal(ext, " << lay.width << ", " << lay.height() << ")\n"
     << "set output 'controls.'.ext\nset multiplot\n"
     << plot::titles(f.with_d ? "Control inputs u(t) with −d(t)" : "Plant inputs u(t)",
                     plot::scenario_label(f.s), lay.height())
     << short_ylabel("u") << "set key inside top right horizontal samplen 3\n";
  for (std::size_t k = 0; k < f.drawn.size(); ++k) {
    const std::size_t i = f.drawn[k];
    const Range ur = f.diverged(i) ? Figures::with_key_room(f.runs[i].u_and_minus_d) : u_range;
    gp << lay.place(static_cast<int>(k))
       << (lay.bottom_row(static_cast<int>(k), static_cast<int>(f.drawn.size())) ? kTimeAxis
                                                                                 : kNoTimeAxis)
       << plot::range("y", ur) << "set title " << quoted(f.label(i)) << "\n"
       << "plot " << f.csv(i) << " using 1:" << f.u_col << " with lines lw 1 lc rgb '"
       << plot::color(i) << "' title 'u'" << f.minus_d(i) << "\n";
    if (k == 0) gp << "unset label\n";
  }
  gp << "unset title\nunset multiplot\n";
}

// u + d per controller: the paper reads u ≈ −d after the transient. Its y-range is that of the
// second half (the transient's u is an order of magnitude larger), with ±max|d| for scale.
void identification_figure(std::ostream& gp, const Figures& f) {
  const Stats late = f.shared([](const Run& r) { return r.u_plus_d_late; });
  const double dmax = f.shared([](const Run& r) { return r.d_abs; }).hi;
  Stats st = late;
  if (dmax > 0) st.add(-1.3 * dmax), st.add(1.3 * dmax);
  if (!st.any()) st.add(-1), st.add(1);
  const Range yr = Figures::with_key_room(st);
  const Layout lay = panel_grid(f.drawn.size(), 130);
  const double t_half = 0.5 * f.s.simulation.duration;
  gp << "eval terminal(ext, " << lay.width << ", " << lay.height() << ")\n"
     << "set output 'identification.'.ext\nset multiplot\n"
     << plot::titles("Identification of the matched disturbance: u + d ≈ 0 ⇔ u ≈ −d",
                     plot::scenario_label(f.s) + "; y-range from t ≥ " + number(t_half) + " s",
                     lay.height())
     << "set ylabel 'u + d' rotate by 90 offset 0,0\nset key inside top right horizontal samplen "
        "2\n";
  for (std::size_t k = 0; k < f.drawn.size(); ++k) {
    const std::size_t i = f.drawn[k];
    const std::string c = plot::color(i);
    const std::string light = "#99" + c.substr(1);  // 60 % transparent
    Range r = yr;
    if (f.diverged(i)) {
      Stats own = f.runs[i].u_plus_d_late;
      if (!own.any()) own = f.runs[i].u_and_minus_d;
      r = Figures::with_key_room(own);
    }
    gp << lay.place(static_cast<int>(k))
       << (lay.bottom_row(static_cast<int>(k), static_cast<int>(f.drawn.size())) ? kTimeAxis
                                                                                 : kNoTimeAxis)
       << plot::range("y", r) << "set title " << quoted(f.label(i)) << "\n"
       << "mean_k = 0; mean_c = 0; mean_s = 0\n"
       << "plot " << f.csv(i) << " using 1:(column(" << f.u_col << ") + column(" << f.d_col
       << ")) with lines lw 0.8 lc rgb '" << light << "' title 'u + d', " << f.csv(i)
       << " using (column(1) - mean_w / 2):(mean(column(" << f.u_col << ") + column(" << f.d_col
       << "))) with lines lw 2 lc rgb '" << c << "' title "
       << quoted("mean over " + number(kMeanWindow) + " s");
    if (dmax > 0)
      gp << ", " << dmax << " with lines lw 1 dt 3 lc rgb 'black' title '±max |d|', " << -dmax
         << " with lines lw 1 dt 3 lc rgb 'black' notitle";
    gp << "\n";
    if (k == 0) gp << "unset label\n";
  }
  gp << "unset title\nunset multiplot\n";
}

// |x(t)|, V(t) and Ψ(t) on log scales: hyperexponential decay (the delayed HOSMC) bends down
// ever faster there, exponential decay is a straight line. Zeros (V = 0 at the origin) are skipped.
void convergence_figure(std::ostream& gp, const Figures& f) {
  Stats nx, lv, lp;
  for (std::size_t i : f.drawn) {
    nx.add(f.runs[i].norm);
    lv.add(f.runs[i].V), lp.add(f.runs[i].psi);
  }
  if (!nx.any_positive()) return;
  const bool has_v = lv.any_positive(), has_psi = lp.any_positive();
  Layout lay;
  lay.rows = 1 + has_v + has_psi;
  lay.panel = lay.rows == 1 ? 320 : 210;
  lay.gap = 12;
  lay.top = 70;
  // The key below the panels: two columns if the labels fit (about 6.5 px a character).
  std::size_t longest = 0;
  for (std::size_t i : f.drawn) {
    const std::string l = f.label(i);
    longest = std::max(longest, plot::width(l));
  }
  const int key_cols = longest * 6.5 + 60 < lay.width / 2 - 40 && f.drawn.size() > 1 ? 2 : 1;
  lay.key = 18 * static_cast<int>((f.drawn.size() + key_cols - 1) / key_cols) + 14;
  const double key_y = (lay.key - 2.0) / lay.height();  // the top of the key, below t [s]
  // With a reference the state norm is that of the tracking error, as in the metrics.
  std::string what = f.tracking ? "|e(t)| (tracking error e = x − x_ref)" : "|x(t)|";
  if (has_v) what += has_psi ? ", V(y(t)) and Ψ(t)" : " and V(y(t))";
  gp << "eval terminal(ext, " << lay.width << ", " << lay.height() << ")\n"
     << "set output 'convergence.'.ext\nset multiplot\n"
     << plot::titles("Convergence on log scales: " + what, plot::scenario_label(f.s), lay.height())
     << "set logscale y\n";
  auto norm = [&f](const Run& r) {
    std::string out = "sqrt(";
    for (int j = 0; j < f.n; ++j) {
      std::string e = "column(" + std::to_string(2 + j) + ")";
      if (r.xref_col) e = "(" + e + " - column(" + std::to_string(r.xref_col + j) + "))";
      out += (j ? " + " : "") + e + "**2";
    }
    return out + ")";
  };
  const Range rx = plot::decades(nx.pos, nx.hi);
  gp << lay.place(0) << (lay.rows == 1 ? kTimeAxis : kNoTimeAxis) << plot::range("y", rx)
     << plot::log_tics("y", rx.lo, rx.hi) << short_ylabel(f.tracking ? "|e|" : "|x|")
     << "set key at screen 0.075," << key_y << " left top horizontal maxcols " << key_cols
     << " reverse Left samplen 3\nplot ";
  for (std::size_t k = 0; k < f.drawn.size(); ++k) {
    const std::size_t i = f.drawn[k];
    gp << (k ? ", " : "") << f.csv(i) << " using 1:(pos(" << norm(f.runs[i])
       << ")) with lines lw 1.2 lc rgb '" << plot::color(i) << "' title " << quoted(f.label(i));
  }
  gp << "\nunset label\nunset key\n";
  // V and Ψ of the ILF controllers; kinds without them (NaN columns) are left out.
  auto log_panel = [&](int row, const Stats& all, int col, const char* name,
                       const Stats Run::*member) {
    const Range r = plot::decades(all.pos, all.hi);
    gp << lay.place(row) << (row + 1 == lay.rows ? kTimeAxis : kNoTimeAxis) << plot::range("y", r)
       << plot::log_tics("y", r.lo, r.hi) << short_ylabel(name) << "plot ";
    bool first = true;
    for (std::size_t i : f.drawn)
      if ((f.runs[i].*member).any_positive()) {
        gp << (first ? "" : ", ") << f.csv(i) << " using 1:(pos(column(" << col
           << "))) with lines lw 1.2 lc rgb '" << plot::color(i) << "' notitle";
        first = false;
      }
    gp << "\n";
  };
  int row = 1;
  if (has_v) log_panel(row++, lv, f.v_col, "V(y)", &Run::V);
  if (has_psi) log_panel(row++, lp, f.psi_col, "Ψ", &Run::psi);
  gp << "unset logscale y\nset ytics autofreq\nset mytics default\nunset multiplot\n";
}

// Captures the child's stderr in a pipe: gnuplot's warnings stay off the user's terminal and
// become part of the error if it fails.
std::string run_capturing(const std::string& program, const fs::path& cwd,
                          const std::string& script, int& status) {
  int fds[2];
  if (::pipe(fds) != 0) throw IoError(std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  const std::string dir = cwd.empty() ? std::string(".") : cwd.string();
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  char* argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    throw IoError("cannot run " + program + ": " + std::strerror(rc));
  }
  std::string err;
  char buf[4096];
  for (;;) {
    const ssize_t k = ::read(fds[0], buf, sizeof buf);
    if (k > 0) {
      err.append(buf, static_cast<std::size_t>(k));
      if (err.size() > (1u << 16)) err.erase(0, err.size() - (1u << 15));  // keep the tail
    } else if (k == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw IoError("waiting for gnuplot failed");
  return err;
}

}  // namespace

std::string find_program(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::string dirs = path;
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

void run_gnuplot(const std::filesystem::path& script) {
  const std::string gnuplot = find_program("gnuplot");
  if (gnuplot.empty())
    throw InputError(  // the request (figures) cannot be met here: exit 2, nothing written
        "gnuplot was not found on PATH: install it, or pass --no-figures (or set "
        "[output] figures = false)");
  int wstatus = 0;
  // In the script's folder, as a user would run it: the script's paths are relative.
  std::string err = run_capturing(fs::absolute(gnuplot).string(), script.parent_path(),
                                  script.filename().string(), wstatus);
  if (!WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    std::string msg = "gnuplot failed on " + script.string() + " (exit status " +
                      std::to_string(WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1) + ")";
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    if (!err.empty()) msg += ":\n" + err;
    throw IoError(msg);  // an external program failed (exit 4; the outputs are discarded)
  }
}

void write_figures(const std::filesystem::path& dir, const Scenario& s,
                   const std::vector<RunMetrics>& metrics, const std::vector<LoopStatus>& status) {
  const int n = s.order;
  Figures f{s, {}, status, {}, n, 2 * n + 2, 2 * n + 3, 2 * n + 4, 2 * n + 5};
  f.with_d = s.plant.kind == PlantKind::kChain;
  f.tracking = !s.reference.r.empty();
  const double t_half = 0.5 * s.simulation.duration;
  for (std::size_t i = 0; i < s.controllers.size(); ++i) {
    f.runs.push_back(i < metrics.size() && metrics[i].samples == 0
                         ? Run{}
                         : scan_csv(dir / (s.controllers[i].name + ".csv"), n, t_half, f.with_d));
    if (f.runs.back().rows > 0) f.drawn.push_back(i);
  }
  std::ostringstream gp;
  gp << plot::script_prelude("Figures of Section 6 (dhosmc simulate)")
     << "set datafile separator ','\nset datafile columnheaders\n"
     << "set xrange [0:" << s.simulation.duration << "]\n"
     << "pos(v) = v > 0 ? v : NaN  # log axes: skip zeros (V = 0 at the origin)\n";
  if (!f.drawn.empty()) {
    double dt = s.simulation.step;  // the CSV's sample spacing ([output] every)
    for (std::size_t i : f.drawn)
      if (f.runs[i].dt > 0) dt = f.runs[i].dt;
    const int mean_n = std::max(1, static_cast<int>(std::lround(kMeanWindow / dt)));
    gp << "# Moving mean of the last mean_n values (a ring buffer), for u + d.\n"
       << "mean_w = " << kMeanWindow << "; mean_n = " << mean_n << "\narray mbuf[mean_n]\n"
       << "mean(v) = (mean_k = mean_k % mean_n + 1, mean_s = mean_s + v - (mean_c >= mean_n ? "
          "mbuf[mean_k] : 0), mbuf[mean_k] = v, mean_c = mean_c + 1, mean_c < mean_n ? NaN : "
          "mean_s / mean_n)\n";
    std::vector<Range> x_ranges;
    for (int j = 0; j < n; ++j) {
      const Stats st = f.shared([j](const Run& r) { return r.x[j]; });
      x_ranges.push_back(plot::padded(st.lo, st.hi));
    }
    const Range u_range =
        Figures::with_key_room(f.shared([](const Run& r) { return r.u_and_minus_d; }));
    gp << "do for [ext in formats] {\n";
    for (std::size_t i : f.drawn) controller_figure(gp, f, i, x_ranges, u_range);
    controls_figure(gp, f, u_range);
    if (f.with_d) identification_figure(gp, f);  // u + d ≈ 0: the chain's reading
    convergence_figure(gp, f);
    gp << "}\n";
  }
  gp << "unset output\n";
  const fs::path script = dir / "figures.gp";
  write_file_synced(script, gp.str());
  run_gnuplot(script);
}

}  // namespace dhosmc
