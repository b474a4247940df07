// Plants other than the chain (issue 17): a linear plant in Brunovsky coordinates and a nonlinear
// plant in normal form, each checked against the chain it is mapped to.
#include "dhosmc/sim/plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <random>

#include "../test_util.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

using Rec = test::Recorder;
using Row = test::Recorder::Row;

// The controller form of a controllable single-input pair, computed here independently of the
// design layer: q the last row of the inverse controllability matrix, T = [q; qA; …; qA^{n−1}],
// so T b = e_n (β = 1) and the last row of T A T⁻¹ is aᵀ = q Aⁿ T⁻¹.
ChainForm controller_form(const Matrix& A, const Vector& b) {
  const int n = static_cast<int>(A.rows());
  Matrix C(n, n);
  Vector v = b;
  for (int j = 0; j < n; ++j) {
    C.col(j) = v;
    v = A * v;
  }
  const Eigen::RowVectorXd q = C.inverse().row(n - 1);
  ChainForm F;
  F.T.resize(n, n);
  Eigen::RowVectorXd r = q;
  for (int i = 0; i < n; ++i) {
    F.T.row(i) = r;
    r = r * A;
  }
  F.T_inv = F.T.inverse();
  F.a = (r * F.T_inv).transpose();
  F.beta = 1.0;
  Eigen::JacobiSVD<Matrix> svd(F.T);
  F.cond_T = svd.singularValues()(0) / svd.singularValues()(n - 1);
  return F;
}

PlantSpec chain_as_linear(int n) {
  PlantSpec p;
  p.kind = PlantKind::kLinear;
  p.A = shift_matrix(n);
  p.b = input_vector(n);
  p.form.T = p.form.T_inv = Matrix::Identity(n, n);
  p.form.a = Vector::Zero(n);
  return p;
}

DelayedHosmcParams delayed(const HomogeneousDesign& D, double eta, double h) {
  DelayedHosmcParams p;
  p.gains = {D.K, D.P};
  p.chi = 1.1;
  p.eta = eta;
  p.step = h;
  return p;
}

HosmcParams ilf(const HomogeneousDesign& D, double h) {
  HosmcParams p;
  p.gains = {D.K, D.P};
  p.v_min = 0.01;
  p.step = h;
  return p;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(Plant, LinearPlantWithTheChainsOwnAbReproducesTheChainBitForBit) {
  for (Method method : {Method::kEuler, Method::kRk4}) {
    const HomogeneousDesign D = design_homogeneous(3, 2.0);
    DelayedHosmc a(delayed(D, 0.1, 5e-3)), b(delayed(D, 0.1, 5e-3));
    Hosmc c(ilf(D, 5e-3)), e(ilf(D, 5e-3));
    SimulationSpec spec;
    spec.duration = 3.0;
    spec.method = method;
    spec.substeps = method == Method::kRk4 ? 2 : 1;
    SignalGenerator s1(test::paper_signals(), 3, 7), s2(test::paper_signals(), 3, 7);
    Simulator chain(spec, test::paper_x0(), s1, {&a, &c});
    Simulator linear(spec, test::paper_x0(), s2, {&b, &e}, chain_as_linear(3));
    Rec r1, r2;
    chain.run(r1);
    linear.run(r2);
    ASSERT_EQ(r1.loops.size(), 2u);
    for (int j = 0; j < 2; ++j) {
      ASSERT_EQ(r1.loops[j].size(), r2.loops[j].size());
      ASSERT_EQ(r1.loops[j].size(), 601u);
      for (std::size_t k = 0; k < r1.loops[j].size(); ++k) {
        const Row &p = r1.loops[j][k], &q = r2.loops[j][k];
        ASSERT_TRUE(same_bits(p.u, q.u)) << k;
        ASSERT_TRUE(same_bits(p.v, q.v)) << k;
        for (int i = 0; i < 3; ++i) ASSERT_TRUE(same_bits(p.x[i], q.x[i])) << k << " " << i;
        for (int i = 0; i < 3; ++i) ASSERT_TRUE(same_bits(p.y[i], q.y[i])) << k << " " << i;
      }
    }
  }
}

// A random controllable (A, b): the plant driven through z = T y, u = v − aᵀz is the chain
// ż = A_chain z + e_n (v + d), run from T x0 with the same d: x_k = T⁻¹ z_k to rounding. Exactly
// so for Euler (the right-hand side at the sample); with RK4 the held u leaves aᵀ(z(t) − z_k)
// inside the sample, the sampled-data effect of the transformation (d_eff, O(h)).
TEST(Plant, RandomLinearPlantInClosedLoopIsTheChainMappedBack) {
  std::mt19937_64 gen(17);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int n = 2; n <= 6; ++n) {
    Matrix A(n, n);
    Vector b(n);
    for (int i = 0; i < n; ++i) {
      b[i] = N(gen);
      for (int j = 0; j < n; ++j) A(i, j) = N(gen);
    }
    PlantSpec p;
    p.kind = PlantKind::kLinear;
    p.A = A;
    p.b = b;
    p.form = controller_form(A, b);
    ASSERT_LT(p.form.cond_T, 1e5) << n;
    // A linear chain law (poles at −2), so that the closed loop does not amplify rounding:
    // u = K z with s^n − K_n s^{n−1} − … − K_1 = (s + 2)^n.
    Vector K(n);
    for (int i = 0; i < n; ++i) {
      double binom = 1;
      for (int j = 0; j < i; ++j) binom = binom * (n - j) / (j + 1);
      K[i] = -binom * std::pow(2.0, n - i);
    }
    LinearFeedback c1(K), c2(K);
    SignalSpec sig;
    sig.d = "0.3*sin(2*t) + 0.1*randn()";
    SignalGenerator s1(sig, n, 3), s2(sig, n, 3);
    SimulationSpec spec;
    spec.step = 1e-3;
    spec.duration = 5.0;
    Vector x0 = Vector::LinSpaced(n, 0.5, -0.5);
    const Vector z0 = p.form.T * x0;
    Simulator plant(spec, x0, s1, {&c1}, p);
    Simulator chain(spec, z0, s2, {&c2});
    Rec rp, rc;
    plant.run(rp);
    chain.run(rc);
    ASSERT_FALSE(plant.status()[0].diverged) << n;
    ASSERT_FALSE(chain.status()[0].diverged) << n;
    ASSERT_EQ(rp.loops[0].size(), rc.loops[0].size());
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < rp.loops[0].size(); ++k) {
      const Vector z = p.form.T * rp.loops[0][k].x;
      worst = std::max(worst, (z - rc.loops[0][k].x).norm());
      scale = std::max(scale, rc.loops[0][k].x.norm());
      // The controller sees the chain: its v is the chain's u, and the plant's d_eff is the
      // chain's d (β = 1, no noise, no δ).
      if (k < 5 || k % 100 == 0) {
        EXPECT_NEAR(rp.loops[0][k].v, rc.loops[0][k].u, 1e-7 * (1 + std::abs(rc.loops[0][k].u)));
        EXPECT_NEAR(rp.loops[0][k].d, rc.loops[0][k].d, 1e-7 * (1 + std::abs(rc.loops[0][k].u)));
      }
    }
    EXPECT_LE(worst, 1e-9 * p.form.cond_T * scale) << "n = " << n << " cond " << p.form.cond_T;
    // And the loop converged: the chain's finite-time law does its job on the real plant.
    EXPECT_LT(rc.loops[0].back().x.norm(), 0.5 * z0.norm()) << n;
  }
}

// The split of the signals a linear plant's samples carry, against T from the controller form
// computed above: β d and T δ for δ in every channel and depending on the state, and the matched
// part β d + (T δ)_n is the d_eff the chain sees (no noise, no actuator: nothing else enters).
// A third-order linear plant with a dense T, in its controller form (β = 1).
PlantSpec dense_linear_plant() {
  PlantSpec p;
  p.kind = PlantKind::kLinear;
  p.A.resize(3, 3);
  p.A << 0.5, -1.0, 0.2, 1.0, 0.0, 0.3, -0.4, 0.7, -1.0;
  p.b.resize(3);
  p.b << 0.3, -0.2, 1.1;
  p.form = controller_form(p.A, p.b);
  return p;
}

TEST(Plant, LinearPlantSamplesSplitTheSignalsInChainCoordinates) {
  const PlantSpec p = dense_linear_plant();
  const Matrix& T = p.form.T;
  ASSERT_GT((T - Matrix::Identity(3, 3)).norm(), 0.1);  // a dense T: the split is not trivial
  SignalSpec sig;
  sig.d = "0.4*sign(x2)";
  sig.delta = {"0.2*cos(t)", "0.1*x1", "0.05"};
  SignalGenerator signals(sig, 3, 1, /*matched_delta_allowed=*/true);
  Vector K(3);
  K << -8, -12, -6;  // (s + 2)^3
  LinearFeedback c(K);
  SimulationSpec spec;
  spec.step = 1e-2;
  spec.duration = 1.0;
  spec.method = Method::kRk4;
  Vector x0(3);
  x0 << 0.5, -0.3, 0.2;
  Simulator sim(spec, x0, signals, {&c}, p);
  Rec r;
  sim.run(r);
  ASSERT_EQ(r.loops[0].size(), 101u);
  for (const Row& row : r.loops[0]) {
    Vector delta(3);
    delta << 0.2 * std::cos(row.t), 0.1 * row.x[0], 0.05;
    const double d = row.x[1] > 0 ? 0.4 : row.x[1] < 0 ? -0.4 : 0.0;
    ASSERT_EQ(row.delta_chain.size(), 3);
    const Vector want = T * delta;
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(row.delta_chain[i], want[i], 1e-14 * (1 + T.norm() * delta.norm())) << row.t;
    EXPECT_EQ(row.beta_d, p.form.beta * d);
    EXPECT_NEAR(row.d, row.beta_d + row.delta_chain[2], 1e-14) << row.t;
  }
  // The other plants carry no split.
  SignalGenerator s2(test::paper_signals(), 3, 1);
  LinearFeedback c2(K);
  LoopHardware hw;
  hw.actuator.u_max = 100;
  Simulator chain(spec, x0, s2, {&c2}, PlantSpec{}, hw);
  Rec rc;
  chain.run(rc);
  EXPECT_EQ(rc.loops[0][0].delta_chain.size(), 0);
  EXPECT_TRUE(std::isnan(rc.loops[0][0].beta_d));
}

// θ̈ = −(g₀/ℓ) sin θ... upright pendulum: ẋ1 = x2, ẋ2 = 9.81 sin x1 − 0.2 x2 + (1 + 0.5 cos x1) u.
PlantSpec pendulum() {
  PlantSpec p;
  p.kind = PlantKind::kNormalForm;
  p.f = "9.81*sin(x1) - 0.2*x2";
  p.g = "1 + 0.5*cos(x1)";
  return p;
}

TEST(Plant, PendulumWithExactNominalModelBehavesAsTheChain) {
  const HomogeneousDesign D = design_homogeneous(2, 1.0);
  // A linear law (to rounding) and the delayed HOSMC (its window maximum and Newton iterations
  // turn rounding into small differences).
  LinearFeedback c1(D.K), c2(D.K);
  DelayedHosmc c3(delayed(D, 0.05, 1e-3)), c4(delayed(D, 0.05, 1e-3));
  SignalSpec sig;  // no d: the chain sees g·d, the plain chain d
  SignalGenerator s1(sig, 2, 1), s2(sig, 2, 1);
  SimulationSpec spec;  // Euler: f and g at the sample, where the cancellation is exact
  spec.step = 1e-3;
  spec.duration = 3.0;
  Vector x0(2);
  x0 << 0.8, -0.5;
  Simulator plant(spec, x0, s1, {&c1, &c3}, pendulum());
  Simulator chain(spec, x0, s2, {&c2, &c4});
  Rec rp, rc;
  plant.run(rp);
  chain.run(rc);
  double worst[2] = {0, 0};
  for (int j = 0; j < 2; ++j)
    for (std::size_t k = 0; k < rp.loops[j].size(); ++k)
      worst[j] = std::max(worst[j], (rp.loops[j][k].x - rc.loops[j][k].x).norm());
  // The cancellation f + g (v − f)/g = v holds to rounding.
  EXPECT_LT(worst[0], 1e-12);
  EXPECT_LT(worst[1], 1e-3);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(rp.loops[j].back().x.norm(), 2e-2) << j;
    EXPECT_NEAR(rp.loops[j].back().x.norm(), rc.loops[j].back().x.norm(), 1e-3) << j;
  }
  // Euler at the sample is exact: ẋ_n(t_k) = v_k, so d_eff = 0 to rounding.
  for (const Row& r : rp.loops[0]) EXPECT_NEAR(r.d, 0.0, 1e-12 * (1 + std::abs(r.v)));
}

// With ĝ = 0.8 g the cancellation leaves d_eff = (g/ĝ − 1)(v − f) = 0.25 (v − f): the measured d
// must equal it, and — Euler, one substep — the finite difference (x_n(k+1) − x_n(k))/h − v_k.
TEST(Plant, PendulumModelErrorIsTheMeasuredDisturbance) {
  PlantSpec p = pendulum();
  p.g_nominal = "0.8*(1 + 0.5*cos(x1))";
  const HomogeneousDesign D = design_homogeneous(2, 1.0);
  Hosmc c(ilf(D, 1e-3));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  SimulationSpec spec;
  spec.step = 1e-3;
  spec.duration = 2.0;
  Vector x0(2);
  x0 << 0.8, -0.5;
  Simulator sim(spec, x0, s, {&c}, p);
  Rec r;
  sim.run(r);
  const auto& rows = r.loops[0];
  double biggest = 0;
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const double x1 = rows[k].x[0], x2 = rows[k].x[1];
    const double f = 9.81 * std::sin(x1) - 0.2 * x2;
    const double model_error = 0.25 * (rows[k].v - f);
    const double fd = (rows[k + 1].x[1] - rows[k].x[1]) / 1e-3 - rows[k].v;
    EXPECT_NEAR(rows[k].d, model_error, 1e-9 * (1 + std::abs(rows[k].v) + std::abs(f))) << k;
    EXPECT_NEAR(rows[k].d, fd, 1e-6 * (1 + std::abs(rows[k].v) + std::abs(f))) << k;
    // The applied u is the one computed with the wrong ĝ.
    EXPECT_NEAR(rows[k].u, (rows[k].v - f) / (0.8 * (1 + 0.5 * std::cos(x1))),
                1e-12 * (1 + std::abs(rows[k].u)));
    biggest = std::max(biggest, std::abs(rows[k].d));
  }
  EXPECT_GT(biggest, 0.5);  // the model error is not small: the check is not vacuous
}

// Plant::sample_rhs against hand computations: ẋ is rhs() bit for bit and the formula of eq.
// (LS), and d_eff = ż_n − v with ż = T ẋ (linear, v = aᵀz_meas + β u_command by the definition
// of u_command) or ż_n = ẋ_n (normal form): for a dense T with β = 2 and a t-dependent f, g. The
// plant keeps nothing between calls: the points in the reverse order give the same bits.
TEST(Plant, SampleRhsIsTheRhsAndTheEffectiveDisturbanceOfOneEvaluation) {
  struct Point {
    double t, u_command, u_applied, d, v;
    StateVector x, w, delta;
  };
  const std::vector<Point> points{
      {0.0, 0.3, 0.3, 0.0, 0.4, test::vec({0.5, -0.3, 0.2}), test::vec({0, 0, 0}),
       test::vec({0, 0, 0})},
      {1.7, -2.5, -1.0, 0.35, -3.0, test::vec({-1.2, 0.8, 2.5}), test::vec({1e-2, -3e-3, 2e-2}),
       test::vec({0.1, -0.2, 0.3})},
      {4.2, 12.0, 10.0, -0.8, 7.5, test::vec({3.0, -4.0, 0.7}), test::vec({-0.2, 0.1, 0.05}),
       test::vec({-0.4, 0.0, -0.15})},
  };
  PlantSpec lin = dense_linear_plant();
  const Matrix A = lin.A;
  const Vector b = lin.b;
  lin.form.T *= 2.0;  // T b = 2 e_n: β = 2, a unchanged (T A T⁻¹ does not see the scale)
  lin.form.T_inv *= 0.5;
  lin.form.beta = 2.0;
  PlantSpec nf;
  nf.kind = PlantKind::kNormalForm;
  nf.f = "9.81*sin(x1) - 0.2*x2*x3 + t";
  nf.g = "1 + 0.5*cos(x1)*(1 + 0.1*t)";
  for (const PlantSpec& ps : {lin, nf, PlantSpec{}}) {
    Plant forward(ps, 3), backward(ps, 3), reference(ps, 3);
    for (Plant* p : {&forward, &backward, &reference}) p->start(points[0].x);
    std::vector<StateVector> xdot(points.size(), StateVector::Zero(3));
    std::vector<double> d_eff(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& q = points[i];
      StateVector z(3);
      forward.to_chain(q.x + q.w, z);
      ASSERT_TRUE(forward.sample_rhs(q.t, q.x, z, q.u_command, q.u_applied, q.d, q.delta, q.v,
                                     xdot[i], d_eff[i]))
          << to_string(ps.kind) << " " << i;
      StateVector want(3);
      ASSERT_TRUE(reference.rhs(q.t, q.x, q.u_applied + q.d, q.delta, want));
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(xdot[i][k], want[k])) << i << " " << k;
      const double scale = 1 + std::abs(q.v) + 10 * q.x.norm() + std::abs(q.u_applied);
      if (ps.kind == PlantKind::kLinear) {
        const Vector xd = A * Vector(q.x) + b * (q.u_applied + q.d) + Vector(q.delta);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(xdot[i][k], xd[k], 1e-14 * scale);
        const Matrix& T = lin.form.T;
        const Vector& a = lin.form.a;
        const Vector zm = T * Vector(q.x + q.w);
        const double hand = 2.0 * q.d + 2.0 * (q.u_applied - q.u_command) +
                            a.dot(T * Vector(q.x) - zm) + (T * Vector(q.delta))[2];
        EXPECT_NEAR(d_eff[i], hand, 1e-13 * scale * T.norm()) << i;
        // ż_n − v with v the one u_command realizes from the measurement.
        const double v = a.dot(zm) + 2.0 * q.u_command;
        EXPECT_NEAR(d_eff[i] + v, (T * xd)[2], 1e-12 * scale * T.norm()) << i;
        if (i > 0) EXPECT_GT(std::abs(hand - 2.0 * q.d), 1e-3) << i;  // not d alone
      } else if (ps.kind == PlantKind::kNormalForm) {
        const double f = 9.81 * std::sin(q.x[0]) - 0.2 * q.x[1] * q.x[2] + q.t;
        const double g = 1 + 0.5 * std::cos(q.x[0]) * (1 + 0.1 * q.t);
        const double xd_n = f + g * (q.u_applied + q.d) + q.delta[2];
        EXPECT_NEAR(xdot[i][2], xd_n, 1e-14 * scale);
        EXPECT_NEAR(xdot[i][0], q.x[1] + q.delta[0], 1e-15 * scale);
        EXPECT_NEAR(d_eff[i], xd_n - q.v, 1e-13 * scale) << i;
      } else {
        EXPECT_EQ(d_eff[i], q.d + (q.u_applied - q.u_command)) << i;
        EXPECT_EQ(xdot[i][2], q.u_applied + q.d + q.delta[2]);
      }
    }
    if (ps.kind == PlantKind::kChain) EXPECT_TRUE(same_bits(d_eff[0], points[0].d));  // u = u_c
    for (std::size_t i = points.size(); i-- > 0;) {
      const Point& q = points[i];
      StateVector z(3), xd(3);
      double de = 0.0;
      backward.to_chain(q.x + q.w, z);
      backward.sample_rhs(q.t, q.x, z, q.u_command, q.u_applied, q.d, q.delta, q.v, xd, de);
      EXPECT_TRUE(same_bits(de, d_eff[i])) << to_string(ps.kind) << " " << i;
      for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(xd[k], xdot[i][k]));
    }
  }
}

// Every substep of a sample on the general path: a normal-form plant whose f, g and d depend on
// the state, u held over the sample, against RK4 and Euler written here (d at each stage's time
// and state). The first stage of substep 0 is the sample's ẋ, the others are evaluated anew: a
// stale or misplaced stage shows up as an O(h) error.
TEST(Plant, SubstepsOfANormalFormPlantAreTheIndependentIntegrator) {
  auto f = [](double x1, double x2) { return 9.81 * std::sin(x1) - 0.2 * x2; };
  auto g = [](double x1) { return 1 + 0.5 * std::cos(x1); };
  auto d = [](double x1, double t) { return 0.3 * std::sin(x1) + 0.2 * std::cos(5 * t); };
  auto rhs = [&](double t, const Vector& x, double u) {
    Vector xd(2);
    xd << x[1] + 0.1 * std::cos(t), f(x[0], x[1]) + g(x[0]) * (u + d(x[0], t));
    return xd;
  };
  for (Method method : {Method::kEuler, Method::kRk4}) {
    SignalSpec sig;
    sig.d = "0.3*sin(x1) + 0.2*cos(5*t)";
    sig.delta = {"0.1*cos(t)", "0"};
    SignalGenerator s(sig, 2, 1);
    LinearFeedback c(test::vec<Vector>({-4.0, -4.0}));
    SimulationSpec spec;
    spec.step = 2e-2;
    spec.duration = 2.0;
    spec.method = method;
    spec.substeps = 3;
    Simulator sim(spec, test::vec<Vector>({0.8, -0.5}), s, {&c}, pendulum());
    Rec r;
    sim.run(r);
    ASSERT_FALSE(sim.status()[0].diverged);
    const auto& rows = r.loops[0];
    ASSERT_EQ(rows.size(), 101u);
    const double hs = spec.step / 3;
    double worst = 0.0, moved = 0.0;
    for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
      Vector x = rows[k].x;
      const double u = rows[k].u, t = rows[k].t;
      // d_eff = ẋ_2 − v at the sample (δ_2 = 0).
      EXPECT_NEAR(rows[k].d, rhs(t, x, u)[1] - rows[k].v, 1e-12 * (1 + std::abs(rows[k].v)));
      for (int j = 0; j < 3; ++j) {
        const double tj = t + j * hs;
        if (method == Method::kEuler) {
          x += hs * rhs(tj, x, u);
          continue;
        }
        const Vector k1 = rhs(tj, x, u), k2 = rhs(tj + hs / 2, x + hs / 2 * k1, u);
        const Vector k3 = rhs(tj + hs / 2, x + hs / 2 * k2, u), k4 = rhs(tj + hs, x + hs * k3, u);
        x += hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      worst = std::max(worst, (x - rows[k + 1].x).norm() / (1 + x.norm()));
      moved = std::max(moved, (rows[k + 1].x - rows[k].x).norm());
    }
    EXPECT_LT(worst, 1e-13) << (method == Method::kRk4 ? "rk4" : "euler");
    EXPECT_GT(moved, 1e-2);  // the state moves by far more than the tolerance each sample
  }
}

TEST(Plant, GReachingZeroIsReportedWithItsTime) {
  PlantSpec p;
  p.kind = PlantKind::kNormalForm;
  p.f = "0";
  p.g = "1 - t";  // the input loses its effect at t = 1
  p.g_nominal = "1";
  LinearFeedback c(Vector::Constant(2, -1.0));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  SimulationSpec spec;
  spec.step = 0.01;
  spec.duration = 3.0;
  spec.method = Method::kRk4;
  Simulator sim(spec, Vector::Ones(2), s, {&c}, p);
  Rec r;
  sim.run(r);
  const LoopStatus& st = sim.status()[0];
  ASSERT_TRUE(st.diverged);
  EXPECT_NE(st.reason.find("plant.g"), std::string::npos) << st.reason;
  EXPECT_GE(st.time, 1.0);
  EXPECT_LE(st.time, 1.0 + 0.01);
  EXPECT_LE(r.loops[0].back().t, 1.0);
}

TEST(Plant, GNominalZeroAtASampleStopsTheLoop) {
  PlantSpec p;
  p.kind = PlantKind::kNormalForm;
  p.f = "0";
  p.g = "1";
  p.g_nominal = "t < 0.5 ? 1 : 0";
  LinearFeedback c(Vector::Constant(2, -1.0));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  SimulationSpec spec;
  spec.step = 0.01;
  spec.duration = 1.0;
  Simulator sim(spec, Vector::Ones(2), s, {&c}, p);
  Rec r;
  sim.run(r);
  ASSERT_TRUE(sim.status()[0].diverged);
  EXPECT_NE(sim.status()[0].reason.find("g_nominal"), std::string::npos);
  EXPECT_NEAR(sim.status()[0].time, 0.5, 1e-12);
}

TEST(Plant, BadPlantsAreRefusedNamingTheKey) {
  auto msg = [](const PlantSpec& p, int n) {
    try {
      validate(p, n);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PlantSpec p = chain_as_linear(3);
  p.A = Matrix::Zero(3, 2);
  EXPECT_EQ(msg(p, 3), "plant.A must be square, got 3x2");
  p = chain_as_linear(3);
  p.b = Vector::Ones(2);
  EXPECT_NE(msg(p, 3).find("plant.b has 2 entries, expected 3"), std::string::npos);
  p = chain_as_linear(3);
  p.form.T(0, 1) = 0.5;  // not the transformation of (A, b)
  EXPECT_NE(msg(p, 3).find("chain form does not transform"), std::string::npos) << msg(p, 3);
  PlantSpec q = pendulum();
  q.f = "x3 + x1";
  EXPECT_EQ(msg(q, 2), "plant.f = \"x3 + x1\" uses x3 but the plant has order 2");
  q = pendulum();
  q.g = "y + 1";
  EXPECT_NE(msg(q, 2).find("plant.g = \"y + 1\": unknown name y"), std::string::npos) << msg(q, 2);
  q = pendulum();
  q.g_nominal = "1 +";
  EXPECT_NE(msg(q, 2).find("plant.g_nominal = \"1 +\""), std::string::npos) << msg(q, 2);
  q = pendulum();
  q.g = "";
  EXPECT_EQ(msg(q, 2), "plant.g is required for plant.kind = \"normal-form\"");
  q = pendulum();
  q.g = "x1 - 0.25";  // the input has no effect at x1 = 0.25
  Plant plant(q, 2);
  EXPECT_NO_THROW(plant.start(StateVector(Vector::Ones(2))));
  try {
    plant.start(StateVector(Vector::Constant(2, 0.25)));
    ADD_FAILURE() << "g(x0) = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plant.g is 0 at plant.x0"), std::string::npos);
  }
}

}  // namespace
}  // namespace dhosmc
