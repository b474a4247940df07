// The numeric ISS certificate beyond n = 3: the homogeneous design n = 4 (ρ = 1) and Theorem 1's
// LMI design n = 5 (ϱ1 = 1, ϱ2 = 0.5, Δ = 1; the homogeneous one's margin is too small), ILF
// HOSMC with V_min = 0.1, w̄ = δ̄_i = 10⁻⁴ (δ̄_n = 0), d̄ = 0.01, 500 samples, 5 % in r (the
// test NumericCertificate.HardInputsOrderFour/Five certifies the same loops).
#include <benchmark/benchmark.h>

#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/design/lmi_design.hpp"
#include "dhosmc/design/numeric_certificate.hpp"
#include "numeric_certificate_bench.hpp"

namespace {

void BM_NumericCertificateOrder(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  dhosmc::Vector K;
  dhosmc::Matrix P;
  if (n == 5) {
    const dhosmc::LmiDesign l = dhosmc::design_lmi(n, 1.0, 0.5, 1.0);
    K = l.K, P = l.P;
  } else {
    const dhosmc::HomogeneousDesign h = dhosmc::design_homogeneous(n, 1.0);
    K = h.K, P = h.P;
  }
  dhosmc::NumericCertificateOptions o;
  o.controller = dhosmc::NumericController::kHosmc;
  o.v_min = 0.1;
  o.w_sup = dhosmc::Vector::Constant(n, 1e-4);
  o.delta_sup = dhosmc::Vector::Constant(n, 1e-4);
  o.delta_sup[n - 1] = 0.0;
  o.d_sup = 0.01;
  o.samples = 500;
  o.rel_tol = 0.05;
  dhosmc::bench::run_numeric_certificate(state, K, P, o);
}
BENCHMARK(BM_NumericCertificateOrder)->Arg(4)->Arg(5)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
