// The controllers' parameter rules are one C function (kernel.h's ilf_params_init): every front
// door gives the same verdict for the same parameters. The fixed-size templates and the C API
// return the same code, in float and double; the dynamic classes throw InputError exactly when
// it is not 0 (with a message naming the parameter), and `dhosmc codegen` refuses exactly then
// (naming the option). The expected code of each case is written from the rule, not taken from
// any of them.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "dhosmc.h"
#include "dhosmc/control/delayed_hosmc.hpp"
#include "dhosmc/control/hosmc.hpp"
#include "dhosmc/error.hpp"
#include "dhosmc/fixed/delayed_hosmc.hpp"
#include "dhosmc/io/codegen.hpp"

namespace dhosmc {
namespace {

using fixed::Status;

// The scalar parameters of either law (defaults: the paper's delayed HOSMC at h = 5 ms).
struct Scalars {
  bool delayed = true;
  bool semi_implicit = false;
  double step = 5e-3, u_max = std::numeric_limits<double>::infinity();
  double chi = 1.1, eta = 0.1, psi_min = 0;
  double v_min = 0, v_max = std::numeric_limits<double>::infinity();
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The doors a case is put to (the window's capacity is each door's own: the template's W = 64,
// DHOSMC_MAX_WINDOW, codegen's limit).
enum Door : unsigned {
  kFixed = 1,      // the templates, float and double
  kCApi = 2,       // dhosmc_storage_size, float and double
  kDynamic = 4,    // dhosmc::Hosmc, dhosmc::DelayedHosmc
  kGenDouble = 8,  // codegen --scalar double
  kGenFloat = 16,  // codegen --scalar float
  kAll = 31,
};

struct Case {
  const char* name;
  Scalars s;
  int code;            // the rule's verdict (DHOSMC_E_*) from the templates and the C API
  const char* names;   // what the dynamic class's message names ("": it accepts)
  const char* option;  // what codegen's message names ("": it accepts)
  unsigned doors = kAll;
};

constexpr double kCapStep = 1.0 / 1024;  // exact in float: η/h is an integer in both scalars

const Case kCases[] = {
    {"delayed, the paper's", {}, DHOSMC_OK, "", ""},
    {"ilf, defaults", {.delayed = false}, DHOSMC_OK, "", ""},
    {"delayed, step 0", {.step = 0}, DHOSMC_E_STEP, "step", "--step"},
    {"delayed, step < 0", {.step = -5e-3}, DHOSMC_E_STEP, "step", "--step"},
    {"delayed, step inf", {.step = kInf}, DHOSMC_E_STEP, "step", "--step"},
    {"ilf semi-implicit, step 0",
     {.delayed = false, .semi_implicit = true, .step = 0},
     DHOSMC_E_STEP,
     "step",
     "--step"},
    {"ilf, step NaN", {.delayed = false, .step = kNaN}, DHOSMC_E_STEP, "step", "--step"},
    {"ilf, step < 0", {.delayed = false, .step = -1}, DHOSMC_E_STEP, "step", "--step"},
    {"delayed, u_max 0", {.u_max = 0}, DHOSMC_E_U_MAX, "u_max", "--u-max"},
    {"ilf, u_max NaN", {.delayed = false, .u_max = kNaN}, DHOSMC_E_U_MAX, "u_max", "--u-max"},
    {"delayed, u_max -inf", {.u_max = -kInf}, DHOSMC_E_U_MAX, "u_max", "--u-max"},
    {"delayed, chi 1", {.chi = 1}, DHOSMC_E_CHI, "chi", "--chi"},
    {"delayed, chi NaN", {.chi = kNaN}, DHOSMC_E_CHI, "chi", "--chi"},
    {"delayed, chi inf", {.chi = kInf}, DHOSMC_E_CHI, "chi", "--chi"},
    {"delayed, psi_min < 0", {.psi_min = -1e-3}, DHOSMC_E_PSI_MIN, "psi_min", "--psi-min"},
    {"delayed, psi_min inf", {.psi_min = kInf}, DHOSMC_E_PSI_MIN, "psi_min", "--psi-min"},
    {"delayed, eta 0", {.eta = 0}, DHOSMC_E_ETA, "eta", "--eta"},
    {"delayed, eta half a step", {.eta = 2.5e-3}, DHOSMC_E_ETA, "eta", "--eta"},
    {"delayed, eta 20.26 steps", {.eta = 0.1013}, DHOSMC_E_ETA, "eta", "--eta"},
    {"delayed, eta NaN", {.eta = kNaN}, DHOSMC_E_ETA, "eta", "--eta"},
    {"delayed, eta one step", {.eta = 5e-3}, DHOSMC_OK, "", ""},
    {"ilf, v_min < 0", {.delayed = false, .v_min = -1}, DHOSMC_E_V_BOUNDS, "v_min", "--v-min"},
    {"ilf, v_max 0", {.delayed = false, .v_max = 0}, DHOSMC_E_V_BOUNDS, "v_max", "--v-max"},
    {"ilf, v_min > v_max",
     {.delayed = false, .v_min = 2, .v_max = 1},
     DHOSMC_E_V_BOUNDS,
     "v_min",
     "--v-min"},
    {"ilf, v_min NaN", {.delayed = false, .v_min = kNaN}, DHOSMC_E_V_BOUNDS, "v_min", "--v-min"},
    {"ilf, v bounds 0.1 … 10", {.delayed = false, .v_min = 0.1, .v_max = 10}, DHOSMC_OK, "", ""},
    // What a law does not use is not checked.
    {"ilf, chi 0 eta NaN (unused)", {.delayed = false, .chi = 0, .eta = kNaN}, DHOSMC_OK, "", ""},
    {"delayed, v_min -1 (unused)", {.v_min = -1}, DHOSMC_OK, "", ""},
    // The ILF HOSMC's explicit law does not use the step: 0 is accepted by the rule (the dynamic
    // class's default), by the fixed core and the C API alike; codegen alone needs it > 0 for its
    // test vectors' loop.
    {"ilf, step 0", {.delayed = false, .step = 0}, DHOSMC_OK, "", "--step", kAll & ~kGenDouble},
    // The window's capacity rule η/h + 1 ≤ capacity, at each door's boundary.
    {"delayed, 64 samples (W = 64)",
     {.step = kCapStep, .eta = 63 * kCapStep},
     DHOSMC_OK,
     "",
     "",
     kFixed},
    {"delayed, 65 samples (W = 64)",
     {.step = kCapStep, .eta = 64 * kCapStep},
     DHOSMC_E_WINDOW_TOO_LONG,
     "",
     "",
     kFixed},
    {"delayed, DHOSMC_MAX_WINDOW samples",
     {.step = kCapStep, .eta = (DHOSMC_MAX_WINDOW - 1) * kCapStep},
     DHOSMC_OK,
     "",
     "",
     kCApi},
    {"delayed, DHOSMC_MAX_WINDOW + 1 samples",
     {.step = kCapStep, .eta = DHOSMC_MAX_WINDOW * kCapStep},
     DHOSMC_E_WINDOW_TOO_LONG,
     "",
     "",
     kCApi},
    {"delayed, codegen's limit + 1 samples",
     {.step = kCapStep, .eta = kCodegenMaxWindow * kCapStep},
     DHOSMC_E_WINDOW_TOO_LONG,
     "",
     "--eta",
     kGenDouble},
    // Accepted (a million-sample window: the vectors' loop is short).
    {"delayed, codegen's limit",
     {.step = kCapStep, .eta = (kCodegenMaxWindow - 1) * kCapStep},
     DHOSMC_OK,
     "",
     "",
     kGenDouble},
};

template <class T>
int fixed_code(const Scalars& s) {
  const Matrix P = test::paper_P();
  const Vector K = test::paper_K();
  auto fill = [&](auto& c) {
    for (int i = 0; i < 3; ++i) c.K[i] = static_cast<T>(K(i));
    for (int i = 0; i < 9; ++i) c.P[i] = static_cast<T>(P(i / 3, i % 3));
    c.step = static_cast<T>(s.step);
    c.u_max = static_cast<T>(s.u_max);
    c.semi_implicit = s.semi_implicit;
  };
  if (s.delayed) {
    typename fixed::DelayedHosmc<T, 3, 64>::Config c;
    fill(c);
    c.chi = static_cast<T>(s.chi);
    c.eta = static_cast<T>(s.eta);
    c.psi_min = static_cast<T>(s.psi_min);
    fixed::DelayedHosmc<T, 3, 64> ctl;
    return static_cast<int>(ctl.init(c));
  }
  typename fixed::Hosmc<T, 3>::Config c;
  fill(c);
  c.v_min = static_cast<T>(s.v_min);
  c.v_max = static_cast<T>(s.v_max);
  fixed::Hosmc<T, 3> ctl;
  return static_cast<int>(ctl.init(c));
}

template <class T>
int c_api_code(const Scalars& s) {
  const Matrix Pm = test::paper_P();
  const Vector Km = test::paper_K();
  T K[3], P[9];
  for (int i = 0; i < 3; ++i) K[i] = static_cast<T>(Km(i));
  for (int i = 0; i < 9; ++i) P[i] = static_cast<T>(Pm(i / 3, i % 3));
  auto fill = [&](auto& c) {
    c.kind = s.delayed ? DHOSMC_DELAYED : DHOSMC_ILF;
    c.n = 3;
    c.K = K;
    c.P = P;
    c.step = static_cast<T>(s.step);
    c.u_max = static_cast<T>(s.u_max);
    c.semi_implicit = s.semi_implicit;
    c.chi = static_cast<T>(s.chi);
    c.eta = static_cast<T>(s.eta);
    c.psi_min = static_cast<T>(s.psi_min);
    c.v_min = static_cast<T>(s.v_min);
    c.v_max = static_cast<T>(s.v_max);
  };
  size_t bytes = 0;
  if constexpr (std::is_same_v<T, double>) {
    dhosmc_config c;
    dhosmc_config_default(&c);
    fill(c);
    return dhosmc_storage_size(&c, &bytes);
  } else {
    dhosmcf_config c;
    dhosmcf_config_default(&c);
    fill(c);
    return dhosmcf_storage_size(&c, &bytes);
  }
}

// "" when the dynamic class accepts the parameters, else its message.
std::string dynamic_message(const Scalars& s) {
  try {
    const IlfGains gains{test::paper_K(), test::paper_P()};
    const IlfDiscretization disc =
        s.semi_implicit ? IlfDiscretization::kSemiImplicit : IlfDiscretization::kExplicit;
    if (s.delayed) {
      DelayedHosmcParams p{.gains = gains, .chi = s.chi, .eta = s.eta};
      p.discretization = disc;
      p.psi_min = s.psi_min;
      p.u_max = s.u_max;
      p.step = s.step;
      DelayedHosmc c(p);
    } else {
      HosmcParams p{.gains = gains};
      p.discretization = disc;
      p.v_min = s.v_min;
      p.v_max = s.v_max;
      p.u_max = s.u_max;
      p.step = s.step;
      Hosmc c(p);
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// "" when codegen accepts them (in T), else its message.
std::string codegen_message(const Scalars& s, const char* scalar) {
  Design d;
  d.kind = "homogeneous";
  d.n = 3;
  d.K = test::paper_K();
  d.P = test::paper_P();
  CodegenOptions o;
  o.controller = s.delayed ? "delayed-hosmc" : "hosmc";
  o.scalar = scalar;
  o.step = s.step;
  o.u_max = s.u_max;
  o.semi_implicit = s.semi_implicit;
  o.chi = s.chi;
  o.have_chi = s.delayed;
  o.eta = s.eta;
  o.have_eta = s.delayed;
  o.psi_min = s.psi_min;
  o.have_psi_min = s.delayed;
  o.v_min = s.v_min;
  o.v_max = s.v_max;
  o.have_v_min = o.have_v_max = !s.delayed;
  o.vectors = 4;
  try {
    (void)generate_controller(d, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// One table, every door: the templates and the C API return the case's code in float and double,
// the dynamic classes and codegen (in both scalars) accept or name the parameter.
TEST(InitRules, EveryFrontDoorGivesTheRulesVerdict) {
  int refused = 0;
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const Scalars& s = c.s;
    refused += c.code != DHOSMC_OK;
    if (c.doors & kFixed) {
      EXPECT_EQ(fixed_code<double>(s), c.code);
      EXPECT_EQ(fixed_code<float>(s), c.code);
    }
    if (c.doors & kCApi) {
      EXPECT_EQ(c_api_code<double>(s), c.code);
      EXPECT_EQ(c_api_code<float>(s), c.code);
    }
    if (c.doors & kDynamic) {
      const std::string dyn = dynamic_message(s);
      if (*c.names)
        EXPECT_NE(dyn.find(c.names), std::string::npos) << dyn;
      else
        EXPECT_EQ(dyn, "");
    }
    for (const auto& [door, scalar] : {std::pair{kGenDouble, "double"}, {kGenFloat, "float"}}) {
      if (!(c.doors & door)) continue;
      const std::string gen = codegen_message(s, scalar);
      if (*c.option)
        EXPECT_NE(gen.find(c.option), std::string::npos) << scalar << ": " << gen;
      else
        EXPECT_EQ(gen, "") << scalar;
    }
  }
  EXPECT_GE(refused, 20);
}

}  // namespace
}  // namespace dhosmc
