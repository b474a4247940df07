// One sample of the simulator on the general (non-chain) path: a plant in normal form whose f, g
// and state-dependent d are muparser expressions, and a linear plant in Brunovsky coordinates,
// each with a linear feedback loop and RK4 (the work per sample is the integrator's rhs calls).
#include <benchmark/benchmark.h>

#include "dhosmc/control/baselines.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

struct Sink final : Observer {
  double acc = 0;
  void on_sample(int, const Sample& s) override { acc += s.u; }
};

SimulationSpec long_rk4() {
  SimulationSpec spec;
  spec.step = 1e-3;
  spec.duration = 1e8 * spec.step;  // never reached
  spec.method = Method::kRk4;
  return spec;
}

Vector gains() {
  Vector K(2);
  K << -25.0, -10.0;
  return K;
}

Vector start() {
  Vector x0(2);
  x0 << 0.5, 0.0;
  return x0;
}

// Steps one loop (linear feedback, RK4) on `plant` from x0; range(0) picks d(t) or d(x).
void run_loop(benchmark::State& state, const PlantSpec& plant, const Vector& x0) {
  SignalSpec sig;
  sig.d = state.range(0) ? "0.3*sign(x2)" : "0.5*sin(3*t)";
  SignalGenerator signals(sig, 2, 1);
  LinearFeedback c(gains());
  Simulator sim(long_rk4(), x0, signals, {&c}, plant);
  Sink sink;
  for (auto _ : state) sim.step(sink);
  benchmark::DoNotOptimize(sink.acc);
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The pendulum of examples/pendulum.toml: muparser rounds of f̂, ĝ at the sample and of f, g at
// the RK4 stages, and d at every stage.
void BM_NormalFormStep(benchmark::State& state) {
  PlantSpec plant;
  plant.kind = PlantKind::kNormalForm;
  plant.f = "19.62*sin(x1) - 0.4*x2";
  plant.g = "4";
  plant.f_nominal = "19.62*x1";
  plant.g_nominal = "3.6";
  run_loop(state, plant, start());
}

// The DC motor of examples/dc_motor.toml, given in a rotated basis (T dense).
void BM_LinearPlantStep(benchmark::State& state) {
  Matrix R(2, 2);
  R << 0.8, -0.6, 0.6, 0.8;
  Matrix A(2, 2);
  A << 0, 1, 0, -20;
  Vector b(2);
  b << 0, 40;
  PlantSpec plant;
  plant.kind = PlantKind::kLinear;
  plant.A = R * A * R.transpose();
  plant.b = R * b;
  plant.form = chain_form(plant.A, plant.b);
  run_loop(state, plant, R * start());
}

// Arg 0: d(t) alone (shared by the loops); 1: d(x) (evaluated per loop and stage).
BENCHMARK(BM_NormalFormStep)->Arg(0)->Arg(1);
BENCHMARK(BM_LinearPlantStep)->Arg(0)->Arg(1);

}  // namespace
}  // namespace dhosmc
