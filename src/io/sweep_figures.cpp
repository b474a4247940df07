#include "dhosmc/io/sweep_figures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "csv.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/sweep_table.hpp"
#include "plot_text.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;

// A swept key as part of a file name: letters, digits, '.', '_' and '-' only.
std::string file_name_part(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return out;
}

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
      {"output.every", "every k-th sample"},
      {"design.rho", "ρ of the design (dV/dt = −ρ)"},
      {"design.rho1", "ϱ₁ of the LMI design"},
      {"design.rho2", "ϱ₂ of the LMI design"},
      {"design.delta", "Δ of the LMI design (|d| ≤ Δ)"},
      {"design.method", "design method"},
      {"design.objective", "LMI objective"}};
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

// Which controllers a controller.<index|name>.* key changes (their legend drops the parameters;
// a design.* key leaves χ, η, … as they are, so they stay in the legend).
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
  if (csv::read_number(t, x)) return plot::number(x);
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front())
    return t.substr(1, t.size() - 2);
  return t;
}

std::string nan_text(double y) {
  return std::isfinite(y) ? csv::number_text(y) : std::string("nan");
}

// Viridis (perceptually uniform, readable in grey), for the heat maps.
const char* kViridis =
    "set palette defined (0 '#440154', 1 '#482878', 2 '#3e4989', 3 '#31688e', 4 '#26828e', "
    "5 '#1f9e89', 6 '#35b779', 7 '#6ece58', 8 '#b5de2b', 9 '#fde725')\n";

}  // namespace

void write_sweep_figures(const fs::path& dir, const SweepSpec& spec, const Scenario& s,
                         const std::vector<ReferenceCurve>& references) {
  if (spec.axes.empty()) return;
  const auto rows = read_sweep_rows(dir, spec, s);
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
      numeric[a] = numeric[a] && csv::read_number(trim(axis.values[v]), xs[a][v]);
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
      for (const SweepRow& r : rows) {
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
          dat << csv::number_text(x[v]);
          for (std::size_t m = 0; m < nm; ++m) {
            const Spread q = spread(pooled[c][v][m]);
            sp[c * nv + v].push_back(q);
            for (double y : {q.min, q.median, q.max}) dat << ' ' << nan_text(y);
          }
          dat << '\n';
        }
        write_sweep_file(fig / (key + "__" + s.controllers[c].name + ".dat"), dat.str());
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
                   csv::number_text(x[order[k]]);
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
                data += csv::number_text(ref.x[i]) + ' ' + csv::number_text(ref.y[i]) + '\n';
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
    for (const SweepRow& r : rows) {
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
          dat << i << ' ' << j << ' ' << csv::number_text(xs[0][ox[i]]) << ' '
              << csv::number_text(xs[1][oy[j]]);
          for (std::size_t m = 0; m < nm; ++m) {
            const Spread q = spread(at[c][p][m]);
            sp[c * nx * ny + p].push_back(q);
            for (double y : {q.min, q.median, q.max}) dat << ' ' << nan_text(y);
          }
          dat << '\n';
        }
        dat << '\n';
      }
      write_sweep_file(fig / (base + "__" + s.controllers[c].name + ".dat"), dat.str());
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
    // A controller no axis touches runs once per seed (shared_controllers): its map would be one
    // colour. It gets none; its median is quoted under the others' titles, the baseline they beat
    // or not.
    std::vector<char> fixed = shared_controllers(spec, s);
    if (std::all_of(fixed.begin(), fixed.end(), [](char f) { return f != 0; })) fixed.clear();
    fixed.resize(nc, 0);
    // Small grids: each cell also shows the min–max over the seeds under its median.
    const bool ranges = nx <= 8 && ny <= 10 && spec.seeds > 1;
    const std::string sub =
        ranges ? "cell: median and [min, max] over " + seeds + " (n/a: undefined)"
               : "median over " + seeds + " (n/a: undefined; min and max: summary.json)";
    for (std::size_t m = 0; m < nm; ++m) {
      std::string baseline;  // the fixed controllers' medians
      for (std::size_t c = 0; c < nc; ++c)
        if (fixed[c]) {
          const double y = sp[c * nx * ny][m].median;
          baseline += (baseline.empty() ? "" : "; ") + who[c] + " (not on the grid): " +
                      (std::isfinite(y) ? plot::number(y) : std::string("n/a"));
        }
      double lo = INFINITY, hi = -INFINITY, pos = INFINITY;
      for (std::size_t c = 0; c < nc; ++c)
        for (std::size_t p = 0; p < nx * ny && !fixed[c]; ++p) {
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
        for (std::size_t p = 0; p < nx * ny && !fixed[c]; ++p)
          any = any || std::isfinite(sp[c * nx * ny + p][m].median);
        if (!any) continue;
        const std::string out = names[m] + "_vs_" + base + "__" + s.controllers[c].name;
        const std::string dat = plot::quoted(base + "__" + s.controllers[c].name + ".dat");
        const std::string col = "column(" + std::to_string(6 + 3 * m) + ")";
        const std::string lo_col = "column(" + std::to_string(5 + 3 * m) + ")";
        const std::string hi_col = "column(" + std::to_string(7 + 3 * m) + ")";
        body << "eval terminal(ext, 860, 660)\nset output " << plot::quoted(out + ".") << ".ext\n"
             << plot::titles(metric_label(names[m]) + " — " + who[c],
                             baseline.empty() ? sub : sub + "; " + baseline, 660, scenario)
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
             << " > " << csv::number_text(mid)
             << " ? 0 : 0xffffff) with labels tc rgb variable font ',10'"
             << (ranges ? " offset 0,0.6" : "");
        if (ranges)
          body << ", " << dat << " using 1:2:(" << col << " == " << col << " ? '[' . cell("
               << lo_col << ") . ', ' . cell(" << hi_col << ") . ']' : ''):(" << col
               << " == " << col << " && " << col << " > " << csv::number_text(mid)
               << " ? 0 : 0xffffff) with labels tc rgb variable font ',8' offset 0,-0.6";
        body << "\nunset object 1\nunset label\nset grid\n";
      }
      // Theorem 3 beside the measurement: where a reference curve exists for one of the two keys
      // (a noise scale), the metric against that key, one median line per value of the other
      // key and controller, the min–max band over all of them, and the certificate (the largest
      // bound over the other key's values, as certificate_curves gives it).
      for (std::size_t a = 0; a < 2; ++a) {
        const GridAxis& axis = spec.axes[a];
        const std::size_t b = 1 - a, nv = axis.values.size(), nu = spec.axes[b].values.size();
        std::vector<const ReferenceCurve*> refs;
        for (const auto& ref : references)
          if (ref.key == axis.key && ref.metric == names[m] && !ref.x.empty()) refs.push_back(&ref);
        if (refs.empty() || !numeric[a]) continue;
        const auto& o = a == 0 ? ox : oy;
        const auto& ou = a == 0 ? oy : ox;
        auto point = [&](std::size_t v, std::size_t u) { return a == 0 ? v * ny + u : u * ny + v; };
        double ylo = INFINITY, yhi = -INFINITY;
        auto extend = [&](double y) {
          if (std::isfinite(y)) ylo = std::min(ylo, y), yhi = std::max(yhi, y);
        };
        for (std::size_t c = 0; c < nc; ++c)
          for (std::size_t p = 0; p < nx * ny; ++p)
            extend(sp[c * nx * ny + p][m].min), extend(sp[c * nx * ny + p][m].max);
        for (const auto* ref : refs)
          for (double y : ref->y)
            if (y > 0 || ylo <= 0) extend(y);
        if (!(ylo <= yhi)) continue;
        const bool logy = ylo > 0 && yhi >= 10 * ylo;
        const double x0 = xs[a][o.front()], x1 = xs[a][o.back()];
        const bool logx = x0 > 0 && x1 >= 10 * x0;
        std::vector<std::string> plots;
        const bool lines = nu <= 6;  // else the band and the pooled median only
        for (std::size_t c = 0; c < nc; ++c) {
          const std::string color = std::string("rgb '") + plot::color(c) + "'";
          std::string band, pooled;
          for (std::size_t v : o) {
            std::vector<double> all;
            double lo = INFINITY, hi = -INFINITY;
            for (std::size_t u = 0; u < nu; ++u) {
              const Spread& q = sp[c * nx * ny + point(v, u)][m];
              if (std::isfinite(q.min)) lo = std::min(lo, q.min);
              if (std::isfinite(q.max)) hi = std::max(hi, q.max);
              all.push_back(q.median);
            }
            if (lo <= hi)
              band += csv::number_text(xs[a][v]) + ' ' + csv::number_text(lo) + ' ' +
                      csv::number_text(hi) + '\n';
            pooled += csv::number_text(xs[a][v]) + ' ' + nan_text(spread(all).median) + '\n';
          }
          if (band.empty()) continue;
          const std::string bb = "$band" + std::to_string(blocks++);
          head << bb << " << EOD\n" << band << "EOD\n";
          plots.push_back(bb + " using 1:2:3 with filledcurves fc " + color +
                          " fs transparent solid 0.15 noborder notitle");
          if (fixed[c] || !lines) {
            const std::string pb = "$median" + std::to_string(blocks++);
            head << pb << " << EOD\n" << pooled << "EOD\n";
            plots.push_back(pb + " using 1:2 with linespoints lw 2 pt 7 ps 0.7 lc " + color +
                            " title " +
                            plot::quoted(who[c] + (fixed[c] ? " (not on the grid)"
                                                            : ", median of the medians")));
            continue;
          }
          for (std::size_t k = 0; k < nu; ++k) {
            std::string data;
            for (std::size_t v : o)
              data += csv::number_text(xs[a][v]) + ' ' +
                      nan_text(sp[c * nx * ny + point(v, ou[k])][m].median) + '\n';
            const std::string mb = "$median" + std::to_string(blocks++);
            head << mb << " << EOD\n" << data << "EOD\n";
            plots.push_back(mb + " using 1:2 with linespoints lw 1.5 dt " + std::to_string(1 + k) +
                            " pt " + std::to_string(5 + 2 * static_cast<int>(k % 4)) +
                            " ps 0.7 lc " + color + " title " +
                            plot::quoted(who[c] + ", " + key_label(spec.axes[b].key, s) + " = " +
                                         value_label(spec.axes[b].values[ou[k]])));
          }
        }
        int nref = 0;
        for (const auto* ref : refs) {
          std::string data;
          for (std::size_t i = 0; i < ref->x.size() && i < ref->y.size(); ++i)
            if (std::isfinite(ref->x[i]) && std::isfinite(ref->y[i]) && (!logy || ref->y[i] > 0) &&
                (!logx || ref->x[i] > 0))
              data += csv::number_text(ref->x[i]) + ' ' + csv::number_text(ref->y[i]) + '\n';
          if (data.empty()) continue;
          const std::string block = "$reference" + std::to_string(blocks++);
          head << block << " << EOD\n" << data << "EOD\n";
          plots.push_back(block + " using 1:2 with linespoints dt " +
                          std::to_string(2 + nref++ % 4) + " lw 2.5 pt 6 lc rgb 'black' title " +
                          plot::quoted(ref->title));
        }
        if (plots.empty()) continue;
        const std::string out = names[m] + "_vs_" + file_name_part(axis.key) + "__certified";
        const auto titled = static_cast<std::size_t>(
            std::count_if(plots.begin(), plots.end(),
                          [](const std::string& p) { return p.find("notitle") == p.npos; }));
        std::string xtics;
        if (nv <= 12) {  // the grid values as tics
          xtics = "set xtics (";
          for (std::size_t k = 0; k < nv; ++k)
            xtics += (k ? ", " : "") + plot::quoted(value_label(axis.values[o[k]])) + " " +
                     csv::number_text(xs[a][o[k]]);
          xtics += ")\nset mxtics 1\n";
        } else {
          xtics = logx ? plot::log_tics("x", x0, x1) : "set xtics autofreq\nset mxtics default\n";
        }
        body << "eval terminal(ext, 900, 700)\nset output " << plot::quoted(out + ".") << ".ext\n"
             << plot::titles(metric_label(names[m]) + " against " + key_label(axis.key, s) +
                                 ": measured and certified",
                             "median per " + key_label(spec.axes[b].key, s) +
                                 " (lines), min–max over " + seeds + " and all " +
                                 key_label(spec.axes[b].key, s) + " (band)",
                             700, scenario)
             << "set xlabel " << plot::quoted(key_label(axis.key, s)) << "\nset ylabel "
             << plot::quoted(metric_label(names[m])) << "\n"
             << (logx ? "set logscale x\n" : "unset logscale x\n") << xtics
             << plot::range("x",
                            logx ? plot::Range{x0 / 1.2, x1 * 1.2} : plot::padded(x0, x1, 0.04));
        if (logy) {
          const plot::Range yr = plot::decades(ylo, yhi);
          body << "set logscale y\n" << plot::range("y", yr) << plot::log_tics("y", yr.lo, yr.hi);
        } else {
          body << "unset logscale y\nset yrange [*:*]\nset ytics autofreq\nset mytics default\n";
        }
        std::size_t longest_title = 0;  // two legend columns when the titles fit (6.5 px each)
        for (const auto& p : plots)
          if (const auto t = p.find(" title "); t != p.npos)
            longest_title = std::max(longest_title, plot::width(p.substr(t + 7)));
        const std::size_t cols = longest_title * 6.5 + 60 < 440 ? 2 : 1;
        body << "set key below horizontal maxcols " << cols
             << " reverse Left samplen 3\nset bmargin " << 4 + 1.2 * ((titled + cols - 1) / cols)
             << "\nplot ";
        for (std::size_t i = 0; i < plots.size(); ++i) body << (i ? ", " : "") << plots[i];
        body << "\nunset label\nunset key\nunset logscale x\nunset logscale y\n";
      }
    }
  }
  std::string script = head.str();
  script += "do for [ext in formats] {\n" + body.str() + "}\nunset output\n";
  const fs::path path = fig / "sweep.gp";
  write_sweep_file(path, script);
  run_gnuplot(path);
}

}  // namespace dhosmc
