#include "dhosmc/sim/reference.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/sim/signals.hpp"

#include <muParser.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace dhosmc {

namespace {

std::string derivative_name(int i) {
  return "r^(" + std::to_string(i) + ")";
}

}  // namespace

ReferenceGenerator::ReferenceGenerator(const ReferenceSpec& spec, int n, double step) : n_(n) {
  check_order(n);
  checked_number(spec.L, "reference.L", NumberRange::positive());
  const int m = static_cast<int>(spec.derivatives.size());
  active_ = !trim(spec.r).empty();
  if (!active_) {
    if (m > 0)
      throw InputError(
          "reference.derivatives are given without reference.r: give r, or remove "
          "them");
    if (spec.differentiate)
      throw InputError(
          "reference.differentiator is set without reference.r: give r, or remove "
          "it");
    return;
  }
  if (m > n)
    throw InputError("reference.derivatives has " + std::to_string(m) + " expressions, at most " +
                     std::to_string(n) +
                     " (r^(1) … r^(n), the plant order n = " + std::to_string(n) + ") are used");
  if (!spec.differentiate && m < n - 1)
    throw InputError("reference.derivatives gives " + std::to_string(m) + " of the " +
                     std::to_string(n - 1) + " derivatives r^(1) … " + derivative_name(n - 1) +
                     " that the tracking error e = x − x_ref needs (plant order " +
                     std::to_string(n) +
                     "): give them, or set reference.differentiator = \"levant\" to estimate "
                     "them");
  given_ = m;
  expressions_.push_back(spec.r);
  for (const auto& e : spec.derivatives) expressions_.push_back(e);
  for (int i = 0; i <= m; ++i) {
    const std::string key =
        i == 0 ? "reference.r" : "reference.derivatives[" + std::to_string(i - 1) + "]";
    const std::string& expr = expressions_[i];
    detail::check_expression(expr, key, "");
    if (expr.find("rand") != std::string::npos)
      throw InputError(key + " = \"" + expr +
                       "\" draws random numbers: a reference is a known function of t (put noise "
                       "into signals.w)");
    const auto state = detail::state_variables(expr);
    if (!state.empty())
      throw InputError(key + " = \"" + expr + "\" uses " + state.front().second +
                       ": a reference is a function of t alone");
    auto p = std::make_unique<mu::Parser>();
    try {
      p->DefineVar("t", &t_);
      p->DefineConst("pi", 3.14159265358979323846);
      p->SetExpr(expr);
      p->Eval();  // syntax and unknown variables surface here
      if (p->GetNumResults() != 1)
        throw InputError(key + " = \"" + expr + "\" has " + std::to_string(p->GetNumResults()) +
                         " comma-separated values: one expression gives one value");
    } catch (const mu::Parser::exception_type& e) {
      throw InputError(key + " = \"" + expr + "\": " + e.GetMsg());
    }
    parsers_.push_back(std::move(p));
  }
  if (spec.differentiate && m < n) {
    const int k = n - m;
    if (k > kMaxStandardDifferentiatorOrder)
      throw InputError("reference.differentiator would estimate " + std::to_string(k) +
                       " derivatives; at most " + std::to_string(kMaxStandardDifferentiatorOrder) +
                       " (Levant's standard coefficients): give more reference.derivatives");
    LevantParams p;
    p.order = k;
    p.L = spec.L;
    p.discretization = DifferentiatorDiscretization::kTaylor;
    checked_number(step, "simulation.step", NumberRange::positive());
    differentiator_ = std::make_unique<LevantDifferentiator>(p, step);
  }
}

ReferenceGenerator::~ReferenceGenerator() = default;

void ReferenceGenerator::reset() {
  if (differentiator_) differentiator_->reset();
}

void ReferenceGenerator::sample(double t, double* out) {
  for (int i = 0; i <= n_; ++i) out[i] = 0.0;
  if (!active_) return;
  t_ = t;
  for (int i = 0; i <= given_; ++i) {
    out[i] = parsers_[i]->Eval();
    if (!std::isfinite(out[i]))
      throw NumericalError((i == 0 ? std::string("reference.r") : derivative_name(i)) + " = \"" +
                           expressions_[i] + "\" is not finite at t = " + shortest_number(t));
  }
  if (!differentiator_) return;  // a missing r^(n) stays 0
  // The differentiator advances one step per call: samples out of order would be estimated as if
  // they were τ apart.
  if (differentiator_->initialized() && !(t > last_t_))
    throw std::logic_error("ReferenceGenerator::sample: times must increase by one step per call");
  last_t_ = t;
  const double f = out[given_];
  if (!differentiator_->initialized()) differentiator_->initialize(f);
  const auto& z = differentiator_->estimate();  // at t, from the samples before t
  for (int i = 1; i <= differentiator_->order(); ++i) out[given_ + i] = z[i];
  differentiator_->update(f);
}

}  // namespace dhosmc
