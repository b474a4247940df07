// The actuator between a controller and the plant ([actuator], issue 17): a computation delay of
// D samples, a rate limit and a saturation, applied identically to every loop. The applied input
// is piecewise constant over a sample like the controller's u (zero-order hold).
#pragma once

#include <limits>
#include <vector>

namespace dhosmc {

/// Largest actuator.delay_samples.
inline constexpr int kMaxDelaySamples = 10000;

struct ActuatorSpec {
  double u_max = std::numeric_limits<double>::infinity();     ///< |u| ≤ u_max (> 0; inf: none)
  double rate_max = std::numeric_limits<double>::infinity();  ///< |u_k − u_{k−1}| ≤ rate_max·h
  int delay_samples = 0;  ///< u computed at t_k is applied from t_{k+D}; before that, 0
  /// No limits and no delay: apply() returns its argument unchanged.
  bool identity() const;
};

/// InputError naming actuator.u_max, actuator.rate_max or actuator.delay_samples: u_max and
/// rate_max must be > 0 (+inf: no limit), 0 ≤ delay_samples ≤ kMaxDelaySamples.
void validate(const ActuatorSpec& spec);

/// One loop's actuator. The order is the physical one: the command leaves the delay line, then
/// the rate limit moves the applied u towards it by at most rate_max·h per sample, then it is
/// clipped to ±u_max. The actuator starts at rest (u_{−1} = 0), so the first applied u is within
/// ±rate_max·h. A non-finite command passes through unchanged (the simulator reports it) and
/// leaves the actuator's state as it was. Allocates only in the constructor.
class Actuator {
 public:
  /// Throws InputError (validate(spec); simulation.step must be a finite number > 0).
  Actuator(const ActuatorSpec& spec, double step);
  /// Back to rest: empty delay line (zeros), u_{−1} = 0.
  void reset();
  /// The applied u for the command computed now (delay, then rate limit, then saturation).
  double apply(double u_command);
  /// Whether the last apply() changed the (delayed) command: clipped by u_max or rate_max.
  bool limited() const { return limited_; }
  const ActuatorSpec& spec() const { return spec_; }

 private:
  ActuatorSpec spec_;
  double max_change_;         // rate_max·h (inf: no rate limit)
  std::vector<double> line_;  // delay line, D entries (ring buffer)
  std::size_t head_ = 0;      // oldest entry of line_
  double previous_ = 0.0;     // u applied at the previous sample
  bool limited_ = false;
};

}  // namespace dhosmc
