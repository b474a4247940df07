#include "dhosmc/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "../test_util.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

TEST(Simulator, EulerIsExactlyTheFormulaOfSection6) {
  SignalGenerator sig(test::paper_signals(), 3, 42);
  LinearFeedback c(test::paper_K() * 0.01);
  SimulationSpec spec;
  spec.duration = 0.05;
  Simulator sim(spec, test::paper_x0(), sig, {&c});
  test::Recorder rec;
  sim.run(rec);
  const auto& rows = rec.loops[0];
  ASSERT_EQ(rows.size(), 11u);
  const Matrix A = shift_matrix(3);
  const Vector b = input_vector(3);
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const double t = rows[k].t;
    EXPECT_DOUBLE_EQ(t, k * 5e-3);
    Vector delta(3);
    delta << 0.03 * std::sin(3 * t), 0.05 * std::cos(5 * t), 0;
    const Vector expected =
        rows[k].x + 5e-3 * (A * rows[k].x + b * (rows[k].u + std::sin(10 * t)) + delta);
    EXPECT_LE((rows[k + 1].x - expected).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(rows[k].u, (test::paper_K() * 0.01).dot(rows[k].y));
    const Vector w = rows[k].y - rows[k].x;
    EXPECT_TRUE((w.array() >= 0).all() && (w.array() < 0.1).all());
  }
}

TEST(Simulator, Rk4IsExactForTheSampledChainWithLinearFeedback) {
  // Zero-order hold: x_{k+1} = Φ x_k + Γ (u_k + d), Φ = Σ A^j h^j/j!, Γ = Σ A^j h^{j+1}/(j+1)! b
  // (A nilpotent: finite sums). RK4's polynomial matches e^{Mh} through M⁴, exact for n + 1 ≤ 5.
  const int n = 3;
  const double h = 0.01;
  SignalSpec s;
  s.d = "0.7";
  SignalGenerator sig(s, n, 1);
  Vector K(3);
  K << -6, -11, -6;
  LinearFeedback c(K);
  SimulationSpec spec;
  spec.step = h;
  spec.duration = 1.0;
  spec.method = Method::kRk4;
  Simulator sim(spec, test::paper_x0(), sig, {&c});
  test::Recorder rec;
  sim.run(rec);
  const Matrix A = shift_matrix(n);
  Matrix Phi = Matrix::Zero(n, n), Ak = Matrix::Identity(n, n);
  Vector Gamma = Vector::Zero(n);
  double fact = 1;
  for (int j = 0; j < n; ++j) {
    Phi += Ak * std::pow(h, j) / fact;
    Gamma += Ak * input_vector(n) * std::pow(h, j + 1) / (fact * (j + 1));
    Ak = Ak * A;
    fact *= j + 1;
  }
  Vector x = test::paper_x0();
  for (const auto& row : rec.loops[0]) {
    EXPECT_LE((row.x - x).norm(), 1e-12 * (1 + x.norm()));
    x = Phi * x + Gamma * (K.dot(x) + 0.7);
  }
}

TEST(Simulator, Rk4ConvergesWithOrderFourInTheSubsteps) {
  SignalSpec s;
  s.d = "sin(3*t) + cos(7*t)";
  s.delta = {"0.5*cos(2*t)", "sin(t)", "0"};
  auto final_state = [&](int substeps) {
    SignalGenerator sig(s, 3, 1);
    Vector K(3);
    K << -6, -11, -6;
    LinearFeedback c(K);
    SimulationSpec spec;
    spec.step = 0.1;
    spec.duration = 2.0;
    spec.method = Method::kRk4;
    spec.substeps = substeps;
    Simulator sim(spec, test::paper_x0(), sig, {&c});
    test::Recorder rec;
    sim.run(rec);
    return Vector(rec.loops[0].back().x);
  };
  const Vector ref = final_state(256);
  const double e1 = (final_state(2) - ref).norm(), e2 = (final_state(4) - ref).norm();
  const double order = std::log2(e1 / e2);
  EXPECT_GT(order, 3.6);
  EXPECT_LT(order, 4.4);
}

// A replay of the signals at stage_times (the sweep's certificate curves) draws exactly what the
// runs draw: d = rand() + t takes one draw per disturbances() call, so one call too many or too
// few at any sample shifts every later d.
TEST(Simulator, StageTimesAreTheTimesOfItsDisturbanceCalls) {
  for (const Method method : {Method::kEuler, Method::kRk4})
    for (const int substeps : {1, 3}) {
      SignalSpec s;
      s.d = "rand() + t";
      SimulationSpec spec;
      spec.duration = 0.05;
      spec.method = method;
      spec.substeps = substeps;
      SignalGenerator sig(s, 3, 7), replay(s, 3, 7);
      LinearFeedback c(test::paper_K() * 0.01);
      Simulator sim(spec, test::paper_x0(), sig, {&c});
      test::Recorder rec;
      sim.run(rec);
      const StageTimes stages = stage_times(spec);
      EXPECT_EQ(stages.count, method == Method::kRk4 ? 2 * substeps + 1 : substeps);
      // The stages tile the sample: the one after euler's last, rk4's last, is at t + h.
      const int last = method == Method::kRk4 ? stages.count - 1 : stages.count;
      EXPECT_NEAR(stages.at(0.0, last), spec.step, 1e-15);
      const auto& rows = rec.loops[0];
      ASSERT_EQ(static_cast<std::int64_t>(rows.size()), step_count(spec) + 1);
      std::int64_t calls = 0;
      StateVector delta(3);
      for (std::size_t k = 0; k < rows.size(); ++k) {
        double d = 0;
        replay.disturbances(rows[k].t, d, delta), ++calls;
        ASSERT_EQ(d, rows[k].d) << "sample " << k << ", substeps " << substeps;
        if (k + 1 == rows.size()) break;
        for (int i = 1; i < stages.count; ++i)
          replay.disturbances(stages.at(rows[k].t, i), d, delta), ++calls;
      }
      EXPECT_EQ(calls, disturbance_calls(spec));
    }
}

TEST(Simulator, SameSeedSameRunAndEveryControllerSeesTheSameNoise) {
  auto run = [](std::uint64_t seed) {
    SignalGenerator sig(test::paper_signals(), 3, seed);
    DelayedHosmc d(DelayedHosmcParams{
        .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
    Hosmc h(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
    SimulationSpec spec;
    spec.duration = 1.0;
    Simulator sim(spec, test::paper_x0(), sig, {&d, &h});
    test::Recorder rec;
    sim.run(rec);
    return rec;
  };
  const test::Recorder a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.loops.size(), 2u);
  bool differs = false;
  for (int j = 0; j < 2; ++j) {
    ASSERT_EQ(a.loops[j].size(), 201u);
    for (std::size_t k = 0; k < a.loops[j].size(); ++k) {
      ASSERT_EQ(a.loops[j][k].x, b.loops[j][k].x);
      ASSERT_EQ(a.loops[j][k].u, b.loops[j][k].u);
      differs |= a.loops[j][k].u != c.loops[j][k].u;
      const Vector w0 = a.loops[0][k].y - a.loops[0][k].x, wj = a.loops[j][k].y - a.loops[j][k].x;
      EXPECT_LE((w0 - wj).cwiseAbs().maxCoeff(), 1e-15);  // same realization for both
    }
  }
  EXPECT_TRUE(differs);
}

// The lockstep simulator evaluates the ILF controllers' norms together
// (HomogeneousNorm::evaluate_batch): every loop must still be exactly what it is alone, for an odd
// number of ILF loops and with another controller between them.
TEST(Simulator, PairedNormsGiveEachLoopExactlyWhatItGivesAlone) {
  auto make = [](int which) -> std::unique_ptr<Controller> {
    if (which == 0)
      return std::make_unique<DelayedHosmc>(DelayedHosmcParams{
          .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
    if (which == 1)
      return std::make_unique<Hosmc>(
          HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
    if (which == 2) return std::make_unique<LinearFeedback>(test::paper_K() * 0.01);
    return std::make_unique<DelayedHosmc>(DelayedHosmcParams{
        .gains = {test::paper_K(), test::paper_P()}, .chi = 1.3, .eta = 0.05, .step = 5e-3});
  };
  SimulationSpec spec;
  spec.duration = 2.0;
  auto run = [&](const std::vector<int>& which) {
    std::vector<std::unique_ptr<Controller>> owned;
    std::vector<Controller*> loops;
    for (int w : which) loops.push_back((owned.push_back(make(w)), owned.back().get()));
    SignalGenerator sig(test::paper_signals(), 3, 7);
    Simulator sim(spec, test::paper_x0(), sig, loops);
    test::Recorder rec;
    sim.run(rec);
    return rec;
  };
  const test::Recorder together = run({0, 2, 1, 3});
  for (int j = 0; j < 4; ++j) {
    const test::Recorder alone = run({std::vector<int>{0, 2, 1, 3}[j]});
    ASSERT_EQ(together.loops[j].size(), alone.loops[0].size());
    for (std::size_t k = 0; k < alone.loops[0].size(); ++k) {
      ASSERT_EQ(together.loops[j][k].x, alone.loops[0][k].x) << "loop " << j << " sample " << k;
      ASSERT_EQ(together.loops[j][k].u, alone.loops[0][k].u) << "loop " << j << " sample " << k;
    }
  }
}

// Two simulators in lockstep (step_lockstep: one norm batch for both, here 3 + 2 ILF loops) give
// each of their loops exactly what it gets alone, also when one run is shorter than the other and
// when a loop diverges early.
TEST(Simulator, LockstepRunsAreExactlyTheRunsAlone) {
  auto delayed = [] {
    return std::make_unique<DelayedHosmc>(DelayedHosmcParams{
        .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  };
  auto hosmc = [] {
    return std::make_unique<Hosmc>(
        HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
  };
  struct Run {
    std::vector<std::unique_ptr<Controller>> owned;
    std::unique_ptr<SignalGenerator> sig;
    std::unique_ptr<Simulator> sim;
    test::Recorder rec;
  };
  auto make = [&](int which, Run& r) {
    SimulationSpec spec;
    spec.duration = which == 0 ? 2.0 : 1.3;
    spec.divergence_limit = 50.0;
    r.owned.clear();
    r.owned.push_back(delayed());
    r.owned.push_back(hosmc());
    if (which == 0) {
      r.owned.push_back(std::make_unique<LinearFeedback>(Vector::Ones(3) * 5.0));  // diverges
      r.owned.push_back(delayed());
    }
    std::vector<Controller*> loops;
    for (auto& c : r.owned) loops.push_back(c.get());
    r.sig = std::make_unique<SignalGenerator>(test::paper_signals(), 3, 11 + which);
    r.sim = std::make_unique<Simulator>(spec, test::paper_x0(), *r.sig, loops);
  };
  Run a, b, a_alone, b_alone;
  make(0, a);
  make(1, b);
  make(0, a_alone);
  make(1, b_alone);
  std::vector<detail::NormJob> jobs;
  while (step_lockstep(*a.sim, a.rec, *b.sim, b.rec, jobs)) {
  }
  a_alone.sim->run(a_alone.rec);
  b_alone.sim->run(b_alone.rec);
  EXPECT_TRUE(a.sim->status()[2].diverged);
  EXPECT_FALSE(a.sim->status()[0].diverged);
  for (auto [together, alone] : {std::pair{&a, &a_alone}, std::pair{&b, &b_alone}}) {
    ASSERT_EQ(together->rec.loops.size(), alone->rec.loops.size());
    for (std::size_t j = 0; j < alone->rec.loops.size(); ++j) {
      ASSERT_EQ(together->rec.loops[j].size(), alone->rec.loops[j].size()) << "loop " << j;
      for (std::size_t k = 0; k < alone->rec.loops[j].size(); ++k) {
        ASSERT_EQ(together->rec.loops[j][k].x, alone->rec.loops[j][k].x) << j << " " << k;
        ASSERT_EQ(together->rec.loops[j][k].u, alone->rec.loops[j][k].u) << j << " " << k;
      }
    }
  }
  EXPECT_EQ(a.rec.loops[0].size(), 401u);
  EXPECT_EQ(b.rec.loops[0].size(), 261u);
}

TEST(Simulator, ReportsDivergenceWithItsTime) {
  SignalGenerator sig(SignalSpec{}, 3, 1);
  LinearFeedback unstable(Vector::Ones(3));
  Vector K(3);
  K << -6, -11, -6;
  LinearFeedback stable(K);
  SimulationSpec spec;
  spec.duration = 100.0;
  spec.divergence_limit = 1e3;
  Simulator sim(spec, test::paper_x0(), sig, {&unstable, &stable});
  test::Recorder rec;
  const auto& st = sim.run(rec);
  EXPECT_TRUE(st[0].diverged);
  EXPECT_GT(st[0].time, 0.0);
  EXPECT_LT(st[0].time, 100.0);
  EXPECT_FALSE(st[1].diverged);
  for (const auto& row : rec.loops[0]) EXPECT_TRUE(row.x.allFinite());
  EXPECT_EQ(rec.loops[1].size(), 20001u);  // the stable loop ran to the end
}

TEST(Simulator, RejectsBadSettings) {
  SignalGenerator sig(SignalSpec{}, 3, 1);
  LinearFeedback c(Vector::Zero(3));
  SimulationSpec spec;
  spec.step = 0;
  EXPECT_THROW(Simulator(spec, test::paper_x0(), sig, {&c}), dhosmc::InputError);
  spec = SimulationSpec{};
  spec.duration = -1;
  EXPECT_THROW(Simulator(spec, test::paper_x0(), sig, {&c}), dhosmc::InputError);
  spec = SimulationSpec{};
  EXPECT_THROW(Simulator(spec, Vector::Zero(2), sig, {&c}), dhosmc::InputError);
}

TEST(Signals, MismatchedPerturbationMustNotBeMatched) {
  SignalSpec s;
  s.delta = {"0", "0", "0.1*sin(t)"};
  EXPECT_THROW(SignalGenerator(s, 3, 1), dhosmc::InputError);
  s.delta = {"0", "0"};
  EXPECT_THROW(SignalGenerator(s, 3, 1), dhosmc::InputError);
  s.delta = {};
  s.d = "sin(10*t";
  EXPECT_THROW(SignalGenerator(s, 3, 1), dhosmc::InputError);
  s.d = "sin(10*tau)";
  try {
    SignalGenerator g(s, 3, 1);
    FAIL();
  } catch (const dhosmc::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("signals.d"), std::string::npos);
  }
}

TEST(Signals, RandomDrawsAreUniformAndNormal) {
  SignalSpec s;
  s.d = "randn()";
  s.w = {"rand()", "rand()"};
  SignalGenerator g(s, 2, 99);
  double sum_u = 0, sum_u2 = 0, sum_n = 0, sum_n2 = 0;
  const int N = 100000;
  StateVector delta, w;
  for (int k = 0; k < N; ++k) {
    double d;
    g.disturbances(k, d, delta);
    g.noise(w);
    sum_u += w[0];
    sum_u2 += w[0] * w[0];
    sum_n += d;
    sum_n2 += d * d;
    ASSERT_NE(w[0], w[1]);  // independent draw per component
  }
  EXPECT_NEAR(sum_u / N, 0.5, 0.005);
  EXPECT_NEAR(sum_u2 / N - 0.25, 1.0 / 12, 0.003);
  EXPECT_NEAR(sum_n / N, 0.0, 0.01);
  EXPECT_NEAR(sum_n2 / N, 1.0, 0.02);
}

TEST(Signals, LetGivesOneSharedDrawAndScalesMultiply) {
  SignalSpec s;
  s.let = {"r = rand()", "r2 = 2*r"};
  s.w = {"0.1*r", "0.05*r2", "0.1*r"};
  s.w_scale = 3.0;
  SignalGenerator g(s, 3, 5);
  StateVector delta, w;
  double d;
  for (int k = 0; k < 100; ++k) {
    g.disturbances(k, d, delta);
    g.noise(w);
    EXPECT_EQ(w[0], w[1]);
    EXPECT_EQ(w[0], w[2]);
    EXPECT_GE(w[0], 0.0);
    EXPECT_LT(w[0], 0.3);
  }
  s.let = {"t = 1"};
  EXPECT_THROW(SignalGenerator(s, 3, 1), dhosmc::InputError);
}

// Replaying the recorded d, δ (and deterministic lets) gives every realization exactly what
// evaluating the expressions gives; times that differ from the record are evaluated.
TEST(Signals, RecordedDisturbancesReplayExactly) {
  SignalSpec s = test::paper_signals();
  s.let = {"ramp = 2*t"};
  s.d = "sin(10*t) + ramp";
  s.w = {"0.1*rand() + ramp", "0.1*rand()", "0.1*rand()"};
  SignalGenerator plain(s, 3, 1), replay(s, 3, 1);
  ASSERT_TRUE(replay.deterministic());
  replay.record_deterministic(50);
  StateVector d1, d2, w1, w2;
  double a, b;
  for (std::uint64_t seed : {3u, 4u, 5u}) {
    plain.reseed(seed);
    replay.reseed(seed);
    for (int k = 0; k < 80; ++k) {  // past the record's end, and one time off the record
      const double t = (seed == 5 && k == 7) ? 0.123 : k * 5e-3;
      plain.disturbances(t, a, d1);
      replay.disturbances(t, b, d2);
      plain.noise(w1);
      replay.noise(w2);
      ASSERT_EQ(a, b) << "t = " << t;
      ASSERT_EQ(d1, d2);
      ASSERT_EQ(w1, w2);
    }
  }
  EXPECT_EQ(replay.replayed(), 50u + 49u);  // seeds 4 and 5 within the record, but t = 0.123
  // Anything random in d, δ or a let: nothing is recorded.
  s = test::paper_signals();
  s.let = {"a = rand()"};
  EXPECT_FALSE(SignalGenerator(s, 3, 1).deterministic());
  s.let.clear();
  s.d = "randn()";
  EXPECT_FALSE(SignalGenerator(s, 3, 1).deterministic());
}

}  // namespace
}  // namespace dhosmc
