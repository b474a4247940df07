// Super-twisting, twisting and quasi-continuous controllers on sampled closed loops: finite-time
// convergence (homogeneity: scaling the initial state by the dilation scales the settling time by
// κ, which no asymptotic law does) and the sampled accuracy |σ^{(i)}| = O(h^{r−i}).
#include "dhosmc/control/classics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/output_feedback.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/sim/simulator.hpp"

#include "../test_util.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

using test::slope;

struct Run {
  std::function<void(const Sample&)> on;
};

// Simulates `c` on the chain (RK4, 4 substeps: the continuous plant under zero-order hold).
void simulate(Controller& c, const Vector& x0, double h, double T, const std::string& d,
              const std::function<void(const Sample&)>& on) {
  SignalSpec s;
  s.d = d;
  const int n = static_cast<int>(x0.size());
  SignalGenerator sig(s, n, 1);
  SimulationSpec spec;
  spec.step = h;
  spec.duration = T;
  spec.method = Method::kRk4;
  spec.substeps = 4;
  Simulator sim(spec, x0, sig, {&c});
  struct Obs : Observer {
    const std::function<void(const Sample&)>* on;
    void on_sample(int, const Sample& s) override { (*on)(s); }
  } obs;
  obs.on = &on;
  sim.run(obs);
  ASSERT_FALSE(sim.status()[0].diverged);
}

// First time after which |g(x)| ≤ eps for the rest of the run.
double settling_time(Controller& c, const Vector& x0, double h, double T,
                     const std::function<double(const Sample&)>& g, double eps) {
  double last_out = 0;
  simulate(c, x0, h, T, "0", [&](const Sample& s) {
    if (std::abs(g(s)) > eps) last_out = s.t;
  });
  return last_out;
}

TEST(SuperTwisting, DefaultGainsAndBadParameters) {
  SuperTwisting st(SuperTwistingParams{.c = Vector::Ones(2), .L = 4.0, .step = 1e-3});
  EXPECT_DOUBLE_EQ(st.k1(), 1.5 * 2.0);
  EXPECT_DOUBLE_EQ(st.k2(), 1.1 * 4.0);
  Vector c(2);
  c << 1, 0;
  EXPECT_THROW(SuperTwisting(SuperTwistingParams{.c = c, .L = 1.0, .step = 1e-3}),
               dhosmc::InputError);
  EXPECT_THROW(SuperTwisting(SuperTwistingParams{.c = Vector::Ones(2), .L = -1.0, .step = 1e-3}),
               dhosmc::InputError);
}

TEST(SuperTwisting, FiniteTimeConvergenceOfSigma) {
  // σ = x1 + x2, σ̇ = u_ST (d = 0): (σ, v) ↦ (κ²σ, κv) with t ↦ κt maps solutions to solutions,
  // so T(κ² σ0) = κ T(σ0); an exponential law would add a constant instead.
  const double h = 1e-4, L = 1.0;
  auto T = [&](double s0) {
    SuperTwisting st(SuperTwistingParams{.c = Vector::Ones(2), .L = L, .step = h});
    Vector x0(2);
    x0 << s0, 0.0;
    return settling_time(
        st, x0, h, 20.0, [](const Sample& s) { return s.x[0] + s.x[1]; }, 1e-4 * s0);
  };
  const double T1 = T(1.0), T4 = T(4.0), T16 = T(16.0);
  std::printf("super-twisting settling times (|σ| ≤ 1e-4 σ0): %.4f %.4f %.4f\n", T1, T4, T16);
  EXPECT_LT(T1, 10.0);
  EXPECT_NEAR(T4 / T1, 2.0, 0.1);
  EXPECT_NEAR(T16 / T4, 2.0, 0.1);
}

TEST(SuperTwisting, SampledAccuracyIsSecondOrderInSigmaFirstInItsDerivative) {
  // With |ḋ| ≤ L: |σ| = O(h²), |σ̇| = O(h) (Levant 1993). σ̇ from the sampled differences.
  std::vector<double> hs{4e-3, 2e-3, 1e-3, 5e-4}, es, eds;
  for (double h : hs) {
    SuperTwisting st(SuperTwistingParams{.c = Vector::Ones(2), .L = 1.0, .step = h});
    Vector x0(2);
    x0 << 1.0, 0.0;
    double es_max = 0, ed_max = 0, prev = NAN;
    simulate(st, x0, h, 20.0, "0.5*sin(t)", [&](const Sample& s) {
      const double sigma = s.x[0] + s.x[1];
      if (s.t >= 10.0) {
        es_max = std::max(es_max, std::abs(sigma));
        ed_max = std::max(ed_max, std::abs(sigma - prev) / h);
      }
      prev = sigma;
    });
    es.push_back(es_max);
    eds.push_back(ed_max);
  }
  const double s0 = slope(hs, es), s1 = slope(hs, eds);
  std::printf(
      "super-twisting accuracy slopes: sigma %.3f (2), sigma' %.3f (1); |σ| = %.3g at h = %g\n", s0,
      s1, es.back(), hs.back());
  EXPECT_NEAR(s0, 2.0, 0.3);
  EXPECT_NEAR(s1, 1.0, 0.3);
}

TEST(Twisting, FiniteTimeConvergenceAndSecondOrderAccuracy) {
  EXPECT_THROW(Twisting(TwistingParams{.r1 = 1.0, .r2 = 2.0}), dhosmc::InputError);
  auto T = [](double k) {
    Twisting tw(TwistingParams{});
    Vector x0(2);
    x0 << k * k, 0.0;
    return settling_time(
        tw, x0, 1e-5, 10.0, [](const Sample& s) { return s.x.norm(); }, 1e-3 * k * k);
  };
  const double T1 = T(1.0), T2 = T(2.0);
  std::printf("twisting settling times: %.4f %.4f\n", T1, T2);
  EXPECT_LT(T1, 5.0);
  EXPECT_NEAR(T2 / T1, 2.0, 0.15);
  std::vector<double> hs{4e-3, 2e-3, 1e-3, 5e-4}, e0, e1;
  for (double h : hs) {
    Twisting tw(TwistingParams{});
    Vector x0(2);
    x0 << 1.0, 0.0;
    double a = 0, b = 0;
    simulate(tw, x0, h, 10.0, "0.5*sin(t)", [&](const Sample& s) {
      if (s.t >= 5.0) a = std::max(a, std::abs(s.x[0])), b = std::max(b, std::abs(s.x[1]));
    });
    e0.push_back(a);
    e1.push_back(b);
  }
  const double s0 = slope(hs, e0), s1 = slope(hs, e1);
  std::printf("twisting accuracy slopes: x1 %.3f (2), x2 %.3f (1)\n", s0, s1);
  EXPECT_NEAR(s0, 2.0, 0.3);
  EXPECT_NEAR(s1, 1.0, 0.3);
}

TEST(QuasiContinuous, PublishedCoefficientsAndFormula) {
  EXPECT_EQ(quasi_continuous_betas(3), (Vector(2) << 1.0, 2.0).finished());
  EXPECT_THROW(quasi_continuous_betas(6), dhosmc::InputError);
  // r = 2: u = −α (σ̇ + |σ|^{1/2} sign σ)/(|σ̇| + |σ|^{1/2}) (Levant 2005).
  QuasiContinuous q(QuasiContinuousParams{.r = 2, .alpha = 3.0});
  Vector y(2);
  y << -4.0, 1.5;
  EXPECT_NEAR(q.step(0, y).u, -3.0 * (1.5 - 2.0) / (1.5 + 2.0), 1e-14);
  // r = 3: −α[σ̈ + 2(|σ̇| + |σ|^{2/3})^{−1/2}(σ̇ + |σ|^{2/3} sign σ)] / [|σ̈| + 2(|σ̇| +
  // |σ|^{2/3})^{1/2}]
  QuasiContinuous q3(QuasiContinuousParams{.r = 3, .alpha = 2.0});
  Vector y3(3);
  y3 << 0.7, -0.2, 0.4;
  const double s23 = std::pow(0.7, 2.0 / 3.0), N1 = 0.2 + s23;
  const double expect =
      -2.0 * (0.4 + 2.0 * std::pow(N1, -0.5) * (-0.2 + s23)) / (0.4 + 2.0 * std::sqrt(N1));
  EXPECT_NEAR(q3.step(0, y3).u, expect, 1e-14);
  EXPECT_EQ(q3.step(0, Vector::Zero(3)).u, 0.0);
}

struct QcCase {
  int r;
  double alpha;
};

TEST(QuasiContinuous, FiniteTimeConvergenceOfX) {
  // d = 0: x ↦ D_r(κ)x, t ↦ κt maps solutions to solutions: settling times scale by κ.
  for (QcCase qc : {QcCase{2, 2.0}, QcCase{3, 10.0}, QcCase{4, 10.0}, QcCase{5, 50.0}}) {
    auto T = [&](double k) {
      QuasiContinuous q(QuasiContinuousParams{.r = qc.r, .alpha = qc.alpha});
      Vector x0 = Vector::Zero(qc.r);
      x0[0] = std::pow(k, qc.r);
      return settling_time(
          q, x0, qc.r < 5 ? 1e-4 : 2e-4, qc.r < 5 ? 30.0 : 60.0,
          [&](const Sample& s) {
            double m = 0;  // homogeneous size: max |x_i|^{1/(r−i)}
            for (int i = 0; i < qc.r; ++i)
              m = std::max(m, std::pow(std::abs(s.x[i]), 1.0 / (qc.r - i)));
            return m;
          },
          0.02 * k);
    };
    const double T1 = T(1.0), T2 = T(2.0);
    std::printf("quasi-continuous r = %d settling times: %.4f %.4f\n", qc.r, T1, T2);
    EXPECT_LT(T1, 25.0) << "r = " << qc.r;
    EXPECT_NEAR(T2 / T1, 2.0, 0.2) << "r = " << qc.r;
  }
}

TEST(QuasiContinuous, SampledAccuracyOfTheRSlidingMode) {
  // |σ^{(i)}| = O(h^{r−i}) with |d| ≤ 0.5 < α (Levant 2005, Th. 2).
  for (QcCase qc : {QcCase{2, 2.0}, QcCase{3, 10.0}}) {
    std::vector<double> hs{2e-3, 1e-3, 5e-4, 2.5e-4};
    std::vector<std::vector<double>> e(qc.r);
    for (double h : hs) {
      QuasiContinuous q(QuasiContinuousParams{.r = qc.r, .alpha = qc.alpha});
      Vector x0 = Vector::Zero(qc.r);
      x0[0] = 1.0;
      std::vector<double> m(qc.r, 0.0);
      simulate(q, x0, h, 20.0, "0.5*sin(t)", [&](const Sample& s) {
        if (s.t >= 10.0)
          for (int i = 0; i < qc.r; ++i) m[i] = std::max(m[i], std::abs(s.x[i]));
      });
      for (int i = 0; i < qc.r; ++i) e[i].push_back(m[i]);
    }
    for (int i = 0; i < qc.r; ++i) {
      const double s = slope(hs, e[i]);
      std::printf("quasi-continuous r = %d: |sigma^(%d)| slope %.3f (expected %d)\n", qc.r, i, s,
                  qc.r - i);
      EXPECT_NEAR(s, qc.r - i, 0.3) << "r = " << qc.r << ", i = " << i;
    }
  }
}

TEST(OutputFeedback, DelayedHosmcFromY1AloneConverges) {
  // Noise- and disturbance-free: the differentiator's error vanishes in finite time, then the
  // delayed HOSMC acts on x̂ = x (Section 5, end); the estimates track x.
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  const double h = 1e-3;
  auto inner = std::make_unique<DelayedHosmc>(
      DelayedHosmcParams{.gains = {D.K, D.P}, .chi = 1.1, .eta = 0.1, .step = h});
  const LevantParams p{.order = 2, .L = 2.0};
  OutputFeedback of(std::move(inner), p, h);
  Vector x0(3);
  x0 << 0.1, 1.0, 3.0;
  double xmax = 0, emax = 0, xmax_state = 0, e0 = 0;
  simulate(of, x0, h, 10.0, "0", [&](const Sample& s) {
    ASSERT_NE(s.xhat, nullptr);
    if (s.t == 0.0) e0 = (*s.xhat - s.x).norm();
    if (s.t >= 8.0)
      xmax = std::max(xmax, s.x.norm()), emax = std::max(emax, (*s.xhat - s.x).norm());
  });
  DelayedHosmc state(DelayedHosmcParams{
      .gains = {D.K, D.P}, .chi = 1.1, .eta = 0.1, .step = h});  // full state, same h
  simulate(state, x0, h, 10.0, "0", [&](const Sample& s) {
    if (s.t >= 8.0) xmax_state = std::max(xmax_state, s.x.norm());
  });
  std::printf(
      "output feedback (h = 1e-3, no d/w): |x| ≤ %.3g (state feedback %.3g), |x̂ − x| ≤ %.3g "
      "(initially %.3g) on [8, 10]\n",
      xmax, xmax_state, emax, e0);
  EXPECT_LT(emax, 2e-3 * e0);                // the estimates converged
  EXPECT_LT(xmax, 2.0 * xmax_state + 1e-3);  // the loop keeps the state-feedback ultimate bound
  EXPECT_LT(xmax, 0.2 * x0.norm());
  LevantParams low = p;
  low.order = 1;  // cannot estimate x3
  EXPECT_THROW(OutputFeedback(std::make_unique<DelayedHosmc>(DelayedHosmcParams{
                                  .gains = {D.K, D.P}, .chi = 1.1, .eta = 0.1, .step = h}),
                              low, h),
               dhosmc::InputError);
}

}  // namespace
}  // namespace dhosmc
