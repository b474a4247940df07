// Hot paths allocate nothing: this binary replaces malloc & co. and counts calls made while a
// counting scope is open (glibc's __libc_* functions do the work).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <vector>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/control/classics.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/differentiator.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/control/output_feedback.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

TEST(NoAllocation, TheCounterSeesAllocations) {
  test::CountingScope scope;
  std::vector<double>* v = new std::vector<double>(100);
  delete v;
  Vector e = Vector::Ones(5);  // Eigen's heap vector goes through malloc
  EXPECT_GE(scope.count(), 3);
}

TEST(NoAllocation, HomogeneousNormEvaluation) {
  HomogeneousNorm V(test::paper_P());
  std::mt19937_64 rng(1);
  std::vector<Vector> ys;
  for (int k = 0; k < 100; ++k) ys.push_back(test::random_direction(3, rng) * (k + 1e-3));
  double acc = 0;
  {
    test::CountingScope scope;
    for (const Vector& y : ys) acc += V(y) + V.evaluate(y, 1.0) + V.Q(1.0, y);
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_GT(acc, 0);
}

// Both ILF laws' steps, for each discretization whose step has its own code: explicit (the
// paper's) and consistent (the implicit solve of s, then u).
class ControllerSteps : public ::testing::TestWithParam<IlfDiscretization> {};

TEST_P(ControllerSteps, AllocateNothing) {
  const IlfDiscretization disc = GetParam();
  DelayedHosmc d(DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                    .chi = 1.1,
                                    .eta = 0.1,
                                    .discretization = disc,
                                    .step = 5e-3});
  Hosmc h(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                      .v_min = 0.1,
                      .discretization = disc,
                      .step = 5e-3});
  std::mt19937_64 rng(2);
  std::vector<Vector> ys;
  for (int k = 0; k < 200; ++k) ys.push_back(test::random_direction(3, rng) * std::exp(-0.05 * k));
  double acc = 0;
  {
    test::CountingScope scope;
    for (std::size_t k = 0; k < ys.size(); ++k)
      acc += d.step(k * 5e-3, ys[k]).u + h.step(k * 5e-3, ys[k]).u;
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

INSTANTIATE_TEST_SUITE_P(NoAllocation, ControllerSteps,
                         ::testing::Values(IlfDiscretization::kExplicit,
                                           IlfDiscretization::kConsistent),
                         [](const ::testing::TestParamInfo<IlfDiscretization>& info) {
                           return info.param == IlfDiscretization::kExplicit ? "Explicit"
                                                                             : "Consistent";
                         });

TEST(NoAllocation, ClassicsDifferentiatorAndOutputFeedbackSteps) {
  LevantDifferentiator diff(LevantParams{.order = 5, .input_order = 3}, 1e-3);
  SuperTwisting st(SuperTwistingParams{.c = Vector::Ones(3), .L = 2.0, .step = 5e-3});
  QuasiContinuous qc(QuasiContinuousParams{.r = 3, .alpha = 10.0});
  Vector c2 = Vector::Ones(2);
  Twisting tw(TwistingParams{});
  const LevantParams op{.order = 2, .L = 2.0};
  OutputFeedback of(std::make_unique<DelayedHosmc>(
                        DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                           .chi = 1.1,
                                           .eta = 0.1,
                                           .discretization = IlfDiscretization::kSemiImplicit,
                                           .step = 5e-3}),
                    op, 5e-3);
  Hosmc si(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                       .v_min = 0.1,
                       .v_max = 1e300,
                       .discretization = IlfDiscretization::kSemiImplicit,
                       .step = 5e-3});
  std::mt19937_64 rng(4);
  std::vector<Vector> ys;
  for (int k = 0; k < 200; ++k) ys.push_back(test::random_direction(3, rng) * std::exp(-0.05 * k));
  Vector y2(2);
  double acc = 0;
  {
    test::CountingScope scope;
    for (std::size_t k = 0; k < ys.size(); ++k) {
      const double t = k * 5e-3;
      diff.update(std::sin(t), 0.1);
      acc += diff.estimate()[2];
      acc += st.step(t, ys[k]).u + qc.step(t, ys[k]).u + of.step(t, ys[k]).u + si.step(t, ys[k]).u;
      y2 = ys[k].head(2);
      acc += tw.step(t, y2).u;
    }
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

struct NullObserver : Observer {
  double acc = 0;
  void on_sample(int, const Sample& s) override { acc += s.u; }
};

TEST(NoAllocation, SimulatorStepWithSignalsAndBothIlfControllers) {
  for (Method method : {Method::kEuler, Method::kRk4}) {
    SignalSpec s;
    s.d = "sin(10*t)";
    s.delta = {"0.03*sin(3*t)", "0.05*cos(5*t)", "0"};
    s.w = {"0.1*rand()", "0.1*rand()", "0.1*randn()"};
    SignalGenerator sig(s, 3, 1);
    DelayedHosmc d(DelayedHosmcParams{
        .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
    Hosmc h(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
    SimulationSpec spec;
    spec.method = method;
    spec.substeps = 2;
    Vector x0(3);
    x0 << 0.1, 1, 3;
    Simulator sim(spec, x0, sig, {&d, &h});
    NullObserver obs;
    for (int k = 0; k < 5; ++k) sim.step(obs);  // warm up
    {
      test::CountingScope scope;
      for (int k = 0; k < 1000; ++k) ASSERT_TRUE(sim.step(obs));
      EXPECT_EQ(scope.count(), 0);
    }
  }
}

TEST(NoAllocation, LockstepStepOfTwoSimulators) {
  DelayedHosmc d1(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  Hosmc h1(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
  DelayedHosmc d2(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  Hosmc h2(HosmcParams{.gains = {test::paper_K(), test::paper_P()}, .v_min = 0.1});
  SignalGenerator s1(test::paper_signals(), 3, 1), s2(test::paper_signals(), 3, 2);
  SimulationSpec spec;
  Simulator a(spec, test::paper_x0(), s1, {&d1, &h1}), b(spec, test::paper_x0(), s2, {&d2, &h2});
  NullObserver oa, ob;
  std::vector<detail::NormJob> jobs;
  jobs.reserve(4);
  for (int k = 0; k < 5; ++k) step_lockstep(a, oa, b, ob, jobs);  // warm up
  test::CountingScope scope;
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(step_lockstep(a, oa, b, ob, jobs));
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace dhosmc
