/* The C API (dhosmc.h): kernel.h included twice, for double under the prefix dhosmc_k_ and for
 * float under dhosmcf_k_, and the API around it (api.inc) written once for both. */
#include "dhosmc.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define DHOSMC_REAL double
#define DHOSMC_FN(name) dhosmc_k_##name
#define DHOSMC_M(name) name
#define DHOSMC_IS_FLOAT 0
#include "dhosmc/fixed/kernel.h"
#undef DHOSMC_REAL
#undef DHOSMC_FN
#undef DHOSMC_M
#undef DHOSMC_IS_FLOAT

#define DHOSMC_REAL float
#define DHOSMC_FN(name) dhosmcf_k_##name
#define DHOSMC_M(name) name##f
#define DHOSMC_IS_FLOAT 1
#include "dhosmc/fixed/kernel.h"
#undef DHOSMC_REAL
#undef DHOSMC_FN
#undef DHOSMC_M
#undef DHOSMC_IS_FLOAT

/* The status codes are kernel.h's rule codes (one set of rules: kernel.h's ilf_params_init). */
typedef char dhosmc_codes_match_
    [DHOSMC_E_ORDER == DHOSMC_CODE_ORDER && DHOSMC_E_NONFINITE == DHOSMC_CODE_NONFINITE &&
             DHOSMC_E_NOT_SYMMETRIC == DHOSMC_CODE_NOT_SYMMETRIC &&
             DHOSMC_E_NOT_POSITIVE == DHOSMC_CODE_NOT_POSITIVE &&
             DHOSMC_E_NOT_A_NORM == DHOSMC_CODE_NOT_A_NORM && DHOSMC_E_CHI == DHOSMC_CODE_CHI &&
             DHOSMC_E_ETA == DHOSMC_CODE_ETA && DHOSMC_E_STEP == DHOSMC_CODE_STEP &&
             DHOSMC_E_WINDOW_TOO_LONG == DHOSMC_CODE_WINDOW_TOO_LONG &&
             DHOSMC_E_PSI_MIN == DHOSMC_CODE_PSI_MIN && DHOSMC_E_U_MAX == DHOSMC_CODE_U_MAX &&
             DHOSMC_E_V_BOUNDS == DHOSMC_CODE_V_BOUNDS
         ? 1
         : -1];

/* The API for double. */
#define R double
#define API(name) dhosmc_##name
#define KN(name) dhosmc_k_##name
#define API_MAGIC 0x64686d63ul /* "dhmc" */
#include "api.inc"
#undef R
#undef API
#undef KN
#undef API_MAGIC

/* The API for float. */
#define R float
#define API(name) dhosmcf_##name
#define KN(name) dhosmcf_k_##name
#define API_MAGIC 0x64686d66ul /* "dhmf" */
#include "api.inc"
#undef R
#undef API
#undef KN
#undef API_MAGIC

const char* dhosmc_status_string(int status) {
  switch (status) {
    case DHOSMC_OK:
      return "ok";
    case DHOSMC_E_ORDER:
      return "n: the order must be in 1..20";
    case DHOSMC_E_NONFINITE:
      return "K or P has a NaN or inf entry";
    case DHOSMC_E_NOT_SYMMETRIC:
      return "P is not symmetric";
    case DHOSMC_E_NOT_POSITIVE:
      return "P is not positive definite";
    case DHOSMC_E_NOT_A_NORM:
      return "P: P G_r + G_r P is not positive definite, V would not be a norm";
    case DHOSMC_E_CHI:
      return "chi must be > 1";
    case DHOSMC_E_ETA:
      return "eta must be a positive multiple of step";
    case DHOSMC_E_STEP:
      return "step must be > 0";
    case DHOSMC_E_WINDOW_TOO_LONG:
      return "eta/step + 1 exceeds DHOSMC_MAX_WINDOW";
    case DHOSMC_E_PSI_MIN:
      return "psi_min must be >= 0";
    case DHOSMC_E_U_MAX:
      return "u_max must be > 0 (inf: no saturation)";
    case DHOSMC_E_V_BOUNDS:
      return "v_min must be >= 0, v_max > 0 and v_min <= v_max";
    case DHOSMC_E_NOT_INITIALIZED:
      return "storage: not initialized by a successful init";
    case DHOSMC_E_KIND:
      return "kind must be DHOSMC_DELAYED or DHOSMC_ILF";
    case DHOSMC_E_OPTION:
      return "semi_implicit must be 0 or 1, on_nonfinite DHOSMC_HOLD or DHOSMC_ZERO";
    case DHOSMC_E_NULL:
      return "a null pointer (config, K, P, storage or bytes)";
    case DHOSMC_E_STORAGE_TOO_SMALL:
      return "storage: fewer bytes than storage_size gives";
    case DHOSMC_E_STORAGE_ALIGN:
      return "storage: not aligned to DHOSMC_STORAGE_ALIGN";
    default:
      return "unknown status";
  }
}

const char* dhosmc_step_status_string(unsigned bits) {
  if (bits == 0u) return "ok";
  if (bits & DHOSMC_STATUS_TIME_REJECTED)
    return "t not finite or not after the last sample: u held";
  if (bits & DHOSMC_STATUS_NONFINITE) return "y has a NaN or inf: u held (or 0), window not fed";
  if (bits & DHOSMC_STATUS_EARLY) return "less than half a step after the last sample: merged";
  if (bits & DHOSMC_STATUS_GAP)
    return "1.5 steps or more after the last sample: V held over the gap";
  if (bits & DHOSMC_STATUS_SATURATED) return "|u| clamped to u_max";
  if (bits & DHOSMC_STATUS_NORM_LIMIT) return "the norm stopped at its iteration limit";
  if (bits & DHOSMC_STATUS_INVALID) return "a null pointer or a storage not initialized";
  return "unknown status bit";
}
