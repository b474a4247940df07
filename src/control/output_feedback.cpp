#include "dhosmc/control/output_feedback.hpp"

#include <cmath>
#include <limits>
#include "dhosmc/error.hpp"

#include <stdexcept>
#include <string>

namespace dhosmc {

LevantParams OutputFeedback::with_input(LevantParams p, int n) {
  if (n < 2)
    raise_error(InputError("observer needs plant.order ≥ 2: with n = 1, y_1 is the whole state"));
  if (p.order < n - 1)
    raise_error(InputError("order must be ≥ plant.order − 1 = " + std::to_string(n - 1) +
                           " to estimate x_1 … x_n, got " + std::to_string(p.order)));
  p.input_order = n;  // y_1^{(n)} = u + d (+ derivatives of δ): L bounds the unknown part
  return p;
}

OutputFeedback::OutputFeedback(std::unique_ptr<Controller> inner, LevantParams observer,
                               double step)
    : inner_(std::move(inner)), diff_(with_input(observer, inner_->order()), step) {
  xhat_.setZero(inner_->order());
}

void OutputFeedback::reset() {
  inner_->reset();
  diff_.reset();
  xhat_.setZero();
}

ControlSample OutputFeedback::step(double t, const Eigen::Ref<const Vector>& y) {
  // A lost y_1 is reported as u = NaN; the differentiator keeps its state (not poisoned by it).
  if (!std::isfinite(y[0])) {
    ControlSample c{std::numeric_limits<double>::quiet_NaN()};
    c.xhat = &xhat_;
    return c;
  }
  if (!diff_.initialized()) diff_.initialize(y[0]);
  xhat_ = diff_.estimate().head(xhat_.size());
  ControlSample c = inner_->step(t, xhat_);
  diff_.update(y[0], c.u);
  c.xhat = &xhat_;
  return c;
}

}  // namespace dhosmc
