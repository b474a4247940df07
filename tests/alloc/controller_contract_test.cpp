// The contract of the Controller interface, checked for every kind (a typed suite, one case per
// kind and variant): reset() replays bit for bit, step() allocates nothing, a non-finite
// measurement is reported as a non-finite control (the simulator then stops the loop naming it),
// and a controller is refused where its order does not match the plant's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/classics.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/control/output_feedback.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

constexpr double kStep = 5e-3;

HosmcParams hosmc(IlfDiscretization disc) {
  return HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                     .v_min = 0.1,
                     .discretization = disc,
                     .step = kStep};
}

DelayedHosmcParams delayed(IlfDiscretization disc) {
  return DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                            .chi = 1.1,
                            .eta = 0.1,
                            .discretization = disc,
                            .step = kStep};
}

Vector vec(std::initializer_list<double> v) {
  return test::vec<Vector>(v);
}

LevantParams observer() {
  return LevantParams{.order = 2, .L = 5.0};
}

// One type per kind (and variant): make() builds it for the chain of its order().
struct IlfExplicit {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<Hosmc>(hosmc(IlfDiscretization::kExplicit));
  }
};
struct IlfSemiImplicit {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<Hosmc>(hosmc(IlfDiscretization::kSemiImplicit));
  }
};
struct DelayedExplicit {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<DelayedHosmc>(delayed(IlfDiscretization::kExplicit));
  }
};
struct DelayedSemiImplicit {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<DelayedHosmc>(delayed(IlfDiscretization::kSemiImplicit));
  }
};
struct Linear {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<LinearFeedback>(vec({-8, -12, -6}));
  }
};
struct Smc {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<FirstOrderSmc>(4.0, vec({1, 2, 1}));
  }
};
struct SuperTwist {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<SuperTwisting>(
        SuperTwistingParams{.c = vec({1, 2, 1}), .L = 2.0, .step = kStep});
  }
};
struct Twist {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<Twisting>(TwistingParams{.r1 = 5.0, .r2 = 3.0});
  }
};
struct QuasiCont {
  static std::unique_ptr<Controller> make() {
    return std::make_unique<QuasiContinuous>(QuasiContinuousParams{.r = 3, .alpha = 4.0});
  }
};
// Output feedback measures y_1 only (the other entries of y are ignored).
struct DelayedOutputFeedback {
  static constexpr int kMeasured = 1;
  static std::unique_ptr<Controller> make() {
    return std::make_unique<OutputFeedback>(DelayedExplicit::make(), observer(), kStep);
  }
};
struct QuasiContOutputFeedback {
  static constexpr int kMeasured = 1;
  static std::unique_ptr<Controller> make() {
    return std::make_unique<OutputFeedback>(QuasiCont::make(), observer(), kStep);
  }
};

// Bit-for-bit equality, NaN equal to NaN of the same pattern.
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Record {
  std::vector<double> u, V, psi, xhat;
};

/// The controller in closed loop with the chain (LS), Euler at kStep, d = sin 10t, δ = 0, and a
/// deterministic measurement noise: the measurements it saw (so that a replay feeds the same y).
std::vector<Vector> closed_loop_measurements(Controller& c, int samples) {
  const int n = c.order();
  Vector x = Vector::Zero(n);
  x[0] = 0.5;
  if (n > 1) x[1] = -1.0;
  std::vector<Vector> ys;
  for (int k = 0; k < samples; ++k) {
    const double t = k * kStep;
    Vector y = x;
    for (int i = 0; i < n; ++i) y[i] += 1e-3 * std::sin(37.0 * k + 11.0 * i);
    ys.push_back(y);
    const double u = c.step(t, y).u;
    if (!std::isfinite(u)) break;
    Vector dx(n);
    for (int i = 0; i + 1 < n; ++i) dx[i] = x[i + 1];
    dx[n - 1] = u + std::sin(10 * t);
    x += kStep * dx;
  }
  return ys;
}

Record replay(Controller& c, const std::vector<Vector>& ys) {
  Record r;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    const ControlSample s = c.step(static_cast<double>(k) * kStep, ys[k]);
    r.u.push_back(s.u);
    r.V.push_back(s.V);
    r.psi.push_back(s.psi);
    if (s.xhat)
      for (Eigen::Index i = 0; i < s.xhat->size(); ++i) r.xhat.push_back((*s.xhat)[i]);
  }
  return r;
}

void expect_same(const Record& a, const Record& b) {
  ASSERT_EQ(a.u.size(), b.u.size());
  ASSERT_EQ(a.xhat.size(), b.xhat.size());
  for (std::size_t k = 0; k < a.u.size(); ++k) {
    ASSERT_TRUE(same_bits(a.u[k], b.u[k]))
        << "u at sample " << k << ": " << a.u[k] << " vs " << b.u[k];
    ASSERT_TRUE(same_bits(a.V[k], b.V[k])) << "V at sample " << k;
    ASSERT_TRUE(same_bits(a.psi[k], b.psi[k])) << "psi at sample " << k;
  }
  for (std::size_t k = 0; k < a.xhat.size(); ++k)
    ASSERT_TRUE(same_bits(a.xhat[k], b.xhat[k])) << "xhat entry " << k;
}

// The entries of y a kind measures: all but for output feedback.
template <class Kind>
int measured(const Controller& c) {
  if constexpr (requires { Kind::kMeasured; })
    return Kind::kMeasured;
  else
    return c.order();
}

template <class Kind>
class ControllerContract : public ::testing::Test {};

using Kinds = ::testing::Types<IlfExplicit, IlfSemiImplicit, DelayedExplicit, DelayedSemiImplicit,
                               Linear, Smc, SuperTwist, Twist, QuasiCont, DelayedOutputFeedback,
                               QuasiContOutputFeedback>;
TYPED_TEST_SUITE(ControllerContract, Kinds);

TYPED_TEST(ControllerContract, ResetReplaysBitForBit) {
  auto c = TypeParam::make();
  const std::vector<Vector> ys = closed_loop_measurements(*c, 400);
  ASSERT_EQ(ys.size(), 400u) << "the closed loop diverged";
  c->reset();
  const Record first = replay(*c, ys);
  // A different history in between (far-away samples, a non-finite one) must not leak through
  // reset(): windows, warm starts, integral terms and the observer all start over.
  for (int k = 0; k < 50; ++k) c->step(k * kStep, ys[k] * 1e3 + Vector::Constant(c->order(), 7));
  Vector bad = ys[3];
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  c->step(50 * kStep, bad);
  c->reset();
  const Record second = replay(*c, ys);
  expect_same(first, second);
  // A fresh object gives the same as a reset one.
  auto fresh = TypeParam::make();
  expect_same(first, replay(*fresh, ys));
  // The records are not trivially equal: the control varies along the run.
  EXPECT_NE(first.u.front(), first.u.back());
}

TYPED_TEST(ControllerContract, StepAllocatesNothing) {
  auto c = TypeParam::make();
  const std::vector<Vector> ys = closed_loop_measurements(*c, 400);
  c->reset();
  double acc = 0;
  {
    test::CountingScope scope;
    for (std::size_t k = 0; k < ys.size(); ++k) acc += c->step(k * kStep, ys[k]).u;
    c->reset();
    for (std::size_t k = 0; k < ys.size(); ++k) acc += c->step(k * kStep, ys[k]).u;
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(acc));
}

TYPED_TEST(ControllerContract, NonFiniteMeasurementIsReported) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  auto probe = TypeParam::make();
  const int n = probe->order();
  for (double b : bad)
    for (int i = 0; i < measured<TypeParam>(*probe); ++i)
      for (int warm : {0, 1}) {
        auto c = TypeParam::make();
        Vector y = Vector::Constant(n, 0.3);
        const double held = warm ? c->step(0.0, y).u : 0.0;  // a warm start, a non-empty window
        y[i] = b;
        const ControlSample s = c->step(warm * kStep, y);
        // Reported: a non-finite u, or (the ILF laws, kernel.h) flagged with the last u held.
        if (s.status & DHOSMC_STATUS_NONFINITE)
          EXPECT_EQ(s.u, held) << "y" << i + 1 << " = " << b << (warm ? " (warm)" : "");
        else
          EXPECT_FALSE(std::isfinite(s.u)) << "y" << i + 1 << " = " << b << (warm ? " (warm)" : "")
                                           << " gave the finite u = " << s.u << " unflagged";
      }
}

TYPED_TEST(ControllerContract, OrderMismatchIsRefused) {
  auto c = TypeParam::make();
  const int n = c->order();
  SimulationSpec spec;
  spec.duration = 0.1;
  SignalSpec sig;
  for (int m : {n - 1, n + 1}) {
    if (m < 1) continue;
    SignalGenerator g(sig, m, 1);
    const Vector x0 = Vector::Ones(m);
    EXPECT_THROW(Simulator(spec, x0, g, {c.get()}), InputError) << "plant order " << m;
  }
  SignalGenerator g(sig, n, 1);
  EXPECT_NO_THROW(Simulator(spec, Vector::Ones(n), g, {c.get()}));
}

TEST(ControllerContract, InconsistentSizesAreRefusedAtConstruction) {
  Matrix P4 = Matrix::Identity(4, 4);
  EXPECT_THROW(Hosmc(HosmcParams{.gains = {test::paper_K(), P4}}), InputError);
  EXPECT_THROW(DelayedHosmc(DelayedHosmcParams{
                   .gains = {test::paper_K(), P4}, .chi = 1.1, .eta = 0.1, .step = kStep}),
               InputError);
  LevantParams low = observer();
  low.order = 1;  // < n − 1 for n = 3
  EXPECT_THROW(OutputFeedback(DelayedExplicit::make(), low, kStep), InputError);
  EXPECT_THROW(QuasiContinuous(QuasiContinuousParams{.r = 3, .alpha = 1.0, .betas = vec({1.0})}),
               InputError);
}

}  // namespace
}  // namespace dhosmc
