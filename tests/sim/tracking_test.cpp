// Reference tracking wired into the simulator ([reference], issue 17 item 5): the error
// e = x − x_ref of a linear law against the closed-loop error ODE solved by hand, Levant's
// estimated derivatives within a measured bound, a DC motor (linear plant, output c x) and the
// refusals naming the key.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/control/baselines.hpp"
#include "dhosmc/design/plant_transform.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/io/scenario_file.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

using Rec = test::Recorder;
using Row = test::Recorder::Row;
using test::vec;

// ë = −4ė − 4e, double pole at −2: e(t) = (e0 + (ė0 + 2 e0) t) e^{−2t}, by hand.
double error_ode(double e0, double de0, double t) {
  return (e0 + (de0 + 2 * e0) * t) * std::exp(-2 * t);
}
double error_ode_rate(double e0, double de0, double t) {
  return ((de0 + 2 * e0) - 2 * (e0 + (de0 + 2 * e0) * t)) * std::exp(-2 * t);
}

SimulationSpec rk4(double step, double duration) {
  SimulationSpec s;
  s.step = step;
  s.duration = duration;
  s.method = Method::kRk4;
  s.substeps = 4;
  return s;
}

TEST(Tracking, ChainErrorObeysTheClosedLoopErrorOde) {
  LinearFeedback c(vec({-4, -4}));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  LoopHardware hw;
  hw.reference = {.r = "sin(t)", .derivatives = {"cos(t)", "-sin(t)"}};
  const double h = 1e-3;
  Simulator sim(rk4(h, 6.0), vec({1, 0}), s, {&c}, PlantSpec{}, hw);
  Rec r;
  sim.run(r);
  ASSERT_EQ(r.loops[0].size(), 6001u);
  // e(0) = x0 − (sin 0, cos 0) = (1, −1).
  double worst = 0;
  for (const Row& row : r.loops[0]) {
    const double t = row.t;
    ASSERT_EQ(row.x_ref.size(), 2);
    EXPECT_EQ(row.x_ref[0], std::sin(t));
    EXPECT_EQ(row.x_ref[1], std::cos(t));
    // The controller acted on e and v carries r'' = −sin t.
    EXPECT_DOUBLE_EQ(row.v,
                     -4 * (row.x[0] - std::sin(t)) - 4 * (row.x[1] - std::cos(t)) - std::sin(t));
    worst = std::max(worst, std::abs(row.x[0] - row.x_ref[0] - error_ode(1, -1, t)));
    worst = std::max(worst, std::abs(row.x[1] - row.x_ref[1] - error_ode_rate(1, -1, t)));
  }
  // The zero-order hold is the only difference from the ODE: the feed-forward r'' held over a
  // sample lags the true one by h/2 |r'''| <= h/2 on average, a disturbance that ë + 4ė + 4e
  // divides by 4 at low frequency: |e − e_ode| ≲ h/8 (measured 1.28e-4 at h = 1e-3; a wrong
  // sign of the feed-forward or of x_ref gives errors ~ 1).
  std::printf("chain: max |e - e_ode| = %.3g at h = %g\n", worst, h);
  EXPECT_LT(worst, 1.5 * h / 8);
  EXPECT_GT(worst, 0.0);
}

TEST(Tracking, LevantDerivativesTrackWithinABound) {
  LinearFeedback c(vec({-4, -4}));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1);
  LoopHardware hw;
  hw.reference = {.r = "sin(t)", .differentiate = true, .L = 2.0};
  Simulator sim(rk4(1e-3, 10.0), vec({0, 1}), s, {&c}, PlantSpec{}, hw);
  Rec r;
  sim.run(r);
  double worst = 0, worst_ref = 0;
  for (const Row& row : r.loops[0]) {
    if (row.t < 5.0) continue;
    worst = std::max(worst, std::abs(row.x[0] - std::sin(row.t)));
    worst_ref = std::max(worst_ref, std::abs(row.x_ref[1] - std::cos(row.t)));
  }
  // Levant's order-2 estimates at h = 1e-3 (|r'''| <= 1 < L = 2) converge within a few seconds;
  // their error enters e'' + 4e' + 4e = (r'' - r''_est) + 4(r' - r'_est), so e is about a
  // quarter of the r'' error. The bounds are 4x the measured 2.6e-3 and 1e-5: without the
  // feed-forward (or with a diverging estimate) |e| is ~ 0.25, the steady error of
  // e'' + 4e' + 4e = -sin t.
  EXPECT_LT(worst_ref, 4e-5);
  EXPECT_LT(worst, 0.01);
  std::printf("levant: max |x1 - r| over t >= 5: %.3g, max |x_ref2 - cos t|: %.3g\n", worst,
              worst_ref);
}

PlantSpec dc_motor(const Vector& c) {
  PlantSpec p;
  p.kind = PlantKind::kLinear;
  p.A.resize(2, 2);
  p.A << 0, 1, 0, -20;
  p.b = vec({0, 40});
  p.c = c;
  p.form = chain_form(p.A, p.b);
  return p;
}

TEST(Tracking, DcMotorTracksItsOutput) {
  const PlantSpec p = dc_motor(vec({1, 0}));
  // y = x1 = γ z1 with γ = c T⁻¹ e_1: z_ref = (r, ṙ)/γ, and x_ref = T⁻¹ z_ref = (r, ṙ).
  const double gamma = p.c.dot(p.form.T_inv.col(0));
  LinearFeedback c(vec({-4, -4}));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1, true);
  LoopHardware hw;
  hw.reference = {.r = "sin(t)", .derivatives = {"cos(t)", "-sin(t)"}};
  const double h = 1e-3;
  const Vector x0 = vec({0.5, 0});
  Simulator sim(rk4(h, 6.0), x0, s, {&c}, p, hw);
  Rec r;
  sim.run(r);
  // e_z = T x − z_ref obeys the chain's error ODE; x1 − r = γ e_z1.
  const Vector z0 = p.form.T * x0;
  const double e0 = z0[0] - 0.0 / gamma, de0 = z0[1] - 1.0 / gamma;
  double worst = 0, late = 0;
  for (const Row& row : r.loops[0]) {
    EXPECT_NEAR(row.x_ref[0], std::sin(row.t), 1e-12);
    EXPECT_NEAR(row.x_ref[1], std::cos(row.t), 1e-12);
    worst =
        std::max(worst, std::abs(row.x[0] - std::sin(row.t) - gamma * error_ode(e0, de0, row.t)));
    if (row.t >= 5.0) late = std::max(late, std::abs(row.x[0] - std::sin(row.t)));
  }
  std::printf("dc motor: max |x1 - r - gamma e_ode| = %.3g (gamma = %g), late |x1 - r| = %.3g\n",
              worst, gamma, late);
  // Under the hold of u the chain input a'z + βu is not held: a_2 = −20 moves it by ≈ 20 |ż_2| h/2
  // ≤ 10 h on average over a sample, which ë + 4ė + 4e divides by 4: ≲ 2.5 h (measured 2.0e-3).
  EXPECT_LT(worst, 1.5 * 2.5 * h);
  EXPECT_LT(late, 1.5 * 2.5 * h);  // the transient (0.5 + ...)e^{-10} is below 1e-3 by then
  // The same motor in the coordinates x' = S x: another T, γ ≠ 1, x_ref' = T'⁻¹ z_ref' = S x_ref.
  // A linear law is invariant under the scaling of z, so the output y = c' x' = x1 must be the
  // run above to rounding (an independent check of z_ref, γ, the feed-forward and x_ref).
  Matrix S(2, 2);
  S << 2, 1, -1, 3;
  PlantSpec q;
  q.kind = PlantKind::kLinear;
  q.A = S * p.A * S.inverse();
  q.b = S * p.b;
  q.c = S.inverse().transpose() * p.c;
  q.form = chain_form(q.A, q.b);
  const double gamma_q = q.c.dot(q.form.T_inv.col(0));
  LinearFeedback c2(vec({-4, -4}));
  SignalGenerator s2(sig, 2, 1, true);
  Simulator sim2(rk4(h, 6.0), S * x0, s2, {&c2}, q, hw);
  Rec rq;
  sim2.run(rq);
  ASSERT_EQ(rq.loops[0].size(), r.loops[0].size());
  double dev = 0, dev_ref = 0;
  for (std::size_t k = 0; k < r.loops[0].size(); ++k) {
    dev = std::max(dev, std::abs(q.c.dot(rq.loops[0][k].x) - r.loops[0][k].x[0]));
    dev_ref =
        std::max(dev_ref, (rq.loops[0][k].x_ref - S * r.loops[0][k].x_ref).cwiseAbs().maxCoeff());
  }
  std::printf(
      "dc motor in x' = S x: gamma = %g, max |y' - y| = %.3g, max |x_ref' - S x_ref| = %.3g\n",
      gamma_q, dev, dev_ref);
  EXPECT_LT(dev, 1e-12);
  EXPECT_LT(dev_ref, 1e-12);
  // The same run from a scenario file: metrics on e = x − x_ref.
  const std::string text = R"toml([plant]
order = 2
x0 = [0.5, 0.0]
kind = "linear"
A = [[0, 1], [0, -20]]
b = [0, 40]
c = [1, 0]
[reference]
r = "sin(t)"
derivatives = ["cos(t)", "-sin(t)"]
[simulation]
step = 1e-3
duration = 6.0
method = "rk4"
substeps = 4
[[controller]]
kind = "linear"
K = [-4, -4]
)toml";
  const ScenarioFile f = read_scenario_text(text, "dc.toml", {});
  EXPECT_EQ(f.scenario.reference.r, "sin(t)");
  ASSERT_EQ(f.scenario.reference.derivatives.size(), 2u);
  Rec r2;
  const RunResult res = run_scenario(f.scenario, {}, r2);
  ASSERT_EQ(r2.loops[0].size(), r.loops[0].size());
  const Row& last = r2.loops[0].back();
  EXPECT_DOUBLE_EQ(res.metrics[0].final_norm, (last.x - last.x_ref).norm());
  EXPECT_LT(res.metrics[0].final_norm, 0.03);
  EXPECT_LT(res.metrics[0].settle_time, 3.0);  // |e| ≤ 0.1 early; |x| itself stays ≈ 1
}

TEST(Tracking, NormalFormPendulumWithExactModelTracksLikeTheChain) {
  // ẍ = −9.81 sin x1 + u, cancelled by the (exact) nominal model: the loop is the chain's up to
  // f held over a sample.
  PlantSpec p;
  p.kind = PlantKind::kNormalForm;
  p.f = "-9.81*sin(x1)";
  p.g = "1";
  LoopHardware hw;
  hw.reference = {.r = "0.5*sin(t)", .derivatives = {"0.5*cos(t)", "-0.5*sin(t)"}};
  const double h = 1e-3;
  LinearFeedback c(vec({-4, -4})), c_chain(vec({-4, -4}));
  SignalSpec sig;
  SignalGenerator s(sig, 2, 1), s_chain(sig, 2, 1);
  Simulator sim(rk4(h, 6.0), vec({0.3, 0}), s, {&c}, p, hw);
  Simulator chain(rk4(h, 6.0), vec({0.3, 0}), s_chain, {&c_chain}, PlantSpec{}, hw);
  Rec r, rc;
  sim.run(r);
  chain.run(rc);
  ASSERT_EQ(r.loops[0].size(), rc.loops[0].size());
  double dev = 0;
  for (std::size_t k = 0; k < r.loops[0].size(); ++k) {
    EXPECT_EQ(r.loops[0][k].x_ref, rc.loops[0][k].x_ref);
    dev = std::max(dev, std::abs(r.loops[0][k].x[0] - rc.loops[0][k].x[0]));
  }
  // f moves by 9.81 |ẋ1| h/2 ≤ 9.81·1.3·h/2 on average over a sample (|ẋ1| ≤ 1.3 here); the error
  // loop divides it by 4: ≲ 1.6 h (measured 4.9e-4 at h = 1e-3).
  std::printf("pendulum vs chain: max |x1 - x1_chain| = %.3g\n", dev);
  EXPECT_LT(dev, 1.6 * h);
}

std::string error_of(const std::string& text, const std::vector<std::string>& sets) {
  try {
    read_scenario_text(text, "s.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Tracking, BadInputNamesTheKey) {
  const std::string chain = R"toml([plant]
order = 2
x0 = [1.0, 0.0]
[reference]
r = "sin(t)"
[[controller]]
kind = "linear"
K = [-4, -4]
)toml";
  // n = 2 needs ṙ (or the differentiator).
  EXPECT_EQ(error_of(chain, {}).rfind("reference.derivatives", 0), 0u) << error_of(chain, {});
  EXPECT_EQ(error_of(chain, {"reference.derivatives=[\"cos(t)\"]"}), "");
  EXPECT_EQ(error_of(chain, {R"(reference.differentiator="levant")"}), "");
  EXPECT_EQ(
      error_of(chain, {R"(reference.differentiator="lev")"}).rfind("reference.differentiator", 0),
      0u);
  EXPECT_EQ(error_of(chain, {"reference.L=0", R"(reference.differentiator="levant")"})
                .rfind("reference.L", 0),
            0u);
  EXPECT_EQ(error_of(chain, {"reference.derivatives=[\"cos(t)\", \"-sin(t)\", \"x\"]"})
                .rfind("reference.", 0),
            0u);
  EXPECT_NE(error_of(chain, {"reference.rr=1"}).find("reference.r"), std::string::npos)
      << error_of(chain, {"reference.rr=1"});
  const std::vector<std::string> motor{R"(plant.kind="linear")", "plant.A=[[0, 1], [0, -20]]",
                                       "plant.b=[0, 40]", "reference.derivatives=[\"cos(t)\"]"};
  // No c: there is no output to track.
  const std::string no_c = error_of(chain, motor);
  EXPECT_EQ(no_c.rfind("reference.r", 0), 0u) << no_c;
  // c = [0, 1] (the speed): relative degree 1 < n, c T⁻¹ is not γ e_1ᵀ.
  auto with = [&](const std::string& c) {
    auto sets = motor;
    sets.push_back("plant.c=" + c);
    return error_of(chain, sets);
  };
  EXPECT_EQ(with("[0, 1]").rfind("plant.c: ", 0), 0u) << with("[0, 1]");
  EXPECT_EQ(with("[0, 0]").rfind("plant.c: ", 0), 0u) << with("[0, 0]");
  EXPECT_EQ(with("[1, 1e-3]").rfind("plant.c: ", 0), 0u);
  EXPECT_EQ(with("[2, 0]"), "");
  EXPECT_EQ(with("[-1, 0]"), "");
}

}  // namespace
}  // namespace dhosmc
