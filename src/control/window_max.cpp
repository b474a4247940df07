#include "dhosmc/control/window_max.hpp"

#include <limits>

#include "dhosmc/error.hpp"

namespace dhosmc {

SlidingWindowMax::SlidingWindowMax(std::size_t length) : ring_(length) {
  if (length == 0) raise_error(InputError("window length must be at least 1"));
  if (length > 100000001) raise_error(InputError("window length exceeds 1e8 + 1 samples"));
  w_.ring = ring_.data();
  w_.length = static_cast<int>(length);
  reset();
}

SlidingWindowMax::SlidingWindowMax(const SlidingWindowMax& other)
    : ring_(other.ring_), w_(other.w_) {
  w_.ring = ring_.data();
}

SlidingWindowMax& SlidingWindowMax::operator=(const SlidingWindowMax& other) {
  ring_ = other.ring_;
  w_ = other.w_;
  w_.ring = ring_.data();
  return *this;
}

double SlidingWindowMax::max() const {
  return w_.filled > 0 ? w_.max : -std::numeric_limits<double>::infinity();
}

}  // namespace dhosmc
