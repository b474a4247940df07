// The consistent discretization of the ILF laws: s = V(x̂_{k+1}) of the implicit Euler step
// x̂ = y + h(A x̂ + b K D_r(V(x̂)⁻¹) x̂), and u = K D_r(s⁻¹) x̂. Checked against dense solves and an
// independent norm, for the homogeneity of the discrete law, its limit h → 0 and the finite-time
// convergence of the disturbance-free discrete loop.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>

#include "../test_util.hpp"
#include "dhosmc/control/consistent_discretization.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

std::unique_ptr<Hosmc> consistent_hosmc(const HomogeneousDesign& D, double h) {
  return std::make_unique<Hosmc>(HosmcParams{
      .gains = {D.K, D.P}, .discretization = IlfDiscretization::kConsistent, .step = h});
}

// x̂ = D_r(s) z of the implicit step for s, z by a dense LU of I − (h/s)A_K (not the O(n)
// resolvent; in z, where the matrix stays well scaled as h/s grows).
Vector dense_step(const HomogeneousDesign& D, double s, double h, const Vector& y) {
  const int n = static_cast<int>(y.size());
  const Matrix AK = shift_matrix(n) + input_vector(n) * D.K.transpose();
  const Matrix M = Matrix::Identity(n, n) - (h / s) * AK;
  return dilation(n, s) * M.partialPivLu().solve(dilation(n, 1.0 / s) * y);
}

TEST(Consistent, SolvesTheImplicitEulerStep) {
  // s is a fixed point: the norm of the dense x̂(s), computed by HomogeneousNorm, is s itself,
  // and the controller's u is K D_r(s⁻¹) x̂(s). Far, near and tiny y; h from 1e-4 to 0.1.
  std::mt19937_64 rng(11);
  for (int n : {2, 3, 4, 5}) {
    const HomogeneousDesign D = design_homogeneous(n, n == 3 ? 2.0 : 1.0);
    const HomogeneousNorm V(D.P);
    const StateVector K = D.K;
    const StateMatrix P = D.P;
    for (double h : {1e-4, 5e-3, 0.1}) {
      const ConsistentLaw law(K, P, h);
      for (int trial = 0; trial < 30; ++trial) {
        const double scale = std::exp(std::uniform_real_distribution<>(-12, 5)(rng));
        const Vector y = dilation(n, scale) * test::random_direction(n, rng);
        const double Vy = V(y);
        const ConsistentSolve r = law.solve(y.data(), Vy);
        ASSERT_TRUE(r.ok) << "n = " << n << " h = " << h << " V_y = " << Vy;
        EXPECT_LE(r.residual, kConsistentTolerance);
        EXPECT_LT(r.V, Vy);  // (I − τA_K)⁻¹ contracts the P-norm
        const Vector xh = dense_step(D, r.V, h, y);
        EXPECT_NEAR(V(xh), r.V, 1e-8 * r.V) << "n = " << n << " h = " << h << " V_y = " << Vy;
        const double u = (D.K.transpose() * dilation(n, 1.0 / r.V) * xh)(0, 0);
        auto c = consistent_hosmc(D, h);
        const ControlSample cs = c->step(0.0, y);
        EXPECT_EQ(cs.status, 0u);
        EXPECT_NEAR(cs.u, u, 1e-8 * (1.0 + std::abs(u))) << "n = " << n << " h = " << h;
      }
    }
  }
}

TEST(Consistent, FeedbackMatchesTheSemiImplicitKernel) {
  // K z(λ) by the two-sided resolvent equals the kernel's semi-implicit feedback at λ where the
  // latter does not cancel (h/λ ≤ 1), and the dense solve everywhere.
  std::mt19937_64 rng(5);
  for (int n : {1, 2, 3, 4}) {  // n = 6 with h/λ ≈ 20: cancellation in the data itself
    const HomogeneousDesign D = design_homogeneous(n, 1.0);
    const StateVector K = D.K;
    const StateMatrix P = D.P;
    const double h = 5e-3;
    const ConsistentLaw law(K, P, h);
    for (int trial = 0; trial < 40; ++trial) {
      const Vector y = Vector::Random(n);
      const double lambda = std::exp(std::uniform_real_distribution<>(-6, 2)(rng));
      const double u = law.feedback(y.data(), lambda);
      const Matrix AK = shift_matrix(n) + input_vector(n) * D.K.transpose();
      const Vector z = (Matrix::Identity(n, n) - (h / lambda) * AK)
                           .partialPivLu()
                           .solve(dilation(n, 1.0 / lambda) * y);
      const double dense = D.K.dot(z);
      EXPECT_NEAR(u, dense, 1e-7 * (1.0 + std::abs(dense))) << "n = " << n << " λ = " << lambda;
      if (h <= lambda) {
        const double semi = semi_implicit_feedback(K, lambda, h, y);
        EXPECT_NEAR(u, semi, 1e-10 * (1.0 + std::abs(semi)));
      }
    }
  }
}

TEST(Consistent, IsHomogeneous) {
  // z(s; D_r(λ)y, h) = z(s/λ; y, h/λ): s(D_r(λ)y, h) = λ s(y, h/λ) and u(D_r(λ)y, h) = u(y, h/λ)
  // (degree −1: the sampling step scales like time).
  std::mt19937_64 rng(7);
  for (int n : {2, 3, 4}) {
    const HomogeneousDesign D = design_homogeneous(n, 2.0);
    const HomogeneousNorm V(D.P);
    const StateVector K = D.K;
    const StateMatrix P = D.P;
    for (int trial = 0; trial < 20; ++trial) {
      const double lambda = std::exp(std::uniform_real_distribution<>(-4, 4)(rng));
      const double h = 5e-3;
      const Vector y = test::random_direction(n, rng);
      const Vector yl = dilation(n, lambda) * y;
      const double hb = h / lambda;  // the law keeps a reference to its step
      const ConsistentLaw a(K, P, h), b(K, P, hb);
      const ConsistentSolve ra = a.solve(yl.data(), V(yl)), rb = b.solve(y.data(), V(y));
      ASSERT_TRUE(ra.ok && rb.ok);
      EXPECT_NEAR(ra.V, lambda * rb.V, 1e-10 * ra.V);
      auto ca = consistent_hosmc(D, h), cb = consistent_hosmc(D, h / lambda);
      const double ua = ca->step(0.0, yl).u, ub = cb->step(0.0, y).u;
      EXPECT_NEAR(ua, ub, 1e-9 * (1.0 + std::abs(ub))) << "n = " << n << " λ = " << lambda;
    }
  }
}

TEST(Consistent, TendsToTheContinuousLawAsTheStepShrinks) {
  // s = V_y − O(h) and u = K D_r(V_y⁻¹) y + O(h): the error shrinks tenfold with h.
  std::mt19937_64 rng(9);
  for (int n : {2, 3, 4}) {
    const HomogeneousDesign D = design_homogeneous(n, 2.0);
    const HomogeneousNorm V(D.P);
    for (int trial = 0; trial < 10; ++trial) {
      const Vector y = test::random_direction(n, rng) * 2.0;
      const double u0 = ilf_feedback(StateVector(D.K), V(y), y);
      double last = 0.0;
      for (double h : {1e-3, 1e-4, 1e-5, 1e-6}) {
        const double err = std::abs(consistent_hosmc(D, h)->step(0.0, y).u - u0);
        if (h < 1e-3) {
          EXPECT_LT(err, 0.2 * last) << "n = " << n << " h = " << h;
          EXPECT_GT(err, 0.02 * last) << "first order, not exact: n = " << n << " h = " << h;
        }
        last = err;
      }
      EXPECT_LT(last, 1e-4 * (1.0 + std::abs(u0)));
    }
  }
}

TEST(Consistent, DisturbanceFreeDiscreteLoopConvergesInFiniteTime) {
  // The discrete closed loop the law is consistent with, x_{k+1} = x̂_{k+1}, from far states
  // (V_0 = 5 … 50): V decreases at every step by ρh (the continuous dV/dt = −ρ of the design)
  // while V ≫ h, then superlinearly (order n/(n−1)): V < 1e-12 V_0 after about V_0/(ρh) steps,
  // the continuous settling time. The explicitly sampled law on this loop stalls at V ~ h.
  std::mt19937_64 rng(13);
  const double h = 5e-3, rho = 2.0;
  for (int n : {2, 3, 4}) {
    const HomogeneousDesign D = design_homogeneous(n, rho);
    const HomogeneousNorm V(D.P);
    const StateVector K = D.K;
    const StateMatrix P = D.P;
    const ConsistentLaw law(K, P, h);
    for (double V0 : {5.0, 50.0}) {
      Vector x = dilation(n, V0) * test::random_direction(n, rng);
      const double start = V(x);
      double Vk = start;
      int k = 0, slow = 0;
      for (; k < 100000 && Vk > 1e-12 * start; ++k) {
        const ConsistentSolve r = law.solve(x.data(), Vk);
        ASSERT_TRUE(r.ok);
        x = dense_step(D, r.V, h, x);
        const double next = V(x);
        ASSERT_LT(next, Vk) << "n = " << n << " k = " << k;
        if (Vk > 1.0 && Vk - next < 0.9 * rho * h) ++slow;
        Vk = next;
      }
      const double steps = start / (rho * h);
      std::printf("n = %d, V0 = %.3g: V < 1e-12 V0 after %d steps (V0/(ρh) = %.1f)\n", n, start, k,
                  steps);
      EXPECT_EQ(slow, 0) << "n = " << n;
      EXPECT_GT(k, 0.9 * steps);
      EXPECT_LT(k, 1.1 * steps + 30);
    }
    // The explicitly sampled law on the same implicit-Euler loop: no convergence below ~h.
    Vector x = dilation(n, 5.0) * test::random_direction(n, rng);
    double Vk = V(x), lowest = Vk;
    for (int k = 0; k < 2000; ++k) {
      const double Ve = V(x);
      const Matrix Ks = D.K.transpose() * dilation(n, 1.0 / Ve);
      x = (Matrix::Identity(n, n) - h * shift_matrix(n))
              .partialPivLu()
              .solve(x + h * input_vector(n) * (Ks * x)(0, 0));
      Vk = V(x);
      if (k > 1500) lowest = std::min(lowest, Vk);
    }
    EXPECT_GT(lowest, 1e-4) << "n = " << n;
  }
}

TEST(Consistent, DelayedLawUsesTheSolvedNormInPsi) {
  // Before the window's floor matters (first sample: M = V_y, floor e^{1−χ} M^χ < s for V_y
  // near 1), Ψ = s and u is the ILF consistent law's; the window holds the measured V_y.
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  const HomogeneousNorm V(D.P);
  const double h = 5e-3;
  DelayedHosmc d(DelayedHosmcParams{.gains = {D.K, D.P},
                                    .chi = 1.1,
                                    .eta = 0.1,
                                    .discretization = IlfDiscretization::kConsistent,
                                    .step = h});
  Vector y(3);
  y << 0.1, 1.0, 3.0;
  const ControlSample c = d.step(0.0, y);
  const ControlSample i = consistent_hosmc(D, h)->step(0.0, y);
  const double Vy = V(y);
  ASSERT_LT(std::exp(1.0 - 1.1) * std::min(Vy, std::pow(Vy, 1.1)), c.psi);
  EXPECT_LT(c.psi, Vy);
  EXPECT_NEAR(c.V, Vy, 1e-12 * Vy);
  EXPECT_DOUBLE_EQ(c.u, i.u);
  // Later, with y shrunk a hundredfold, the floor from the window's V_y holds Ψ above s.
  const ControlSample later = d.step(h, y * 0.01);
  EXPECT_NEAR(later.psi, std::exp(1.0 - 1.1) * std::min(Vy, std::pow(Vy, 1.1)), 1e-12);
  const double semi = semi_implicit_feedback(StateVector(D.K), later.psi, h, y * 0.01);
  EXPECT_NEAR(later.u, semi, 1e-12 * std::abs(semi));
}

TEST(Consistent, AStepToTheOriginIsSolved) {
  // y along b with |y_n| small: (C) has no root, x̂ = 0 solves the implicit step with
  // u = −y_n/h (0 = y + h b u), which the law returns, unflagged.
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  const double h = 5e-3;
  for (double yn : {1e-4, -3e-3}) {
    Vector y = Vector::Zero(3);
    y[2] = yn;
    const ControlSample s = consistent_hosmc(D, h)->step(0.0, y);
    EXPECT_EQ(s.status, 0u);
    EXPECT_NEAR(s.u, -yn / h, 1e-9 * std::abs(yn / h));
  }
}

TEST(Consistent, AnUncertifiedSolveIsReported) {
  // A P with a NaN: no value of (C) is a number, no root is certified; the solve says so and
  // returns V_y (the controllers then use the semi-implicit law and flag NORM_LIMIT).
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  const StateVector K = D.K;
  StateMatrix P = D.P;
  P(1, 1) = std::nan("");
  const double h = 5e-3;
  const ConsistentLaw law(K, P, h);
  const ConsistentSolve r = law.solve(test::paper_x0().data(), 1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.V, 1.0);
}

TEST(Consistent, RefusesAZeroStep) {
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  EXPECT_THROW(
      Hosmc(HosmcParams{.gains = {D.K, D.P}, .discretization = IlfDiscretization::kConsistent}),
      InputError);
  EXPECT_EQ(parse_ilf_discretization("consistent"), IlfDiscretization::kConsistent);
}

}  // namespace
}  // namespace dhosmc
