// Output feedback (Section 5, end): only y_1 = x_1 + w_1 is measured; Levant's differentiator in
// observer form (the known control enters at y_1^{(n)} = u + d) estimates x̂ = (z_0, …, z_{n−1})
// and any state-feedback controller is applied to x̂. The estimation error acts as the noise w of
// Theorem 3.
#pragma once

#include <memory>

#include "dhosmc/control/controller.hpp"
#include "dhosmc/control/differentiator.hpp"

namespace dhosmc {

class OutputFeedback final : public Controller {
 public:
  /// The differentiator's order must be ≥ n − 1 (n = inner->order() ≥ 2); its input_order is set
  /// to n. Throws InputError naming the parameter (order, L, …).
  OutputFeedback(std::unique_ptr<Controller> inner, LevantParams observer, double step);
  /// u_k = inner(x̂(t_k)), then the differentiator advances with y_1(t_k) and u_k.
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override;
  int order() const override { return inner_->order(); }
  std::string_view kind() const override { return inner_->kind(); }
  const LevantDifferentiator& differentiator() const { return diff_; }
  const Controller& inner() const { return *inner_; }

 private:
  static LevantParams with_input(LevantParams p, int n);
  std::unique_ptr<Controller> inner_;
  LevantDifferentiator diff_;
  StateVector xhat_;
};

}  // namespace dhosmc
