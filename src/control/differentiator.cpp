#include "dhosmc/control/differentiator.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/fixed/kernels.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dhosmc {

Vector standard_lambdas(int order) {
  if (order < 1 || order > kMaxStandardDifferentiatorOrder)
    raise_error(InputError("order must be in 1.." +
                           std::to_string(kMaxStandardDifferentiatorOrder) +
                           " for the standard coefficients (give lambda for higher orders), got " +
                           std::to_string(order)));
  static const double kLambda[] = {1.1, 1.5, 2.0, 3.0, 5.0, 8.0};  // Levant (2003)
  Vector l(order + 1);
  for (int j = 0; j <= order; ++j) l[j] = kLambda[j];
  return l;
}

Vector nonrecursive_lambdas(const Eigen::Ref<const Vector>& lambda) {
  const int k = static_cast<int>(lambda.size()) - 1;
  Vector t(k + 1);
  t[k] = lambda[k];
  for (int j = k - 1; j >= 0; --j)
    t[j] = lambda[j] * std::pow(t[j + 1], static_cast<double>(j) / (j + 1));
  return t;
}

std::string_view to_string(DifferentiatorDiscretization d) {
  return d == DifferentiatorDiscretization::kExplicit ? "explicit" : "taylor";
}

LevantDifferentiator::LevantDifferentiator(const LevantParams& p, double step)
    : k_(p.order), L_(p.L), tau_(step), disc_(p.discretization), input_order_(p.input_order) {
  if (k_ < 1 || k_ > kMaxOrder)
    raise_error(InputError("order must be in 1.." + std::to_string(kMaxOrder) + ", got " +
                           std::to_string(k_)));
  if (!(L_ > 0.0) || !std::isfinite(L_)) raise_error(InputError("L must be a finite number > 0"));
  if (!(tau_ > 0.0) || !std::isfinite(tau_)) raise_error(InputError("step must be > 0"));
  if (input_order_ < -1 || input_order_ > k_ + 1)
    raise_error(InputError("input_order must be in 0..order+1 or -1"));
  Vector lambda;
  if (p.lambda.size() == 0) {
    lambda = standard_lambdas(k_);
  } else {
    if (p.lambda.size() != k_ + 1)
      raise_error(InputError("lambda has " + std::to_string(p.lambda.size()) +
                             " entries, expected order + 1 = " + std::to_string(k_ + 1)));
    if (!p.lambda.allFinite() || !(p.lambda.minCoeff() > 0.0))
      raise_error(InputError("lambda entries must be finite numbers > 0"));
    lambda = p.lambda;
  }
  const Vector t = nonrecursive_lambdas(lambda);
  gain_.resize(k_ + 1);
  for (int i = 0; i <= k_; ++i)
    gain_[i] = t[k_ - i] * std::pow(L_, static_cast<double>(i + 1) / (k_ + 1));
  taylor_.resize(k_ + 2);
  taylor_[0] = 1.0;
  for (int m = 1; m <= k_ + 1; ++m) taylor_[m] = taylor_[m - 1] * tau_ / m;
  z_.setZero(k_ + 1);
}

void LevantDifferentiator::reset() {
  z_.setZero();
  initialized_ = false;
}

void LevantDifferentiator::initialize(double f) {
  z_.setZero();
  z_[0] = f;
  initialized_ = true;
}

void LevantDifferentiator::update(double f, double input) {
  // The fixed core's update (kernel.h), on this object's storage: one implementation.
  fixed::kernel_double::levant_params p{};
  p.k = k_;
  p.tau = tau_;
  p.taylor = disc_ == DifferentiatorDiscretization::kTaylor;
  p.input_order = input_order_;
  p.inv_k1 = 1.0 / (k_ + 1);
  p.gain = gain_.data();
  p.taylor_coefficients = taylor_.data();
  int initialized = initialized_;
  fixed::kernel::levant_update(&p, z_.data(), &initialized, f, input);
  initialized_ = initialized != 0;
}

}  // namespace dhosmc
