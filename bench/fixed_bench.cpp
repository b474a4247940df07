// The fixed-size core, n = 3 (the paper's K and P): the kernel's norm warm-started from the
// previous sample, and the delayed HOSMC step, in float and double, beside the dynamic
// DelayedHosmc::step on the same measurements.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "../tests/test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/fixed/homogeneous_norm.hpp"

namespace dhosmc {
namespace {

constexpr int kSamples = 1024;  // a power of two: index & (kSamples − 1)

// A contracting, slowly turning sequence of measurements, as a sampled loop feeds the norm
// (V changes by about 1 % per sample).
template <class T>
std::vector<std::array<T, 3>> measurements() {
  std::mt19937_64 rng(42);
  Vector dir = test::random_direction(3, rng);
  std::vector<std::array<T, 3>> ys;
  for (int k = 0; k < kSamples; ++k) {
    dir = (dir + 0.02 * test::random_direction(3, rng)).normalized();
    const Vector y = dilation(3, std::exp(-0.004 * k)) * dir;
    ys.push_back({static_cast<T>(y[0]), static_cast<T>(y[1]), static_cast<T>(y[2])});
  }
  return ys;
}

template <class C>
void paper_design(C& c) {
  const Matrix P = test::paper_P();
  const Vector K = test::paper_K();
  for (int i = 0; i < 3; ++i) {
    c.K[i] = static_cast<std::remove_reference_t<decltype(c.K[0])>>(K[i]);
    for (int j = 0; j < 3; ++j)
      c.P[i * 3 + j] = static_cast<std::remove_reference_t<decltype(c.K[0])>>(P(i, j));
  }
}

template <class T>
void BM_FixedNormWarm(benchmark::State& state) {
  fixed::HomogeneousNorm<T, 3> V;
  fixed::IlfConfig<T, 3> c;
  paper_design(c);
  if (V.init(c.P) != fixed::Status::kOk) state.SkipWithError("init");
  const auto ys = measurements<T>();
  std::size_t k = 0;
  T v = T(0);
  long iterations = 0;
  for (auto _ : state) {
    int it = 0;
    v = V(ys[k++ & (kSamples - 1)], v, &it);  // warm: the previous sample's V
    iterations += it;
    benchmark::DoNotOptimize(v);
  }
  state.counters["iterations"] = static_cast<double>(iterations) / state.iterations();
}
BENCHMARK_TEMPLATE(BM_FixedNormWarm, float);
BENCHMARK_TEMPLATE(BM_FixedNormWarm, double);

template <class T>
void BM_FixedDelayedStep(benchmark::State& state) {
  fixed::DelayedHosmc<T, 3, 21> d;
  typename fixed::DelayedHosmc<T, 3, 21>::Config c;
  paper_design(c);
  c.step = T(5e-3);
  c.chi = T(1.1);
  c.eta = T(0.1);
  if (d.init(c) != fixed::Status::kOk) state.SkipWithError("init");
  const auto ys = measurements<T>();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.step(5e-3 * static_cast<double>(k), ys[k & (kSamples - 1)].data()));
    ++k;
  }
}
BENCHMARK_TEMPLATE(BM_FixedDelayedStep, float);
BENCHMARK_TEMPLATE(BM_FixedDelayedStep, double);

void BM_DynamicDelayedStep(benchmark::State& state) {
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  std::vector<Vector> ys;
  for (const auto& y : measurements<double>()) ys.push_back(Eigen::Map<const Vector>(y.data(), 3));
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.step(5e-3 * static_cast<double>(k), ys[k & (kSamples - 1)]).u);
    ++k;
  }
}
BENCHMARK(BM_DynamicDelayedStep);

}  // namespace
}  // namespace dhosmc
