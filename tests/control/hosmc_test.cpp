#include "dhosmc/control/hosmc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "../test_util.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/factory.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

IlfGains paper_gains() {
  return {test::paper_K(), test::paper_P()};
}

TEST(Hosmc, ControlIsTheDefinition) {
  Hosmc c(HosmcParams{.gains = paper_gains()});
  HomogeneousNorm V(test::paper_P());
  Vector y(3);
  y << 0.1, 1.0, 3.0;
  const double v = V(y);
  const double expected = test::paper_K().dot(dilation(3, 1.0 / v) * y);
  const ControlSample s = c.step(0.0, y);
  EXPECT_NEAR(s.u, expected, 1e-12 * std::abs(expected));
  EXPECT_DOUBLE_EQ(s.V, v);
  EXPECT_TRUE(std::isnan(s.psi));
  EXPECT_EQ(c.step(0.0, Vector::Zero(3)).u, 0.0);
}

TEST(Hosmc, ControlIsHomogeneousOfDegreeZero) {
  // u(D_r(λ)y) = K D_r((λV)⁻¹) D_r(λ) y = u(y): bounded, and discontinuous only at 0.
  Hosmc c(HosmcParams{.gains = paper_gains()});
  std::mt19937_64 rng(2);
  for (int k = 0; k < 100; ++k) {
    const Vector y = test::random_direction(3, rng);
    const double u = c.step(0, y).u;
    for (double lam : {1e-80, 1e-5, 0.3, 7.0, 1e60}) {
      const Vector ys = dilation(3, lam) * y;
      EXPECT_NEAR(c.step(0, ys).u, u, 1e-11 * std::max(1.0, std::abs(u)));
    }
  }
}

TEST(Hosmc, VminMakesItLinearNearTheOrigin) {
  // docs/paper-facts.md §2: with V ≤ v_min the control is K D_r(1/v_min) y.
  Hosmc c(HosmcParams{.gains = paper_gains(), .v_min = 0.1});
  Vector y(3);
  y << 1e-6, -2e-6, 3e-6;
  const double linear = test::paper_K().dot(dilation(3, 10.0) * y);
  EXPECT_NEAR(c.step(0, y).u, linear, 1e-12 * std::abs(linear));
  EXPECT_THROW(Hosmc(HosmcParams{.gains = paper_gains(), .v_min = 2.0, .v_max = 1.0}),
               dhosmc::InputError);
}

TEST(DelayedPsi, EquationPsi) {
  const double chi = 1.1, c = std::exp(1 - chi);
  EXPECT_DOUBLE_EQ(delayed_psi(0.5, 0.5, chi), 0.5);  // V = M ⇒ Ψ = V
  EXPECT_DOUBLE_EQ(delayed_psi(3.0, 3.0, chi), 3.0);
  EXPECT_DOUBLE_EQ(delayed_psi(0.01, 4.0, chi), c * 4.0);                 // M > 1: e^{1−χ} M
  EXPECT_DOUBLE_EQ(delayed_psi(1e-6, 0.2, chi), c * std::pow(0.2, chi));  // M < 1: e^{1−χ} M^χ
  EXPECT_DOUBLE_EQ(delayed_psi(0.0, 0.0, chi), 0.0);
}

TEST(DelayedHosmc, EqualsHosmcWhileVDoesNotDecrease) {
  // With V non-decreasing the window maximum is V itself and Ψ = V (eq. Psi).
  DelayedHosmc d(DelayedHosmcParams{.gains = paper_gains(), .chi = 1.1, .eta = 0.1, .step = 0.005});
  Hosmc h(HosmcParams{.gains = paper_gains()});
  std::mt19937_64 rng(4);
  const Vector dir = test::random_direction(3, rng);
  for (int k = 1; k < 50; ++k) {
    const Vector y = dilation(3, 1.0 + 0.1 * k) * dir;
    const ControlSample sd = d.step(k * 0.005, y), sh = h.step(k * 0.005, y);
    EXPECT_DOUBLE_EQ(sd.psi, sd.V);
    EXPECT_NEAR(sd.u, sh.u, 1e-12 * std::abs(sh.u));
  }
}

TEST(DelayedHosmc, PsiRemembersTheWindowMaximumForEtaOverHPlusOneSamples) {
  const double h = 0.01, eta = 0.05, chi = 1.5;
  DelayedHosmc d(DelayedHosmcParams{.gains = paper_gains(), .chi = chi, .eta = eta, .step = h});
  EXPECT_EQ(d.window_length(), 6u);
  HomogeneousNorm V(test::paper_P());
  std::mt19937_64 rng(6);
  const Vector dir = test::random_direction(3, rng);
  const Vector big = dilation(3, 2.0 / V(dir)) * dir;     // V = 2
  const Vector small = dilation(3, 0.01 / V(dir)) * dir;  // V = 0.01
  d.step(0, big);
  for (int k = 1; k <= 5; ++k) {  // the sample V = 2 is still in the window t−η … t
    const ControlSample s = d.step(k * h, small);
    EXPECT_NEAR(s.psi, std::exp(1 - chi) * 2.0, 1e-12) << k;
  }
  const ControlSample s = d.step(6 * h, small);  // now it has left: M = 0.01
  EXPECT_NEAR(s.psi, std::max(0.01, std::exp(1 - chi) * std::pow(0.01, chi)), 1e-14);
  d.reset();
  EXPECT_NEAR(d.step(0, small).psi, 0.01, 1e-14);
}

// The sampling step is the last field: an initializer written for the old order {gains, chi, eta,
// step, ...} does not compile (step would initialize `norm`), rather than meaning something else.
template <class T, class... A>
concept BraceInitializable = requires(A&&... a) {
  T{std::forward<A>(a)...};
};
static_assert(!BraceInitializable<DelayedHosmcParams, IlfGains, double, double, double>);
static_assert(BraceInitializable<DelayedHosmcParams, IlfGains, double, double, NormOptions,
                                 IlfDiscretization, double>);

TEST(DelayedHosmc, RejectsBadParameters) {
  EXPECT_THROW(DelayedHosmc(DelayedHosmcParams{
                   .gains = paper_gains(), .chi = 1.0, .eta = 0.1, .step = 0.005}),
               dhosmc::InputError);
  EXPECT_THROW(DelayedHosmc(DelayedHosmcParams{
                   .gains = paper_gains(), .chi = 1.1, .eta = 0.0, .step = 0.005}),
               dhosmc::InputError);
  EXPECT_THROW(
      DelayedHosmc(DelayedHosmcParams{.gains = paper_gains(), .chi = 1.1, .eta = 0.1, .step = 0.0}),
      dhosmc::InputError);
  EXPECT_THROW(DelayedHosmc(DelayedHosmcParams{
                   .gains = paper_gains(), .chi = 1.1, .eta = 0.1, .step = 0.003}),
               dhosmc::InputError);
  EXPECT_NO_THROW(DelayedHosmc(
      DelayedHosmcParams{.gains = paper_gains(), .chi = 1.1, .eta = 0.1, .step = 0.1 / 30}));
  IlfGains bad = paper_gains();
  bad.K = Vector::Ones(2);
  EXPECT_THROW(
      DelayedHosmc(DelayedHosmcParams{.gains = bad, .chi = 1.1, .eta = 0.1, .step = 0.005}),
      dhosmc::InputError);
}

TEST(Baselines, LinearAndFirstOrderSmc) {
  Vector K(2), c(2), y(2);
  K << -2, -3;
  c << 1, 2;
  y << 0.5, -1;
  EXPECT_DOUBLE_EQ(LinearFeedback(K).step(0, y).u, -2 * 0.5 + 3);
  EXPECT_DOUBLE_EQ(FirstOrderSmc(4, c).step(0, y).u, 4.0);  // σ = −1.5 < 0
  EXPECT_THROW(FirstOrderSmc(0, c), dhosmc::InputError);
}

TEST(Factory, BuildsEveryKindAndRejectsUnknown) {
  for (const std::string& kind : controller_kinds()) {
    if (kind == "twisting") continue;  // n = 2 only (tests/control/classics_test.cpp)
    ControllerSpec s;
    s.kind = controller_kind(kind);
    s.K = test::paper_K();
    s.P = test::paper_P();
    s.c = Vector::Ones(3);
    s.alpha = 1.0;
    auto c = make_controller(s, 0.005, 3);
    EXPECT_EQ(c->kind(), kind);
    EXPECT_EQ(c->order(), 3);
  }
  EXPECT_THROW(controller_kind("twisting-ish"), dhosmc::InputError);
}

}  // namespace
}  // namespace dhosmc
