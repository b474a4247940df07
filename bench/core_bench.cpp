// Norm, controller and simulator costs. Every benchmark also reports its cost in units of one
// evaluation of Q(V, y) (eq. Q) measured in the same process (see ns_per_Q): counter "Q_evals".
#include <benchmark/benchmark.h>

#include <ctime>
#include <random>
#include <vector>

#include "../tests/test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

Matrix bench_P(int n) {
  if (n == 3) return test::paper_P();
  std::mt19937_64 rng(n);
  return test::random_admissible_P(n, rng);
}

// A slowly contracting, wandering sequence of measurements: what a sampled loop feeds the norm.
std::vector<Vector> trajectory(int n, int count) {
  std::mt19937_64 rng(42);
  Vector dir = test::random_direction(n, rng);
  std::vector<Vector> ys;
  for (int k = 0; k < count; ++k) {
    dir = (dir + 0.02 * test::random_direction(n, rng)).normalized();
    ys.push_back(dilation(n, std::exp(-0.004 * k)) * dir);
  }
  return ys;
}

// Thread CPU time: the Q_evals ratio stays meaningful on a loaded machine.
double cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

// One evaluation of Q(V, y): each call's V depends on the previous result, so evaluations do not
// overlap in the pipeline — the cost of one call, as in a bisection or Newton iteration (an
// independent stream of calls is ~2.5x cheaper per call on this machine: BM_Q).
double ns_per_Q(const HomogeneousNorm& V, const std::vector<Vector>& ys) {
  double v = 1.0;
  const int reps = 200000;
  const double t0 = cpu_ns();
  for (int k = 0; k < reps; ++k) {
    v = 1.0 + 1e-300 * V.Q(v, ys[k & 1023]);
    benchmark::DoNotOptimize(v);
  }
  return (cpu_ns() - t0) / reps;
}

template <class F>
void timed(benchmark::State& state, double q_ns, F&& body) {
  const double t0 = cpu_ns();
  for (auto _ : state) body();
  const double ns = (cpu_ns() - t0) / state.iterations();
  state.counters["Q_ns"] = q_ns;
  state.counters["Q_evals"] = ns / q_ns;
}

void BM_Q(benchmark::State& state) {  // independent calls: throughput
  const int n = static_cast<int>(state.range(0));
  HomogeneousNorm V(bench_P(n));
  const auto ys = trajectory(n, 1024);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  double v = 1.0;
  timed(state, q, [&] {
    benchmark::DoNotOptimize(V.Q(v, ys[k++ & 1023]));
    v += 1e-12;
  });
}

void BM_QLatency(benchmark::State& state) {  // dependent calls: the unit of the Q_evals counters
  const int n = static_cast<int>(state.range(0));
  HomogeneousNorm V(bench_P(n));
  const auto ys = trajectory(n, 1024);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  double v = 1.0;
  timed(state, q, [&] {
    v = 1.0 + 1e-300 * V.Q(v, ys[k++ & 1023]);
    benchmark::DoNotOptimize(v);
  });
}

void BM_Norm(benchmark::State& state) {  // cold start
  const int n = static_cast<int>(state.range(0));
  HomogeneousNorm V(bench_P(n));
  auto ys = trajectory(n, 1024);
  std::mt19937_64 rng(1);
  std::shuffle(ys.begin(), ys.end(), rng);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  timed(state, q, [&] { benchmark::DoNotOptimize(V(ys[k++ & 1023])); });
}

void BM_NormWarm(benchmark::State& state) {  // from the previous sample's V
  const int n = static_cast<int>(state.range(0));
  HomogeneousNorm V(bench_P(n));
  const auto ys = trajectory(n, 1024);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  double prev = V(ys[0]);
  timed(state, q, [&] {
    const std::size_t i = k++ & 1023;
    prev = V.evaluate(ys[i], i == 0 ? 0.0 : prev);
    benchmark::DoNotOptimize(prev);
  });
}

struct NullObserver : Observer {
  double acc = 0;
  void on_sample(int, const Sample& s) override { acc += s.u; }
};

// The measurements y = x + w the delayed HOSMC sees in the paper's Section 6 run (2001 samples,
// noise-dominated after the transient): the norm's input in the sweep benchmark.
std::vector<Vector> paper_loop_measurements() {
  struct Recorder : Observer {
    std::vector<Vector> ys;
    void on_sample(int loop, const Sample& s) override {
      if (loop == 0) ys.push_back(s.y);
    }
  } rec;
  SignalGenerator sig(test::paper_signals(), 3, 1);
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  SimulationSpec spec;  // h = 5e-3, T = 10, Euler
  Vector x0(3);
  x0 << 0.1, 1, 3;
  Simulator sim(spec, x0, sig, {&d});
  sim.run(rec);
  return rec.ys;
}

void BM_NormPaperLoop(
    benchmark::State& state) {  // the closed loop's inputs, warm as the controllers
  HomogeneousNorm V(test::paper_P());
  const auto ys = paper_loop_measurements();
  const double q = ns_per_Q(V, trajectory(3, 1024));
  std::size_t i = 0;
  double prev = 0.0;
  timed(state, q, [&] {
    prev = V.evaluate(ys[i], prev);
    benchmark::DoNotOptimize(prev);
    if (++i == ys.size()) i = 0, prev = 0.0;
  });
}

void BM_NormPaperLoopPair(benchmark::State& state) {  // two loops' norms, evaluate_pair
  HomogeneousNorm V(test::paper_P());
  const auto ys = paper_loop_measurements();
  const double q = ns_per_Q(V, trajectory(3, 1024));
  const std::size_t shift = ys.size() / 2;
  std::size_t i = 0;
  double a = 0.0, b = 0.0;
  timed(state, q, [&] {
    HomogeneousNorm::evaluate_pair(V, ys[i], a, a, V, ys[(i + shift) % ys.size()], b, b);
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
    if (++i == ys.size()) i = 0, a = b = 0.0;
  });
  state.counters["per_norm_Q_evals"] = state.counters["Q_evals"] / 2;
}

void BM_NormPaperLoopBatch(benchmark::State& state) {  // range(0) loops' norms, one vector
  const int lanes = static_cast<int>(state.range(0));
  HomogeneousNorm V(test::paper_P());
  const auto ys = paper_loop_measurements();
  const double q = ns_per_Q(V, trajectory(3, 1024));
  const std::size_t m = ys.size();
  std::size_t i = 0;
  double v[4] = {0, 0, 0, 0};
  detail::NormJob jobs[4];
  timed(state, q, [&] {
    for (int l = 0; l < 4; ++l)
      jobs[l] = detail::NormJob{&V, ys[(i + l * m / 4) % m].data(), v[l], &v[l]};
    HomogeneousNorm::evaluate_batch(jobs, 4);
    benchmark::DoNotOptimize(v);
    if (++i == m) i = 0, v[0] = v[1] = v[2] = v[3] = 0.0;
  });
  state.counters["per_norm_Q_evals"] = state.counters["Q_evals"] / lanes;
}

void BM_NormBisectionToolbox(benchmark::State& state) {  // the toolbox's |Q| ≤ 1e-6, ≤ 20 steps
  const int n = static_cast<int>(state.range(0));
  HomogeneousNorm V(bench_P(n), NormOptions{NormMethod::kBisection, 1e-6, 20});
  const auto ys = trajectory(n, 1024);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  timed(state, q, [&] { benchmark::DoNotOptimize(V(ys[k++ & 1023])); });
}

void BM_DelayedStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Matrix P = bench_P(n);
  DelayedHosmc c(DelayedHosmcParams{
      .gains = {Vector::Constant(n, -1.0), P}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  HomogeneousNorm V(P);
  const auto ys = trajectory(n, 1024);
  const double q = ns_per_Q(V, ys);
  std::size_t k = 0;
  timed(state, q, [&] {
    const std::size_t i = k++ & 1023;
    if (i == 0) c.reset();
    benchmark::DoNotOptimize(c.step(i * 5e-3, ys[i]).u);
  });
}

// The paper's Section 6 loop: signals (muparser), noise, both ILF controllers, Euler.
void BM_PaperClosedLoopStep(benchmark::State& state) {
  SignalGenerator sig(test::paper_signals(), 3, 1);
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  Hosmc h(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
  SimulationSpec spec;
  spec.duration = 1e9 * spec.step;
  Vector x0(3);
  x0 << 0.1, 1, 3;
  Simulator sim(spec, x0, sig, {&d, &h});
  NullObserver obs;
  HomogeneousNorm V(test::paper_P());
  const double q = ns_per_Q(V, trajectory(3, 1024));
  timed(state, q, [&] { sim.step(obs); });
  state.counters["steps_per_s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_Q)->Arg(3)->Arg(6)->Arg(10);
BENCHMARK(BM_QLatency)->Arg(3)->Arg(6)->Arg(10);
BENCHMARK(BM_Norm)->Arg(3)->Arg(6)->Arg(10);
BENCHMARK(BM_NormWarm)->Arg(3)->Arg(6)->Arg(10);
BENCHMARK(BM_NormPaperLoop);
BENCHMARK(BM_NormPaperLoopPair);
BENCHMARK(BM_NormPaperLoopBatch)->Arg(2)->Arg(4);
BENCHMARK(BM_NormBisectionToolbox)->Arg(3);
BENCHMARK(BM_DelayedStep)->Arg(3);
BENCHMARK(BM_PaperClosedLoopStep);

}  // namespace
}  // namespace dhosmc
