// The numeric certificate on an analysis norm W = V_{P_a}, the paper's n = 3 design at d̄ = 1
// (d = sin 10t), w̄ = 0.1·s, δ̄ = (0.03, 0.05, 0)·s: (0) choosing P_a by the sampled proxy (NLopt),
// (1) the branch and bound on W's level sets for the proxy's P_a (docs/certificate.md, "An analysis
// norm"; the counters say whether it certified, its boxes and r*).
#include <benchmark/benchmark.h>

#include "dhosmc/design/numeric_certificate.hpp"

namespace {

void BM_NumericAnalysisPaper(benchmark::State& state) {
  dhosmc::Vector K(3);
  K << -310.4, -91.7333, -12.0;
  dhosmc::Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  dhosmc::NumericCertificateOptions o;
  o.controller = dhosmc::NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = dhosmc::Vector::Constant(3, 0.1);
  o.delta_sup = dhosmc::Vector(3);
  o.delta_sup << 0.03, 0.05, 0.0;
  o.d_sup = 1.0;
  if (state.range(0) == 0) {
    o.analysis = dhosmc::AnalysisNorm::kOptimized;
    o.box_budget = 1;  // the choice only
  } else {
    o.analysis = dhosmc::AnalysisNorm::kGiven;
    // The V path's budget, so that the benchmark smoke stays short: the analysis default (3·10⁵)
    // certifies r* = 9.89 in 1.9·10⁶ boxes, 257 s (session 12).
    o.box_budget = 50000;
    o.P_a = dhosmc::Matrix(3, 3);
    o.P_a << 201.73639425469511, 29.874544735541484, 0.98832472679057515, 29.874544735541484,
        6.792288727422414, 0.34103378560576203, 0.98832472679057515, 0.34103378560576203,
        0.047470177752362556;
  }
  for (auto _ : state) {
    const dhosmc::NumericCertificate c = dhosmc::numeric_certificate(K, P, o);
    state.counters["certified"] = c.certified ? 1.0 : 0.0;
    state.counters["r_star"] = c.r_star;
    state.counters["boxes"] = static_cast<double>(c.boxes_total);
    state.counters["proxy_evaluations"] = c.optimize_evaluations;
    state.counters["margin"] = c.margin_sampled;
  }
}
BENCHMARK(BM_NumericAnalysisPaper)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
