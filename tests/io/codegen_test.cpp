// dhosmc codegen (io/codegen.hpp): the generated C compiled with gcc -std=c99 -Wall -Wextra
// -Werror -pedantic and checked against the library on the paper's closed loop (Section 6).
#include "dhosmc/io/codegen.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/design/homogeneous_design.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/design_file.hpp"
#include "test_util.hpp"

namespace dhosmc {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_file;
using testing::sh_quote;
using testing::write_file;

CodegenOptions paper_options(const std::string& scalar) {
  CodegenOptions o;
  o.controller = "delayed-hosmc";
  o.scalar = scalar;
  o.chi = 1.1;
  o.eta = 0.1;
  o.have_chi = o.have_eta = true;
  o.step = 5e-3;
  return o;
}

/// The closed-form design of order n (ρ = 2); n = 0: the certified LMI design of the examples.
Design paper_design(int n = 3) {
  if (n == 0)
    return read_design_file(std::string(DHOSMC_SOURCE_DIR) + "/examples/paper_lmi_design.json");
  return to_design(design_homogeneous(n, 2.0));
}

/// The numbers of the C initializer that follows `decl` (hex floats, INFINITY, 12u).
std::vector<double> numbers_after(const std::string& text, const std::string& decl) {
  const auto at = text.find(decl);
  EXPECT_NE(at, std::string::npos) << decl;
  if (at == std::string::npos) return {};
  const auto open = text.find("= {", at), close = text.find("};", open);
  std::string body = text.substr(open + 3, close - open - 3);
  for (char& c : body)
    if (c == '{' || c == '}' || c == '\n') c = ' ';
  std::vector<double> v;
  std::stringstream ss(body);
  for (std::string item; std::getline(ss, item, ',');) {
    item = trim(item);
    if (item.empty()) continue;
    if (item.find("INFINITY") != std::string::npos)
      v.push_back(item[0] == '-' ? -INFINITY : INFINITY);
    else
      v.push_back(std::strtod(item.c_str(), nullptr));  // stops at the f / u suffix
  }
  return v;
}

bool have_gcc() {
  return std::system("command -v gcc >/dev/null 2>&1") == 0;
}

const char* kFlags = "gcc -std=c99 -Wall -Wextra -Werror -pedantic -O2";

/// `program` (with @N@ for the name) compiled against the generated files in `dir` and run;
/// its stdout, or "" (and a test failure) if it did not compile or run.
std::string compile_and_run(const fs::path& dir, const std::string& name, std::string program,
                            const std::string& tag) {
  for (std::size_t i; (i = program.find("@N@")) != std::string::npos;) program.replace(i, 3, name);
  const fs::path src = dir / (tag + ".c"), exe = dir / tag, log = dir / (tag + ".log"),
                 out = dir / (tag + ".out");
  write_file(src, program);
  const std::string cc = std::string(kFlags) + " -I" + sh_quote(dir.string()) + " " +
                         sh_quote((dir / (name + ".c")).string()) + " " + sh_quote(src.string()) +
                         " -lm -o " + sh_quote(exe.string()) + " >" + sh_quote(log.string()) +
                         " 2>&1";
  if (std::system(cc.c_str()) != 0) {
    ADD_FAILURE() << "gcc failed:\n" << read_file(log);
    return "";
  }
  if (std::system((sh_quote(exe.string()) + " >" + sh_quote(out.string())).c_str()) != 0) {
    ADD_FAILURE() << tag << " failed";
    return "";
  }
  return read_file(out);
}

/// Replays the vectors through the generated controller (the state copied half-way: it holds no
/// pointer into itself across steps), then one sample with a NaN: prints the samples whose u or
/// status differs bitwise, max |Δu|, and the NaN sample's status and u.
const char* kReplay = R"(#include <math.h>
#include <stdio.h>
#include <string.h>
#include "@N@.h"
#include "@N@_vectors.h"
int main(void) {
  static @N@_state a, b;
  @N@_state* st = &a;
  long k, du = 0, ds = 0;
  double max_abs = 0;
  @N@_real u = 0, nan_y[@N@_ORDER], last = 0;
  unsigned s;
  @N@_reset(&a);
  for (k = 0; k < @N@_VECTORS; ++k) {
    if (k == @N@_VECTORS / 2) {
      memcpy(&b, &a, sizeof a);
      memset(&a, 0xff, sizeof a);
      st = &b;
    }
    s = @N@_step(st, @N@_vec_t[k], @N@_vec_y[k], &u);
    if (memcmp(&u, &@N@_vec_u[k], sizeof u) != 0) ++du;
    if (s != @N@_vec_status[k]) ++ds;
    if (fabs((double)u - (double)@N@_vec_u[k]) > max_abs) max_abs = fabs((double)u - (double)@N@_vec_u[k]);
    last = u;
  }
  for (k = 0; k < @N@_ORDER; ++k) nan_y[k] = 0;
  nan_y[0] = (@N@_real)NAN;
  s = @N@_step(st, @N@_vec_t[@N@_VECTORS - 1] + 1.0, nan_y, &u);
  printf("%ld %ld %.17g %u %d\n", du, ds, max_abs, s, memcmp(&u, &last, sizeof u) == 0 ? 1 : (u == 0 ? 0 : -1));
  return 0;
}
)";

/// The paper's loop in C: the plant in double (the generator's formulas, the vectors' comment),
/// driven by the generated controller; prints the samples whose t, y or u differs bitwise from
/// the vectors and max |x_1| over the second half.
const char* kLoop = R"(#include <math.h>
#include <stdio.h>
#include <string.h>
#include "@N@.h"
#include "@N@_vectors.h"
typedef unsigned int u32;
int main(void) {
  static @N@_state st;
  const int n = @N@_ORDER;
  const double h = @N@_vec_t[1];
  double x[@N@_ORDER], nx[@N@_ORDER], delta[@N@_ORDER], tail = 0;
  const double x0[3] = {0.1, 1.0, 3.0};
  u32 lcg = 12345u;
  long k, dt = 0, dy = 0, du = 0;
  int i;
  for (i = 0; i < n; ++i) {
    x[i] = i < 3 ? x0[i] : 0.0;
    delta[i] = 0.0;
  }
  @N@_reset(&st);
  for (k = 0; k < @N@_VECTORS; ++k) {
    const double t = (double)k * h;
    @N@_real y[@N@_ORDER], u = 0;
    double d;
    for (i = 0; i < n; ++i) {
      double w;
      lcg = (u32)(1664525u * lcg + 1013904223u);
      w = 0.1 * (double)(lcg >> 8) * 0x1p-24;
      y[i] = (@N@_real)(x[i] + w);
    }
    (void)@N@_step(&st, t, y, &u);
    if (memcmp(&t, &@N@_vec_t[k], sizeof t) != 0) ++dt;
    if (memcmp(y, @N@_vec_y[k], sizeof y) != 0) ++dy;
    if (memcmp(&u, &@N@_vec_u[k], sizeof u) != 0) ++du;
    d = sin(10.0 * t);
    delta[0] = 0.03 * sin(3.0 * t);
    if (n > 1) delta[1] = 0.05 * cos(5.0 * t);
    for (i = 0; i + 1 < n; ++i) nx[i] = x[i] + h * (x[i + 1] + delta[i]);
    nx[n - 1] = x[n - 1] + h * (((double)u + d) + delta[n - 1]);
    memcpy(x, nx, sizeof x);
    if (k >= @N@_VECTORS / 2 && fabs(x[0]) > tail) tail = fabs(x[0]);
  }
  printf("%ld %ld %ld %.17g\n", dt, dy, du, tail);
  return 0;
}
)";

// ---- The generated text ------------------------------------------------------------------------

TEST(Codegen, KernelTextIsKernelHSplitAtItsFunctionSection) {
  const KernelText k = kernel_text();
  EXPECT_EQ(k.types + k.functions,
            read_file(fs::path(DHOSMC_SOURCE_DIR) / "include/dhosmc/fixed/kernel.h"))
      << "the compiled-in kernel.h is stale: reconfigure";
  EXPECT_EQ(k.functions.rfind("#ifndef DHOSMC_KERNEL_TYPES_ONLY\n/* ---- functions ---- */", 0),
            0u);
  EXPECT_NE(k.types.find("} DHOSMC_FN(ilf_state);"), std::string::npos);
  EXPECT_EQ(k.types.find("static inline"), std::string::npos);
}

template <class T>
void expect_exact_constants(const std::string& scalar) {
  const Design d = paper_design();
  const GeneratedController g = generate_controller(d, paper_options(scalar));
  const std::vector<double> K = numbers_after(g.source, "dhosmc_ctrl_K[3]"),
                            P = numbers_after(g.source, "dhosmc_ctrl_P[9]"),
                            hl = numbers_after(g.source, "dhosmc_ctrl_half_log2_diag[3]");
  ASSERT_EQ(K.size(), 3u);
  ASSERT_EQ(P.size(), 9u);
  ASSERT_EQ(hl.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(K[i], static_cast<double>(static_cast<T>(d.K(i)))) << i;
    // ½ log2 P_ii of the scalar's P, independently: log2 in long double.
    const T Pii = static_cast<T>(d.P(i, i));
    const double tol = std::is_same_v<T, float> ? 2e-7 : 1e-15;
    EXPECT_NEAR(hl[i], 0.5 * std::log2(static_cast<long double>(Pii)), tol * std::abs(hl[i]));
    for (int j = 0; j < 3; ++j)
      EXPECT_EQ(P[i * 3 + j], static_cast<double>(static_cast<T>(d.P(i, j)))) << i << j;
  }
  // The header: the interface of codegen_api.md.
  EXPECT_NE(g.header.find("#define dhosmc_ctrl_ORDER 3\n"), std::string::npos);
  EXPECT_NE(g.header.find("#define dhosmc_ctrl_WINDOW 21 "), std::string::npos);  // 0.1/5e-3 + 1
  EXPECT_NE(g.header.find("typedef " + scalar + " dhosmc_ctrl_real;"), std::string::npos);
  EXPECT_NE(g.header.find("unsigned dhosmc_ctrl_step(dhosmc_ctrl_state* st, double t, const "
                          "dhosmc_ctrl_real y[dhosmc_ctrl_ORDER], dhosmc_ctrl_real* u);"),
            std::string::npos);
  EXPECT_EQ(g.header.find("#include"), std::string::npos);
  // The .c includes its header and <math.h>, nothing else.
  std::size_t includes = 0;
  for (std::size_t at = 0; (at = g.source.find("#include", at)) != std::string::npos; ++at)
    ++includes;
  EXPECT_EQ(includes, 2u);
  // χ and e^{1−χ} as the scalar holds them.
  const T chi = static_cast<T>(1.1);
  const std::string params = g.source.substr(g.source.find("_params = {"));
  char want[64];
  std::snprintf(want, sizeof want, ".chi = %a%s,\n    .e1chi = %a%s,", static_cast<double>(chi),
                std::is_same_v<T, float> ? "f" : "",
                static_cast<double>(static_cast<T>(std::exp(1.0 - static_cast<double>(chi)))),
                std::is_same_v<T, float> ? "f" : "");
  EXPECT_NE(params.find(want), std::string::npos) << want << "\n" << params;
}
TEST(Codegen, ConstantsAreExactHexFloatsFloat) {
  expect_exact_constants<float>("float");
}
TEST(Codegen, ConstantsAreExactHexFloatsDouble) {
  expect_exact_constants<double>("double");
}

// ---- The vectors: the library's paper loop -----------------------------------------------------

struct ParsedVectors {
  std::vector<double> t, y, u, status;
};
ParsedVectors parse_vectors(const std::string& text, const std::string& name = "dhosmc_ctrl") {
  return {numbers_after(text, name + "_vec_t["), numbers_after(text, name + "_vec_y["),
          numbers_after(text, name + "_vec_u["), numbers_after(text, name + "_vec_status[")};
}

template <class T>
void expect_vectors_are_the_fixed_core() {
  const Design d = paper_design();
  const auto o = paper_options(std::is_same_v<T, float> ? "float" : "double");
  const ParsedVectors v = parse_vectors(generate_controller(d, o).vectors);
  ASSERT_EQ(v.t.size(), 2000u);
  ASSERT_EQ(v.y.size(), 6000u);
  ASSERT_EQ(v.u.size(), 2000u);
  // The compile-time-order template of dhosmc/fixed/ (its own init) on the same inputs.
  fixed::DelayedHosmc<T, 3, 32> c;
  typename fixed::DelayedHosmc<T, 3, 32>::Config cfg;
  for (int i = 0; i < 3; ++i) {
    cfg.K[i] = static_cast<T>(d.K(i));
    for (int j = 0; j < 3; ++j) cfg.P[i * 3 + j] = static_cast<T>(d.P(i, j));
  }
  cfg.step = static_cast<T>(5e-3);
  cfg.chi = static_cast<T>(1.1);
  cfg.eta = static_cast<T>(0.1);
  ASSERT_EQ(c.init(cfg), fixed::Status::kOk);
  EXPECT_EQ(c.window_length(), 21);
  int differ = 0;
  for (int k = 0; k < 2000; ++k) {
    EXPECT_EQ(v.t[k], k * 5e-3);
    const T y[3] = {static_cast<T>(v.y[3 * k]), static_cast<T>(v.y[3 * k + 1]),
                    static_cast<T>(v.y[3 * k + 2])};
    const auto s = c.step(v.t[k], y);
    differ += static_cast<double>(s.u) != v.u[k] || s.status != v.status[k];
  }
  EXPECT_EQ(differ, 0);
  // The noise: y − w of consecutive samples moves like the plant (|Δx| ≤ h·max|ẋ|), so y keeps
  // the generator's w: y_1 − x_1 ∈ [0, 0.1) at k = 0 where x_1 = 0.1.
  EXPECT_GE(v.y[0], 0.1);
  EXPECT_LT(v.y[0], 0.2);
  // The loop is the paper's: it converges (x_0 = (0.1, 1, 3)); over the last 2.5 s |y_1| stays
  // within the noise 0.1 plus the ultimate bound.
  double tail = 0;
  for (int k = 1500; k < 2000; ++k) tail = std::max(tail, std::abs(v.y[3 * k]));
  EXPECT_LT(tail, 0.15);
}
TEST(Codegen, VectorsAreTheFixedCoresPaperLoopFloat) {
  expect_vectors_are_the_fixed_core<float>();
}
TEST(Codegen, VectorsAreTheFixedCoresPaperLoopDouble) {
  expect_vectors_are_the_fixed_core<double>();
}

TEST(Codegen, VectorsAgreeWithTheDynamicController) {
  // The library's dynamic DelayedHosmc (its own norm solver) on the double vectors' inputs.
  const Design d = paper_design();
  const ParsedVectors v = parse_vectors(generate_controller(d, paper_options("double")).vectors);
  DelayedHosmc c({{d.K, d.P},
                  1.1,
                  0.1,
                  {},
                  IlfDiscretization::kExplicit,
                  0.0,
                  std::numeric_limits<double>::infinity(),
                  5e-3});
  double worst = 0, umax = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vector y = Eigen::Map<const Vector>(&v.y[3 * k], 3);
    worst = std::max(worst, std::abs(c.step(v.t[k], y).u - v.u[k]));
    umax = std::max(umax, std::abs(v.u[k]));
  }
  EXPECT_GT(umax, 10.0);  // u ≈ −d plus chattering: a real signal
  EXPECT_LT(worst, 1e-9 * umax) << worst;
  std::printf("dynamic vs fixed-core vectors: max |du| = %.3g (max |u| = %.3g)\n", worst, umax);
}

template <class Ctl>
double float_against_double(const std::string& controller, double* umax) {
  // The float vectors' y through the double controller of the same (float-rounded) K and P.
  const Design d = paper_design();
  CodegenOptions o = paper_options("float");
  if (controller == "hosmc") {
    o.controller = "hosmc";
    o.have_chi = o.have_eta = false;
    o.v_min = 0.1;
    o.have_v_min = true;
  }
  const ParsedVectors v = parse_vectors(generate_controller(d, o).vectors);
  Ctl c;
  typename Ctl::Config cfg;
  for (int i = 0; i < 3; ++i) {
    cfg.K[i] = static_cast<float>(d.K(i));
    for (int j = 0; j < 3; ++j) cfg.P[i * 3 + j] = static_cast<float>(d.P(i, j));
  }
  cfg.step = 5e-3;
  if constexpr (requires { cfg.v_min; }) cfg.v_min = 0.1;
  EXPECT_EQ(c.init(cfg), fixed::Status::kOk);
  double worst = 0;
  *umax = 0;
  for (int k = 0; k < 2000; ++k) {
    const double y[3] = {v.y[3 * k], v.y[3 * k + 1], v.y[3 * k + 2]};
    worst = std::max(worst, std::abs(c.step(v.t[k], y).u - v.u[k]));
    *umax = std::max(*umax, std::abs(v.u[k]));
  }
  return worst;
}

TEST(Codegen, FloatVectorsTrackTheDoubleController) {
  double umax = 0;
  const double delayed = float_against_double<fixed::DelayedHosmc<double, 3, 32>>("delayed", &umax);
  EXPECT_LT(delayed, 1e-3 * umax);
  std::printf("float vs double, delayed HOSMC: max |du| = %.3g (max |u| = %.3g)\n", delayed, umax);
  const double ilf = float_against_double<fixed::Hosmc<double, 3>>("hosmc", &umax);
  EXPECT_LT(ilf, 1e-3 * umax);  // a wrong float root gave |du| = 2.2e4 here
  std::printf("float vs double, ILF HOSMC: max |du| = %.3g (max |u| = %.3g)\n", ilf, umax);
}

TEST(Codegen, OptionsChangeTheVectors) {
  const Design d = paper_design();
  const auto base = parse_vectors(generate_controller(d, paper_options("double")).vectors).u;
  auto with = [&](auto edit) {
    CodegenOptions o = paper_options("double");
    edit(o);
    return parse_vectors(generate_controller(d, o).vectors);
  };
  const auto sat = with([](CodegenOptions& o) { o.u_max = 50; });
  int saturated = 0;
  for (std::size_t k = 0; k < sat.u.size(); ++k) {
    EXPECT_LE(std::abs(sat.u[k]), 50.0);
    saturated += (static_cast<unsigned>(sat.status[k]) & DHOSMC_STATUS_SATURATED) != 0;
  }
  EXPECT_GT(saturated, 0);
  EXPECT_NE(with([](CodegenOptions& o) { o.semi_implicit = true; }).u, base);
  EXPECT_NE(with([](CodegenOptions& o) {
              o.psi_min = 1.0;
              o.have_psi_min = true;
            }).u,
            base);
  EXPECT_EQ(with([](CodegenOptions& o) { o.on_nonfinite = "zero"; }).u, base);  // no NaN in y
  EXPECT_EQ(with([](CodegenOptions& o) { o.vectors = 7; }).u.size(), 7u);
}

// ---- Compiled with gcc -------------------------------------------------------------------------

struct Variant {
  const char* label;
  int n;
  const char* scalar;
  void (*edit)(CodegenOptions&);
};

void none(CodegenOptions&) {}
void hosmc(CodegenOptions& o) {
  o.controller = "hosmc";
  o.have_chi = o.have_eta = false;
  o.v_min = 0.1;
  o.have_v_min = true;
}

class CodegenCompiled : public ::testing::TestWithParam<Variant> {};

TEST_P(CodegenCompiled, MatchesTheVectorsBitForBitAndDrivesThePlant) {
  if (!have_gcc()) GTEST_SKIP() << "gcc not found: the generated C is not compiled";
  const Variant& p = GetParam();
  CodegenOptions o = paper_options(p.scalar);
  o.name = std::string("ctl_") + p.label;
  p.edit(o);
  const fs::path dir = fresh_dir(p.label);
  const Design d = paper_design(p.n);
  write_generated_controller(d, o, (dir / "gen").string());
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "gen")) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{o.name + ".c", o.name + ".h", o.name + "_vectors.h"}));

  // Replay: every u and status bit for bit (float too: the host's float arithmetic is the same
  // IEEE single operations in C as in the library's C++).
  std::stringstream r(compile_and_run(dir / "gen", o.name, kReplay, "replay"));
  long du = -1, ds = -1;
  double max_abs = -1;
  unsigned nan_status = 0;
  int nan_u = -2;
  r >> du >> ds >> max_abs >> nan_status >> nan_u;
  EXPECT_EQ(du, 0) << "samples whose u differs; max |du| = " << max_abs;
  EXPECT_EQ(ds, 0) << "samples whose status differs";
  EXPECT_EQ(max_abs, 0.0);
  // A NaN in y: flagged, u held (default) or zero, never NaN.
  EXPECT_EQ(nan_status & DHOSMC_STATUS_NONFINITE, DHOSMC_STATUS_NONFINITE);
  EXPECT_EQ(nan_u, o.on_nonfinite == "hold" ? 1 : 0);

  // The closed loop in C gives the vectors' trajectory: y (hence x) and u bit for bit.
  std::stringstream l(compile_and_run(dir / "gen", o.name, kLoop, "loop"));
  long dt = -1, dy = -1, dul = -1;
  double tail = -1;
  l >> dt >> dy >> dul >> tail;
  EXPECT_EQ(dt, 0);
  EXPECT_EQ(dy, 0);
  EXPECT_EQ(dul, 0);
  // x_1 from 0.1 (x_2 = 1, x_3 = 3) held near 0 under the noise 0.1 (it reached 281 in float
  // before the norm's overflow fix of kernel.h).
  EXPECT_GE(tail, 0.0);
  EXPECT_LT(tail, 0.2) << "max |x_1| over the second half";
}

INSTANTIATE_TEST_SUITE_P(
    Variants, CodegenCompiled,
    ::testing::Values(
        Variant{"delayed_float", 3, "float", none}, Variant{"delayed_double", 3, "double", none},
        Variant{"hosmc_float", 3, "float", hosmc}, Variant{"hosmc_double", 3, "double", hosmc},
        Variant{"semi_implicit_float", 3, "float",
                [](CodegenOptions& o) { o.semi_implicit = true; }},
        Variant{"semi_implicit_double", 3, "double",
                [](CodegenOptions& o) { o.semi_implicit = true; }},
        Variant{"psi_min_float", 3, "float",
                [](CodegenOptions& o) { o.psi_min = 1.0, o.have_psi_min = true; }},
        Variant{"psi_min_double", 3, "double",
                [](CodegenOptions& o) { o.psi_min = 1.0, o.have_psi_min = true; }},
        Variant{"u_max_float", 3, "float", [](CodegenOptions& o) { o.u_max = 50; }},
        Variant{"u_max_double", 3, "double", [](CodegenOptions& o) { o.u_max = 50; }},
        Variant{"zero_on_nan_float", 3, "float",
                [](CodegenOptions& o) { o.on_nonfinite = "zero"; }},
        Variant{"n2_float", 2, "float", none}, Variant{"n2_double", 2, "double", none},
        Variant{"n5_float", 5, "float", none}, Variant{"n5_double", 5, "double", none},
        Variant{"n5_hosmc_double", 5, "double", hosmc},
        // The largest orders the fixed core accepts for the closed-form design (see below).
        Variant{"n6_float", 6, "float", none}, Variant{"n7_double", 7, "double", none},
        Variant{"n1_double", 1, "double", none}, Variant{"lmi_design_float", 0, "float", none}),
    [](const auto& info) { return std::string(info.param.label); });

TEST(CodegenCompiledCheck, AOneUlpChangeOfAGainIsCaught) {
  // The replay can fail: K_1 moved by one ulp in the generated .c makes u differ.
  if (!have_gcc()) GTEST_SKIP() << "gcc not found: the generated C is not compiled";
  for (const char* scalar : {"float", "double"}) {
    const fs::path dir = fresh_dir(scalar);
    write_generated_controller(paper_design(), paper_options(scalar), (dir / "gen").string());
    const fs::path c = dir / "gen" / "dhosmc_ctrl.c";
    std::string src = read_file(c);
    const auto at =
        src.find("dhosmc_ctrl_K[3] = {\n    ") + std::strlen("dhosmc_ctrl_K[3] = {\n    ");
    const auto end = src.find(',', at);
    const double k1 = std::strtod(src.substr(at, end - at).c_str(), nullptr);
    char moved[64];
    if (std::string(scalar) == "float")
      std::snprintf(moved, sizeof moved, "%af",
                    static_cast<double>(std::nextafter(static_cast<float>(k1), 0.0f)));
    else
      std::snprintf(moved, sizeof moved, "%a", std::nextafter(k1, 0.0));
    src.replace(at, end - at, moved);
    write_file(c, src);
    std::stringstream r(compile_and_run(dir / "gen", "dhosmc_ctrl", kReplay, "replay"));
    long du = -1;
    r >> du;
    EXPECT_GT(du, 100) << scalar;
  }
}

// ---- Refused -----------------------------------------------------------------------------------

TEST(Codegen, RefusesWhatTheFixedCoreRefuses) {
  const Design d = paper_design();
  auto message = [&](auto edit, const Design& design) {
    CodegenOptions o = paper_options("float");
    edit(o);
    try {
      generate_controller(design, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto msg = [&](auto edit) { return message(edit, d); };
  EXPECT_EQ(msg([](CodegenOptions& o) { o.chi = 1.0; }), "--chi 1: chi must be > 1");
  // > 1 in double, 1 in float: the rule is applied to what the controller will hold.
  EXPECT_EQ(msg([](CodegenOptions& o) { o.chi = 1.00000001; }),
            "--chi 1.00000001 (1 in float): chi must be > 1");
  EXPECT_EQ(msg([](CodegenOptions& o) { o.eta = 0.0123; }),
            "--eta 0.0123 (0.012299999594688416 in float) with --step 0.005 "
            "(0.004999999888241291 in float): eta must be a positive multiple of the step");
  EXPECT_NE(msg([](CodegenOptions& o) { o.eta = 0; }).find("--eta 0 "), std::string::npos);
  EXPECT_NE(msg([](CodegenOptions& o) { o.eta = 1e5; }).find("exceeds the window capacity"),
            std::string::npos);
  EXPECT_EQ(msg([](CodegenOptions& o) { o.step = 1e-50; }),
            "--step 1e-50 (0 in float): step must be > 0");
  EXPECT_EQ(msg([](CodegenOptions& o) { o.psi_min = -1; }), "--psi-min -1: psi_min must be >= 0");
  EXPECT_EQ(msg([](CodegenOptions& o) { o.u_max = 0; }), "--u-max 0: u_max must be > 0");
  EXPECT_EQ(msg([](CodegenOptions& o) {
              hosmc(o);
              o.v_min = 2;
              o.v_max = 1;
              o.have_v_max = true;
            }),
            "--v-min 2, --v-max 1: v_min must be >= 0, v_max > 0 and v_min <= v_max");
  EXPECT_EQ(msg([](CodegenOptions& o) { o.scalar = "half"; }),
            "--scalar must be float or double, got \"half\"");
  EXPECT_EQ(msg([](CodegenOptions& o) { o.controller = "pid"; }),
            "--controller must be delayed-hosmc or hosmc, got \"pid\"");
  EXPECT_NE(msg([](CodegenOptions& o) { o.name = "2x"; }).find("--name"), std::string::npos);
  EXPECT_NE(msg([](CodegenOptions& o) { o.vectors = 0; }).find("--vectors"), std::string::npos);
  EXPECT_NE(msg([](CodegenOptions& o) { o.step = NAN; }).find("--step"), std::string::npos);
  // The largest orders: the closed-form P of n = 7 rounded to float is not ≻ 0, and that of n = 8
  // has PG + GP ≻ 0 only beyond double's precision (λmin/λmax ≈ 6e-30): refused as the fixed
  // core refuses them, though `dhosmc design homogeneous` certifies n = 8 in binary128.
  EXPECT_EQ(message([](CodegenOptions&) {}, paper_design(7)),
            "design: P (in float): P is not positive definite");
  EXPECT_EQ(message([](CodegenOptions& o) { o.scalar = "double"; }, paper_design(8)),
            "design: P (in double): P G_r + G_r P is not positive definite: V would not be a norm");
  // P: norm_setup's verdicts, on the scalar's P.
  Design bad = d;
  bad.P(2, 2) = -1;
  EXPECT_EQ(message([](CodegenOptions&) {}, bad),
            "design: P (in float): P is not positive definite");
  bad = d;
  bad.P(0, 0) = 1e39;  // finite in double, inf in float
  EXPECT_EQ(message([](CodegenOptions&) {}, bad),
            "design: P (in float): a parameter (K, P, chi, eta, step, ...) is not finite");
}

}  // namespace
}  // namespace dhosmc

namespace dhosmc {
namespace {

TEST(CodegenCompiledCheck, TwoControllersInOneProgramAndTheHeaderInCxx) {
  // Each header undefines the kernel's macros: a float and a double controller coexist, and the
  // header compiles as C++ (extern "C").
  if (!have_gcc()) GTEST_SKIP() << "gcc not found: the generated C is not compiled";
  const fs::path dir = fresh_dir("two");
  CodegenOptions a = paper_options("float"), b = paper_options("double");
  a.name = "ctl_a";
  b.name = "ctl_b";
  b.controller = "hosmc";
  b.have_chi = b.have_eta = false;
  write_generated_controller(paper_design(), a, dir.string());
  write_generated_controller(paper_design(2), b, dir.string());
  const std::string prog = R"(#include <stdio.h>
#include "ctl_a.h"
#include "ctl_b.h"
#include "ctl_a_vectors.h"
#include "ctl_b_vectors.h"
int main(void) {
  ctl_a_state sa;
  ctl_b_state sb;
  int k, bad = 0;
  ctl_a_reset(&sa);
  ctl_b_reset(&sb);
  for (k = 0; k < ctl_a_VECTORS; ++k) {
    ctl_a_real ua;
    ctl_b_real ub;
    (void)ctl_a_step(&sa, ctl_a_vec_t[k], ctl_a_vec_y[k], &ua);
    (void)ctl_b_step(&sb, ctl_b_vec_t[k], ctl_b_vec_y[k], &ub);
    bad += ua != ctl_a_vec_u[k];
    bad += ub != ctl_b_vec_u[k];
  }
  printf("%d %d\n", bad, (int)(sizeof(ctl_a_real) + sizeof(ctl_b_real)));
  return 0;
}
)";
  write_file(dir / "two.c", prog);
  const std::string cc =
      std::string(kFlags) + " -I" + sh_quote(dir.string()) + " " +
      sh_quote((dir / "ctl_a.c").string()) + " " + sh_quote((dir / "ctl_b.c").string()) + " " +
      sh_quote((dir / "two.c").string()) + " -lm -o " + sh_quote((dir / "two").string()) + " 2>" +
      sh_quote((dir / "two.log").string());
  ASSERT_EQ(std::system(cc.c_str()), 0) << read_file(dir / "two.log");
  ASSERT_EQ(
      std::system(
          (sh_quote((dir / "two").string()) + " >" + sh_quote((dir / "two.out").string())).c_str()),
      0);
  EXPECT_EQ(read_file(dir / "two.out"), "0 12\n");
  if (std::system("command -v clang >/dev/null 2>&1") == 0) {  // the same flags, clang
    std::string clang = cc;
    clang.replace(0, 3, "clang");
    EXPECT_EQ(std::system(clang.c_str()), 0) << read_file(dir / "two.log");
  }
  if (std::system("command -v g++ >/dev/null 2>&1") != 0) return;
  write_file(dir / "use.cpp",
             "#include \"ctl_a.h\"\nint main() { ctl_a_state s; ctl_a_reset(&s); float u = 0; "
             "const float y[ctl_a_ORDER] = {}; return (int)ctl_a_step(&s, 0.0, y, &u); }\n");
  const std::string cxx = "g++ -std=c++17 -Wall -Wextra -Werror -pedantic -fsyntax-only -I" +
                          sh_quote(dir.string()) + " " + sh_quote((dir / "use.cpp").string()) +
                          " 2>" + sh_quote((dir / "use.log").string());
  EXPECT_EQ(std::system(cxx.c_str()), 0) << read_file(dir / "use.log");
}

}  // namespace
}  // namespace dhosmc
