// The optimizer of dhosmc tune on synthetic objectives with known optima: the design, the
// stages, the budget, constraints, the Pareto set, determinism.
#include "dhosmc/analysis/tune.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace dhosmc {
namespace {

// An evaluator of metric vectors f(x) computed point by point.
TuneEvaluator from(std::function<std::vector<double>(const std::vector<double>&)> f,
                   int* calls = nullptr) {
  return [f, calls](const std::vector<std::vector<double>>& xs) {
    std::vector<std::vector<double>> out;
    for (const auto& x : xs) out.push_back(f(x));
    if (calls) *calls += static_cast<int>(xs.size());
    return out;
  };
}

TEST(Tune, HaltonPointsAreTheRadicalInverses) {
  // Hand values: base 2 digits of i reversed behind the point, base 3 likewise.
  const double want[4][2] = {{0.5, 1.0 / 3}, {0.25, 2.0 / 3}, {0.75, 1.0 / 9}, {0.125, 4.0 / 9}};
  for (int i = 1; i <= 4; ++i) {
    const auto u = halton_point(i, 2);
    EXPECT_DOUBLE_EQ(u[0], want[i - 1][0]) << i;
    EXPECT_DOUBLE_EQ(u[1], want[i - 1][1]) << i;
  }
  EXPECT_DOUBLE_EQ(halton_point(7, 3)[2], 2.0 / 5 + 1.0 / 25);  // 7 = 1·5 + 2: digits 2, 1
  EXPECT_THROW(halton_point(1, 0), std::runtime_error);
}

TEST(Tune, AxisValuesHitTheBoundsAndTheGeometricMidpoint) {
  const TuneAxis lin{"k", -2, 6, false}, log{"k", 1e-3, 10, true};
  EXPECT_EQ(axis_value(lin, 0), -2);
  EXPECT_EQ(axis_value(lin, 1), 6);
  EXPECT_DOUBLE_EQ(axis_value(lin, 0.25), 0);
  EXPECT_EQ(axis_value(log, 0), 1e-3);
  EXPECT_EQ(axis_value(log, 1), 10);
  EXPECT_NEAR(axis_value(log, 0.5), 0.1, 1e-15);
  EXPECT_NEAR(axis_value(log, 0.25), std::pow(10.0, -2.0), 1e-16);
}

TEST(Tune, AQuantizedAxisTakesTheNearestMultipleInsideTheRange) {
  const TuneAxis q{"eta", 0.012, 1, true, 0.005};  // multiples 0.015 … 1
  EXPECT_DOUBLE_EQ(axis_value(q, 0), 0.015);       // 0.012 rounds to 0.010, below the range
  EXPECT_DOUBLE_EQ(axis_value(q, 1), 1.0);
  EXPECT_DOUBLE_EQ(axis_value(q, 0.5), 0.110);  // √(0.012) = 0.1095… → 22·0.005
  TuneProblem p;
  p.axes = {{"eta", 0.001, 0.004, false, 0.005}};
  p.objectives = {0};
  EXPECT_THROW(
      run_tune(p,
               [](const auto& xs) { return std::vector<std::vector<double>>(xs.size(), {0.0}); }),
      InputError);
}

TEST(Tune, AggregatesOverSeeds) {
  const std::vector<double> v{4, 1, 3, 2};
  EXPECT_EQ(aggregate(v, TuneAggregate::kMean), 2.5);
  EXPECT_EQ(aggregate(v, TuneAggregate::kMedian), 2.5);
  EXPECT_EQ(aggregate({5, 1, 3}, TuneAggregate::kMedian), 3);
  EXPECT_EQ(aggregate(v, TuneAggregate::kMax), 4);
  EXPECT_TRUE(std::isnan(aggregate({1, NAN, 3}, TuneAggregate::kMean)));
  EXPECT_TRUE(std::isnan(aggregate({1, NAN, 3}, TuneAggregate::kMax)));
  EXPECT_EQ(aggregate({1, INFINITY}, TuneAggregate::kMean), INFINITY);
}

TEST(Tune, FindsTheMinimumOfASmoothFunctionWithinTheBudget) {
  // A rotated, badly scaled quadratic with its minimum at (0.3, 2) inside [0,1]×[1,3].
  TuneProblem p;
  p.axes = {{"a", 0, 1, false}, {"b", 1, 3, false}};
  p.objectives = {0};
  p.evaluations = 80;
  p.original = {0.9, 1.2};
  int calls = 0;
  const auto r = run_tune(p, from(
                                 [](const std::vector<double>& x) {
                                   const double u = x[0] - 0.3, v = x[1] - 2;
                                   return std::vector<double>{10 * u * u + u * v + v * v + 1};
                                 },
                                 &calls));
  EXPECT_EQ(r.local_algorithm, "BOBYQA");
  ASSERT_GE(r.best, 0);
  const auto& b = r.evaluations[r.best];
  EXPECT_NEAR(b.x[0], 0.3, 1e-4);
  EXPECT_NEAR(b.x[1], 2.0, 1e-4);
  EXPECT_LT(b.metrics[0], 1 + 1e-7);
  EXPECT_LE(static_cast<int>(r.evaluations.size()), p.evaluations);
  EXPECT_EQ(calls, static_cast<int>(r.evaluations.size()));  // each point evaluated once
  // The stages in order: the original, half the rest as Halton points, then the local search.
  EXPECT_EQ(r.evaluations[0].stage, TuneStage::kOriginal);
  EXPECT_EQ(r.evaluations[0].x, p.original);
  for (int i = 1; i <= 40; ++i) EXPECT_EQ(r.evaluations[i].stage, TuneStage::kGlobal) << i;
  for (std::size_t i = 41; i < r.evaluations.size(); ++i)
    EXPECT_EQ(r.evaluations[i].stage, TuneStage::kLocal) << i;
  EXPECT_DOUBLE_EQ(r.evaluations[1].x[0], 0.5);
  EXPECT_DOUBLE_EQ(r.evaluations[1].x[1], 1 + 2.0 / 3);
  // Every point inside the box.
  for (const auto& e : r.evaluations) {
    EXPECT_GE(e.x[0], 0);
    EXPECT_LE(e.x[0], 1);
    EXPECT_GE(e.x[1], 1);
    EXPECT_LE(e.x[1], 3);
  }
}

TEST(Tune, ALogAxisFindsAnOptimumDecadesBelowTheTop) {
  TuneProblem p;
  p.axes = {{"eta", 1e-4, 1, true}, {"c", -1, 1, false}};
  p.objectives = {0};
  p.evaluations = 60;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            const double l = std::log10(x[0]) + 3;  // minimum at eta = 1e-3
                            return std::vector<double>{l * l + (x[1] - 0.5) * (x[1] - 0.5)};
                          }));
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(r.evaluations[r.best].x[0], 1e-3, 1e-6);
  EXPECT_NEAR(r.evaluations[r.best].x[1], 0.5, 1e-3);
}

TEST(Tune, HonoursAConstraintWithCobyla) {
  // min (x−2)² + (y−2)² subject to x + y ≤ 2 on [0,3]²: the optimum (1, 1) on the boundary.
  TuneProblem p;
  p.axes = {{"x", 0, 3, false}, {"y", 0, 3, false}};
  p.objectives = {0};
  p.constraints = {{1, true, 2.0}};
  p.evaluations = 120;
  const auto r = run_tune(
      p, from([](const std::vector<double>& x) {
        return std::vector<double>{(x[0] - 2) * (x[0] - 2) + (x[1] - 2) * (x[1] - 2), x[0] + x[1]};
      }));
  EXPECT_EQ(r.local_algorithm, "COBYLA");
  ASSERT_GE(r.best, 0);
  const auto& b = r.evaluations[r.best];
  EXPECT_TRUE(b.feasible);
  EXPECT_LE(b.metrics[1], 2.0);  // the chosen point meets it exactly, not within a tolerance
  EXPECT_NEAR(b.x[0], 1, 2e-3);
  EXPECT_NEAR(b.x[1], 1, 2e-3);
  // No feasible evaluation is better than the chosen one.
  for (const auto& e : r.evaluations) {
    if (e.feasible) {
      EXPECT_GE(e.metrics[0], b.metrics[0]);
    }
  }
  // ≥ constraints as well: x ≥ 2.5 moves the optimum to (2.5, 2).
  p.constraints = {{2, false, 2.5}};
  const auto s =
      run_tune(p, from([](const std::vector<double>& x) {
                 return std::vector<double>{(x[0] - 2) * (x[0] - 2) + (x[1] - 2) * (x[1] - 2),
                                            x[0] + x[1], x[0]};
               }));
  ASSERT_GE(s.best, 0);
  EXPECT_GE(s.evaluations[s.best].x[0], 2.5);
  EXPECT_NEAR(s.evaluations[s.best].x[0], 2.5, 2e-3);
  EXPECT_NEAR(s.evaluations[s.best].x[1], 2.0, 2e-3);
}

TEST(Tune, ReportsTheLeastViolationWhenNothingIsFeasible) {
  TuneProblem p;
  p.axes = {{"x", 0, 1, false}, {"y", 0, 1, false}};
  p.objectives = {0};
  p.constraints = {{1, true, -1.0}};  // x + y ≤ −1: impossible on the box
  p.evaluations = 40;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            return std::vector<double>{x[0], x[0] + x[1]};
                          }));
  EXPECT_EQ(r.best, -1);
  ASSERT_GE(r.best_violation, 0);
  for (const auto& e : r.evaluations) {
    EXPECT_FALSE(e.feasible);
    // violation = (x + y + 1)/1 by hand
    EXPECT_DOUBLE_EQ(e.violation, e.x[0] + e.x[1] + 1);
    EXPECT_GE(e.violation, r.evaluations[r.best_violation].violation);
  }
}

TEST(Tune, NonNumberObjectivesAreInfeasibleAndDoNotStopTheSearch) {
  TuneProblem p;
  p.axes = {{"x", 0, 1, false}, {"y", 0, 1, false}};
  p.objectives = {0};
  p.evaluations = 60;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            // "diverges" right of 0.8; minimum at (0.6, 0.5)
                            const double f =
                                (x[0] - 0.6) * (x[0] - 0.6) + (x[1] - 0.5) * (x[1] - 0.5);
                            return std::vector<double>{x[0] > 0.8 ? NAN : f};
                          }));
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(r.evaluations[r.best].x[0], 0.6, 1e-3);
  for (const auto& e : r.evaluations) {
    if (e.x[0] > 0.8) {
      EXPECT_FALSE(e.feasible);
    }
  }
}

TEST(Tune, OneParameter) {
  TuneProblem p;
  p.axes = {{"x", -5, 5, false}};
  p.objectives = {0};
  p.evaluations = 40;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            return std::vector<double>{std::abs(x[0] - 1.25) + 3};
                          }));
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(r.evaluations[r.best].x[0], 1.25, 1e-4);
}

TEST(Tune, IsDeterministicAndStopsOnTheEvaluatorsException) {
  TuneProblem p;
  p.axes = {{"x", 0, 1, false}, {"y", 0, 2, false}};
  p.objectives = {0};
  p.evaluations = 50;
  auto f = [](const std::vector<double>& x) {
    return std::vector<double>{std::sin(5 * x[0]) + std::cos(3 * x[1]) + x[0] * x[1]};
  };
  const auto a = run_tune(p, from(f)), b = run_tune(p, from(f));
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) {
    EXPECT_EQ(a.evaluations[i].x, b.evaluations[i].x);
    EXPECT_EQ(a.evaluations[i].metrics, b.evaluations[i].metrics);
  }
  // An exception of the evaluator in the local stage reaches the caller unchanged (not as an
  // NLopt failure).
  int n = 0;
  struct Stop : std::runtime_error {
    Stop() : std::runtime_error("stop") {}
  };
  EXPECT_THROW(run_tune(p,
                        [&](const std::vector<std::vector<double>>& xs) {
                          n += static_cast<int>(xs.size());
                          if (n > 30) throw Stop();
                          return from(f)(xs);
                        }),
               Stop);
}

TEST(Tune, ALogAxisOverSevenDecadesSpreadsTheDesignAndFindsTheOptimum) {
  // η ∈ [1e-6, 10]: the minimum at η = 10^-4.3 (5.0119e-5), five decades below the top, where
  // a linear axis would put 1e-5 of the design.
  TuneProblem p;
  p.axes = {{"eta", 1e-6, 1e1, true}, {"c", -1, 1, false}};
  p.objectives = {0};
  p.evaluations = 80;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            const double l = std::log10(x[0]) + 4.3;
                            return std::vector<double>{l * l + (x[1] - 0.2) * (x[1] - 0.2)};
                          }));
  // Every decade holds Halton points (40 points over 7 decades: 5.7 expected in each).
  int per_decade[7] = {};
  for (const auto& e : r.evaluations) {
    ASSERT_GE(e.x[0], 1e-6);
    ASSERT_LE(e.x[0], 10.0);
    if (e.stage == TuneStage::kGlobal)
      ++per_decade[std::min(6, static_cast<int>(std::floor(std::log10(e.x[0]) + 6)))];
  }
  for (int d = 0; d < 7; ++d) EXPECT_GE(per_decade[d], 4) << "decade 1e" << d - 6;
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(std::log10(r.evaluations[r.best].x[0]), -4.3, 1e-3);
  EXPECT_NEAR(r.evaluations[r.best].x[1], 0.2, 1e-3);
}

TEST(Tune, AOneParameterLogAxisFindsAnOptimumAtItsLowEnd) {
  // |log10 k − log10 3e-6| on [1e-6, 10]: a kink 0.48 decades above the lower bound (COBYLA).
  TuneProblem p;
  p.axes = {{"k", 1e-6, 1e1, true}};
  p.objectives = {0};
  p.evaluations = 40;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            return std::vector<double>{std::abs(std::log10(x[0] / 3e-6))};
                          }));
  EXPECT_EQ(r.local_algorithm, "COBYLA");
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(r.evaluations[r.best].x[0] / 3e-6, 1, 1e-3);
}

TEST(Tune, ABudgetBelowTheGlobalStageTruncatesItAndSkipsTheLocalStage) {
  // --global 50 with a budget of 10: the original, then the first 9 Halton points, no local
  // stage; the best is the least of those 10.
  TuneProblem p;
  p.axes = {{"x", 0, 1, false}, {"y", 0, 2, false}};
  p.objectives = {0};
  p.evaluations = 10;
  p.global = 50;
  p.original = {0.9, 0.1};
  auto f = [](const std::vector<double>& x) {
    return std::vector<double>{(x[0] - 0.3) * (x[0] - 0.3) + (x[1] - 1.2) * (x[1] - 1.2)};
  };
  int calls = 0;
  const auto r = run_tune(p, from(f, &calls));
  ASSERT_EQ(r.evaluations.size(), 10u);
  EXPECT_EQ(calls, 10);
  EXPECT_EQ(r.local_result, "no budget left");
  EXPECT_EQ(r.evaluations[0].stage, TuneStage::kOriginal);
  for (int i = 1; i < 10; ++i) {
    EXPECT_EQ(r.evaluations[i].stage, TuneStage::kGlobal);
    const auto u = halton_point(i, 2);
    EXPECT_EQ(r.evaluations[i].x[0], u[0]);
    EXPECT_EQ(r.evaluations[i].x[1], 2 * u[1]);
  }
  int least = 0;
  for (int i = 1; i < 10; ++i)
    if (f(r.evaluations[i].x)[0] < f(r.evaluations[least].x)[0]) least = i;
  EXPECT_EQ(r.best, least);
  // The smallest budgets: 2 with an original (one Halton point), 1 without.
  p.evaluations = 2;
  const auto two = run_tune(p, from(f));
  ASSERT_EQ(two.evaluations.size(), 2u);
  EXPECT_EQ(two.evaluations[1].stage, TuneStage::kGlobal);
  p.original.clear();
  p.evaluations = 1;
  EXPECT_EQ(run_tune(p, from(f)).evaluations.size(), 1u);
  p.original = {0.9, 0.1};
  EXPECT_THROW(run_tune(p, from(f)), InputError);  // 1 < the original + one point
}

TEST(Tune, ThreeParametersWithAConstraintActiveAtTheOptimum) {
  // min |v − (1, 1, 1)|² subject to x + 2y + 3z ≤ 1, x on a log axis over 4 decades: the
  // projection onto the half-space, v* = a − (a·n − 1)/|n|² n = (9, 4, −1)/14 by hand, with the
  // constraint active. COBYLA sees it curved (x = 10^(4u − 3)).
  TuneProblem p;
  p.axes = {{"x", 1e-3, 10, true}, {"y", -1, 2, false}, {"z", -1, 2, false}};
  p.objectives = {0};
  p.constraints = {{1, true, 1.0}};
  p.evaluations = 300;
  const auto r =
      run_tune(p, from([](const std::vector<double>& v) {
                 const double a = v[0] - 1, b = v[1] - 1, c = v[2] - 1;
                 return std::vector<double>{a * a + b * b + c * c, v[0] + 2 * v[1] + 3 * v[2]};
               }));
  EXPECT_EQ(r.local_algorithm, "COBYLA");
  ASSERT_GE(r.best, 0);
  const auto& b = r.evaluations[r.best];
  EXPECT_TRUE(b.feasible);
  EXPECT_LE(b.metrics[1], 1.0);
  EXPECT_GT(b.metrics[1], 1.0 - 1e-3);  // active
  EXPECT_NEAR(b.x[0], 9.0 / 14, 5e-3);
  EXPECT_NEAR(b.x[1], 4.0 / 14, 5e-3);
  EXPECT_NEAR(b.x[2], -1.0 / 14, 5e-3);
  // The optimum's value by hand: (a·n − 1)²/|n|² = 25/14.
  EXPECT_NEAR(b.metrics[0], 25.0 / 14, 1e-4);
}

TEST(Tune, AConstraintMetricThatIsInfiniteInPartOfTheBoxIsInfeasibleThere) {
  // A settling time: +∞ (never settles) for k < 0.18, else 0.9/k; minimize k (max |u|) subject
  // to settle ≤ 3: the optimum k = 0.3 with the constraint active, on a log axis over 7 decades.
  TuneProblem p;
  p.axes = {{"k", 1e-6, 10, true}};
  p.objectives = {0};
  p.constraints = {{1, true, 3.0}};
  p.evaluations = 60;
  const auto r = run_tune(p, from([](const std::vector<double>& x) {
                            const double settle = x[0] < 0.18 ? INFINITY : 0.9 / x[0];
                            return std::vector<double>{x[0], settle};
                          }));
  ASSERT_GE(r.best, 0);
  const auto& b = r.evaluations[r.best];
  EXPECT_LE(b.metrics[1], 3.0);
  EXPECT_NEAR(b.x[0], 0.3, 0.3e-3);
  for (const auto& e : r.evaluations) {
    if (e.x[0] < 0.18) {
      EXPECT_FALSE(e.feasible);
      EXPECT_EQ(e.violation, INFINITY);
    }
  }
}

TEST(Tune, AnInfiniteConstraintInCobylasFirstSimplexDoesNotStopTheSearch) {
  // min 1/(1 + x) subject to m(x) ≤ 0.4, m(x) = x up to 0.41 and +∞ above: the optimum x = 0.4.
  // COBYLA starts at the best Halton point 0.375 and its first step (0.025) lands at 0.4, its
  // next beyond 0.41: given +∞ there, it stopped on roundoff at 0.375 after 12 evaluations.
  TuneProblem p;
  p.axes = {{"x", 0, 1, false}};
  p.objectives = {0};
  p.constraints = {{1, true, 0.4}};
  p.evaluations = 20;
  const auto r =
      run_tune(p, from([](const std::vector<double>& x) {
                 return std::vector<double>{1 / (1 + x[0]), x[0] > 0.41 ? INFINITY : x[0]};
               }));
  EXPECT_NE(r.local_result, "stopped: roundoff limited");
  ASSERT_GE(r.best, 0);
  EXPECT_NEAR(r.evaluations[r.best].x[0], 0.4, 1e-4);
  EXPECT_LE(r.evaluations[r.best].metrics[1], 0.4);
}

TEST(Tune, ParetoFrontIsTheBruteForceNonDominatedSet) {
  TuneProblem p;
  p.objectives = {0, 1};
  p.constraints = {{2, true, 0.5}};
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TuneEvaluation> ev;
  for (int i = 0; i < 300; ++i) {
    TuneEvaluation e;
    // Values on a coarse lattice: ties and duplicates occur.
    e.metrics = {std::round(10 * u(gen)) / 10, std::round(10 * u(gen)) / 10, u(gen)};
    classify(p, e);
    ev.push_back(e);
  }
  const auto front = pareto_front(p, ev);
  std::vector<char> in(ev.size(), 0);
  for (int i : front) in[i] = 1;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    bool dominated = false;  // by any feasible point: strictly better in one, no worse in both
    for (std::size_t j = 0; j < ev.size(); ++j)
      if (ev[j].feasible &&
          ((ev[j].metrics[0] < ev[i].metrics[0] && ev[j].metrics[1] <= ev[i].metrics[1]) ||
           (ev[j].metrics[0] <= ev[i].metrics[0] && ev[j].metrics[1] < ev[i].metrics[1])))
        dominated = true;
    EXPECT_EQ(in[i] != 0, ev[i].feasible && !dominated) << i;
  }
  // By hand: (1,3), (2,2), (3,1) form the front of these, (2,3) and (3,3) do not; (0,0) is
  // infeasible.
  std::vector<TuneEvaluation> h(6);
  const double m[6][3] = {{1, 3, 0}, {2, 2, 0}, {3, 1, 0}, {2, 3, 0}, {3, 3, 0}, {0, 0, 1}};
  for (int i = 0; i < 6; ++i) {
    h[i].metrics = {m[i][0], m[i][1], m[i][2]};
    classify(p, h[i]);
  }
  EXPECT_EQ(pareto_front(p, h), (std::vector<int>{0, 1, 2}));
}

TEST(Tune, RefusesBadProblems) {
  TuneProblem p;
  p.objectives = {0};
  auto f = from([](const std::vector<double>&) { return std::vector<double>{0}; });
  EXPECT_THROW(run_tune(p, f), InputError);  // no axes
  p.axes = {{"x", 1, 1, false}};
  EXPECT_THROW(run_tune(p, f), InputError);  // empty range
  p.axes = {{"x", 0, 1, true}};
  EXPECT_THROW(run_tune(p, f), InputError);  // log axis through 0
  p.axes = {{"x", 0, 1, false}};
  p.objectives.clear();
  EXPECT_THROW(run_tune(p, f), InputError);
}

}  // namespace
}  // namespace dhosmc
