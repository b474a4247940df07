// The numeric ISS certificate of the paper's n = 3 design (examples/paper.toml K, P): the ILF
// HOSMC with V_min = 0.1 and the delayed HOSMC with χ = 1.1, η = 0.1, for w̄ = 0.1 per component
// (the scenario's 0.1·rand()), δ̄ = (0.03, 0.05, 0) and d̄ = 0.1 (d̄ = 1 is not dominated by this
// (K, P): refused, see docs/certificate.md).
#include <benchmark/benchmark.h>

#include "dhosmc/design/numeric_certificate.hpp"
#include "numeric_certificate_bench.hpp"

namespace {

void BM_NumericCertificatePaper(benchmark::State& state) {
  dhosmc::Vector K(3);
  K << -310.4, -91.7333, -12.0;
  dhosmc::Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  dhosmc::NumericCertificateOptions o;
  o.controller = state.range(0) == 0 ? dhosmc::NumericController::kHosmc
                                     : dhosmc::NumericController::kDelayedHosmc;
  o.v_min = state.range(0) == 0 ? 0.1 : 0.0;
  o.chi = 1.1;
  o.eta = 0.1;
  o.w_sup = dhosmc::Vector::Constant(3, 0.1);
  o.delta_sup = dhosmc::Vector(3);
  o.delta_sup << 0.03, 0.05, 0.0;
  o.d_sup = 0.1;
  dhosmc::bench::run_numeric_certificate(state, K, P, o);
}
BENCHMARK(BM_NumericCertificatePaper)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
