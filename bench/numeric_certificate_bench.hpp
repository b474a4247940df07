// What the numeric certificate benchmarks share: one certificate per iteration, its r* and
// boxes as counters, an uncertified loop reported as the benchmark's error.
#pragma once

#include <benchmark/benchmark.h>

#include "dhosmc/design/numeric_certificate.hpp"

namespace dhosmc::bench {

inline void run_numeric_certificate(benchmark::State& state, const Vector& K, const Matrix& P,
                                    const NumericCertificateOptions& o) {
  for (auto _ : state) {
    const NumericCertificate c = numeric_certificate(K, P, o);
    if (!c.certified) {
      state.SkipWithError(c.reason.c_str());
      break;
    }
    state.counters["r_star"] = c.r_star;
    state.counters["boxes"] = static_cast<double>(c.boxes_total);
    state.counters["seconds"] = c.seconds;
  }
}

}  // namespace dhosmc::bench
