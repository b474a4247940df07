// Sliding maximum over the last L samples, M(t) = max_{θ∈[−η,0]} V_y(y(t+θ)) on a grid, eq. (Psi):
// the delay window of the fixed-size core (fixed/kernel.h), on heap storage sized at construction.
#pragma once

#include <cstddef>
#include <vector>

#include "dhosmc/fixed/kernels.hpp"

namespace dhosmc {

class SlidingWindowMax {
 public:
  /// Window of `length` ≥ 1 samples: the current one and the length − 1 before it.
  explicit SlidingWindowMax(std::size_t length);
  SlidingWindowMax(const SlidingWindowMax& other);
  SlidingWindowMax& operator=(const SlidingWindowMax& other);

  /// Appends v and returns the maximum of the window ending at v.
  double push(double v) { return fixed::kernel::window_add(&w_, 1, v); }
  /// Adds the sample v taken `bins` sample periods after the last one (kernel.h's rules: 0 joins
  /// the last bin, keeping the larger value; g ≥ 2 holds the last value over the g − 1 missed
  /// bins) and returns the maximum.
  double add(int bins, double v) { return fixed::kernel::window_add(&w_, bins, v); }
  /// Maximum of the current window (−inf when empty).
  double max() const;
  std::size_t length() const { return ring_.size(); }
  void reset() { fixed::kernel::window_reset(&w_); }

 private:
  std::vector<double> ring_;
  fixed::kernel_double::window w_{};
};

}  // namespace dhosmc
