// The semi-implicit discretization of the ILF controllers, u = K_h (I − h(A + bK_h))⁻¹ y with
// K_h = K D_r(λ⁻¹): the O(n) solve against a dense one, and what it changes in closed loop.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <random>

#include "../test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

TEST(SemiImplicit, MatchesTheDenseSolve) {
  std::mt19937_64 rng(3);
  for (int n : {1, 2, 3, 5, 8}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Vector K = -Vector::Random(n).cwiseAbs() * 50.0;
      const Vector y = Vector::Random(n);
      const double lambda = std::exp(std::uniform_real_distribution<>(-3, 2)(rng));
      const double h = 5e-3;
      const Matrix Kh = K.transpose() * dilation(n, 1.0 / lambda);
      const Matrix M = Matrix::Identity(n, n) - h * (shift_matrix(n) + input_vector(n) * Kh);
      const double expect = (Kh * M.partialPivLu().solve(y))(0, 0);
      const double got = semi_implicit_feedback(StateVector(K), lambda, h, y);
      EXPECT_NEAR(got, expect, 1e-9 * (1.0 + std::abs(expect))) << "n = " << n;
    }
  }
  EXPECT_EQ(semi_implicit_feedback(StateVector(test::paper_K()), 0.0, 5e-3, Vector::Ones(3)), 0.0);
}

struct Bound {
  double chattering, x3;
};

// Noise-, d- and δ-free closed loop of the paper (explicit Euler plant, as in Section 6).
Bound run(bool delayed, IlfDiscretization disc, double h, Method method) {
  SignalGenerator sig(SignalSpec{}, 3, 1);
  std::unique_ptr<Controller> c;
  if (delayed)
    c = std::make_unique<DelayedHosmc>(
        DelayedHosmcParams{.gains = {test::paper_K(), test::paper_P()},
                           .chi = 1.1,
                           .eta = 0.1,
                           .discretization = disc,
                           .step = h});
  else
    c = std::make_unique<Hosmc>(HosmcParams{.gains = {test::paper_K(), test::paper_P()},
                                            .v_max = 1e300,
                                            .discretization = disc,
                                            .step = h});
  SimulationSpec spec;
  spec.step = h;
  spec.duration = 10.0;
  spec.method = method;
  Vector x0(3);
  x0 << 0.1, 1.0, 3.0;
  Simulator sim(spec, x0, sig, {c.get()});
  struct : Observer {
    double tv = 0, last = NAN, x3 = 0;
    void on_sample(int, const Sample& s) override {
      if (s.t >= 5.0) {
        if (!std::isnan(last)) tv += std::abs(s.u - last);
        x3 = std::max(x3, std::abs(s.x[2]));
      }
      last = s.u;
    }
  } obs;
  sim.run(obs);
  return {obs.tv / 5.0, obs.x3};
}

TEST(SemiImplicit, ShrinksTheChatteringThatTheStepLeavesTheExplicitLaw) {
  // Without w, d, δ the theory gives x → 0; sampled explicitly, K D_r(λ⁻¹) outgrows the step
  // (h |K_3|/λ > 2) and both ILF controllers chatter with an O(h) ultimate bound. The
  // semi-implicit law is the implicit Euler control of the frozen linear loop: stable for any
  // λ, it removes most of it.
  for (Method m : {Method::kEuler, Method::kRk4}) {
    for (bool delayed : {true, false}) {
      for (double h : {5e-3, 1e-3}) {
        const Bound e = run(delayed, IlfDiscretization::kExplicit, h, m);
        const Bound s = run(delayed, IlfDiscretization::kSemiImplicit, h, m);
        std::printf("%-8s %-13s h = %g: chattering %.4g -> %.4g, max|x3| %.4g -> %.4g\n",
                    m == Method::kEuler ? "euler" : "rk4", delayed ? "delayed-hosmc" : "hosmc", h,
                    e.chattering, s.chattering, e.x3, s.x3);
        EXPECT_GT(e.x3, 0.01);  // the explicit law chatters at the paper's step
        EXPECT_LT(s.x3, 0.3 * e.x3);
        EXPECT_LT(s.chattering, 0.3 * e.chattering);
      }
    }
  }
}

}  // namespace
}  // namespace dhosmc
