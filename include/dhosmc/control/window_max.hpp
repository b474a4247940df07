// Sliding maximum over the last L samples in O(1) amortized time (monotone queue on a ring
// buffer sized at construction): M(t) = max_{θ∈[−η,0]} V_y(y(t+θ)) on a grid, eq. (Psi).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dhosmc {

class SlidingWindowMax {
 public:
  /// Window of `length` ≥ 1 samples: the current one and the length − 1 before it.
  explicit SlidingWindowMax(std::size_t length);

  /// Appends v and returns the maximum of the window ending at v.
  double push(double v);
  /// Maximum of the current window (−inf when empty).
  double max() const;
  std::size_t length() const { return length_; }
  void reset();

 private:
  struct Entry {
    std::int64_t index;
    double value;
  };
  std::size_t length_;
  std::vector<Entry> ring_;  // candidates, values strictly decreasing from head to tail
  std::size_t head_ = 0, size_ = 0;
  std::int64_t next_ = 0;
};

}  // namespace dhosmc
