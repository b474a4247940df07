// libFuzzer: the homogeneous norm on arbitrary doubles (subnormals, ±inf, NaN, huge and tiny P).
// Input: order byte, then doubles for P (n×n, symmetrized), y (n) and a warm-start guess.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "dhosmc/error.hpp"
#include "dhosmc/model/homogeneous_norm.hpp"

using namespace dhosmc;

#define REQUIRE(c) \
  if (!(c)) __builtin_trap()

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int n = 1 + data[0] % kMaxOrder;
  ++data;
  --size;
  auto next = [&]() {
    double v = 0.0;
    if (size >= sizeof v) {
      std::memcpy(&v, data, sizeof v);
      data += sizeof v;
      size -= sizeof v;
    }
    return v;
  };
  Matrix P(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) P(i, j) = next();
  if (P.allFinite()) P = 0.5 * (P + P.transpose()).eval();
  Vector y(n);
  for (int i = 0; i < n; ++i) y[i] = next();
  const double guess = next();
  try {
    const HomogeneousNorm V(P);
    const double cold = V(y), warm = V.evaluate(y, guess);
    if (y.hasNaN()) {
      REQUIRE(std::isnan(cold) && std::isnan(warm));
    } else if (!y.allFinite()) {
      REQUIRE(cold == INFINITY && warm == INFINITY);
    } else if (y.isZero(0.0)) {
      REQUIRE(cold == 0.0 && warm == 0.0);
    } else {
      REQUIRE(cold >= 0.0 && warm >= 0.0);  // never NaN for finite input
      // V = 0 for y ≠ 0 only when the true V underflows: λmin|z|² ≤ zᵀPz = 1 gives
      // V ≥ max_i (|y_i| √λmin)^{1/r_i}; when that lower bound is representable, V must be > 0.
      long double lower = 0;
      for (int i = 0; i < n; ++i)
        lower = std::max(lower, std::pow(std::fabs(static_cast<long double>(y[i])) *
                                             std::sqrt(static_cast<long double>(V.lambda_min())),
                                         1.0L / (n - i)));
      if (lower > 1e-290L) REQUIRE(cold > 0.0 && warm > 0.0);
      if (std::isfinite(cold) && std::isfinite(warm))
        REQUIRE(std::abs(cold - warm) <= 1e-9 * cold);  // both converge to the same root
    }
    // The batch (four lanes of one vector for n ≤ 7) is evaluate() bit for bit, lane by lane.
    const Vector y2 = -y, y3 = 0.5 * y;
    double out[4];
    const detail::NormJob jobs[4] = {{&V, y.data(), 0.0, &out[0]},
                                     {&V, y.data(), guess, &out[1]},
                                     {&V, y2.data(), guess, &out[2]},
                                     {&V, y3.data(), 2.0 * guess, &out[3]}};
    HomogeneousNorm::evaluate_batch(jobs, 4);
    auto same = [](double a, double b) {
      return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
    };
    REQUIRE(same(out[0], cold) && same(out[1], warm));
    REQUIRE(same(out[2], V.evaluate(y2, guess)) && same(out[3], V.evaluate(y3, 2.0 * guess)));
  } catch (const dhosmc::InputError&) {  // inadmissible P: refused, as documented
  }
  return 0;
}
