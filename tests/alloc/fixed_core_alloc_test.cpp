// The fixed-size core allocates nothing: init, step, update and reset of every template, in float
// and double, under the counting malloc of this binary.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "../test_util.hpp"
#include "counting_malloc.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/fixed/differentiator.hpp"
#include "dhosmc/fixed/homogeneous_norm.hpp"

namespace dhosmc::fixed {
namespace {

template <class T>
void exercise(double& acc, long& allocations) {
  // The paper's design, converted before counting (Eigen allocates).
  std::array<T, 3> K;
  std::array<T, 9> P;
  const Matrix Pd = test::paper_P();
  const Vector Kd = test::paper_K();
  for (int i = 0; i < 3; ++i) {
    K[i] = static_cast<T>(Kd[i]);
    for (int j = 0; j < 3; ++j) P[i * 3 + j] = static_cast<T>(Pd(i, j));
  }
  test::CountingScope scope;
  HomogeneousNorm<T, 3> V;
  Hosmc<T, 3> h;
  DelayedHosmc<T, 3, 64> d;
  LevantDifferentiator<T, 2> diff;
  typename Hosmc<T, 3>::Config hc;
  hc.K = K;
  hc.P = P;
  hc.step = T(5e-3);
  hc.v_min = T(0.1);
  typename DelayedHosmc<T, 3, 64>::Config dc;
  dc.K = K;
  dc.P = P;
  dc.step = T(5e-3);
  dc.eta = T(0.1);
  dc.psi_min = T(1e-3);
  dc.u_max = T(100);
  bool ok = V.init(P) == Status::kOk && h.init(hc) == Status::kOk && d.init(dc) == Status::kOk &&
            diff.init({.L = T(2), .step = T(5e-3)}) == Status::kOk;
  T guess = T(0);
  for (int k = 0; k < 500; ++k) {
    const double t = 5e-3 * k, a = std::exp(-t);
    std::array<T, 3> y = {static_cast<T>(a * std::cos(t)), static_cast<T>(a * std::sin(2 * t)),
                          static_cast<T>(0.5 + a)};
    if (k % 97 == 13) y[1] = T(NAN);              // flagged samples too
    const double tk = k % 89 == 7 ? t - 1.0 : t;  // and rejected times
    guess = V(y, guess);
    acc += static_cast<double>(h.step(tk, y.data()).u + d.step(tk, y.data()).u + guess);
    diff.update(y[0]);
    acc += static_cast<double>(diff.estimate()[1]);
    if (k == 250) {
      h.reset();
      d.reset();
      diff.reset();
    }
  }
  ok = ok && d.init(dc) == Status::kOk;  // re-init
  EXPECT_TRUE(ok);
  allocations = scope.count();
}

TEST(NoAllocation, FixedCoreInitStepReset) {
  double acc = 0;
  long a_double = -1, a_float = -1;
  exercise<double>(acc, a_double);
  exercise<float>(acc, a_float);
  EXPECT_EQ(a_double, 0);
  EXPECT_EQ(a_float, 0);
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace dhosmc::fixed
