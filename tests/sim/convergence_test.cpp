// The convergence claims of Theorems 1 and 2 checked on simulated closed loops (no d, δ, w).
#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/sim/simulator.hpp"

namespace dhosmc {
namespace {

// Max |V(x(t)) − (V(x0) − ρt)| over t ≤ 0.8·V(x0)/ρ for the ILF HOSMC sampled at h.
double settling_line_error(double h, double* V0_out = nullptr) {
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  HomogeneousNorm V(D.P);
  const double V0 = V(test::paper_x0());
  if (V0_out) *V0_out = V0;
  SignalGenerator sig(SignalSpec{}, 3, 1);
  Hosmc c(HosmcParams{.gains = {D.K, D.P}});
  SimulationSpec spec;
  spec.step = h;
  spec.duration = 0.8 * V0 / 2.0;
  spec.method = Method::kRk4;
  Simulator sim(spec, test::paper_x0(), sig, {&c});
  struct : Observer {
    const HomogeneousNorm* V;
    double V0, err = 0;
    void on_sample(int, const Sample& s) override {
      err = std::max(err, std::abs((*V)(s.x) - (V0 - 2.0 * s.t)));
    }
  } obs;
  obs.V = &V;
  obs.V0 = V0;
  sim.run(obs);
  return obs.err;
}

TEST(Convergence, IlfHosmcWithClosedFormGainsDecreasesVAtRateRho) {
  // docs/paper-facts.md §1: (A + bK + ρG)X + X(A + bK + ρG)ᵀ = 0 ⇒ dV/dt = −ρ exactly; sampling
  // adds O(h).
  double V0;
  const double e1 = settling_line_error(1e-4, &V0), e2 = settling_line_error(5e-5);
  EXPECT_LT(e1, 2e-3 * V0);
  RecordProperty("error_h1e-4_over_V0", std::to_string(e1 / V0));
  RecordProperty("ratio", std::to_string(e1 / e2));
  EXPECT_NEAR(e1 / e2, 2.0, 0.3);  // first order in the sampling step: the model is exact
}

TEST(Convergence, DelayedHosmcIsFasterThanAnyExponential) {
  // Theorem 2: hyperexponential decay. On the decay's tail, once V < 5e-3 and until underflow,
  // ln of the envelope of |x| over consecutive windows has strictly decreasing increments
  // (concave, steepening), whereas any exponential would keep them constant.
  const HomogeneousDesign D = design_homogeneous(3, 2.0);
  SignalGenerator sig(SignalSpec{}, 3, 1);
  const double h = 1e-5;
  DelayedHosmc c(DelayedHosmcParams{.gains = {D.K, D.P}, .chi = 1.1, .eta = 0.1, .step = h});
  SimulationSpec spec;
  spec.step = h;
  spec.duration = 2.0;
  spec.method = Method::kRk4;
  Simulator sim(spec, test::paper_x0(), sig, {&c});
  struct : Observer {
    double t_start = -1, window = 0.02, env = 0, next = 0;
    std::vector<double> log_env;
    bool done = false;
    void on_sample(int, const Sample& s) override {
      if (done) return;
      if (t_start < 0) {
        if (s.V < 5e-3)
          t_start = next = s.t;
        else
          return;
      }
      const double nx = s.x.norm();
      if (nx < 1e-250) {
        done = true;
        return;
      }
      env = std::max(env, nx);
      if (s.t >= next + window) {
        log_env.push_back(std::log(env));
        env = 0;
        next += window;
      }
    }
  } obs;
  sim.run(obs);
  ASSERT_GT(obs.t_start, 0);
  ASSERT_GE(obs.log_env.size(), 5u);
  std::vector<double> inc;
  for (std::size_t j = 1; j < obs.log_env.size(); ++j)
    inc.push_back(obs.log_env[j] - obs.log_env[j - 1]);
  for (std::size_t j = 1; j < inc.size(); ++j) EXPECT_LT(inc[j], inc[j - 1]) << "window " << j;
  EXPECT_GT(inc.back() / inc.front(), 5.0);  // the local exponential rate keeps growing
}

}  // namespace
}  // namespace dhosmc
