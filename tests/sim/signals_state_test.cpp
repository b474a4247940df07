// State-dependent signals (issue 17): x1…xn in d, δ, w and the lets, and common random numbers
// (every loop sees the same draws at a sample, whatever its state).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../test_util.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/signals.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

using test::vec;

std::string error_of(const SignalSpec& s, int n, bool matched_allowed = false) {
  try {
    SignalGenerator g(s, n, 1, matched_allowed);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StateSignals, ExpressionsSeeTheLoopState) {
  SignalSpec s;
  s.d = "0.3*sign(x2)";
  s.delta = {"x1*x3", "-x2/0.05", "0"};
  s.w = {"0", "0.5*x3", "0"};
  SignalGenerator g(s, 3, 7);
  ASSERT_TRUE(g.state_dependent());
  EXPECT_EQ(g.state_key(), "signals.d");
  EXPECT_FALSE(g.deterministic());  // no record by time alone
  const StageTimes one{1, 0.0};
  double d;
  StateVector delta, w;
  g.begin_sample(0.0, one);
  g.disturbances(0, vec({2.0, -4.0, 3.0}), d, delta);
  EXPECT_EQ(d, -0.3);
  EXPECT_EQ(delta, vec({6.0, 80.0, 0.0}));
  g.disturbances(0, vec({2.0, 1e-300, 3.0}), d, delta);
  EXPECT_EQ(d, 0.3);
  g.disturbances(0, vec({2.0, 0.0, 3.0}), d, delta);
  EXPECT_EQ(d, 0.0);
  g.noise(vec({0.0, 0.0, -8.0}), w);
  EXPECT_EQ(w, vec({0.0, 0.0, 0.0}) + vec({0.0, -4.0, 0.0}));
}

TEST(StateSignals, CoulombFrictionStopsADoubleIntegratorByHand) {
  // ẋ1 = x2, ẋ2 = d = −0.3 sign(x2), u = 0, explicit Euler with h = 0.01 from x = (0, 1):
  // x2 = 1 − 0.3 t until it reaches 0 at t = 10/3, then it stays within 0.3 h of 0.
  SignalSpec s;
  s.d = "-0.3*sign(x2)";
  SignalGenerator g(s, 2, 1);
  const double h = 0.01;
  const StageTimes euler{1, h};
  StateVector x(2), delta;
  x << 0.0, 1.0;
  for (int k = 0; k < 500; ++k) {
    const double t = k * h;
    if (t < 3.3) {
      EXPECT_NEAR(x[1], 1.0 - 0.3 * t, 1e-12) << "t = " << t;
    }
    if (t > 3.34) {
      EXPECT_LE(std::abs(x[1]), 0.3 * h * (1 + 1e-9)) << "t = " << t;
    }
    double d;
    g.begin_sample(t, euler);
    g.disturbances(0, x, d, delta);
    EXPECT_EQ(std::abs(d), x[1] == 0.0 ? 0.0 : 0.3);
    x[0] += h * x[1];
    x[1] += h * d;
  }
}

TEST(StateSignals, LetsMayUseTheStateAndStageTimesMatchTheSimulator) {
  SignalSpec s;
  s.let = {"v = x2 - t"};
  s.d = "v*v";
  SignalGenerator g(s, 2, 1);
  EXPECT_EQ(g.state_key(), "signals.let[0]");
  const StageTimes rk4{5, 0.5 * 0.01 / 2};  // rk4 with 2 substeps at h = 0.01
  const double t = 0.37;
  g.begin_sample(t, rk4);
  for (int i = 0; i < rk4.count; ++i) {
    double d;
    StateVector delta;
    g.disturbances(i, vec({0.0, 1.5}), d, delta);
    const double v = 1.5 - rk4.at(t, i);
    EXPECT_EQ(d, v * v) << "stage " << i;
  }
}

TEST(StateSignals, StateBeyondTheOrderIsRefusedNamingTheKey) {
  SignalSpec s;
  s.d = "x4";
  EXPECT_NE(error_of(s, 3).find("signals.d uses x4 but the plant has order 3"), std::string::npos)
      << error_of(s, 3);
  s.d = "0";
  s.delta = {"0", "2*x0", "0"};
  EXPECT_NE(error_of(s, 3).find("signals.delta[1] uses x0"), std::string::npos) << error_of(s, 3);
  s.delta = {};
  s.w = {"0", "0", "sin(x12)"};
  EXPECT_NE(error_of(s, 3).find("signals.w[2] uses x12 but the plant has order 3"),
            std::string::npos);
  s.w = {};
  s.let = {"v = x3"};
  EXPECT_NE(error_of(s, 2).find("signals.let[0] uses x3 but the plant has order 2"),
            std::string::npos);
  s.let = {"x1 = t"};
  EXPECT_NE(error_of(s, 3).find("reserved for the state"), std::string::npos) << error_of(s, 3);
  s.let = {"x7 = t"};
  EXPECT_NE(error_of(s, 3).find("signals.let[0]"), std::string::npos);
  // Names that only contain x are not state components.
  s.let = {"xa = 2", "max2 = 1"};
  s.d = "xa + max2 + 1e5*exp(-t)";
  EXPECT_EQ(error_of(s, 3), "");
  EXPECT_FALSE(SignalGenerator(s, 3, 1).state_dependent());
}

TEST(StateSignals, TwoLoopsWithDifferentStatesGetTheSameDraws) {
  // sign(x) flips the draw exactly, so equality is exact whatever the state.
  SignalSpec s;
  s.d = "sign(x1)*randn()";
  s.w = {"rand()", "sign(x2)*rand()"};
  SignalGenerator g(s, 2, 11);
  const StageTimes stages{3, 0.001};
  const StateVector xa = vec({0.5, -2.0}), xb = vec({-7.0, 3.0});
  double da, db;
  StateVector delta, wa, wb;
  double previous_w0 = -1.0;
  for (int k = 0; k < 50; ++k) {
    g.begin_sample(k * 0.003, stages);
    g.noise(xa, wa);
    g.noise(xb, wb);
    EXPECT_EQ(wa[0], wb[0]);
    EXPECT_EQ(wa[1], -wb[1]);
    EXPECT_NE(wa[0], -wa[1]);       // two draws, not one
    EXPECT_NE(wa[0], previous_w0);  // fresh at each sample
    previous_w0 = wa[0];
    double stage0 = 0.0;
    for (int i = 0; i < stages.count; ++i) {
      g.disturbances(i, xa, da, delta);
      g.disturbances(i, xb, db, delta);
      EXPECT_EQ(db, -da);
      // RK4 evaluates the midpoint twice, at two states: the same draw.
      g.disturbances(i, xa + xb, db, delta);
      EXPECT_EQ(db, -da);
      if (i == 0) stage0 = da;
      if (i > 0) {
        EXPECT_NE(da, stage0);  // each stage its own draw
      }
    }
  }
}

TEST(StateSignals, DrawsComeFromTheSeededGeneratorInOrder) {
  // One loop, one stage, d = rand() + 0·x1: the k-th sample's d is the k-th uniform of the seed,
  // and w's draws are separate from d's (w = rand() is not d).
  SignalSpec s;
  s.d = "rand() + 0*x1";
  s.w = {"rand()"};
  SignalGenerator g(s, 1, 99);
  Rng ref(99);
  const StageTimes one{1, 0.0};
  for (int k = 0; k < 20; ++k) {
    double d;
    StateVector delta, w;
    g.begin_sample(k * 0.1, one);
    g.disturbances(0, vec({3.0}), d, delta);
    g.noise(vec({3.0}), w);
    EXPECT_EQ(d, ref.uniform());
    EXPECT_EQ(w[0], ref.uniform());
  }
  // reseed: the same realization again.
  g.reseed(99);
  Rng again(99);
  double d;
  StateVector delta;
  g.begin_sample(0.0, one);
  g.disturbances(0, vec({-1.0}), d, delta);
  EXPECT_EQ(d, again.uniform());
}

TEST(StateSignals, ALetDrawIsSharedByDAndW) {
  SignalSpec s;
  s.let = {"r = rand()"};
  s.d = "r*sign(x1)";
  s.w = {"r"};
  SignalGenerator g(s, 1, 3);
  const StageTimes two{2, 0.5};
  double d, d1;
  StateVector delta, w;
  g.begin_sample(1.0, two);
  g.disturbances(0, vec({2.0}), d, delta);
  g.noise(vec({-5.0}), w);
  EXPECT_EQ(d, w[0]);
  g.disturbances(1, vec({2.0}), d1, delta);
  EXPECT_NE(d1, d);  // stage 1 has its own draw of r
}

TEST(StateSignals, StateIndependentCallsAreRefusedForStateSignals) {
  SignalSpec s;
  s.d = "0.3*sign(x2)";
  SignalGenerator g(s, 3, 1);
  double d;
  StateVector delta, w;
  try {
    g.disturbances(0.0, d, delta);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("signals.d uses the plant state"), std::string::npos);
  }
  EXPECT_THROW(g.noise(w), InputError);
}

TEST(StateSignals, MatchedDeltaOnlyWhenAllowed) {
  SignalSpec s;
  s.delta = {"0", "0.5*x1 + 1"};  // δ_n = 1 at x = 0
  EXPECT_NE(error_of(s, 2).find("signals.delta[1]"), std::string::npos);
  EXPECT_EQ(error_of(s, 2, true), "");
  SignalSpec at_zero;
  at_zero.delta = {"0", "x1*x2"};  // zero at x = 0: refused at load all the same
  EXPECT_NE(error_of(at_zero, 2).find("signals.delta[1]"), std::string::npos);
  SignalGenerator g(s, 2, 1, true);
  double d;
  StateVector delta;
  g.begin_sample(0.0, StageTimes{1, 0.0});
  g.disturbances(0, vec({4.0, 0.0}), d, delta);
  EXPECT_EQ(delta, vec({0.0, 3.0}));
  // The state-independent path too.
  SignalSpec c;
  c.delta = {"0", "cos(t)"};
  EXPECT_NE(error_of(c, 2).find("signals.delta[1]"), std::string::npos);
  SignalGenerator h(c, 2, 1, true);
  h.disturbances(0.0, d, delta);
  EXPECT_EQ(delta, vec({0.0, 1.0}));
}

TEST(StateSignals, StateIndependentSignalsKeepTheirDrawSequence) {
  // Accepting x in the grammar changes nothing for signals in t: the same draws as the seed's.
  SignalSpec s;
  s.d = "rand()";
  s.w = {"randn()", "rand()"};
  SignalGenerator g(s, 2, 5);
  EXPECT_FALSE(g.state_dependent());
  EXPECT_EQ(g.state_key(), "");
  Rng ref(5);
  for (int k = 0; k < 10; ++k) {
    double d;
    StateVector delta, w;
    g.disturbances(k * 0.1, d, delta);
    g.noise(w);
    EXPECT_EQ(d, ref.uniform());
    EXPECT_EQ(w[0], ref.normal());
    EXPECT_EQ(w[1], ref.uniform());
  }
}

}  // namespace
}  // namespace dhosmc
