// The full-size randomized accuracy check of the homogeneous norm (the CI test runs a small one):
//   dhosmc_norm_accuracy [inputs per order = 1e7] [first order = 1] [last order = 12] [seed = 1]
// Exit status 1 if any answer is off by more than 1e-12 relative or a batch lane differs.
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "norm_reference.hpp"

int main(int argc, char** argv) {
  const long long count = argc > 1 ? static_cast<long long>(std::atof(argv[1])) : 10000000;
  const int first = argc > 2 ? std::atoi(argv[2]) : 1, last = argc > 3 ? std::atoi(argv[3]) : 12;
  const unsigned long seed = argc > 4 ? std::strtoul(argv[4], nullptr, 10) : 1;
  bool ok = true;
  for (int n = first; n <= last; ++n) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = dhosmc::test::accuracy_run(n, count, seed);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "n=%2d designs=%d inputs=%lld evaluations=%lld wrong=%lld batch_mismatches=%lld worst=%.3g"
        " slow=%lld max_iterations=%d (%.1f s)\n",
        n, r.designs, count, r.evaluations, r.wrong, r.batch_mismatches, r.worst, r.slow,
        r.max_iterations, s);
    if (r.wrong > 0) {
      std::printf("  worst: y =");
      for (double v : r.worst_y) std::printf(" %.17g", v);
      std::printf("  guess %.17g  V %.17g  reference %.17Lg\n", r.worst_guess, r.worst_V,
                  r.worst_ref);
      for (const auto& f : r.failures) {
        std::printf("  wrong: P#%d y =", f.norm);
        for (double v : f.y) std::printf(" %a", v);
        std::printf("  guess %a  V %.17g  reference %.17Lg\n", f.guess, f.V, f.ref);
      }
    }
    std::fflush(stdout);
    ok = ok && r.wrong == 0 && r.batch_mismatches == 0;
  }
  return ok ? 0 : 1;
}
