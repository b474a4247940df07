// The reference a loop tracks ([reference], issue 17): r(t) as a muparser expression in t, with
// its derivatives r^(1), r^(2), … either given as expressions or estimated online by Levant's
// differentiator from the samples of the highest one given. The controllers then act on
// e = x − x_ref with x_ref = (r, r^(1), …, r^(n−1)); r^(n) is the feed-forward.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dhosmc/control/differentiator.hpp"
#include "dhosmc/model/chain.hpp"

namespace mu {
class Parser;
}

namespace dhosmc {

/// [reference]. The expressions are in t alone (no rand()/randn(), no state x): a reference is a
/// known function of time.
struct ReferenceSpec {
  std::string r{};  ///< empty: no reference (regulation to 0)
  std::vector<std::string>
      derivatives{};  ///< r^(1), r^(2), …, r^(m), m ≤ n (reference.derivatives)
  /// reference.differentiator = "levant": estimate r^(m+1) … r^(n) by Levant's differentiator of
  /// order n − m applied to the samples of r^(m) (r itself when m = 0).
  bool differentiate = false;
  /// reference.L: the differentiator's bound |r^(n+1)| ≤ L (Levant's Lipschitz constant).
  double L = 1.0;
};

/// InputError naming reference.KEY: a parse error, an unknown variable, rand() or x in an
/// expression, more than n derivatives, derivatives or a differentiator without r, fewer than
/// n − 1 derivatives without the differentiator (e needs r^(1) … r^(n−1)), an order n − m above
/// kMaxStandardDifferentiatorOrder, L not > 0. Without the differentiator r^(n) may be missing:
/// it is then taken as 0, and the true r^(n) acts on the error dynamics as part of the matched
/// disturbance d (ė_n = u + d − r^(n)).
class ReferenceGenerator {
 public:
  ReferenceGenerator(const ReferenceSpec& spec, int n, double step);
  ~ReferenceGenerator();
  ReferenceGenerator(const ReferenceGenerator&) = delete;
  ReferenceGenerator& operator=(const ReferenceGenerator&) = delete;

  bool active() const { return active_; }  ///< spec.r not empty
  int order() const { return n_; }
  /// Whether r^(i) (0 ≤ i ≤ n) is an estimate of the differentiator (else exact, or 0 for a
  /// missing r^(n)).
  bool estimated(int i) const { return differentiator_ && i > given_; }
  /// Back to before the first sample (the differentiator forgets its state).
  void reset();
  /// r, r^(1), …, r^(n) at sample time t (n + 1 values into out; zeros when not active); call
  /// once per sample, at t_k = k·step in order (the differentiator advances by one step). An
  /// estimate of r^(i) at t_k uses the samples up to t_{k−1}; at the first sample it is 0.
  /// Throws NumericalError when an expression is not finite at t. Allocates nothing.
  void sample(double t, double* out);

 private:
  int n_, given_ = 0;  // given_ = m: r^(0) … r^(m) are expressions
  bool active_ = false;
  double t_ = 0.0, last_t_ = 0.0;
  std::vector<std::string> expressions_;  // r, r^(1), …, r^(m)
  std::vector<std::unique_ptr<mu::Parser>> parsers_;
  std::unique_ptr<LevantDifferentiator> differentiator_;
};

}  // namespace dhosmc
