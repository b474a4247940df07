// controller.on_nonfinite in the simulated loop is the deployed rule: Section 6's scenario with
// lost measurements (a NaN or inf in w, hence in y) run by the simulator, and the recorded y fed
// to the C API (the kernel codegen bakes in) with the same on_nonfinite, sample for sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "../io/test_util.hpp"
#include "dhosmc.h"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/io/outputs.hpp"
#include "dhosmc/io/scenario_file.hpp"

namespace dhosmc {
namespace {

using testing::example;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// y_2 lost (NaN) at t = 1 … 1.02 and 4, 4.005, y_3 infinite at t = 6, 6.005: nine samples at
// h = 5e-3 (the bounds lie between samples); the rest is the paper's noise.
const char* kLostW =
    "signals.w=[\"0.1*rand()\", \"(t > 0.9999 && t < 1.0201) || (t > 3.9999 && t < 4.0051) ? "
    "sqrt(-1) : 0.1*rand()\", \"t > 5.9999 && t < 6.0051 ? 1/0 : 0.1*rand()\"]";

struct Loop {
  Trace trace;
  ControllerSpec spec;
  double step = 0;
};

std::vector<Loop> simulate(const std::string& rule) {
  const ScenarioFile f = read_scenario_file(
      example("paper.toml"),
      {"simulation.duration=8", kLostW, "controller.*.on_nonfinite=\"" + rule + "\""});
  ScenarioRun run(f.scenario, metrics_options(f));
  TraceRecorder recorder(f.scenario);
  const RunResult r = run.run(recorder);
  for (const LoopStatus& s : r.status) EXPECT_FALSE(s.diverged);
  std::vector<Loop> out;
  for (std::size_t i = 0; i < f.scenario.controllers.size(); ++i)
    out.push_back({recorder.traces()[i], f.scenario.controllers[i], f.scenario.simulation.step});
  return out;
}

// The C API controller of a scenario's ILF controller (Section 6's: explicit law, no u_max).
struct CController {
  std::vector<std::uint64_t> mem;
  dhosmc_config c{};
  std::vector<double> K, P;
  CController(const ControllerSpec& s, double step, int on_nonfinite) {
    dhosmc_config_default(&c);
    const int n = static_cast<int>(s.K.size());
    for (int i = 0; i < n; ++i) K.push_back(s.K(i));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P.push_back(s.P(i, j));
    c.kind = s.kind == ControllerKind::kDelayedHosmc ? DHOSMC_DELAYED : DHOSMC_ILF;
    c.n = n;
    c.K = K.data();
    c.P = P.data();
    c.step = step;
    c.chi = s.chi;
    c.eta = s.eta;
    c.psi_min = s.psi_min;
    c.v_min = s.v_min;
    c.v_max = s.v_max;
    c.u_max = s.u_max;
    c.on_nonfinite = on_nonfinite;
    std::size_t bytes = 0;
    EXPECT_EQ(dhosmc_storage_size(&c, &bytes), DHOSMC_OK);
    mem.assign(bytes / 8 + 1, 0);
    EXPECT_EQ(dhosmc_init(mem.data(), mem.size() * 8, &c), DHOSMC_OK);
  }
  unsigned step(double t, const double* y, double* u) {
    return dhosmc_step(mem.data(), t, y, u, nullptr);
  }
};

TEST(OnNonFiniteLoop, TheSimulatedLawIsTheCApisSampleForSample) {
  for (const char* rule : {"hold", "zero"}) {
    const std::vector<Loop> loops = simulate(rule);
    ASSERT_EQ(loops.size(), 2u);
    for (const Loop& l : loops) {
      const std::string what = std::string(rule) + " " + l.spec.name;
      EXPECT_EQ(l.spec.on_nonfinite,
                rule[0] == 'h' ? fixed::OnNonFinite::kHold : fixed::OnNonFinite::kZero);
      CController api(l.spec, l.step, rule[0] == 'h' ? DHOSMC_HOLD : DHOSMC_ZERO);
      const std::size_t n = 3, samples = l.trace.t.size();
      ASSERT_EQ(samples, 1601u);
      int lost = 0, gaps = 0;
      double worst = 0, umax = 0, last_u = 0, api_last_u = 0;
      for (std::size_t k = 0; k < samples; ++k) {
        const double* y = &l.trace.y[k * n];
        bool finite = true;
        for (std::size_t i = 0; i < n; ++i) finite = finite && std::isfinite(y[i]);
        double u = -7;
        const unsigned status = api.step(l.trace.t[k], y, &u);
        const double sim = l.trace.u[k];
        ASSERT_TRUE(std::isfinite(sim)) << what << " k = " << k;
        if (!finite) {
          ++lost;
          // NONFINITE, and GAP for the second and later samples of an outage (delayed law).
          EXPECT_EQ(status & ~unsigned(DHOSMC_STATUS_GAP), unsigned(DHOSMC_STATUS_NONFINITE))
              << what << " k = " << k;
          // Each gives exactly the rule's u: its own last u (bit for bit) or +0.
          EXPECT_TRUE(same_bits(sim, rule[0] == 'h' ? last_u : 0.0)) << what << " k = " << k;
          EXPECT_TRUE(same_bits(u, rule[0] == 'h' ? api_last_u : 0.0)) << what << " k = " << k;
        } else {
          // The norms are solved differently (HomogeneousNorm vs kernel.h), the rest is one code.
          worst = std::max(worst, std::abs(u - sim));
          umax = std::max(umax, std::abs(sim));
          gaps += (status & DHOSMC_STATUS_GAP) != 0;
          EXPECT_EQ(status & DHOSMC_STATUS_NONFINITE, 0u) << what << " k = " << k;
        }
        last_u = sim;
        api_last_u = u;
      }
      EXPECT_EQ(lost, 9) << what;
      // The lost samples were not fed: the delayed law's window saw three gaps (one per outage).
      EXPECT_EQ(gaps, l.spec.kind == ControllerKind::kDelayedHosmc ? 3 : 0) << what;
      EXPECT_GT(umax, 10.0) << what;
      EXPECT_LT(worst, 1e-9 * umax) << what << ": max |du| = " << worst;
      std::printf("%s: %d lost samples; finite ones max |du| = %.3g (max |u| = %.3g)\n",
                  what.c_str(), lost, worst, umax);
    }
  }
}

// The rule changes the loop only at the lost samples' u (and, through them, the plant): a loop
// without lost measurements is the same bit for bit under both rules.
TEST(OnNonFiniteLoop, WithoutLostSamplesTheRuleChangesNoBit) {
  auto run = [](const char* rule) {
    const ScenarioFile f = read_scenario_file(
        example("paper.toml"),
        {"simulation.duration=2", std::string("controller.*.on_nonfinite=\"") + rule + "\""});
    ScenarioRun r(f.scenario, metrics_options(f));
    TraceRecorder rec(f.scenario);
    r.run(rec);
    return rec.traces();
  };
  const auto hold = run("hold"), zero = run("zero");
  ASSERT_EQ(hold.size(), zero.size());
  for (std::size_t i = 0; i < hold.size(); ++i) {
    ASSERT_EQ(hold[i].u.size(), zero[i].u.size());
    EXPECT_EQ(std::memcmp(hold[i].u.data(), zero[i].u.data(), hold[i].u.size() * sizeof(double)),
              0);
  }
}

}  // namespace
}  // namespace dhosmc
