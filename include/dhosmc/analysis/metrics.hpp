// Metrics of one closed-loop run, accumulated online (memory does not grow with the duration).
#pragma once

#include <cstdint>
#include <limits>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

/// Settings of the metrics that need a scale ([output] settle_radius, hf_cutoff).
struct MetricsOptions {
  double settle_radius = 0.1;  ///< r of the settling time (ball |x| ≤ r, Euclidean norm)
  double hf_cutoff = 10.0;     ///< cutoff f_c [Hz] of the high-frequency share of u
  double step = 0.0;           ///< sampling step h of u (0: the high-frequency share is NaN)
  /// The least time the run must stay in the ball after settle_time for it to count: a run
  /// that only dips into the ball in its last samples has not settled.
  double settle_dwell = 0.0;
  /// Whether saturation_share is computed (the scenario has an actuator limit).
  bool actuator = false;
};

struct RunMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double final_norm = 0;      ///< |x(T)|
  double max_abs_u = 0;       ///< max |u| over the run (= the L∞ norm of u)
  double chattering = 0;      ///< total variation of u over the second half / its time span
  double rms_u_plus_d = 0;    ///< RMS of u + d over the second half (how well u identifies −d)
  Vector ultimate;            ///< max |x_i| per component over the second half
  double ultimate_bound = 0;  ///< max |x| over the second half (the empirical ultimate bound)
  /// First sample time after which |x| ≤ settle_radius for the rest of the run; +∞ if |x(T)| > r
  /// or if the run stays in the ball for less than settle_dwell after it.
  double settle_time = std::numeric_limits<double>::infinity();
  double u_l1 = 0, u_l2 = 0;  ///< ∫|u| dt and (∫u² dt)^½, exact for u held over each sample
  /// Energy of the high-pass filtered u over the energy of u, second half; see MetricsAccumulator.
  double hf_share = kNaN;
  /// Least-squares fit of ln|x| = a − λt over the samples with |x| > r: λ and R² of the fit.
  double exp_rate = kNaN, exp_r2 = kNaN;
  /// Least-squares fit of ln(−ln|x|) = a + βt over the samples with r < |x| < 1: β and R².
  /// Exponential decay gives a concave curve (β → 0, poor R²); hyperexponential decay
  /// |x| = exp(−c e^{βt}) a straight line.
  double hyperexp_rate = kNaN, hyperexp_r2 = kNaN;
  std::int64_t samples = 0;
  /// Share of the samples at which the actuator limited the command (u_max or rate_max); NaN
  /// when the scenario has no actuator limit.
  double saturation_share = kNaN;
};

/// Streaming least-squares line y = a + βt: sums of t − t₀ and y − y₀ about the first point (no
/// division per point; the shift keeps the co-moments free of cancellation for sampled runs).
class LineFit {
 public:
  void add(double t, double y) {
    if (n_++ == 0) t0_ = t, y0_ = y;
    const double dt = t - t0_, dy = y - y0_;
    st_ += dt;
    sy_ += dy;
    stt_ += dt * dt;
    sty_ += dt * dy;
    syy_ += dy * dy;
  }
  std::int64_t count() const { return n_; }
  double slope() const;      ///< NaN with fewer than 3 points or a constant t
  double r_squared() const;  ///< 1 for collinear points; NaN when undefined

 private:
  void moments(double& ctt, double& cty, double& cyy) const;
  std::int64_t n_ = 0;
  double t0_ = 0, y0_ = 0, st_ = 0, sy_ = 0, stt_ = 0, sty_ = 0, syy_ = 0;
};

/// The high-frequency share uses a 2nd-order Butterworth high-pass filter (bilinear transform,
/// cutoff prewarped so that |H(f_c)|² = ½ exactly) run over the whole of u; the share is
/// Σ y_k² / Σ u_k² over the second half (the filter's transient has decayed by then). A sinusoid
/// at f_c gives ½, one a decade below ≈ 10⁻⁴, one a decade above ≈ 1. It is NaN when f_c is not
/// below the Nyquist frequency 1/(2h) or h is unknown, and 0 when u ≡ 0 in the second half.
class MetricsAccumulator {
 public:
  /// Samples with t ≥ t_half belong to the "second half".
  MetricsAccumulator(int n, double t_half, const MetricsOptions& options = {});
  void add(double t, const StateVector& x, double u, double d);
  /// add() for a sample whose actuator did or did not limit the command.
  void add(double t, const StateVector& x, double u, double d, bool limited) {
    limited_ += limited ? 1 : 0;
    add(t, x, u, d);
  }
  RunMetrics result() const;

 private:
  int n_;
  double t_half_;
  MetricsOptions opt_;
  RunMetrics m_;
  StateVector ultimate_;
  double last_u_ = 0, last_t_ = 0, first_t2_ = 0, last_t2_ = 0, tv_ = 0, sum_sq_ = 0;
  double l1_ = 0, l2sq_ = 0;
  bool hp_ok_ = false;
  double b0_ = 0, a1_ = 0, a2_ = 0;           // high-pass coefficients (b1 = −2 b0, b2 = b0)
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;  // filter memory
  double hf_num_ = 0, hf_den_ = 0;
  LineFit exp_fit_, hyper_fit_;
  std::int64_t n2_ = 0;
  double last_r_ = 0;  // |x| of the last sample
  std::int64_t limited_ = 0;
};

}  // namespace dhosmc
