// One interface for every controller: sample y_k at t_k, return u_k. Controllers own their state
// (windows, warm starts) and allocate nothing in step().
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "dhosmc/model/chain.hpp"

namespace dhosmc {

class HomogeneousNorm;
class Simulator;

/// What a controller returns at a sample: the control and, where defined, V_y(y_k) and Ψ(y_t).
struct ControlSample {
  double u = 0.0;
  double V = std::numeric_limits<double>::quiet_NaN();
  double psi = std::numeric_limits<double>::quiet_NaN();
  const StateVector* xhat = nullptr;  ///< the state estimate used, for output feedback
  /// Bits of fixed/kernel.h (DHOSMC_STATUS_*; fixed::StepStatus): 0 for a normal sample. The ILF
  /// laws flag a rejected time or a non-finite y (u held or zero), an early or late sample and
  /// a saturated u.
  unsigned status = 0;
};

/// The norm evaluation a controller's step begins with, V_y(y_k) = norm->evaluate(y_k, guess):
/// a lockstep simulator evaluates those of its loops together (HomogeneousNorm::evaluate_batch).
struct NormRequest {
  const HomogeneousNorm* norm = nullptr;  ///< none: the step is not of this form
  double guess = 0.0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// The control u_k for the measurement y_k (size order()) taken at t_k.
  virtual ControlSample step(double t, const Eigen::Ref<const Vector>& y) = 0;
  /// Back to the state before the first sample.
  virtual void reset() = 0;
  virtual int order() const = 0;
  virtual std::string_view kind() const = 0;

 protected:
  // The simulator's alone: it evaluates the norms of its loops together, then steps with them.
  friend class Simulator;
  /// What step(t, y) would evaluate first (nothing by default).
  virtual NormRequest norm_request() const { return {}; }
  /// step(t, y), bit for bit, given V = norm_request().norm->evaluate(y, guess).
  virtual ControlSample step_with_norm(double t, const Eigen::Ref<const Vector>& y, double V) {
    (void)V;
    return step(t, y);
  }
};

}  // namespace dhosmc
