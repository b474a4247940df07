// The delayed HOSMC in a plain sampled loop with dhosmc::core alone (Eigen, no exceptions needed):
// the paper's Section 6 closed loop, n = 3, Euler at h = 5e-3, x0 = (0.1, 1, 3), d = sin 10t,
// δ = (0.03 sin 3t, 0.05 cos 5t, 0), w = 0.1·uniform[0, 1) from a fixed generator. It checks what
// the paper shows — x1 settles into a ball of the noise's size despite d, δ and w — or exits 1.
//   core_loop          run the loop, print the ultimate bound of x1 over the last 5 s
//   core_loop refuse   build with χ = 0.5: the error handler must receive "chi must be > 1"
// Built by DHOSMC_NO_EXCEPTIONS (tests/core/CMakeLists.txt); see docs/embedded.md.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/error.hpp"

namespace {

// The printed design of Section 6.
dhosmc::IlfGains paper_gains() {
  dhosmc::IlfGains g;
  g.K.resize(3);
  g.K << -310.4, -91.7333, -12.0;
  g.P.resize(3, 3);
  g.P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  return g;
}

// xorshift64*: a noise source that is the same on every target.
double uniform(std::uint64_t& s) {
  s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
  return static_cast<double>((s * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

// Without exceptions the handler must not return; here it ends the refusal check.
void expect_chi(const char* kind, const char* message) {
  std::printf("refused: %s: %s\n", kind, message);
  const bool ok = std::strcmp(kind, "InputError") == 0 && std::strncmp(message, "chi", 3) == 0;
  std::_Exit(ok ? 0 : 1);
}

}  // namespace

int main(int argc, char** argv) {
  const double h = 5e-3;
  if (argc > 1 && std::strcmp(argv[1], "refuse") == 0) {
    dhosmc::set_error_handler(&expect_chi);
    dhosmc::DelayedHosmc bad(
        dhosmc::DelayedHosmcParams{.gains = paper_gains(), .chi = 0.5, .eta = 0.1, .step = h});
    std::printf("chi = 0.5 was accepted\n");
    return 1;
  }
  dhosmc::DelayedHosmc control(
      dhosmc::DelayedHosmcParams{.gains = paper_gains(), .chi = 1.1, .eta = 0.1, .step = h});
  dhosmc::StateVector x(3), y(3);
  x << 0.1, 1.0, 3.0;
  std::uint64_t seed = 0x9e3779b97f4a7c15ull;
  double ultimate = 0.0, u_max = 0.0;
  const int steps = 2000;  // T = 10 s
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    for (int i = 0; i < 3; ++i) y[i] = x[i] + 0.1 * uniform(seed);
    const double u = control.step(t, y).u;
    if (!std::isfinite(u)) {
      std::printf("non-finite u at t = %g\n", t);
      return 1;
    }
    if (t >= 5.0) ultimate = std::fmax(ultimate, std::fabs(x[0]));
    u_max = std::fmax(u_max, std::fabs(u));
    const double d = std::sin(10 * t);
    const dhosmc::StateVector x0 = x;
    x[0] += h * (x0[1] + 0.03 * std::sin(3 * t));
    x[1] += h * (x0[2] + 0.05 * std::cos(5 * t));
    x[2] += h * (u + d);
  }
  std::printf("delayed HOSMC, paper loop: max |x1| over t in [5, 10] = %.6g, max |u| = %.6g\n",
              ultimate, u_max);
  // y = x + w with w in [0, 0.1) (mean 0.05): x1 settles within the noise amplitude, not better.
  return ultimate < 0.1 ? 0 : 1;
}
