// Internal: the binary128 (IEEE quadruple) type of the extra-precision checks. GCC's __float128
// where the target has it (x86-64); where long double is binary128 itself (aarch64), long double.
#pragma once

#include <cfloat>

namespace dhosmc::detail {

#if defined(__SIZEOF_FLOAT128__) && !(LDBL_MANT_DIG == 113)
using Binary128 = __float128;
#elif LDBL_MANT_DIG == 113
using Binary128 = long double;
#else
#error "dhosmc needs a binary128 type (__float128 or a 113-bit long double)"
#endif
inline constexpr Binary128 kBinary128Epsilon = 0x1p-112;  // 2^-112, both formats

}  // namespace dhosmc::detail
