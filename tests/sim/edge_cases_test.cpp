// Numerical edge cases: y at and near 0, P near singular, χ → 1⁺, η of one step, very small and
// very large steps, an LMI at the edge of feasibility. Each must give a correct answer or a
// reported failure — never a hang, a NaN carried on, or an unverified result.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "../test_util.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

TEST(EdgeCases, ControlAtAndNearTheOriginIsZeroOrBounded) {
  // zᵀPz = 1 for z = D_r(V⁻¹)y, so |u| = |K z| ≤ |K| / sqrt(λmin(P)) for every y ≠ 0.
  Hosmc c(HosmcParams{.gains = {test::paper_K(), test::paper_P()}});
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.1, .eta = 0.1, .step = 5e-3});
  EXPECT_EQ(c.step(0, Vector::Zero(3)).u, 0.0);
  EXPECT_EQ(d.step(0, Vector::Zero(3)).u, 0.0);
  const double bound = test::paper_K().norm() / std::sqrt(c.norm().lambda_min());
  std::mt19937_64 rng(1);
  for (double mag : {1e-300, 1e-200, 1e-100, 1e-20, 4.9e-324}) {
    for (int k = 0; k < 20; ++k) {
      const Vector y = test::random_direction(3, rng) * mag;
      const ControlSample s = c.step(0, y);
      ASSERT_TRUE(std::isfinite(s.u)) << mag;
      EXPECT_LE(std::abs(s.u), bound * (1 + 1e-9)) << mag;
      EXPECT_GE(s.V, 0.0);
    }
  }
}

TEST(EdgeCases, NearlySingularPStillSolvesQ) {
  // The closed-form designs of high order have very ill-conditioned P (κ ≈ 1e15 at n = 8): the
  // norm must still satisfy Q(V(y), y) = 0 with a bounded number of iterations, at any scale.
  for (int n : {6, 7, 8}) {
    const Matrix P = design_homogeneous(n, 1.0).P;
    Eigen::SelfAdjointEigenSolver<Matrix> e(P);
    const double kappa = e.eigenvalues().maxCoeff() / e.eigenvalues().minCoeff();
    EXPECT_GT(kappa, 1e6) << n;
    const HomogeneousNorm V(P);
    std::mt19937_64 rng(n);
    for (int k = 0; k < 200; ++k) {
      const Vector y = dilation(n, std::exp(-10.0 + 0.1 * k)) * test::random_direction(n, rng);
      NormStats st;
      const double v = V.evaluate(y, 0.0, &st);
      ASSERT_GT(v, 0.0);
      EXPECT_LE(std::abs(V.Q(v, y)), 1e-11) << "n = " << n << ", kappa = " << kappa;
      EXPECT_LE(st.iterations, 80);
    }
  }
}

TEST(EdgeCases, ChiJustAboveOneAndEtaOfOneStep) {
  const double h = 5e-3;
  DelayedHosmc d(DelayedHosmcParams{
      .gains = {test::paper_K(), test::paper_P()}, .chi = 1.0 + 1e-12, .eta = h, .step = h});
  EXPECT_EQ(d.window_length(), 2u);  // samples t − h and t
  HomogeneousNorm V(test::paper_P());
  std::mt19937_64 rng(3);
  double prev = 0;
  for (int k = 0; k < 50; ++k) {
    const Vector y = test::random_direction(3, rng) * std::exp(-0.1 * k);
    const ControlSample s = d.step(k * h, y);
    const double v = V(y);
    // χ → 1⁺: Ψ → max over the window {t − h, t} of V.
    EXPECT_NEAR(s.psi, std::max(v, prev), 1e-9 * std::max(v, prev));
    prev = v;
  }
}

TEST(EdgeCases, VeryLargeStep) {
  // h = 0.5: the ILF HOSMC's control stays bounded (|u| ≤ |K|/sqrt(λmin P)), so the loop runs to
  // the end with finite values; a linear loop with the same gains diverges, reported with a time.
  SignalGenerator sig(SignalSpec{}, 3, 1);
  Hosmc ilf(HosmcParams{.gains = {test::paper_K(), test::paper_P()}});
  LinearFeedback linear(test::paper_K());
  SimulationSpec spec;
  spec.step = 0.5;
  spec.duration = 1000.0;
  Simulator sim(spec, test::paper_x0(), sig, {&ilf, &linear});
  test::Recorder rec;
  const auto& st = sim.run(rec);
  EXPECT_FALSE(st[0].diverged);
  EXPECT_EQ(rec.loops[0].size(), 2001u);
  const double bound = test::paper_K().norm() / std::sqrt(ilf.norm().lambda_min());
  for (const auto& r : rec.loops[0]) {
    EXPECT_TRUE(r.x.allFinite());
    EXPECT_LE(std::abs(r.u), bound * (1 + 1e-9));
  }
  ASSERT_TRUE(st[1].diverged);
  EXPECT_GT(st[1].time, 0.0);
  EXPECT_LT(st[1].time, 1000.0);
  for (const auto& r : rec.loops[1]) EXPECT_TRUE(r.x.allFinite());
}

TEST(EdgeCases, VerySmallStepMatchesTheContinuousTimeRate) {
  // h = 1e-6 for 0.01 s: the ILF HOSMC with closed-form gains decreases V at rate ρ = 2.
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  HomogeneousNorm V(D.P);
  SignalGenerator sig(SignalSpec{}, 3, 1);
  Hosmc c(HosmcParams{.gains = {D.K, D.P}});
  SimulationSpec spec;
  spec.step = 1e-6;
  spec.duration = 0.01;
  spec.method = Method::kRk4;
  Simulator sim(spec, test::paper_x0(), sig, {&c});
  test::Recorder rec;
  sim.run(rec);
  const double V0 = V(test::paper_x0()), V1 = V(rec.loops[0].back().x);
  EXPECT_NEAR((V0 - V1) / 0.01, 2.0, 1e-4);
}

TEST(EdgeCases, LmiAtTheEdgeOfFeasibilityIsVerifiedOrRefused) {
  // ϱ1 just above ϱ2Δ²: either a design whose LMIs an independent Eigen check confirms, or a
  // NumericalError — never an unverified answer.
  for (double rho1 : {0.5 + 1e-3, 0.5 + 1e-7}) {
    try {
      const LmiDesign d = design_lmi(3, rho1, 0.5, 1.0);
      const auto m = lmi_margins(d.X, d.Y, d.rho1, d.rho2);
      EXPECT_GT(m.at("X"), 0.0) << rho1;
      EXPECT_GT(m.at("Upsilon"), 0.0) << rho1;
      EXPECT_GT(m.at("Schur"), -1e-7) << rho1;
    } catch (const NumericalError& e) {
      SUCCEED() << "refused: " << e.what();
    }
  }
}

}  // namespace
}  // namespace dhosmc
