// The full adversarial search of the norm's iteration count (fixed_test_util.hpp's
// iteration_search) for float and double, n = 1 … 12 and 20: the evidence behind
// kNormWorstIterations<T> (homogeneous_norm.hpp); `ctest -C fixed_search -L fixed_search` runs it.
// Usage: dhosmc_fixed_norm_search [SAMPLES_PER_P] (default 4000); exit 1 if a count exceeds the
// documented worst case or the norm's limit flag is set, 2 on a bad argument.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dhosmc/fixed/homogeneous_norm.hpp"
#include "fixed_test_util.hpp"

namespace {

template <class T>
bool search(const char* label, long long samples) {
  dhosmc::test::fixed::SearchResult r;
  for (int n = 1; n <= 13; ++n) {
    const int order = n == 13 ? 20 : n;
    const int before = r.max_iterations;
    dhosmc::test::fixed::iteration_search<T>(order, samples, 4, 4, 1, r);
    if (r.max_iterations > before)
      std::printf("[%s] n=%d: max now %d\n", label, order, r.max_iterations);
  }
  std::printf("[%s] %lld cases, max %d iterations (%s), documented %d; limit flag %lld, bad %lld\n",
              label, r.cases, r.max_iterations, r.worst.c_str(),
              dhosmc::fixed::kNormWorstIterations<T>, r.limit_hits, r.bad);
  std::printf("[%s] iterations: cases\n", label);
  for (int i = 0; i < 64; ++i)
    if (r.histogram[i]) std::printf("  %2d: %d\n", i, r.histogram[i]);
  return r.max_iterations <= dhosmc::fixed::kNormWorstIterations<T> && r.limit_hits == 0 &&
         r.bad == 0;
}

}  // namespace

int main(int argc, char** argv) {
  long long samples = 4000;
  if (argc > 2 || (argc == 2 && (samples = std::atoll(argv[1])) <= 0)) {
    std::fprintf(stderr, "usage: %s [SAMPLES_PER_P > 0]\n", argv[0]);
    return 2;
  }
  const bool d = search<double>("double", samples);
  const bool f = search<float>("float", samples);
  return d && f ? 0 : 1;
}
