// controller.on_nonfinite in the simulated loop is the deployed rule: Section 6's scenario with
// lost measurements (a NaN or inf in w, hence in y) run by the simulator, and the recorded y fed
// to the C API (the kernel codegen bakes in) with the same on_nonfinite, sample for sample.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../io/test_util.hpp"
#include "dhosmc.h"
#include "dhosmc/analysis/run_scenario.hpp"
#include "dhosmc/control/factory.hpp"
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

// Around the lost samples huge ones: w₁ ~ 1e150 on (2.9, 3.1), where y₂ is lost at t = 3 … 3.02;
// y₁ lost at the first sample (t = 0) and the last (t = 8), y₃ infinite on t = 5 … 5.2 (41
// samples: the delayed law's whole window, 21). 48 lost samples.
const char* kExtremeW =
    "signals.w=[\"t < 1e-4 || t > 7.9999 ? sqrt(-1) : (t > 2.9 && t < 3.1 ? 1e150 * (2 + rand()) "
    ": 0.1*rand())\", \"t > 2.9999 && t < 3.0201 ? sqrt(-1) : 0.1*rand()\", \"t > 4.9999 && t < "
    "5.2001 ? 1/0 : 0.1*rand()\"]";

std::vector<Loop> simulate(const std::string& rule, const char* w = kLostW) {
  const ScenarioFile f = read_scenario_file(
      example("paper.toml"),
      {"simulation.duration=8", w, "controller.*.on_nonfinite=\"" + rule + "\""});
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

// The simulated loops of `w` under `rule` against the C API fed their recorded y: `lost` samples
// with a non-finite y, `gaps` finite ones after an outage (delayed law).
void expect_the_c_apis_law(const char* rule, const char* w, int lost_expected, int gaps_expected) {
  const std::vector<Loop> loops = simulate(rule, w);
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
    EXPECT_EQ(lost, lost_expected) << what;
    // The lost samples were not fed: the delayed law's window saw the gaps.
    EXPECT_EQ(gaps, l.spec.kind == ControllerKind::kDelayedHosmc ? gaps_expected : 0) << what;
    EXPECT_GT(umax, 10.0) << what;
    EXPECT_LT(worst, 1e-9 * umax) << what << ": max |du| = " << worst;
    std::printf("%s: %d lost samples; finite ones max |du| = %.3g (max |u| = %.3g)\n", what.c_str(),
                lost, worst, umax);
  }
}

TEST(OnNonFiniteLoop, TheSimulatedLawIsTheCApisSampleForSample) {
  for (const char* rule : {"hold", "zero"}) expect_the_c_apis_law(rule, kLostW, 9, 3);  // 3 outages
}

// The same with huge samples around an outage, the first and last samples lost and the delayed
// law's whole window: a gap after each of the two outages followed by a sample (t = 0 has no
// sample before it).
TEST(OnNonFiniteLoop, HugeSamplesTheFirstTheLastAndAWholeWindowLostAsTheCApi) {
  for (const char* rule : {"hold", "zero"}) expect_the_c_apis_law(rule, kExtremeW, 48, 2);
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

// Extreme magnitudes around outages, sample by sample against the C API, for both rules and
// both laws of Section 6 (the delayed one's window is η/h + 1 = 21 samples): |y_i| ~ 1e±150
// (and decades mixed within one y), a NaN at the first sample, a lost burst between huge and
// between tiny samples, 30 lost samples in a row (the whole window), a single −inf, and the last
// three samples lost. Lost samples give the rule's u bit for bit (the last u, +0 at the first
// sample, or +0), flagged NONFINITE (with GAP inside an outage); finite ones give the C API's u to
// 1e-9 of the a-priori bound √(K P⁻¹ Kᵀ), which no u exceeds (u = K z with zᵀPz ≤ 1), and no NaN.
TEST(OnNonFiniteLoop, HugeAndTinyMeasurementsAroundOutagesAsTheCApi) {
  const ScenarioFile f = read_scenario_file(example("paper.toml"), {});
  const double h = f.scenario.simulation.step, nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  const int samples = 400;
  std::vector<double> ys(3 * samples);
  std::vector<bool> lost(samples, false);
  std::mt19937_64 g(19);
  std::uniform_real_distribution<double> unit(0.5, 2.0);
  for (int k = 0; k < samples; ++k) {
    const int kind = (k / 10) % 4;  // huge, tiny, ordinary, mixed decades: ten samples each
    for (int i = 0; i < 3; ++i) {
      const double e = kind == 0 ? 150 : kind == 1 ? -150 : kind == 2 ? 0 : 150.0 * (i - 1);
      ys[3 * k + i] = (g() >> 63 ? -1.0 : 1.0) * unit(g) * std::pow(10.0, e);
    }
  }
  const auto lose = [&](int k, int i, double v) {
    ys[3 * k + i] = v;
    lost[k] = true;
  };
  lose(0, 0, nan);
  for (int k = 8; k < 12; ++k) lose(k, 1, nan);   // between huge (k < 10) and tiny samples
  for (int k = 14; k < 17; ++k) lose(k, 2, inf);  // among tiny ones
  for (int k = 100; k < 130; ++k) lose(k, k % 3, k % 2 ? nan : -inf);  // the whole window
  lose(205, 0, -inf);
  for (int k = samples - 3; k < samples; ++k) lose(k, 1, nan);
  long lost_seen = 0, gap_after = 0;
  for (const char* rule : {"hold", "zero"}) {
    const bool hold = rule[0] == 'h';
    for (ControllerSpec spec : f.scenario.controllers) {
      spec.on_nonfinite = hold ? fixed::OnNonFinite::kHold : fixed::OnNonFinite::kZero;
      const std::string what = std::string(rule) + " " + spec.name;
      const bool delayed = spec.kind == ControllerKind::kDelayedHosmc;
      const std::unique_ptr<Controller> lib = make_controller(spec, h);
      CController api(spec, h, hold ? DHOSMC_HOLD : DHOSMC_ZERO);
      const double bound = std::sqrt(spec.K.dot(spec.P.ldlt().solve(spec.K)));
      double lib_last = 0, api_last = 0, worst = 0;
      for (int k = 0; k < samples; ++k) {
        const double t = k * h;
        const Vector y = Eigen::Map<const Vector>(&ys[3 * k], 3);
        const ControlSample c = lib->step(t, y);
        double u = -7;
        const unsigned status = api.step(t, &ys[3 * k], &u);
        ASSERT_TRUE(std::isfinite(c.u) && std::isfinite(u)) << what << " k = " << k;
        EXPECT_EQ(c.status, status) << what << " k = " << k;
        if (lost[k]) {
          ++lost_seen;
          const bool inside = k > 0 && lost[k - 1];  // the 2nd… sample of an outage
          EXPECT_EQ(status, DHOSMC_STATUS_NONFINITE | (delayed && inside ? DHOSMC_STATUS_GAP : 0u))
              << what << " k = " << k;
          EXPECT_TRUE(same_bits(c.u, hold ? lib_last : 0.0)) << what << " k = " << k;
          EXPECT_TRUE(same_bits(u, hold ? api_last : 0.0)) << what << " k = " << k;
        } else {
          EXPECT_EQ(status & ~unsigned(DHOSMC_STATUS_GAP), 0u) << what << " k = " << k;
          if (k > 0 && lost[k - 1] && delayed) gap_after += (status & DHOSMC_STATUS_GAP) != 0;
          EXPECT_LE(std::abs(u), bound * (1 + 1e-12)) << what << " k = " << k;
          worst = std::max(worst, std::abs(u - c.u));
        }
        lib_last = c.u;
        api_last = u;
      }
      EXPECT_LT(worst, 1e-9 * bound) << what;
      std::printf("%s: extreme magnitudes, max |du| = %.3g (bound %.4g)\n", what.c_str(), worst,
                  bound);
    }
  }
  EXPECT_EQ(lost_seen, 4 * (1 + 4 + 3 + 30 + 1 + 3));
  // GAP at the sample after each outage that follows a used sample (four; k = 0 has none before
  // it), in both rules' delayed loops.
  EXPECT_EQ(gap_after, 2 * 4);
}

}  // namespace
}  // namespace dhosmc
