// Parameter tuning (dhosmc tune): a global low-discrepancy design of a box, then NLopt's
// derivative-free local search from its best point, on an objective that is a deterministic
// function of the parameters (common random numbers: the same seeds at every point).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dhosmc/analysis/sweep.hpp"

namespace dhosmc {

/// One tuned parameter: a scenario key and its range, searched linearly or in log10 (lo > 0).
struct TuneAxis {
  std::string key;
  double lo = 0, hi = 1;
  bool log = false;
  /// > 0: the values are the multiples k·quantum in [lo, hi] (η of the delayed HOSMC must be a
  /// multiple of the step h).
  double quantum = 0;
};

/// The value of `a` at u ∈ [0, 1] (lo at 0, hi at 1 exactly; geometric for a log axis); with a
/// quantum, the nearest multiple k·quantum inside [lo, hi].
double axis_value(const TuneAxis& a, double u);

/// metric ≤ bound (upper = true) or metric ≥ bound.
struct TuneConstraint {
  int metric = 0;  ///< index in the metric vector the evaluator returns
  bool upper = true;
  double bound = 0;
};

/// How the per-seed values of a metric become the objective.
enum class TuneAggregate { kMean, kMedian, kMax };
/// Mean, median (mean of the two middle values) or max; NaN if any value is NaN (a seed that
/// diverged or never settled cannot be averaged away), ±inf propagates.
double aggregate(const std::vector<double>& values, TuneAggregate how);

struct TuneProblem {
  std::vector<TuneAxis> axes;
  std::vector<int> objectives;  ///< metric indices; the first is optimized, all form the front
  std::vector<TuneConstraint> constraints;
  int evaluations = 200;  ///< total budget, the original point included
  /// Points of the global stage; 0: half the budget left after the original point.
  int global = 0;
  /// The scenario's own values (one per axis), evaluated first as stage "original"; empty: none.
  /// A candidate for the best point only when inside the box.
  std::vector<double> original;
};

enum class TuneStage { kOriginal, kGlobal, kLocal };
const char* to_string(TuneStage s);

struct TuneEvaluation {
  std::vector<double> x;        ///< parameter values
  std::vector<double> metrics;  ///< aggregated, as the evaluator returned them
  TuneStage stage = TuneStage::kGlobal;
  double violation = 0;   ///< Σ of the relative constraint violations (+inf for a NaN metric)
  bool feasible = false;  ///< no violation and every objective a number
};

/// Aggregated metric vectors of a batch of points (parameter values); may throw, e.g. to stop.
using TuneEvaluator =
    std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>&)>;

struct TuneResult {
  std::vector<TuneEvaluation> evaluations;  ///< in evaluation order
  int best = -1;                ///< least first objective among the feasible candidates; -1 if none
  int best_violation = -1;      ///< when best = -1: the candidate of least violation
  std::string local_algorithm;  ///< "BOBYQA" (no constraints) or "COBYLA"
  std::string local_result;     ///< NLopt's return code, or why the local stage did not run
};

/// The i-th point (i ≥ 1) of the Halton sequence in [0, 1)^d (bases 2, 3, 5, …): exact
/// radical inverses, so the design is the same on every machine.
std::vector<double> halton_point(std::int64_t i, int d);

/// Runs the stages: the original point (if given), `global` Halton points (one batch), then NLopt's
/// LN_BOBYQA (LN_COBYLA with constraints, each g(x) = (value − bound)/max(|bound|, 1e-300) ≤ 0)
/// on the unit cube of the axes from the best point so far, until the budget is spent or the
/// search converges (relative step 1e-6 of the box). A global stage larger than the budget left
/// after the original point is cut to it (no local stage then). A non-finite objective or
/// constraint is given to NLopt as a finite value worse than any seen. Throws InputError on an
/// empty or invalid problem. Exceptions of the evaluator propagate (the evaluations before stay
/// unreported).
TuneResult run_tune(const TuneProblem& problem, const TuneEvaluator& evaluate);

/// Indices of the non-dominated feasible evaluations in the objectives of `problem` (a dominates
/// b: ≤ in every objective, < in one; equal points are all kept), in evaluation order.
std::vector<int> pareto_front(const TuneProblem& problem,
                              const std::vector<TuneEvaluation>& evaluations);

/// The violation and feasibility of `e` under `problem` (sets e.violation, e.feasible).
void classify(const TuneProblem& problem, TuneEvaluation& e);

}  // namespace dhosmc
