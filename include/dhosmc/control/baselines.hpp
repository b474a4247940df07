// Classic baselines: linear state feedback u = K y and first-order SMC u = −k sign(cᵀy).
#pragma once

#include "dhosmc/control/controller.hpp"

namespace dhosmc {

class LinearFeedback final : public Controller {
 public:
  explicit LinearFeedback(const Eigen::Ref<const Vector>& K);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override {}
  int order() const override { return static_cast<int>(K_.size()); }
  std::string_view kind() const override { return "linear"; }

 private:
  StateVector K_;
};

class FirstOrderSmc final : public Controller {
 public:
  /// Sliding variable σ = cᵀy; k > 0.
  FirstOrderSmc(double k, const Eigen::Ref<const Vector>& c);
  ControlSample step(double t, const Eigen::Ref<const Vector>& y) override;
  void reset() override {}
  int order() const override { return static_cast<int>(c_.size()); }
  std::string_view kind() const override { return "smc"; }

 private:
  double k_;
  StateVector c_;
};

}  // namespace dhosmc
