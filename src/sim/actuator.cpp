#include "dhosmc/sim/actuator.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"

#include <cmath>
#include <string>

namespace dhosmc {

bool ActuatorSpec::identity() const {
  return std::isinf(u_max) && u_max > 0 && std::isinf(rate_max) && rate_max > 0 &&
         delay_samples == 0;
}

void validate(const ActuatorSpec& spec) {
  NumberRange positive_or_inf = NumberRange::positive();
  positive_or_inf.allow_inf = true;
  checked_number(spec.u_max, "actuator.u_max", positive_or_inf);
  checked_number(spec.rate_max, "actuator.rate_max", positive_or_inf);
  checked_integer(spec.delay_samples, "actuator.delay_samples", 0, kMaxDelaySamples);
}

Actuator::Actuator(const ActuatorSpec& spec, double step) : spec_(spec) {
  validate(spec);
  checked_number(step, "simulation.step", NumberRange::positive());
  max_change_ = spec.rate_max * step;  // inf stays inf; a finite product > 0 (both ≤ 1e150)
  line_.assign(static_cast<std::size_t>(spec.delay_samples), 0.0);
}

void Actuator::reset() {
  std::fill(line_.begin(), line_.end(), 0.0);
  head_ = 0;
  previous_ = 0.0;
  limited_ = false;
}

double Actuator::apply(double u_command) {
  double u = u_command;
  if (!line_.empty()) {  // the command of D samples ago leaves the line, this one enters it
    u = line_[head_];
    line_[head_] = u_command;
    head_ = head_ + 1 == line_.size() ? 0 : head_ + 1;
  }
  limited_ = false;
  if (!std::isfinite(u)) return u;
  const double delayed = u;
  if (u > previous_ + max_change_) u = previous_ + max_change_;
  if (u < previous_ - max_change_) u = previous_ - max_change_;
  // Clipping moves u towards [−u_max, u_max], which holds previous_: the rate bound still holds.
  if (u > spec_.u_max) u = spec_.u_max;
  if (u < -spec_.u_max) u = -spec_.u_max;
  limited_ = u != delayed;
  previous_ = u;
  return u;
}

}  // namespace dhosmc
