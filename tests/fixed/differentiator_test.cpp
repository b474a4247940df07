// The fixed-size Levant differentiator (kernel.h's levant_update): bit for bit the dynamic
// dhosmc::LevantDifferentiator in double, close to it in float, and its init() checks.
#include "dhosmc/fixed/differentiator.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "dhosmc/control/differentiator.hpp"

namespace dhosmc::fixed {
namespace {

// f = sin t + 0.3 sin 3t plus noise, with a known input at input_order; z after every sample.
template <int K>
void compare(bool taylor, int input_order, bool own_lambda, double tau) {
  LevantParams dp{.order = K,
                  .L = 2.5,
                  .discretization = taylor ? DifferentiatorDiscretization::kTaylor
                                           : DifferentiatorDiscretization::kExplicit,
                  .input_order = input_order};
  typename LevantDifferentiator<double, K>::Config fc{
      .L = 2.5, .step = tau, .taylor = taylor, .input_order = input_order};
  if (own_lambda) {
    dp.lambda = Vector(K + 1);
    for (int j = 0; j <= K; ++j) dp.lambda[j] = fc.lambda[j] = 1.2 + 0.7 * j;
  }
  dhosmc::LevantDifferentiator dyn(dp, tau);
  LevantDifferentiator<double, K> fix;
  ASSERT_EQ(fix.init(fc), Status::kOk);
  for (int i = 0; i <= K; ++i)
    ASSERT_EQ(std::bit_cast<std::uint64_t>(fix.coefficients()[i]),
              std::bit_cast<std::uint64_t>(dyn.coefficients()[i]));
  std::mt19937_64 rng(K * 10 + input_order + 2);
  std::uniform_real_distribution<double> U(-1e-3, 1e-3);
  for (int j = 0; j < 3000; ++j) {
    const double t = j * tau, f = std::sin(t) + 0.3 * std::sin(3 * t) + U(rng);
    const double input = std::cos(2 * t);
    dyn.update(f, input);
    ASSERT_EQ(fix.update(f, input), Status::kOk);
    for (int i = 0; i <= K; ++i)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(fix.estimate()[i]),
                std::bit_cast<std::uint64_t>(dyn.estimate()[i]))
          << "K=" << K << " taylor=" << taylor << " sample " << j << " z_" << i;
  }
  dyn.reset();
  fix.reset();
  dyn.update(0.5);
  fix.update(0.5);
  for (int i = 0; i <= K; ++i) ASSERT_EQ(fix.estimate()[i], dyn.estimate()[i]);
}

TEST(FixedLevant, BitIdenticalToTheDynamicDifferentiatorInDouble) {
  for (bool taylor : {true, false}) {
    compare<1>(taylor, -1, false, 1e-3);
    compare<2>(taylor, -1, false, 1e-3);
    compare<2>(taylor, 2, false, 5e-3);
    compare<3>(taylor, 3, false, 1e-3);
    compare<5>(taylor, 4, false, 1e-3);
    compare<5>(taylor, -1, true, 2e-3);
    compare<7>(taylor, 0, true, 1e-3);
  }
}

TEST(FixedLevant, FloatTracksTheDerivatives) {
  LevantDifferentiator<float, 2> f;
  LevantDifferentiator<double, 2> d;
  ASSERT_EQ(f.init({.L = 10.0f, .step = 1e-3f}), Status::kOk);
  ASSERT_EQ(d.init({.L = 10.0, .step = 1e-3}), Status::kOk);
  double worst_dot = 0;
  for (int j = 0; j < 10000; ++j) {
    const double t = j * 1e-3;
    f.update(static_cast<float>(std::sin(t)));
    d.update(std::sin(t));
    if (t > 2) worst_dot = std::max(worst_dot, std::abs(f.estimate()[1] - std::cos(t + 1e-3)));
  }
  // Exact in continuous time after the transient; sampled, |ż − ḟ| = O(L τ^{2/3}) ≈ 1e-1 here.
  EXPECT_LT(worst_dot, 0.1);
  EXPECT_NEAR(f.estimate()[0], d.estimate()[0], 1e-4);
}

TEST(FixedLevant, InitRefusesBadParameters) {
  LevantDifferentiator<double, 2> d;
  EXPECT_EQ(d.update(1.0), Status::kNotInitialized);
  EXPECT_EQ(d.init({.L = 0.0, .step = 1e-3}), Status::kBadDifferentiator);
  EXPECT_EQ(d.init({.L = 1.0, .step = 0.0}), Status::kBadStep);
  EXPECT_EQ(d.init({.L = NAN, .step = 1e-3}), Status::kNonFiniteParameter);
  EXPECT_EQ(d.init({.L = 1.0, .step = 1e-3, .input_order = 4}), Status::kBadDifferentiator);
  EXPECT_EQ(d.init({.L = 1.0, .step = 1e-3, .lambda = {1.0, -1.0, 2.0}}),
            Status::kBadDifferentiator);
  EXPECT_FALSE(d.ok());
  LevantDifferentiator<double, 6> six;  // no standard coefficients beyond order 5
  EXPECT_EQ(six.init({.L = 1.0, .step = 1e-3}), Status::kBadDifferentiator);
  EXPECT_EQ(six.init({.L = 1.0, .step = 1e-3, .lambda = {1, 1, 1, 1, 1, 1, 1}}), Status::kOk);
}

}  // namespace
}  // namespace dhosmc::fixed
