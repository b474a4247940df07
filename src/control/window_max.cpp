#include "dhosmc/control/window_max.hpp"
#include "dhosmc/error.hpp"

#include <limits>
#include <stdexcept>

namespace dhosmc {

SlidingWindowMax::SlidingWindowMax(std::size_t length) : length_(length), ring_(length) {
  if (length == 0) raise_error(InputError("window length must be at least 1"));
}

double SlidingWindowMax::push(double v) {
  const std::int64_t k = next_++;
  // Drop the candidate that left the window [k − L + 1, k], then those dominated by v.
  if (size_ > 0 && ring_[head_].index <= k - static_cast<std::int64_t>(length_)) {
    head_ = head_ + 1 == length_ ? 0 : head_ + 1;
    --size_;
  }
  while (size_ > 0) {
    std::size_t tail = head_ + size_ - 1;
    if (tail >= length_) tail -= length_;
    if (ring_[tail].value > v) break;
    --size_;
  }
  std::size_t slot = head_ + size_;
  if (slot >= length_) slot -= length_;
  ring_[slot] = Entry{k, v};
  ++size_;
  return ring_[head_].value;
}

double SlidingWindowMax::max() const {
  return size_ > 0 ? ring_[head_].value : -std::numeric_limits<double>::infinity();
}

void SlidingWindowMax::reset() {
  head_ = size_ = 0;
  next_ = 0;
}

}  // namespace dhosmc
