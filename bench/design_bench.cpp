#include <benchmark/benchmark.h>

#include "dhosmc/design/certificate.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"

namespace {

// ρ = 0.5: the closed form for ρ = 2 is refused from n = 9 on (not admissible in double).
void BM_DesignHomogeneous(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(dhosmc::design_homogeneous(n, 0.5));
}
BENCHMARK(BM_DesignHomogeneous)->Arg(3)->Arg(6)->Arg(10)->Unit(benchmark::kMicrosecond);

// LMI design (ϱ1 = 1, ϱ2 = 0.5, Δ = 1); an order that does not verify is reported as skipped.
void BM_DesignLmi(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(dhosmc::design_lmi(n, 1.0, 0.5, 1.0));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
}
BENCHMARK(BM_DesignLmi)->Arg(3)->Arg(6)->Arg(10)->Unit(benchmark::kMillisecond);

// Certificate of the homogeneous design (ρ = 2) at χ = 1.1 (from n = 8 its certificate fails).
void BM_Certify(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dhosmc::Design d = dhosmc::to_design(dhosmc::design_homogeneous(n, 2.0));
  dhosmc::CertificateOptions o;
  o.chi = 1.1;
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(dhosmc::certify(d, o));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
}
BENCHMARK(BM_Certify)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond);

}  // namespace
