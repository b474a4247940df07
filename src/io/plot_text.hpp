// Helpers shared by the gnuplot scripts of `simulate` and `sweep` (internal to src/io). Every
// label is UTF-8 on a noenhanced terminal: controller names and keys may hold '_' or '^', which
// enhanced text would turn into sub- and superscripts, so x₁, 10⁻³ and χ are Unicode characters
// of a font that has them (FreeSans, from fonts-freefont-otf).
#pragma once

#include <string>
#include <vector>

#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc::plot {

/// Okabe–Ito colours (distinguishable with colour-blindness), then two greys/browns.
extern const char* const kPalette[8];
inline const char* color(std::size_t i) {
  return kPalette[i % 8];
}

/// A gnuplot single-quoted string: no escapes, '' stands for '.
std::string quoted(const std::string& s);
/// Unicode sub-/superscript digits of i: subscript(12) = "₁₂", superscript(-3) = "⁻³".
std::string subscript(int i);
std::string superscript(int i);
/// Short text of a number for labels: 0.1, 12, 5·10⁻³, 2.5·10⁶.
std::string number(double v);

/// [lo, hi] widened by `frac` of its width (a constant gets ±max(|v|·frac, 1e-12)).
struct Range {
  double lo, hi;
};
Range padded(double lo, double hi, double frac = 0.05);
/// [10^floor(log10 lo), 10^ceil(log10 hi)] for 0 < lo ≤ hi (lo floored at 1e-300).
Range decades(double lo, double hi);
/// "set <axis>tics (...)" with labels 10ⁿ at every k-th decade of [lo, hi] (at most ~8 labels),
/// so that log axes need no enhanced text.
std::string log_tics(const std::string& axis, double lo, double hi);
/// "set <axis>range [lo:hi]" with %.17g bounds.
std::string range(const std::string& axis, Range r);

/// Script header: UTF-8, the relocation (cd to the script's folder from ARG0, so that the
/// relative data paths work whatever the working directory), `formats` (default 'png svg pdf';
/// gnuplot -e "formats='png'" draws one) and terminal(ext, w, h), a "set terminal" command for
/// `eval`. `w`, `h` are PNG pixels; the PDF is w/144 × h/144 inches (the same look:
/// text 11 pt, lines 0.6 of cairo's default width).
std::string script_prelude(const std::string& what);

/// The controller as the paper names it, with the parameters that matter:
/// "delayed HOSMC (χ = 1.1, η = 0.1 s)", "ILF HOSMC (V_min = 0.1)", "super-twisting (L = 12)".
/// The file name is prefixed ("delayed-output: …") unless the description starts with it.
/// Without `parameters` only the law: "delayed HOSMC" (for a sweep that changes them).
std::string controller_label(const ControllerSpec& c, bool parameters = true);
/// Labels of a figure: its title (14 pt), a subtitle and an optional third line (10 pt) at the
/// top centre of a canvas `height` pixels high; "unset label" after the first plot of a multiplot.
std::string titles(const std::string& title, const std::string& subtitle, int height,
                   const std::string& third = "");
/// Number of characters (UTF-8 code points) of s, for layouts.
std::size_t width(const std::string& s);
/// "n = 3, x₀ = (0.1, 1, 3), d = sin(10*t), …, h = 5·10⁻³ s (explicit Euler), T = 10 s, seed 1".
/// The quantities of the `swept` keys (a sweep's grid) read "h swept" etc., and swept scales are
/// left out: the scenario shown is the sweep's, not its first point.
std::string scenario_label(const Scenario& s, const std::vector<std::string>& swept = {});

}  // namespace dhosmc::plot
