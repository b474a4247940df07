// The numeric ISS certificate beyond n = 3: the homogeneous designs n = 4 and 5 (ρ = 1), ILF
// HOSMC with V_min = 0.1, w̄ = δ̄_i = 10⁻⁴ (δ̄_n = 0), d̄ = 0.01, 500 samples, 5 % in r (the
// test NumericCertificate.HardInputsOrderFour/Five certifies the same loops).
#include <benchmark/benchmark.h>

#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/numeric_certificate.hpp"

namespace {

void BM_NumericCertificateOrder(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dhosmc::HomogeneousDesign h = dhosmc::design_homogeneous(n, 1.0);
  dhosmc::NumericCertificateOptions o;
  o.controller = dhosmc::NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = dhosmc::Vector::Constant(n, 1e-4);
  o.delta_sup = dhosmc::Vector::Constant(n, 1e-4);
  o.delta_sup[n - 1] = 0.0;
  o.d_sup = 0.01;
  o.samples = 500;
  o.rel_tol = 0.05;
  for (auto _ : state) {
    const dhosmc::NumericCertificate c = dhosmc::numeric_certificate(h.K, h.P, o);
    if (!c.certified) {
      state.SkipWithError(c.reason.c_str());
      break;
    }
    state.counters["r_star"] = c.r_star;
    state.counters["boxes"] = static_cast<double>(c.boxes_total);
  }
}
BENCHMARK(BM_NumericCertificateOrder)->Arg(4)->Arg(5)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
