// libFuzzer: the C API (dhosmc.h) on arbitrary bytes, as a config and as a sequence of (t, y),
// in double or float. Properties: no crash or sanitizer report (storage allocated to the byte so
// that ASan sees any write past it); init either refuses with a known status or builds a
// controller; a sample whose y was used gives a finite u with |u| ≤ u_max and a V that agrees
// with a cold-started norm; a rejected sample gives the held u (or 0 for a non-finite y with
// DHOSMC_ZERO); a storage moved with memcpy continues bit for bit.
//
// Input: a flags byte, an order byte, then per parameter either raw scalar bits or a value
// derived from one byte (so that valid configs are common), then samples: a time byte and n
// values each.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "dhosmc.h"
#include "dhosmc/fixed/kernels.hpp"

// On a failure: the check, the config and the last sample (the reproducer's story), then trap.
static std::string g_context;
#define REQUIRE(c)                                                                          \
  do {                                                                                      \
    if (!(c)) {                                                                             \
      std::fprintf(stderr, "fuzz_c_api.cpp:%d: %s\n%s\n", __LINE__, #c, g_context.c_str()); \
      __builtin_trap();                                                                     \
    }                                                                                       \
  } while (0)

namespace {

struct Bytes {
  const std::uint8_t* data;
  std::size_t size;
  std::uint8_t byte() {
    if (size == 0) return 0;
    --size;
    return *data++;
  }
  template <class T>
  T raw() {
    T v = T(0);
    if (size >= sizeof v) {
      std::memcpy(&v, data, sizeof v);
      data += sizeof v;
      size -= sizeof v;
    }
    return v;
  }
};

template <class T>
struct Api;
template <>
struct Api<double> {
  using Config = dhosmc_config;
  using Info = dhosmc_info;
  static constexpr auto defaults = dhosmc_config_default;
  static constexpr auto size = dhosmc_storage_size;
  static constexpr auto init = dhosmc_init;
  static constexpr auto step = dhosmc_step;
  static constexpr auto reset = dhosmc_reset;
  static constexpr auto window = dhosmc_window_length;
};
template <>
struct Api<float> {
  using Config = dhosmcf_config;
  using Info = dhosmcf_info;
  static constexpr auto defaults = dhosmcf_config_default;
  static constexpr auto size = dhosmcf_storage_size;
  static constexpr auto init = dhosmcf_init;
  static constexpr auto step = dhosmcf_step;
  static constexpr auto reset = dhosmcf_reset;
  static constexpr auto window = dhosmcf_window_length;
};

std::string hex(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

// A value over many decades from one byte: ±2^((b mod 64) − 32) × (1 + b/256).
template <class T>
T decades(std::uint8_t b, std::uint8_t m) {
  return T(std::ldexp(1.0 + m / 256.0, (b & 63) - 32));
}

template <class T>
void run(Bytes& in, std::uint8_t flags) {
  using A = Api<T>;
  const bool raw = flags & 0x40;
  const std::uint8_t nb = in.byte();
  const int n = raw && (nb & 0x80) ? int(std::int8_t(nb)) : 1 + nb % DHOSMC_MAX_ORDER;
  const int m = n >= 1 && n <= DHOSMC_MAX_ORDER ? n : 1;
  std::vector<T> K(m), P(m * m);
  typename A::Config c;
  A::defaults(&c);
  c.kind = (flags & 2) ? DHOSMC_ILF : DHOSMC_DELAYED;
  c.n = n;
  c.semi_implicit = (flags >> 2) & 1;
  c.on_nonfinite = (flags >> 3) & 1;
  if (raw && (flags & 0x80)) {
    c.kind = std::int8_t(in.byte());
    c.on_nonfinite = std::int8_t(in.byte());
  }
  // P: raw (symmetrized when finite) or diagonally dominant around a scale over decades.
  const std::uint8_t pm = in.byte();
  const T scale = decades<T>(pm, 0);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j <= i; ++j) {
      T v = (pm & 0x80) ? in.raw<T>()
                        : scale * (i == j ? T(1 + in.byte() / 32.0)
                                          : T((int(in.byte()) - 128) / (256.0 * m)));
      P[i * m + j] = P[j * m + i] = v;
    }
  for (int i = 0; i < m; ++i) {
    const std::uint8_t b = in.byte();
    K[i] = (b & 0x80) ? in.raw<T>() : -decades<T>(in.byte(), b);
  }
  c.K = K.data();
  c.P = P.data();
  // The scalars: raw bits, or a sane value from one byte.
  const std::uint8_t sm = in.byte();
  const T step = (sm & 1) ? in.raw<T>() : decades<T>(in.byte() % 20 + 12, 0);  // 2^-20 … 2^-1
  c.step = step;
  c.chi = (sm & 2) ? in.raw<T>() : T(1 + (1 + in.byte()) / 128.0);
  c.eta = (sm & 4) ? in.raw<T>() : T(step * T(1 + in.byte() % 64));
  c.psi_min = (sm & 8) ? in.raw<T>() : (in.byte() & 1 ? decades<T>(in.byte(), 0) : T(0));
  c.u_max = (sm & 16) ? in.raw<T>() : (in.byte() & 1 ? decades<T>(in.byte() | 32, 0) : INFINITY);
  c.v_min = (sm & 32) ? in.raw<T>() : (in.byte() & 1 ? T(0.1) : T(0));
  c.v_max = (sm & 64) ? in.raw<T>() : T(INFINITY);

  char line[400];
  g_context = std::is_same_v<T, float> ? "float" : "double";
  std::snprintf(line, sizeof line,
                " kind %d n %d semi %d on_nonfinite %d step %a chi %a eta %a psi_min %a u_max %a "
                "v_min %a v_max %a\nK",
                c.kind, n, c.semi_implicit, c.on_nonfinite, double(c.step), double(c.chi),
                double(c.eta), double(c.psi_min), double(c.u_max), double(c.v_min),
                double(c.v_max));
  g_context += line;
  for (int i = 0; i < m; ++i) g_context += " " + hex(K[i]);
  g_context += "\nP";
  for (int i = 0; i < m * m; ++i) g_context += " " + hex(P[i]);
  const std::string config_context = g_context;
  size_t bytes = 0;
  const int size_status = A::size(&c, &bytes);
  REQUIRE(size_status >= 0 && size_status <= DHOSMC_E_STORAGE_ALIGN);
  REQUIRE(std::strcmp(dhosmc_status_string(size_status), "unknown status") != 0);
  // A null or tiny storage is refused, never written past.
  REQUIRE(A::init(nullptr, bytes, &c) == DHOSMC_E_NULL);
  if (size_status != DHOSMC_OK) {
    REQUIRE(bytes == 0);
    std::vector<double> mem(DHOSMC_STORAGE_HEADER / 8);
    REQUIRE(A::init(mem.data(), mem.size() * 8, &c) == size_status);
    T y[DHOSMC_MAX_ORDER] = {}, u = T(3);
    REQUIRE(A::step(mem.data(), 0.0, y, &u, nullptr) == DHOSMC_STATUS_INVALID && u == T(0));
    return;
  }
  {
    void* small = std::malloc(bytes - 1);
    REQUIRE(A::init(small, bytes - 1, &c) == DHOSMC_E_STORAGE_TOO_SMALL);
    std::free(small);
  }
  void* mem = std::malloc(bytes);
  REQUIRE(A::init(mem, bytes, &c) == DHOSMC_OK);
  const int length = A::window(mem);
  REQUIRE(bytes == DHOSMC_STORAGE_BYTES_OF(sizeof(T), n, length));
  REQUIRE(c.kind == DHOSMC_ILF ? length == 1 : length >= 2);

  // The cold-start reference norm of the same P.
  T half_log2_diag[DHOSMC_MAX_ORDER];
  REQUIRE(dhosmc::fixed::kernel::norm_setup(n, P.data(), half_log2_diag) == 0);
  const T u_max = c.u_max;
  const bool zero = c.on_nonfinite == DHOSMC_ZERO;
  double t = 0;
  T last_u = 0;
  int k = 0;
  while (in.size > 0 && k < 4096) {
    const std::uint8_t tb = in.byte();
    switch (tb & 7) {
      case 0:
      case 1:
      case 2:
        t += double(step);
        break;  // on time
      case 3:
        t += double(step) * (tb >> 3) / 8.0;
        break;  // early, late or repeated
      case 4:
        t += double(step) * (1 + (tb >> 3));
        break;  // a gap
      case 5:
        t -= double(step) * (tb >> 3);
        break;  // backward
      case 6:
        t = in.raw<double>();
        break;  // anything, NaN and inf too
      default:
        break;  // the same stamp
    }
    T y[DHOSMC_MAX_ORDER];
    for (int i = 0; i < n; ++i) {
      const std::uint8_t b = in.byte();
      y[i] = (b & 0x80) ? in.raw<T>() : T((int(in.byte()) - 128) / 64.0) * decades<T>(b, 0);
    }
    typename A::Info info{};
    T u = T(-1);
    const unsigned s = A::step(mem, t, y, &u, &info);
    g_context = config_context + "\nsample " + std::to_string(k) + " t " + hex(t) + " y";
    for (int i = 0; i < n; ++i) g_context += " " + hex(y[i]);
    g_context += "\nu " + hex(u) + " V " + hex(info.V) + " psi " + hex(info.psi) + " status " +
                 std::to_string(s);
    REQUIRE(!(s & DHOSMC_STATUS_INVALID));
    if (s & DHOSMC_STATUS_UNUSED) {
      // The u of the last used sample, or 0 for a non-finite y with DHOSMC_ZERO.
      const T want = zero && !(s & DHOSMC_STATUS_TIME_REJECTED) ? T(0) : last_u;
      REQUIRE(std::memcmp(&u, &want, sizeof u) == 0);
      REQUIRE(info.V == T(0) && info.psi == T(0));
    } else {
      REQUIRE(std::isfinite(u));
      REQUIRE(std::abs(u) <= u_max);
      // Clamped to u_max, or an overflowed u to the largest finite value when u_max = inf.
      if (s & DHOSMC_STATUS_SATURATED)
        REQUIRE(std::abs(u) == (std::isfinite(u_max) ? u_max : std::numeric_limits<T>::max()));
      // V = inf only when the true V exceeds the scalar's range (a finite y near its limits).
      REQUIRE(info.V >= T(0));
      REQUIRE(info.psi >= info.V || c.kind == DHOSMC_ILF);
      // The warm-started V is the cold-started one (the same root of eq. (Q)).
      unsigned cs = 0;
      const T cold =
          dhosmc::fixed::kernel::norm(n, P.data(), half_log2_diag, y, T(0), nullptr, &cs);
      const T lo = std::is_same_v<T, float> ? T(1e-30) : T(1e-290);
      const double tol = std::is_same_v<T, float> ? 1e-4 : 1e-9;
      if (!(s & DHOSMC_STATUS_NORM_LIMIT) && cs == 0 && cold > lo && cold < T(1) / lo &&
          info.V > lo)
        REQUIRE(std::abs(double(info.V) - double(cold)) <= tol * double(cold));
      last_u = u;
    }
    ++k;
    if (k == 40) {  // move the storage: the copy continues, the original is gone
      void* moved = std::malloc(bytes);
      std::memcpy(moved, mem, bytes);
      std::memset(mem, 0xa5, bytes);
      std::free(mem);
      mem = moved;
    }
    if (k == 3000) {
      REQUIRE(A::reset(mem) == DHOSMC_OK);
      last_u = 0;
    }
  }
  std::free(mem);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in{data, size};
  const std::uint8_t flags = in.byte();
  if (flags & 1)
    run<float>(in, flags);
  else
    run<double>(in, flags);
  return 0;
}
