#include "dhosmc/io/codegen.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "dhosmc/error.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/fixed/kernels.hpp"
#include "dhosmc/fixed/status.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/files.hpp"

namespace dhosmc {
namespace detail {
extern const char kKernelHText[];  // kernel.h, compiled in by CMake (CMakeLists.txt)
}

KernelText kernel_text() {
  const std::string text = detail::kKernelHText;
  const std::string split = "#ifndef DHOSMC_KERNEL_TYPES_ONLY\n/* ---- functions ---- */\n";
  const auto at = text.find(split);
  if (at == std::string::npos || text.find(split, at + 1) != std::string::npos)
    throw Error("kernel.h has no single function-section marker: codegen cannot split it");
  return {text.substr(0, at), text.substr(at)};
}

namespace {

using fixed::Status;

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

std::string hex(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

/// An exact C literal of v in the scalar T: a hex float (f-suffixed for float), INFINITY for inf.
template <class T>
std::string literal(T v) {
  constexpr bool is_float = std::is_same_v<T, float>;
  if (std::isinf(v))
    return std::string(v < 0 ? "-" : "") + (is_float ? "INFINITY" : "(double)INFINITY");
  return hex(static_cast<double>(v)) + (is_float ? "f" : "");
}

/// "12 entries" of a C initializer, `per_line` to a line.
template <class F>
std::string initializer(int count, int per_line, F item) {
  std::string s = "{";
  for (int i = 0; i < count; ++i) {
    s += (i % per_line == 0 ? "\n    " : " ") + item(i) + (i + 1 < count ? "," : "");
  }
  return s + "}";
}

/// What the user gave for an option, and as the scalar saw it when that differs.
template <class T>
std::string shown(const std::string& option, double given) {
  std::string s = option + " " + shortest_number(given);
  const T as = static_cast<T>(given);
  if (static_cast<double>(as) != given && std::is_same_v<T, float>)
    s += " (" + shortest_number(static_cast<double>(as)) + " in float)";
  return s;
}

struct Baked {
  std::vector<double> K, P, half_log2_diag;  // as the scalar holds them (exactly)
};

/// The paper's closed loop of Section 6 (codegen.hpp; the comment of the vectors file states
/// it): the controller through the kernel on p, the plant in double.
template <class T>
struct Vectors {
  std::vector<double> t;
  std::vector<T> y, u;
  std::vector<unsigned> status;
};

template <class T>
Vectors<T> paper_loop(const typename fixed::Kernel<T>::IlfParams& p, bool delayed, long long count,
                      double h) {
  namespace k = fixed::kernel;
  const int n = p.n;
  std::vector<T> ring(static_cast<std::size_t>(p.window_length));
  typename fixed::Kernel<T>::IlfState s{};
  k::ilf_reset(&s, ring.data(), p.window_length);
  std::vector<double> x(n, 0.0), next(n), delta(n, 0.0);
  const double x0[3] = {0.1, 1.0, 3.0};
  for (int i = 0; i < n && i < 3; ++i) x[i] = x0[i];
  std::uint32_t lcg = 12345u;
  std::vector<T> y(n);
  Vectors<T> v;
  for (long long j = 0; j < count; ++j) {
    const double t = static_cast<double>(j) * h;
    for (int i = 0; i < n; ++i) {
      lcg = 1664525u * lcg + 1013904223u;
      const double w = 0.1 * static_cast<double>(lcg >> 8) * 0x1p-24;
      y[i] = static_cast<T>(x[i] + w);
    }
    T u = T(0);
    const unsigned st = delayed ? k::delayed_step(&p, &s, t, y.data(), &u, nullptr)
                                : k::hosmc_step(&p, &s, t, y.data(), &u, nullptr);
    v.t.push_back(t);
    v.y.insert(v.y.end(), y.begin(), y.end());
    v.u.push_back(u);
    v.status.push_back(st);
    const double d = std::sin(10.0 * t);
    delta[0] = 0.03 * std::sin(3.0 * t);
    if (n > 1) delta[1] = 0.05 * std::cos(5.0 * t);
    for (int i = 0; i + 1 < n; ++i) next[i] = x[i] + h * (x[i + 1] + delta[i]);
    next[n - 1] = x[n - 1] + h * ((static_cast<double>(u) + d) + delta[n - 1]);
    x.swap(next);
  }
  return v;
}

[[noreturn]] void refuse(const std::string& what, Status s) {
  throw InputError(what + ": " + fixed::to_string(s));
}

template <class T>
GeneratedController generate(const Design& d, const CodegenOptions& o, bool delayed) {
  namespace k = fixed::kernel;
  using Params = typename fixed::Kernel<T>::IlfParams;
  constexpr bool is_float = std::is_same_v<T, float>;
  const char* scalar = is_float ? "float" : "double";
  const int n = d.n;
  const std::string& src = o.design_source;
  if (n < 1 || n > DHOSMC_KERNEL_MAX_ORDER || d.K.size() != n || d.P.rows() != n || d.P.cols() != n)
    throw InputError(src + ": K and P must be of the order n = " + std::to_string(n) + " in 1.." +
                     std::to_string(DHOSMC_KERNEL_MAX_ORDER));
  // The values as the scalar holds them: every check below is the fixed core's, on these.
  std::vector<T> K(n), P(n * n), hl(n);
  for (int i = 0; i < n; ++i) K[i] = static_cast<T>(d.K(i));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) P[i * n + j] = static_cast<T>(d.P(i, j));
  if (!k::all_finite(n, K.data()))
    throw InputError(src + ": K: " + fixed::to_string(Status::kNonFiniteParameter) + " in " +
                     scalar);
  if (const Status s = fixed::norm_setup_status(k::norm_setup(n, P.data(), hl.data()));
      s != Status::kOk)
    refuse(src + ": P (in " + scalar + ")", s);
  // The test vectors run the loop at the step: > 0 here even for the ILF's explicit law (which
  // kernel.h's rules let be 0, unused by the controller).
  if (!(o.step > 0.0)) refuse(shown<T>("--step", o.step), Status::kBadStep);
  // kernel.h's parameter rules, the ones the generated controller's library twins apply.
  Params p{};
  const Status s = static_cast<Status>(k::ilf_params_init(
      &p, n, delayed, o.semi_implicit, static_cast<T>(o.step), static_cast<T>(o.u_max),
      o.on_nonfinite == "hold", static_cast<T>(o.v_min), static_cast<T>(o.v_max),
      static_cast<T>(o.chi), static_cast<T>(o.eta), static_cast<T>(o.psi_min), kCodegenMaxWindow));
  switch (s) {
    case Status::kOk:
      break;
    case Status::kBadStep:
      refuse(shown<T>("--step", o.step), s);
    case Status::kBadUMax:
      refuse(shown<T>("--u-max", o.u_max), s);
    case Status::kBadChi:
      refuse(shown<T>("--chi", o.chi), s);
    case Status::kBadPsiMin:
      refuse(shown<T>("--psi-min", o.psi_min), s);
    case Status::kBadVBounds:
      refuse(shown<T>("--v-min", o.v_min) + ", " + shown<T>("--v-max", o.v_max), s);
    case Status::kWindowTooLong:
      throw InputError(shown<T>("--eta", o.eta) + " with " + shown<T>("--step", o.step) + ": " +
                       fixed::to_string(s) + " (" + std::to_string(kCodegenMaxWindow) +
                       " samples)");
    default:  // kBadEta
      refuse(shown<T>("--eta", o.eta) + " with " + shown<T>("--step", o.step), s);
  }
  p.K = K.data();
  p.P = P.data();
  p.half_log2_diag = hl.data();

  const std::string& N = o.name;
  std::string U = N;
  for (char& c : U) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const KernelText kt = kernel_text();
  const std::string macros =
      std::string("#define DHOSMC_REAL ") + scalar + "\n#define DHOSMC_FN(name) " + N +
      "_k_##name\n#define DHOSMC_M(name) " + (is_float ? "name##f" : "name") +
      "\n#define DHOSMC_IS_FLOAT " + (is_float ? "1" : "0") +
      "\n#define DHOSMC_KERNEL_ORDER_BOUND " + std::to_string(n) + "\n";
  const std::string undefs =
      "#undef DHOSMC_REAL\n#undef DHOSMC_FN\n#undef DHOSMC_M\n#undef DHOSMC_IS_FLOAT\n"
      "#undef DHOSMC_KERNEL_ORDER_BOUND\n";
  std::string what =
      delayed
          ? "delayed HOSMC of Theorem 2 (chi = " + shortest_number(o.chi) +
                ", eta = " + shortest_number(o.eta) +
                (o.psi_min > 0 ? ", psi_min = " + shortest_number(o.psi_min) : std::string()) + ")"
          : "ILF HOSMC of Theorem 1 (v_min = " + shortest_number(o.v_min) +
                ", v_max = " + shortest_number(o.v_max) + ")";
  what += ", step " + shortest_number(o.step) + (o.semi_implicit ? ", semi-implicit" : "") +
          (std::isinf(o.u_max) ? "" : ", u_max = " + shortest_number(o.u_max)) +
          ", non-finite y: " + o.on_nonfinite;
  std::string named = src;  // inside a C comment: no "*/", no line break
  for (std::size_t i; (i = named.find("*/")) != std::string::npos;) named.replace(i, 2, "*_/");
  for (char& c : named)
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  const std::string banner = "/* Generated by dhosmc codegen from " + named + " (kind " + d.kind +
                             ", n = " + std::to_string(n) + "): the " + what + ", in " + scalar +
                             ".\n * Do not edit: regenerate.";

  GeneratedController g;
  g.header =
      banner +
      " C99, includes nothing; usable from C++ (extern \"C\").\n"
      " * Call " +
      N + "_reset once, then " + N +
      "_step once per sample: u for the measured y at t\n * (seconds, a double clock: a float "
      "one loses the step). It returns DHOSMC_STATUS_* bits (0: normal).\n * The state "
      "holds no pointer that outlives a step: it may be copied. */\n#ifndef " +
      U + "_GENERATED_H\n#define " + U +
      "_GENERATED_H\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n#define " + N + "_ORDER " +
      std::to_string(n) + "\n#define " + N + "_WINDOW " + std::to_string(p.window_length) +
      " /* samples: " + (delayed ? "eta/step + 1" : "1 (no window)") + " */\ntypedef " + scalar +
      " " + N + "_real;\n\n/* The kernel's types (dhosmc/fixed/kernel.h, verbatim). */\n" + macros +
      "#define DHOSMC_KERNEL_TYPES_ONLY\n" + kt.types + "#undef DHOSMC_KERNEL_TYPES_ONLY\n" +
      undefs + "\ntypedef struct {\n  " + N + "_k_ilf_state s;\n  " + N + "_real ring[" + N +
      "_WINDOW];\n} " + N + "_state;\n\n/* Must be called before the first step. */\nvoid " + N +
      "_reset(" + N + "_state* st);\n/* u for y (" + N +
      "_ORDER values) at t; returns DHOSMC_STATUS_* bits. */\n"
      "unsigned " +
      N + "_step(" + N + "_state* st, double t, const " + N + "_real y[" + N + "_ORDER], " + N +
      "_real* u);\n\n#ifdef __cplusplus\n}\n#endif\n#endif\n";

  auto arr = [&](const char* id, const std::vector<T>& v) {  // P: a row to a line
    return "static const " + N + "_real " + N + "_" + id + "[" + std::to_string(v.size()) + "] = " +
           initializer(static_cast<int>(v.size()), n, [&](int i) { return literal<T>(v[i]); }) +
           ";\n";
  };
  g.source =
      banner +
      " C99, <math.h> only.\n * Bit for bit the library's fixed-size core (dhosmc/fixed/) when "
      "compiled without contraction\n * into fused multiply-adds (-ffp-contract=off; x86-64 "
      "has none by default). */\n#include \"" +
      N + ".h\"\n\n#include <math.h>\n\n" + macros +
      "\n/* The kernel's functions (dhosmc/fixed/kernel.h, verbatim). Those this controller does "
      "not call\n * (norm_setup, the other law, Levant's) are unused static inline functions: "
      "clang warns of\n * them in a .c file. */\n#if defined(__GNUC__)\n#pragma GCC diagnostic "
      "push\n#pragma GCC diagnostic ignored \"-Wunused-function\"\n#endif\n" +
      kt.functions + "#if defined(__GNUC__)\n#pragma GCC diagnostic pop\n#endif\n" + undefs +
      "\n/* The design and its constants, exact (hex floats): K = Y X^-1, P = X^-1 (row-major), "
      "the\n * norm's 1/2 log2 P_ii (norm_setup), chi and e^(1 - chi) of eq. (Psi), the window "
      "eta/step + 1. */\n" +
      arr("K", K) + arr("P", P) + arr("half_log2_diag", hl) + "static const " + N +
      "_k_ilf_params " + N + "_params = {\n    .n = " + std::to_string(n) + ",\n    .K = " + N +
      "_K,\n    .P = " + N + "_P,\n    .half_log2_diag = " + N +
      "_half_log2_diag,\n    .semi_implicit = " + (p.semi_implicit ? "1" : "0") +
      ",\n    .step = " + literal<T>(p.step) + ",\n    .inv_step = " + literal<T>(p.inv_step) +
      ",\n    .u_max = " + literal<T>(p.u_max) +
      ",\n    .hold_on_nonfinite = " + (p.hold_on_nonfinite ? "1" : "0") +
      ",\n    .v_min = " + literal<T>(p.v_min) + ",\n    .v_max = " + literal<T>(p.v_max) +
      ",\n    .chi = " + literal<T>(p.chi) + ",\n    .e1chi = " + literal<T>(p.e1chi) +
      ",\n    .psi_min = " + literal<T>(p.psi_min) +
      ",\n    .window_length = " + std::to_string(p.window_length) + "\n};\n\nvoid " + N +
      "_reset(" + N + "_state* st) { " + N + "_k_ilf_reset(&st->s, st->ring, " + N +
      "_WINDOW); }\n\nunsigned " + N + "_step(" + N + "_state* st, double t, const " + N +
      "_real y[" + N + "_ORDER], " + N +
      "_real* u) {\n  st->s.win.ring = st->ring; /* the state may have been copied */\n  return " +
      N + (delayed ? "_k_delayed_step" : "_k_hosmc_step") + "(&" + N +
      "_params, &st->s, t, y, u, 0);\n}\n";

  const Vectors<T> v = paper_loop<T>(p, delayed, o.vectors, o.step);
  const int m = static_cast<int>(o.vectors);
  g.vectors =
      banner +
      "\n * Test vectors: the paper's closed loop of Section 6 run by the library (the kernel of "
      "dhosmc/fixed/,\n * this controller's scalar and constants), the plant in double. Sample k = "
      "0 … " +
      N + "_VECTORS − 1:\n *   t_k = k h (double, h = " + shortest_number(o.step) + " = " +
      hex(o.step) +
      ");\n *   noise: s_0 = 12345, s ← 1664525 s + 1013904223 (mod 2^32) once per component "
      "in the order\n *     1 … n, w_i = 0.1 · (double)(s >> 8) · 2^-24;\n *   y_i = (" +
      N + "_real)(x_i + w_i), the sum in double; u_k = " + N + "_step(t_k, y_k), after " + N +
      "_reset;\n *   x(0) = (0.1, 1, 3) padded with zeros or truncated to n; d = sin 10t, δ = "
      "(0.03 sin 3t, 0.05 cos 5t, 0, …)\n *     truncated to n; explicit Euler in double, for i < "
      "n: x_i ← x_i + h (x_{i+1} + δ_i),\n *     x_n ← x_n + h (((double)u_k + d) + δ_n), "
      "all at t_k. */\n#ifndef " +
      U + "_VECTORS_GENERATED_H\n#define " + U + "_VECTORS_GENERATED_H\n#include \"" + N +
      ".h\"\n\n#define " + N + "_VECTORS " + std::to_string(m) + "\nstatic const double " + N +
      "_vec_t[" + N + "_VECTORS] = " + initializer(m, 4, [&](int i) { return hex(v.t[i]); }) +
      ";\nstatic const " + N + "_real " + N + "_vec_y[" + N + "_VECTORS][" + N + "_ORDER] = " +
      initializer(m, 1,
                  [&](int i) {
                    return initializer(n, n, [&](int j) { return literal<T>(v.y[i * n + j]); });
                  }) +
      ";\nstatic const " + N + "_real " + N + "_vec_u[" + N +
      "_VECTORS] = " + initializer(m, 4, [&](int i) { return literal<T>(v.u[i]); }) +
      ";\nstatic const unsigned " + N + "_vec_status[" + N + "_VECTORS] = " +
      initializer(m, 16, [&](int i) { return std::to_string(v.status[i]) + "u"; }) +
      ";\n\n#endif\n";
  return g;
}

}  // namespace

GeneratedController generate_controller(const Design& d, const CodegenOptions& options) {
  CodegenOptions o = options;
  if (!o.discretization.empty()) {
    if (o.discretization == "consistent")
      throw InputError(std::string("--discretization consistent is not generated: ") +
                       kConsistentRefusal);
    if (o.discretization != "explicit" && o.discretization != "semi-implicit")
      throw InputError("--discretization must be explicit or semi-implicit, got \"" +
                       o.discretization + "\"");
    if (o.semi_implicit && o.discretization == "explicit")
      throw InputError("--discretization explicit contradicts --semi-implicit");
    o.semi_implicit = o.discretization == "semi-implicit";
  }
  if (o.controller != "delayed-hosmc" && o.controller != "hosmc")
    throw InputError("--controller must be delayed-hosmc or hosmc, got \"" + o.controller + "\"");
  if (o.scalar != "float" && o.scalar != "double")
    throw InputError("--scalar must be float or double, got \"" + o.scalar + "\"");
  if (o.on_nonfinite != "hold" && o.on_nonfinite != "zero")
    throw InputError("--on-nonfinite must be hold or zero, got \"" + o.on_nonfinite + "\"");
  if (!valid_name(o.name))
    throw InputError(
        "--name must be a C identifier of 1..64 letters, digits and '_' starting "
        "with a letter, got \"" +
        o.name + "\"");
  checked_integer(o.vectors, "--vectors", 1, kCodegenMaxVectors);
  const bool delayed = o.controller == "delayed-hosmc";
  auto not_for = [&](bool given, const char* option) {
    if (given)
      throw InputError(std::string(option) + " does not apply to --controller " + o.controller);
  };
  if (delayed) {
    not_for(o.have_v_min, "--v-min");
    not_for(o.have_v_max, "--v-max");
    if (!o.have_chi) throw InputError("--chi is required for --controller delayed-hosmc");
    if (!o.have_eta) throw InputError("--eta is required for --controller delayed-hosmc");
  } else {
    not_for(o.have_chi, "--chi");
    not_for(o.have_eta, "--eta");
    not_for(o.have_psi_min, "--psi-min");
  }
  // Numbers only finite and bounded here; their ranges are the fixed core's rules (generate).
  NumberRange finite;
  NumberRange inf_ok;
  inf_ok.allow_inf = true;
  checked_number(o.step, "--step", finite);
  if (delayed) {
    checked_number(o.chi, "--chi", finite);
    checked_number(o.eta, "--eta", finite);
    checked_number(o.psi_min, "--psi-min", finite);
  } else {
    checked_number(o.v_min, "--v-min", finite);
    checked_number(o.v_max, "--v-max", inf_ok);
  }
  checked_number(o.u_max, "--u-max", inf_ok);
  return o.scalar == "float" ? generate<float>(d, o, delayed) : generate<double>(d, o, delayed);
}

void write_generated_controller(const Design& d, const CodegenOptions& o,
                                const std::string& out_dir) {
  const GeneratedController g = generate_controller(d, o);
  OutputDirectory out(out_dir, "--out " + out_dir);
  write_file_synced(out.path() / (o.name + ".h"), g.header);
  write_file_synced(out.path() / (o.name + ".c"), g.source);
  write_file_synced(out.path() / (o.name + "_vectors.h"), g.vectors);
  out.commit();
}

}  // namespace dhosmc
