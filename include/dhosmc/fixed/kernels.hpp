// The C99 kernel (kernel.h) for float and for double, as C++ overloads: one text, the same IEEE
// operations in the C++ templates, the C API and generated code.
#pragma once

#include <math.h>

#include <type_traits>

namespace dhosmc::fixed::kernel_float {
#define DHOSMC_REAL float
#define DHOSMC_FN(name) name
#define DHOSMC_M(name) name##f
#define DHOSMC_IS_FLOAT 1
#include "dhosmc/fixed/kernel.h"
#undef DHOSMC_REAL
#undef DHOSMC_FN
#undef DHOSMC_M
#undef DHOSMC_IS_FLOAT
}  // namespace dhosmc::fixed::kernel_float

namespace dhosmc::fixed::kernel_double {
#define DHOSMC_REAL double
#define DHOSMC_FN(name) name
#define DHOSMC_M(name) name
#define DHOSMC_IS_FLOAT 0
#include "dhosmc/fixed/kernel.h"
#undef DHOSMC_REAL
#undef DHOSMC_FN
#undef DHOSMC_M
#undef DHOSMC_IS_FLOAT
}  // namespace dhosmc::fixed::kernel_double

namespace dhosmc::fixed {

/// The kernel's types for the scalar T (float or double); its functions are overloads on T.
template <class T>
struct Kernel {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>,
                "the fixed-size core is for float and double");
  static constexpr bool kFloat = std::is_same_v<T, float>;
  template <class F, class D>
  using Pick = std::conditional_t<kFloat, F, D>;
  using IlfParams = Pick<kernel_float::ilf_params, kernel_double::ilf_params>;
  using IlfState = Pick<kernel_float::ilf_state, kernel_double::ilf_state>;
  using StepInfo = Pick<kernel_float::step_info, kernel_double::step_info>;
  using LevantParams = Pick<kernel_float::levant_params, kernel_double::levant_params>;
};

namespace kernel {
using namespace kernel_float;
using namespace kernel_double;
}  // namespace kernel

}  // namespace dhosmc::fixed
