// Metrics of one closed-loop run, accumulated online (memory does not grow with the duration).
#pragma once

#include <cstdint>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct RunMetrics {
  double final_norm = 0;    ///< |x(T)|
  double max_abs_u = 0;     ///< max |u| over the run
  double chattering = 0;    ///< total variation of u over the second half / its time span
  double rms_u_plus_d = 0;  ///< RMS of u + d over the second half (how well u identifies −d)
  Vector ultimate;          ///< max |x_i| per component over the second half
  std::int64_t samples = 0;
};

class MetricsAccumulator {
 public:
  /// Samples with t ≥ t_half belong to the "second half".
  MetricsAccumulator(int n, double t_half);
  void add(double t, const StateVector& x, double u, double d);
  RunMetrics result() const;

 private:
  int n_;
  double t_half_;
  RunMetrics m_;
  StateVector ultimate_;
  double last_u_ = 0, first_t2_ = 0, last_t2_ = 0, tv_ = 0, sum_sq_ = 0;
  std::int64_t n2_ = 0;
  StateVector last_x_;
};

}  // namespace dhosmc
