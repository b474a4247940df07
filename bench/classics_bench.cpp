// Costs of one sample of Levant's differentiator and of the baseline controllers (issue 5).
#include <benchmark/benchmark.h>

#include <cmath>

#include "dhosmc/control/classics.hpp"
#include "dhosmc/control/differentiator.hpp"
#include "dhosmc/control/hosmc.hpp"

namespace dhosmc {
namespace {

void BM_LevantStep(benchmark::State& state) {
  const LevantParams p{.order = static_cast<int>(state.range(0)), .L = 1.0};
  const double h = 1e-3;
  LevantDifferentiator D(p, h);
  double t = 0;
  for (auto _ : state) {
    D.update(std::sin(t));
    benchmark::DoNotOptimize(D.estimate().data());
    t += h;
  }
}
BENCHMARK(BM_LevantStep)->DenseRange(1, 5);

void BM_SuperTwistingStep(benchmark::State& state) {
  SuperTwisting st(SuperTwistingParams{.c = Vector::Ones(3), .L = 2.0, .step = 5e-3});
  Vector y(3);
  y << 0.1, -0.2, 0.3;
  double t = 0;
  for (auto _ : state) {
    y[0] = 0.1 * std::sin(t);
    benchmark::DoNotOptimize(st.step(t, y).u);
    t += 5e-3;
  }
}
BENCHMARK(BM_SuperTwistingStep);

void BM_QuasiContinuousStep(benchmark::State& state) {
  const int r = static_cast<int>(state.range(0));
  QuasiContinuous qc(QuasiContinuousParams{.r = r, .alpha = 10.0});
  Vector y = Vector::Constant(r, 0.1);
  double t = 0;
  for (auto _ : state) {
    y[0] = 0.1 * std::sin(t);
    benchmark::DoNotOptimize(qc.step(t, y).u);
    t += 5e-3;
  }
}
BENCHMARK(BM_QuasiContinuousStep)->DenseRange(2, 5);

void BM_SemiImplicitFeedback(benchmark::State& state) {
  StateVector K(3);
  K << -310.4, -91.7333, -12.0;
  Vector y(3);
  y << 0.1, -0.2, 0.3;
  double lambda = 0.5;
  for (auto _ : state) {
    lambda = lambda < 2.0 ? lambda * 1.0001 : 0.5;
    benchmark::DoNotOptimize(semi_implicit_feedback(K, lambda, 5e-3, y));
  }
}
BENCHMARK(BM_SemiImplicitFeedback);

}  // namespace
}  // namespace dhosmc
