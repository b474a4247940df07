// The C API (dhosmc.h) against dhosmc::fixed: the same u, V, Ψ, status and iteration count bit
// for bit on the paper's loop and on hard inputs (float and double, both laws, n = 1 … 20), each
// bad input's status (the same code as the C++ init where both have it), and kernel.h's rules
// for a rejected time and a non-finite y.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "dhosmc.h"
#include "dhosmc/fixed/delayed_hosmc.hpp"

namespace {

using dhosmc::fixed::DelayedHosmc;
using dhosmc::fixed::Hosmc;
using dhosmc::fixed::OnNonFinite;
using dhosmc::fixed::Status;

static_assert(DHOSMC_STATUS_TIME_REJECTED == dhosmc::fixed::kTimeRejected &&
              DHOSMC_STATUS_NONFINITE == dhosmc::fixed::kNonFinite &&
              DHOSMC_STATUS_EARLY == dhosmc::fixed::kEarly &&
              DHOSMC_STATUS_GAP == dhosmc::fixed::kGap &&
              DHOSMC_STATUS_SATURATED == dhosmc::fixed::kSaturated &&
              DHOSMC_STATUS_NORM_LIMIT == dhosmc::fixed::kNormLimit);
static_assert(DHOSMC_MAX_ORDER == 20);
// The codes the C API shares with dhosmc::fixed::Status.
static_assert(DHOSMC_E_ORDER == int(Status::kBadOrder) &&
              DHOSMC_E_NONFINITE == int(Status::kNonFiniteParameter) &&
              DHOSMC_E_NOT_SYMMETRIC == int(Status::kNotSymmetric) &&
              DHOSMC_E_NOT_POSITIVE == int(Status::kNotPositiveDefinite) &&
              DHOSMC_E_NOT_A_NORM == int(Status::kNotANorm) &&
              DHOSMC_E_CHI == int(Status::kBadChi) && DHOSMC_E_ETA == int(Status::kBadEta) &&
              DHOSMC_E_STEP == int(Status::kBadStep) &&
              DHOSMC_E_WINDOW_TOO_LONG == int(Status::kWindowTooLong) &&
              DHOSMC_E_PSI_MIN == int(Status::kBadPsiMin) &&
              DHOSMC_E_U_MAX == int(Status::kBadUMax) &&
              DHOSMC_E_V_BOUNDS == int(Status::kBadVBounds) &&
              DHOSMC_E_NOT_INITIALIZED == int(Status::kNotInitialized));

// The C API of one scalar.
template <class T>
struct Api;
template <>
struct Api<double> {
  using Config = dhosmc_config;
  using Info = dhosmc_info;
  static void defaults(Config* c) { dhosmc_config_default(c); }
  static int size(const Config* c, size_t* b) { return dhosmc_storage_size(c, b); }
  static int init(void* m, size_t b, const Config* c) { return dhosmc_init(m, b, c); }
  static unsigned step(void* m, double t, const double* y, double* u, Info* i) {
    return dhosmc_step(m, t, y, u, i);
  }
  static int reset(void* m) { return dhosmc_reset(m); }
  static int window(const void* m) { return dhosmc_window_length(m); }
};
template <>
struct Api<float> {
  using Config = dhosmcf_config;
  using Info = dhosmcf_info;
  static void defaults(Config* c) { dhosmcf_config_default(c); }
  static int size(const Config* c, size_t* b) { return dhosmcf_storage_size(c, b); }
  static int init(void* m, size_t b, const Config* c) { return dhosmcf_init(m, b, c); }
  static unsigned step(void* m, double t, const float* y, float* u, Info* i) {
    return dhosmcf_step(m, t, y, u, i);
  }
  static int reset(void* m) { return dhosmcf_reset(m); }
  static int window(const void* m) { return dhosmcf_window_length(m); }
};

template <class T>
bool same_bits(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Caller storage: 8-byte aligned.
struct Storage {
  explicit Storage(size_t bytes) : words((bytes + 7) / 8 + 1) {}
  void* data() { return words.data(); }
  size_t bytes() const { return words.size() * 8; }
  std::vector<std::uint64_t> words;
};

constexpr std::array<double, 3> kK = {-310.4, -91.7333, -12.0};
constexpr std::array<double, 9> kP = {60.2035, 14.0373, 1.1637, 14.0373, 3.4227,
                                      0.3023,  1.1637,  0.3023, 0.0302};
constexpr double kStep = 5e-3;

// The options a loop runs with (both laws share them).
struct Options {
  bool delayed = true;
  bool semi_implicit = false;
  double u_max = INFINITY;
  double psi_min = 0;
  double v_min = 0.1;  // Section 6's HOSMC
  bool zero_on_nonfinite = false;
  bool events = false;  // rejected, early, late and non-finite samples mixed in
};

// A C API controller and its dhosmc::fixed twin, from one set of parameters.
template <class T, int N, int W>
struct Pair {
  using A = Api<T>;
  typename A::Config c{};
  std::array<T, N> K{};
  std::array<T, N * N> P{};
  DelayedHosmc<T, N, W> delayed;
  Hosmc<T, N> ilf;
  Storage mem{0};
  Options o;

  Pair(const Options& opt, const double* K0, const double* P0, double step) : o(opt) {
    for (int i = 0; i < N; ++i) K[i] = T(K0[i]);
    for (int i = 0; i < N * N; ++i) P[i] = T(P0[i]);
    A::defaults(&c);
    c.kind = o.delayed ? DHOSMC_DELAYED : DHOSMC_ILF;
    c.n = N;
    c.K = K.data();
    c.P = P.data();
    c.step = T(step);
    c.chi = T(1.1);
    c.eta = T(0.1);
    c.psi_min = T(o.psi_min);
    c.v_min = T(o.v_min);
    c.u_max = T(o.u_max);
    c.semi_implicit = o.semi_implicit;
    c.on_nonfinite = o.zero_on_nonfinite ? DHOSMC_ZERO : DHOSMC_HOLD;
    size_t bytes = 0;
    EXPECT_EQ(A::size(&c, &bytes), DHOSMC_OK);
    mem = Storage(bytes);
    EXPECT_EQ(A::init(mem.data(), bytes, &c), DHOSMC_OK);
    const auto fill = [&](auto& cfg) {
      cfg.K = K;
      cfg.P = P;
      cfg.step = c.step;
      cfg.semi_implicit = o.semi_implicit;
      cfg.u_max = c.u_max;
      cfg.on_nonfinite = o.zero_on_nonfinite ? OnNonFinite::kZero : OnNonFinite::kHold;
    };
    if (o.delayed) {
      typename DelayedHosmc<T, N, W>::Config d{};
      fill(d);
      d.chi = c.chi;
      d.eta = c.eta;
      d.psi_min = c.psi_min;
      EXPECT_EQ(delayed.init(d), Status::kOk);
      EXPECT_EQ(A::window(mem.data()), delayed.window_length());
    } else {
      typename Hosmc<T, N>::Config h{};
      fill(h);
      h.v_min = c.v_min;
      EXPECT_EQ(ilf.init(h), Status::kOk);
      EXPECT_EQ(A::window(mem.data()), 1);
    }
  }

  // One sample through both; every output compared bit for bit. Returns the C API's u.
  T step(double t, const T* y, unsigned* status = nullptr) {
    typename A::Info info{};
    T u = T(-7);
    const unsigned s = A::step(mem.data(), t, y, &u, &info);
    const auto r = o.delayed ? delayed.step(t, y) : ilf.step(t, y);
    EXPECT_TRUE(same_bits(u, r.u)) << "t = " << t << ": " << u << " vs " << r.u;
    EXPECT_TRUE(same_bits(info.V, r.V)) << "t = " << t;
    EXPECT_TRUE(same_bits(info.psi, r.psi)) << "t = " << t;
    EXPECT_EQ(s, r.status) << "t = " << t;
    EXPECT_EQ(info.iterations, r.iterations) << "t = " << t;
    if (status) *status = s;
    return u;
  }
};

// Section 6's loop: ẋ = Ax + b(u + d) + δ, y = x + 0.1 rnd(1), explicit Euler, 10 s. With
// events, the sample times and values carry every case of kernel.h's rules.
template <class T>
unsigned paper_loop(const Options& o) {
  Pair<T, 3, 32> pair(o, kK.data(), kP.data(), kStep);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> rnd(0.0, 1.0);
  double x[3] = {0.1, 1.0, 3.0}, t_last = -1;
  unsigned seen = 0;
  for (int k = 0; k < 2000; ++k) {
    double t = k * kStep;
    T y[3];
    for (int i = 0; i < 3; ++i) y[i] = T(x[i] + 0.1 * rnd(rng));
    if (o.events) {
      if (k % 97 == 13) y[k % 3] = std::numeric_limits<T>::quiet_NaN();
      if (k % 101 == 7) y[1] = -std::numeric_limits<T>::infinity();
      if (k % 89 == 5) t = t_last;                 // repeated stamp
      if (k % 83 == 3) t = t_last - kStep;         // backward
      if (k % 79 == 11) t = NAN;                   // no clock
      if (k % 73 == 17) t = t_last + 0.3 * kStep;  // early: merged into the last bin
      if (k % 71 == 19) t += 0.4 * kStep;          // late but the next bin
      if (k >= 600 && k < 605) continue;           // a gap of 6 steps
    }
    unsigned s = 0;
    const T u = pair.step(t, y, &s);
    seen |= s;
    if (!(s & DHOSMC_STATUS_UNUSED)) t_last = t;
    EXPECT_TRUE(std::isfinite(u));
    EXPECT_LE(std::abs(double(u)), o.u_max);
    // Euler with the paper's disturbances, on the uniform grid.
    const double tk = k * kStep;
    const double d = std::sin(10 * tk), d1 = 0.03 * std::sin(3 * tk), d2 = 0.05 * std::cos(5 * tk);
    const double x0 = x[0] + kStep * (x[1] + d1), x1 = x[1] + kStep * (x[2] + d2);
    x[2] += kStep * (double(u) + d);
    x[0] = x0;
    x[1] = x1;
  }
  EXPECT_LT(std::abs(x[0]), 0.1);  // the loop converged to the noise's neighbourhood
  return seen;
}

template <class T>
void paper_loops() {
  for (int delayed = 0; delayed <= 1; ++delayed)
    for (int variant = 0; variant < 3; ++variant) {
      Options o;
      o.delayed = delayed;
      if (variant >= 1) {
        o.semi_implicit = true;
        o.u_max = 40;
        o.psi_min = 1e-3;
        o.zero_on_nonfinite = true;
      }
      o.events = variant == 2;
      SCOPED_TRACE(testing::Message() << "delayed " << delayed << " variant " << variant);
      const unsigned seen = paper_loop<T>(o);
      if (variant == 1) EXPECT_TRUE(seen & DHOSMC_STATUS_SATURATED);
      if (variant == 2) {
        unsigned want = DHOSMC_STATUS_NONFINITE | DHOSMC_STATUS_SATURATED;
        if (delayed) want |= DHOSMC_STATUS_TIME_REJECTED | DHOSMC_STATUS_EARLY | DHOSMC_STATUS_GAP;
        EXPECT_EQ(seen & want, want) << seen;
      }
    }
}

TEST(CApi, PaperLoopBitForBitDouble) {
  paper_loops<double>();
}
TEST(CApi, PaperLoopBitForBitFloat) {
  paper_loops<float>();
}

// Open loop on hard inputs: y over 10^±30 (float 10^±15) per component, sign changes, zeros,
// n = 1, 7 and the maximum 20; P diagonally dominant (P ≻ 0 and PG + GP ≻ 0).
template <class T, int N>
void hard_inputs() {
  std::array<double, N> K;
  std::array<double, N * N> P;
  for (int i = 0; i < N; ++i) {
    K[i] = -(1.0 + i) * 3.0;
    for (int j = 0; j < N; ++j) P[i * N + j] = i == j ? 1.0 + 0.5 * i : 0.3 / N;
  }
  const double decades = std::is_same_v<T, float> ? 15 : 30;
  std::mt19937_64 rng(N);
  std::uniform_real_distribution<double> e(-decades, decades), s(-1, 1);
  for (int delayed = 0; delayed <= 1; ++delayed)
    for (int semi = 0; semi <= 1; ++semi) {
      Options o;
      o.delayed = delayed;
      o.semi_implicit = semi;
      o.v_min = 0;
      Pair<T, N, 32> pair(o, K.data(), P.data(), kStep);
      for (int k = 0; k < 400; ++k) {
        std::array<T, N> y;
        for (int i = 0; i < N; ++i) y[i] = k % 17 == 3 ? T(0) : T(s(rng) * std::pow(10.0, e(rng)));
        pair.step(k * kStep, y.data());
      }
    }
}

TEST(CApi, HardInputsBitForBit) {
  hard_inputs<double, 1>();
  hard_inputs<double, 7>();
  hard_inputs<double, 20>();
  hard_inputs<float, 1>();
  hard_inputs<float, 7>();
  hard_inputs<float, 20>();
}

// The paper's config with one field changed: the status the C API gives, and the same code from
// dhosmc::fixed's init where it has one.
template <class T>
void bad_inputs() {
  using A = Api<T>;
  std::array<T, 3> K;
  std::array<T, 9> P;
  for (int i = 0; i < 3; ++i) K[i] = T(kK[i]);
  for (int i = 0; i < 9; ++i) P[i] = T(kP[i]);
  auto paper = [&](int kind) {
    typename A::Config c;
    A::defaults(&c);
    c.kind = kind;
    c.n = 3;
    c.K = K.data();
    c.P = P.data();
    c.step = T(kStep);
    return c;
  };
  // The C++ init on the same parameters (n = 3).
  auto cxx = [&](const typename A::Config& c) {
    const auto fill = [&](auto& cfg) {
      for (int i = 0; i < 3; ++i) cfg.K[i] = c.K[i];
      for (int i = 0; i < 9; ++i) cfg.P[i] = c.P[i];
      cfg.step = c.step;
      cfg.u_max = c.u_max;
    };
    if (c.kind == DHOSMC_DELAYED) {
      typename DelayedHosmc<T, 3, 32>::Config d{};
      fill(d);
      d.chi = c.chi;
      d.eta = c.eta;
      d.psi_min = c.psi_min;
      DelayedHosmc<T, 3, 32> x;
      const Status s = x.init(d);
      // W = 32 here, the C API's limit is DHOSMC_MAX_WINDOW.
      return s == Status::kWindowTooLong ? -1 : int(s);
    }
    typename Hosmc<T, 3>::Config h{};
    fill(h);
    h.v_min = c.v_min;
    h.v_max = c.v_max;
    Hosmc<T, 3> x;
    return int(x.init(h));
  };
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  struct Case {
    const char* what;
    int kind;
    void (*edit)(typename A::Config&, std::array<T, 3>&, std::array<T, 9>&, T nan, T inf);
    int want;
    bool shared;  // dhosmc::fixed has the same check
  };
  using C = typename A::Config;
  using K3 = std::array<T, 3>;
  using P9 = std::array<T, 9>;
  const Case cases[] = {
      {"n = 0", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.n = 0; }, DHOSMC_E_ORDER, false},
      {"n = 21", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.n = 21; }, DHOSMC_E_ORDER, false},
      {"n = -5", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.n = -5; }, DHOSMC_E_ORDER, false},
      {"kind", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.kind = 2; }, DHOSMC_E_KIND, false},
      {"K null", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.K = nullptr; }, DHOSMC_E_NULL, false},
      {"P null", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.P = nullptr; }, DHOSMC_E_NULL, false},
      {"semi_implicit", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.semi_implicit = 2; },
       DHOSMC_E_OPTION, false},
      {"on_nonfinite", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.on_nonfinite = -1; },
       DHOSMC_E_OPTION, false},
      {"K NaN", DHOSMC_DELAYED, [](C&, K3& k, P9&, T n, T) { k[1] = n; }, DHOSMC_E_NONFINITE, true},
      {"K inf", DHOSMC_ILF, [](C&, K3& k, P9&, T, T i) { k[2] = -i; }, DHOSMC_E_NONFINITE, true},
      {"P inf", DHOSMC_DELAYED, [](C&, K3&, P9& p, T, T i) { p[0] = i; }, DHOSMC_E_NONFINITE,
       true},
      {"P NaN", DHOSMC_ILF, [](C&, K3&, P9& p, T n, T) { p[5] = n; }, DHOSMC_E_NONFINITE, true},
      {"P asymmetric", DHOSMC_DELAYED, [](C&, K3&, P9& p, T, T) { p[1] *= T(1.01); },
       DHOSMC_E_NOT_SYMMETRIC, true},
      {"P indefinite", DHOSMC_DELAYED, [](C&, K3&, P9& p, T, T) { p[8] = T(-0.03); },
       DHOSMC_E_NOT_POSITIVE, true},
      // P ≻ 0 but P G + G P is not: a strong coupling of the first and last states.
      {"P G + G P", DHOSMC_ILF,
       [](C&, K3&, P9& p, T, T) {
         p = {T(1), T(0), T(0.95), T(0), T(1), T(0), T(0.95), T(0), T(1)};
       },
       DHOSMC_E_NOT_A_NORM, true},
      {"step 0", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.step = 0; }, DHOSMC_E_STEP, true},
      {"step NaN", DHOSMC_ILF, [](C& c, K3&, P9&, T n, T) { c.step = n; }, DHOSMC_E_STEP, true},
      {"step inf", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T i) { c.step = i; }, DHOSMC_E_STEP,
       true},
      {"u_max 0", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.u_max = 0; }, DHOSMC_E_U_MAX, true},
      {"u_max NaN", DHOSMC_ILF, [](C& c, K3&, P9&, T n, T) { c.u_max = n; }, DHOSMC_E_U_MAX, true},
      {"chi 1", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.chi = 1; }, DHOSMC_E_CHI, true},
      {"chi NaN", DHOSMC_DELAYED, [](C& c, K3&, P9&, T n, T) { c.chi = n; }, DHOSMC_E_CHI, true},
      {"chi inf", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T i) { c.chi = i; }, DHOSMC_E_CHI, true},
      {"psi_min < 0", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.psi_min = T(-1e-3); },
       DHOSMC_E_PSI_MIN, true},
      {"psi_min inf", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T i) { c.psi_min = i; },
       DHOSMC_E_PSI_MIN, true},
      {"eta 0", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.eta = 0; }, DHOSMC_E_ETA, true},
      {"eta half a step", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.eta = T(2.5e-3); },
       DHOSMC_E_ETA, true},
      {"eta not a multiple", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.eta = T(0.1013); },
       DHOSMC_E_ETA, true},
      {"eta NaN", DHOSMC_DELAYED, [](C& c, K3&, P9&, T n, T) { c.eta = n; }, DHOSMC_E_ETA, true},
      {"eta too long", DHOSMC_DELAYED, [](C& c, K3&, P9&, T, T) { c.eta = T(1e4); },
       DHOSMC_E_WINDOW_TOO_LONG, false},
      {"v_min < 0", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.v_min = -1; }, DHOSMC_E_V_BOUNDS,
       true},
      {"v_max 0", DHOSMC_ILF, [](C& c, K3&, P9&, T, T) { c.v_max = 0; }, DHOSMC_E_V_BOUNDS, true},
      {"v_min > v_max", DHOSMC_ILF,
       [](C& c, K3&, P9&, T, T) {
         c.v_min = 2;
         c.v_max = 1;
       },
       DHOSMC_E_V_BOUNDS, true},
      {"v_min NaN", DHOSMC_ILF, [](C& c, K3&, P9&, T n, T) { c.v_min = n; }, DHOSMC_E_V_BOUNDS,
       true},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    for (int i = 0; i < 3; ++i) K[i] = T(kK[i]);
    for (int i = 0; i < 9; ++i) P[i] = T(kP[i]);
    C c = paper(k.kind);
    k.edit(c, K, P, nan, inf);
    const int want = k.want;
    Storage mem(DHOSMC_STORAGE_BYTES(20, 64));
    size_t bytes = 1;
    EXPECT_EQ(A::size(&c, &bytes), want);
    EXPECT_EQ(bytes, 0u);
    EXPECT_EQ(A::init(mem.data(), mem.bytes(), &c), want);
    EXPECT_STRNE(dhosmc_status_string(want), "unknown status");
    // Nothing was built: a step is refused, u = 0.
    T y[3] = {1, 2, 3}, u = 5;
    EXPECT_EQ(A::step(mem.data(), 0.0, y, &u, nullptr), DHOSMC_STATUS_INVALID);
    EXPECT_EQ(u, T(0));
    EXPECT_EQ(A::reset(mem.data()), DHOSMC_E_NOT_INITIALIZED);
    if (k.shared && c.n == 3) EXPECT_EQ(cxx(c), want);
  }
  // The paper's own parameters pass both.
  const C ok = paper(DHOSMC_DELAYED);
  EXPECT_EQ(cxx(ok), 0);
  size_t bytes = 0;
  EXPECT_EQ(A::size(&ok, &bytes), DHOSMC_OK);
  EXPECT_EQ(bytes, DHOSMC_STORAGE_BYTES_OF(sizeof(T), 3, 21));
}

TEST(CApi, BadInputsDouble) {
  bad_inputs<double>();
}
TEST(CApi, BadInputsFloat) {
  bad_inputs<float>();
}

TEST(CApi, StorageChecks) {
  std::array<double, 3> K = kK;
  std::array<double, 9> P = kP;
  dhosmc_config c;
  dhosmc_config_default(&c);
  c.n = 3;
  c.K = K.data();
  c.P = P.data();
  c.step = kStep;
  size_t bytes = 0;
  ASSERT_EQ(dhosmc_storage_size(&c, &bytes), DHOSMC_OK);
  Storage mem(bytes + 64);
  auto* base = static_cast<unsigned char*>(mem.data());
  EXPECT_EQ(dhosmc_init(nullptr, bytes, &c), DHOSMC_E_NULL);
  EXPECT_EQ(dhosmc_init(mem.data(), bytes, nullptr), DHOSMC_E_NULL);
  EXPECT_EQ(dhosmc_storage_size(&c, nullptr), DHOSMC_E_NULL);
  for (int off = 1; off < 8; ++off)
    EXPECT_EQ(dhosmc_init(base + off, bytes, &c), DHOSMC_E_STORAGE_ALIGN) << off;
  EXPECT_EQ(dhosmc_init(mem.data(), bytes - 1, &c), DHOSMC_E_STORAGE_TOO_SMALL);
  EXPECT_EQ(dhosmc_init(mem.data(), 0, &c), DHOSMC_E_STORAGE_TOO_SMALL);
  // Zeroed storage and a float step on a double controller are refused.
  std::memset(mem.data(), 0, mem.bytes());
  double y[3] = {1, 2, 3}, u = 4;
  EXPECT_EQ(dhosmc_step(mem.data(), 0.0, y, &u, nullptr), DHOSMC_STATUS_INVALID);
  EXPECT_EQ(dhosmc_window_length(mem.data()), -1);
  ASSERT_EQ(dhosmc_init(mem.data(), bytes, &c), DHOSMC_OK);
  float yf[3] = {1, 2, 3}, uf = 4;
  EXPECT_EQ(dhosmcf_step(mem.data(), 0.0, yf, &uf, nullptr), DHOSMC_STATUS_INVALID);
  EXPECT_EQ(uf, 0.0f);
  EXPECT_EQ(dhosmc_step(mem.data(), 0.0, y, &u, nullptr), 0u);
  // A re-init that fails leaves no controller behind (not the old one).
  c.chi = 0.5;
  EXPECT_EQ(dhosmc_init(mem.data(), bytes, &c), DHOSMC_E_CHI);
  EXPECT_EQ(dhosmc_step(mem.data(), 1.0, y, &u, nullptr), DHOSMC_STATUS_INVALID);
  // The bytes needed grow with the window: η = 1 s is 201 samples.
  c.chi = 1.1;
  c.eta = 1.0;
  ASSERT_EQ(dhosmc_storage_size(&c, &bytes), DHOSMC_OK);
  EXPECT_EQ(bytes, DHOSMC_STORAGE_BYTES(3, 201));
  EXPECT_EQ(dhosmc_init(mem.data(), mem.bytes(), &c), DHOSMC_E_STORAGE_TOO_SMALL);
  EXPECT_STREQ(dhosmc_step_status_string(0), "ok");
  EXPECT_STRNE(dhosmc_step_status_string(DHOSMC_STATUS_GAP), "ok");
}

// kernel.h's rules through the C API, each against a run without the odd sample:
// - a rejected time (repeated, backward, NaN, inf) returns TIME_REJECTED with u held (the last
//   u, bit for bit) and changes nothing: the run continues as if it had not been there;
// - a non-finite y returns NONFINITE with u held (or 0) and feeds nothing: the run continues as
//   if the sample had been missed (the next one reports the gap).
template <class T>
void odd_samples(bool delayed, bool zero) {
  SCOPED_TRACE(testing::Message() << "delayed " << delayed << " zero " << zero);
  using A = Api<T>;
  Options o;
  o.delayed = delayed;
  o.zero_on_nonfinite = zero;
  Pair<T, 3, 32> ref(o, kK.data(), kP.data(), kStep), odd(o, kK.data(), kP.data(), kStep);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> rnd(-1, 1);
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  T last_u = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kStep;
    T y[3] = {T(0.3 * rnd(rng)), T(rnd(rng)), T(3 * rnd(rng))};
    if (delayed && k % 50 == 25 && k > 0) {  // the odd run alone sees bad times, with finite y
      for (double bad : {t - kStep, t - 2 * kStep, double(NAN), double(INFINITY), -1e300}) {
        typename A::Info info{};
        T u = T(-9);
        EXPECT_EQ(A::step(odd.mem.data(), bad, y, &u, &info), DHOSMC_STATUS_TIME_REJECTED);
        EXPECT_TRUE(same_bits(u, last_u));
        EXPECT_EQ(info.V, T(0));
        EXPECT_EQ(info.psi, T(0));
      }
    }
    if (k % 50 == 40) {  // a non-finite y: the reference misses the sample
      T bad[3] = {y[0], k % 100 == 40 ? nan : -inf, y[2]};
      typename A::Info info{};
      T u = T(-9);
      const unsigned s = A::step(odd.mem.data(), t, bad, &u, &info);
      EXPECT_EQ(s, DHOSMC_STATUS_NONFINITE);
      EXPECT_TRUE(same_bits(u, zero ? T(0) : last_u));
      EXPECT_EQ(info.V, T(0));
      continue;
    }
    unsigned s_ref = 0, s_odd = 0;
    const T u_ref = ref.step(t, y, &s_ref), u_odd = odd.step(t, y, &s_odd);
    EXPECT_TRUE(same_bits(u_ref, u_odd)) << "k = " << k;
    EXPECT_EQ(s_ref, s_odd) << "k = " << k;
    if (delayed && k % 50 == 41) EXPECT_TRUE(s_ref & DHOSMC_STATUS_GAP);
    last_u = u_ref;
  }
}

TEST(CApi, RejectedTimeAndNonFiniteY) {
  for (int delayed = 0; delayed <= 1; ++delayed)
    for (int zero = 0; zero <= 1; ++zero) {
      odd_samples<double>(delayed, zero);
      odd_samples<float>(delayed, zero);
    }
}

// reset returns to the state after init: the same outputs again, bit for bit.
TEST(CApi, ResetReplays) {
  Options o;
  Pair<double, 3, 32> p(o, kK.data(), kP.data(), kStep);
  std::vector<double> first;
  for (int pass = 0; pass < 2; ++pass) {
    double x[3] = {0.1, 1.0, 3.0};
    for (int k = 0; k < 100; ++k) {
      double u = 0;
      ASSERT_EQ(dhosmc_step(p.mem.data(), k * kStep, x, &u, nullptr), 0u);
      if (pass == 0)
        first.push_back(u);
      else
        EXPECT_TRUE(same_bits(u, first[k])) << k;
      x[0] += kStep * x[1];
      x[1] += kStep * x[2];
      x[2] += kStep * u;
    }
    ASSERT_EQ(dhosmc_reset(p.mem.data()), DHOSMC_OK);
  }
}

}  // namespace

namespace {

// A float sample of the paper's ILF loop (t = 9.515 s) whose warm start (the last V) made the
// norm's far-branch step overflow q to NaN, which the bracket took for the root: V = 3.4e-9
// instead of 0.4735, u = 10151 instead of 8.7 (kernel.h fix: an overflowed q is above 1).
TEST(CApi, FloatNormWarmStartOverflow) {
  dhosmc::fixed::HomogeneousNorm<float, 3> V;
  std::array<float, 9> P;
  for (int i = 0; i < 9; ++i) P[i] = float(kP[i]);
  ASSERT_EQ(V.init(P), Status::kOk);
  const float y[3] = {-0x1.45c38ep-5f, 0x1.dc5c18p-3f, 0x1.f39b8cp-2f};
  int it = 0;
  const float warm = V(y, 0x1.9b4f2cp-1f, &it), cold = V(y);
  EXPECT_NEAR(warm, cold, 4e-7f * cold) << it;
  EXPECT_LE(it, dhosmc::fixed::kNormWorstIterations<float>);
  // The double norm of the same y.
  dhosmc::fixed::HomogeneousNorm<double, 3> Vd;
  ASSERT_EQ(Vd.init(kP), Status::kOk);
  const double yd[3] = {y[0], y[1], y[2]};
  EXPECT_NEAR(warm, Vd(yd), 2e-6 * Vd(yd));
}

}  // namespace

namespace {

// An ILF float controller of the paper's design with the given clamps.
struct FloatIlf {
  std::array<float, 3> K, P;
  std::array<float, 9> P9;
  Storage mem{DHOSMCF_STORAGE_BYTES(3, 1)};
  FloatIlf(float v_max, float u_max) {
    for (int i = 0; i < 3; ++i) K[i] = float(kK[i]);
    for (int i = 0; i < 9; ++i) P9[i] = float(kP[i]);
    dhosmcf_config c;
    dhosmcf_config_default(&c);
    c.kind = DHOSMC_ILF;
    c.n = 3;
    c.K = K.data();
    c.P = P9.data();
    c.step = 5e-3f;
    c.v_max = v_max;
    c.u_max = u_max;
    EXPECT_EQ(dhosmcf_init(mem.data(), mem.bytes(), &c), DHOSMC_OK);
  }
  unsigned step(double t, const float* y, float* u) {
    return dhosmcf_step(mem.data(), t, y, u, nullptr);
  }
};

// The feedback beyond float's range (λ = v_max far below V): never inf or NaN, but ±u_max (or
// ±FLT_MAX without u_max) with the sign of the largest term, flagged saturated.
TEST(CApi, OverflowedFeedbackSaturates) {
  const float fmax = std::numeric_limits<float>::max();
  // K_1 y_1 λ^-3 = −310.4e20·1e18 = −3.1e40 alone overflows: u = −FLT_MAX.
  const float y1[3] = {1e20f, 0, 0};
  // K_1 y_1 λ^-3 = −3.1e40 and K_2 y_2 λ^-2 = +9.2e41 both overflow (inf − inf = NaN): the
  // second is larger, u = +u_max.
  const float y2[3] = {1e20f, -1e28f, 0};
  float u = 0;
  FloatIlf none(1e-6f, INFINITY), fifty(1e-6f, 50.0f);
  EXPECT_EQ(none.step(0.0, y1, &u), DHOSMC_STATUS_SATURATED);
  EXPECT_EQ(u, -fmax);
  EXPECT_EQ(none.step(0.005, y2, &u), DHOSMC_STATUS_SATURATED);
  EXPECT_EQ(u, fmax);
  EXPECT_EQ(fifty.step(0.0, y1, &u), DHOSMC_STATUS_SATURATED);
  EXPECT_EQ(u, -50.0f);
  EXPECT_EQ(fifty.step(0.005, y2, &u), DHOSMC_STATUS_SATURATED);
  EXPECT_EQ(u, 50.0f);
}

// A zero gain times an overflowed y_i λ^{-r_i} (0·inf = NaN) is a zero term: u = 0, not a
// saturation.
TEST(CApi, ZeroGainTimesOverflowIsZero) {
  const float K[2] = {-1.0f, 0.0f}, P[4] = {1, 0, 0, 1};
  dhosmcf_config c;
  dhosmcf_config_default(&c);
  c.kind = DHOSMC_ILF;
  c.n = 2;
  c.K = K;
  c.P = P;
  c.step = 5e-3f;
  c.v_max = 1e-30f;  // λ = 1e-30: y_2/λ = -1e40 overflows
  Storage mem(DHOSMCF_STORAGE_BYTES(2, 1));
  ASSERT_EQ(dhosmcf_init(mem.data(), mem.bytes(), &c), DHOSMC_OK);
  const float y[2] = {0.0f, -1e10f};
  float u = 1;
  EXPECT_EQ(dhosmcf_step(mem.data(), 0.0, y, &u, nullptr), 0u);
  EXPECT_EQ(u, 0.0f);
}

// |y_n| near FLT_MAX with λ = V > 2^6 (the exactly scaled branch of the feedback): u is the
// bounded K D_r(V⁻¹) y (zᵀPz = 1), as in double; y_n m^{-1} alone used to overflow to inf.
TEST(CApi, FeedbackOfHugeYIsFinite) {
  FloatIlf f(INFINITY, INFINITY);
  const float y[3] = {0, 0, -3e38f};
  float u = 0;
  EXPECT_EQ(f.step(0.0, y, &u), 0u);
  dhosmc_config c;
  dhosmc_config_default(&c);
  c.kind = DHOSMC_ILF;
  c.n = 3;
  std::array<double, 3> K;
  std::array<double, 9> P;
  for (int i = 0; i < 3; ++i) K[i] = f.K[i];
  for (int i = 0; i < 9; ++i) P[i] = f.P9[i];
  c.K = K.data();
  c.P = P.data();
  c.step = 5e-3;
  Storage mem(DHOSMC_STORAGE_BYTES(3, 1));
  ASSERT_EQ(dhosmc_init(mem.data(), mem.bytes(), &c), DHOSMC_OK);
  const double yd[3] = {0, 0, -3e38};
  double ud = 0;
  EXPECT_EQ(dhosmc_step(mem.data(), 0.0, yd, &ud, nullptr), 0u);
  EXPECT_TRUE(std::isfinite(u));
  EXPECT_NEAR(u, ud, 1e-5 * std::abs(ud));
  EXPECT_GT(ud, 0);  // −12 z_3, z_3 < 0
}

// A finite y whose V exceeds float's range (V ≈ |y_3| √P_33 ≫ FLT_MAX): a non-finite sample,
// u held, nothing fed; the next ordinary sample is a gap, not an infinite Ψ for η seconds.
TEST(CApi, OverflowedNormIsANonFiniteSample) {
  std::array<float, 3> K;
  std::array<float, 9> P;
  for (int i = 0; i < 3; ++i) K[i] = float(kK[i]);
  for (int i = 0; i < 9; ++i) P[i] = float(kP[i]);
  P[8] = 1e20f;  // still P ≻ 0 and P G + G P ≻ 0
  for (int zero = 0; zero <= 1; ++zero) {
    dhosmcf_config c;
    dhosmcf_config_default(&c);
    c.n = 3;
    c.K = K.data();
    c.P = P.data();
    c.step = 5e-3f;
    c.on_nonfinite = zero ? DHOSMC_ZERO : DHOSMC_HOLD;
    Storage mem(DHOSMCF_STORAGE_BYTES(3, 21));
    ASSERT_EQ(dhosmcf_init(mem.data(), mem.bytes(), &c), DHOSMC_OK);
    const float y[3] = {0.1f, 1.0f, 3.0f}, huge[3] = {0.1f, 1.0f, 1e30f};
    float u0 = 0, u1 = 1, u2 = 0;
    dhosmcf_info info{};
    ASSERT_EQ(dhosmcf_step(mem.data(), 0.0, y, &u0, &info), 0u);
    EXPECT_EQ(dhosmcf_step(mem.data(), 0.005, huge, &u1, &info), DHOSMC_STATUS_NONFINITE);
    EXPECT_EQ(u1, zero ? 0.0f : u0);
    EXPECT_EQ(info.V, 0.0f);
    EXPECT_EQ(dhosmcf_step(mem.data(), 0.010, y, &u2, &info), DHOSMC_STATUS_GAP);
    EXPECT_TRUE(std::isfinite(info.psi) && std::isfinite(u2) && u2 != 0.0f);
  }
}

}  // namespace
