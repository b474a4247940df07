#include "dhosmc/control/baselines.hpp"

#include <cmath>
#include <limits>
#include "dhosmc/error.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dhosmc {

LinearFeedback::LinearFeedback(const Eigen::Ref<const Vector>& K) : K_(K) {
  check_order(static_cast<int>(K.size()));
  if (!K.allFinite()) raise_error(InputError("K has a non-finite entry"));
}

ControlSample LinearFeedback::step(double, const Eigen::Ref<const Vector>& y) {
  return ControlSample{K_.dot(y)};
}

FirstOrderSmc::FirstOrderSmc(double k, const Eigen::Ref<const Vector>& c) : k_(k), c_(c) {
  check_order(static_cast<int>(c.size()));
  if (!(k > 0.0) || !std::isfinite(k)) raise_error(InputError("k must be a finite number > 0"));
  if (!c.allFinite()) raise_error(InputError("c has a non-finite entry"));
}

ControlSample FirstOrderSmc::step(double, const Eigen::Ref<const Vector>& y) {
  const double sigma = c_.dot(y);
  if (!std::isfinite(sigma)) return ControlSample{std::numeric_limits<double>::quiet_NaN()};
  return ControlSample{sigma > 0.0 ? -k_ : (sigma < 0.0 ? k_ : 0.0)};
}

}  // namespace dhosmc
