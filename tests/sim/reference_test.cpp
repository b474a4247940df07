// The reference generator: given derivatives exactly, Levant's estimates of the missing ones
// against r = sin t (every derivative known), and the refusals naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/sim/reference.hpp"

namespace dhosmc {
namespace {

// The k-th derivative of sin at t.
double sin_derivative(int k, double t) {
  switch (k % 4) {
    case 0:
      return std::sin(t);
    case 1:
      return std::cos(t);
    case 2:
      return -std::sin(t);
    default:
      return -std::cos(t);
  }
}

std::string error_of(const ReferenceSpec& s, int n, double step = 5e-3) {
  try {
    ReferenceGenerator g(s, n, step);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Reference, GivenDerivativesAreEvaluatedExactly) {
  ReferenceGenerator g({.r = "2*sin(3*t)", .derivatives = {"6*cos(3*t)", "-18*sin(3*t)"}}, 3, 5e-3);
  ASSERT_TRUE(g.active());
  double out[4];
  for (double t : {0.0, 0.25, 1.7, 100.0}) {
    g.sample(t, out);
    EXPECT_EQ(out[0], 2 * std::sin(3 * t));
    EXPECT_EQ(out[1], 6 * std::cos(3 * t));
    EXPECT_EQ(out[2], -18 * std::sin(3 * t));
    EXPECT_EQ(out[3], 0.0);  // r^(3) not given: 0 (it acts as part of d)
  }
  EXPECT_FALSE(g.estimated(3));
}

TEST(Reference, InactiveGivesZeros) {
  ReferenceGenerator g({}, 2, 5e-3);
  EXPECT_FALSE(g.active());
  double out[3] = {1, 2, 3};
  g.sample(0.5, out);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.0);
}

// Largest |estimate − r^(i)| over [t_from, T] for r = sin t with the first m derivatives given.
std::vector<double> levant_errors(int n, int m, double step, double L, double t_from, double T) {
  ReferenceSpec s{.r = "sin(t)", .differentiate = true, .L = L};
  const char* d[] = {"cos(t)", "-sin(t)", "-cos(t)", "sin(t)"};
  for (int i = 0; i < m; ++i) s.derivatives.push_back(d[i]);
  ReferenceGenerator g(s, n, step);
  std::vector<double> err(n + 1, 0.0), out(n + 1);
  const auto steps = static_cast<long>(std::llround(T / step));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * step;
    g.sample(t, out.data());
    if (t < t_from) continue;
    for (int i = 0; i <= n; ++i) err[i] = std::max(err[i], std::abs(out[i] - sin_derivative(i, t)));
  }
  return err;
}

// Livne & Levant (2014): with exact samples, |z_i − f^(i)| ≤ μ_i L τ^(k+1−i) after the transient.
// The constants μ_i are not published for these coefficients; 30 bounds the measured 14, 12, 5.5
// (i = 1, 2, 3 at k = 3) with a margin, and halving τ must divide each error by about 2^(k+1−i).
TEST(Reference, LevantEstimatesSinAtThePaperStep) {
  const double h = 5e-3, L = 1.0;  // L = 1 ≥ |r^(4)| = |sin t|
  const std::vector<double> e = levant_errors(3, 0, h, L, 10.0, 30.0);
  const std::vector<double> e2 = levant_errors(3, 0, h / 2, L, 10.0, 30.0);
  EXPECT_EQ(e[0], 0.0);  // r itself is exact
  for (int i = 1; i <= 3; ++i) {
    const int p = 3 + 1 - i;
    EXPECT_LE(e[i], 30 * L * std::pow(h, p)) << "r^(" << i << ")";
    EXPECT_GT(e[i], 0.0);
    EXPECT_GE(e[i] / e2[i], 0.7 * std::pow(2.0, p))
        << "r^(" << i << "): " << e[i] << " → " << e2[i];
    EXPECT_LE(e[i] / e2[i], 1.4 * std::pow(2.0, p))
        << "r^(" << i << "): " << e[i] << " → " << e2[i];
  }
}

TEST(Reference, LevantDifferentiatesTheHighestGivenDerivative) {
  // r^(1) = cos t given: a second-order differentiator of cos estimates r^(2), r^(3), each more
  // accurately than the third-order one on r.
  const double h = 5e-3, L = 1.0;
  const std::vector<double> e = levant_errors(3, 1, h, L, 10.0, 30.0);
  const std::vector<double> e_all = levant_errors(3, 0, h, L, 10.0, 30.0);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[1], 0.0);
  for (int i = 2; i <= 3; ++i) {
    EXPECT_LE(e[i], 30 * L * std::pow(h, 3 + 1 - i)) << "r^(" << i << ")";
    EXPECT_LT(e[i], e_all[i]) << "r^(" << i << ")";
  }
  // All n given: no estimate, everything exact.
  const std::vector<double> exact = levant_errors(3, 3, h, L, 0.0, 5.0);
  for (double v : exact) EXPECT_EQ(v, 0.0);
}

TEST(Reference, ResetRepeatsTheEstimates) {
  ReferenceGenerator g({.r = "sin(t)", .differentiate = true, .L = 1.0}, 2, 5e-3);
  std::vector<double> first, out(3);
  for (int k = 0; k < 300; ++k) {
    g.sample(k * 5e-3, out.data());
    first.insert(first.end(), out.begin(), out.end());
  }
  g.reset();
  for (int k = 0; k < 300; ++k) {
    g.sample(k * 5e-3, out.data());
    for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], first[3 * k + i]);
  }
  EXPECT_THROW(g.sample(299 * 5e-3, out.data()), std::logic_error);  // not after the last
  EXPECT_TRUE(g.estimated(1));
  EXPECT_TRUE(g.estimated(2));
  EXPECT_FALSE(g.estimated(0));
}

TEST(Reference, NonFiniteReferenceIsANumericalError) {
  ReferenceGenerator g({.r = "1/(t-1)", .derivatives = {"-1/(t-1)^2"}}, 2, 0.5);
  double out[3];
  g.sample(0.5, out);
  try {
    g.sample(1.0, out);
    FAIL();
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("reference.r"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t = 1"), std::string::npos) << e.what();
  }
}

void expect_error(const ReferenceSpec& s, int n, const std::string& text) {
  const std::string e = error_of(s, n);
  EXPECT_NE(e.find(text), std::string::npos) << "got: " << e;
}

TEST(Reference, BadSpecsNameTheKey) {
  expect_error({.r = "sin(t)", .derivatives = {"cos(t)"}}, 3,
               "reference.derivatives gives 1 of the 2 derivatives");
  expect_error({.r = "sin(t)"}, 2, "reference.derivatives gives 0 of the 1");
  expect_error({.r = "sin(t)", .derivatives = {"1", "2", "3", "4"}}, 3,
               "reference.derivatives has 4 expressions");
  expect_error({.r = "sin(t) + 0.1*rand()"}, 1, "reference.r");
  expect_error({.r = "sin(t) + 0.1*rand()"}, 1, "random");
  expect_error({.r = "t", .derivatives = {"randn()"}}, 2, "reference.derivatives[0]");
  expect_error({.r = "x1 + t"}, 1, "reference.r = \"x1 + t\" uses x1");
  expect_error({.r = "sin(w*t)"}, 1, "reference.r = \"sin(w*t)\"");
  expect_error({.r = "t", .derivatives = {"1", "a = 2"}}, 3, "reference.derivatives[1]");
  expect_error({.r = "t, 2"}, 1, "comma-separated");
  expect_error({.derivatives = {"1"}}, 2, "without reference.r");
  expect_error({.differentiate = true}, 2, "reference.differentiator");
  expect_error({.r = "t", .differentiate = true, .L = 0.0}, 2, "reference.L");
  expect_error({.r = "t", .differentiate = true, .L = std::nan("")}, 2, "reference.L");
  expect_error({.r = "t", .differentiate = true}, 6, "at most 5");
  EXPECT_EQ(error_of({.r = "t", .differentiate = true}, 5), "");
  EXPECT_EQ(error_of({.r = "t^2/2", .derivatives = {"t"}}, 2), "");  // r^(n) may be missing
  EXPECT_EQ(error_of({.r = "pi*t"}, 1), "");
}

}  // namespace
}  // namespace dhosmc
