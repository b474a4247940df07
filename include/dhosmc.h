/* The C API of dhosmc's fixed-size core (C99): the delayed HOSMC of Theorem 2, eqs. (u), (Psi),
 * and the ILF HOSMC of Theorem 1, eq. (HOSM_ctrl), for a runtime order 1 ≤ n ≤ 20, in double
 * (dhosmc_*) and in float (dhosmcf_*). The arithmetic is dhosmc/fixed/kernel.h, the same as
 * dhosmc::fixed::DelayedHosmc / Hosmc and the code `dhosmc codegen` writes, bit for bit.
 *
 * The caller provides the storage (no heap, no globals, no locks; one controller per storage):
 *
 *   dhosmc_config c;
 *   size_t bytes;
 *   dhosmc_config_default(&c);               (then set kind, n, K, P, step, chi, eta, ...)
 *   if (dhosmc_storage_size(&c, &bytes) != DHOSMC_OK) ...
 *   void* mem = ...;                          (bytes, aligned to DHOSMC_STORAGE_ALIGN)
 *   int s = dhosmc_init(mem, bytes, &c);      (copies K and P: the arrays may go away)
 *   if (s != DHOSMC_OK) puts(dhosmc_status_string(s));
 *   unsigned bits = dhosmc_step(mem, t, y, &u, NULL);   (every sample)
 *
 * Every bad input is a status, never a crash: a null pointer, n outside 1..20, a non-finite or
 * invalid parameter, too little or misaligned storage (init), a storage init did not succeed on
 * (step: DHOSMC_STATUS_INVALID; a failed init marks it, a zeroed one has no mark; memory never
 * written is detected unless it happens to hold the mark). The storage holds no pointer that is
 * not re-derived: it may be copied or moved (memcpy) between samples. Usable from C++ (extern "C"),
 * Rust FFI (plain int/double fields, no enums or bit-fields in the structs) and a Simulink
 * S-function (size the work vector with dhosmc_storage_size or DHOSMC_STORAGE_BYTES). */
#ifndef DHOSMC_H
#define DHOSMC_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The step status bits: these are kernel.h's definitions, verbatim (the guard lets both headers
 * be included in either order; the tests check the values agree). */
#ifndef DHOSMC_KERNEL_COMMON
#define DHOSMC_KERNEL_COMMON
#define DHOSMC_KERNEL_MAX_ORDER 20
/* Status bits of a step (0: a normal sample). */
#define DHOSMC_STATUS_TIME_REJECTED 1u /* t not finite or not after the last sample: u held */
#define DHOSMC_STATUS_NONFINITE 2u     /* y has a NaN or inf: u held (or 0), window not fed */
#define DHOSMC_STATUS_EARLY 4u         /* < half a step after the last sample: merged by max */
#define DHOSMC_STATUS_GAP 8u         /* ≥ 1.5 steps after the last sample: V held over the gap */
#define DHOSMC_STATUS_SATURATED 16u  /* |u| clamped to u_max */
#define DHOSMC_STATUS_NORM_LIMIT 32u /* the norm stopped at its iteration limit (not seen) */
#endif
/* A step on a null pointer or a storage dhosmc_init did not succeed on: nothing is computed, u
 * (if not null) is set to 0. */
#define DHOSMC_STATUS_INVALID 0x8000u
/* A sample whose y was used (the window fed, u computed): neither of these bits set. */
#define DHOSMC_STATUS_UNUSED (DHOSMC_STATUS_TIME_REJECTED | DHOSMC_STATUS_NONFINITE)

#define DHOSMC_MAX_ORDER DHOSMC_KERNEL_MAX_ORDER
/* The longest delay window, η/h + 1 samples. */
#define DHOSMC_MAX_WINDOW 1048576

/* Storage: a fixed header, then K (n), P (n²), ½ log2 P_ii (n) and the window (length values)
 * in the scalar. DHOSMC_STORAGE_BYTES is what dhosmc_storage_size returns, usable for a static
 * buffer, e.g. static double mem[DHOSMC_STORAGE_BYTES(3, 21) / sizeof(double)]. */
#define DHOSMC_STORAGE_HEADER 256
#define DHOSMC_STORAGE_ALIGN 8
#define DHOSMC_STORAGE_BYTES_OF(scalar_size, n, window_length) \
  ((size_t)DHOSMC_STORAGE_HEADER +                             \
   ((size_t)(n) * (size_t)(n) + 2u * (size_t)(n) + (size_t)(window_length)) * (scalar_size))
#define DHOSMC_STORAGE_BYTES(n, window_length) \
  DHOSMC_STORAGE_BYTES_OF(sizeof(double), n, window_length)
#define DHOSMCF_STORAGE_BYTES(n, window_length) \
  DHOSMC_STORAGE_BYTES_OF(sizeof(float), n, window_length)

/* Controller kinds (dhosmc_config.kind). The ILF HOSMC has no window (length 1). */
#define DHOSMC_DELAYED 0 /* Theorem 2: λ = Ψ = max(V, e^{1−χ} min(M, M^χ), psi_min) */
#define DHOSMC_ILF 1     /* Theorem 1: λ = clamp(V, v_min, v_max) */
/* What u is for a sample with a non-finite y (dhosmc_config.on_nonfinite). */
#define DHOSMC_HOLD 0 /* the last u */
#define DHOSMC_ZERO 1 /* 0 */

/* What init, storage_size and reset return. 0 … 14 are dhosmc::fixed::Status's values. */
enum {
  DHOSMC_OK = 0,
  DHOSMC_E_ORDER = 1,              /* n outside 1..20 */
  DHOSMC_E_NONFINITE = 2,          /* a NaN or inf in K or P */
  DHOSMC_E_NOT_SYMMETRIC = 3,      /* P ≠ Pᵀ beyond 1e-12 of its largest entry */
  DHOSMC_E_NOT_POSITIVE = 4,       /* P is not positive definite */
  DHOSMC_E_NOT_A_NORM = 5,         /* P G_r + G_r P is not positive definite */
  DHOSMC_E_CHI = 6,                /* chi ≤ 1 */
  DHOSMC_E_ETA = 7,                /* eta not a positive multiple of step */
  DHOSMC_E_STEP = 8,               /* step ≤ 0 or not finite (0 allowed: ILF, explicit) */
  DHOSMC_E_WINDOW_TOO_LONG = 9,    /* eta/step + 1 > DHOSMC_MAX_WINDOW */
  DHOSMC_E_PSI_MIN = 10,           /* psi_min < 0 */
  DHOSMC_E_U_MAX = 11,             /* u_max ≤ 0 or NaN (inf: no saturation) */
  DHOSMC_E_V_BOUNDS = 12,          /* v_min < 0, v_max ≤ 0 or v_min > v_max */
  DHOSMC_E_NOT_INITIALIZED = 14,   /* reset on a storage init did not succeed on */
  DHOSMC_E_KIND = 15,              /* kind neither DHOSMC_DELAYED nor DHOSMC_ILF */
  DHOSMC_E_OPTION = 16,            /* semi_implicit not 0/1, on_nonfinite not HOLD/ZERO */
  DHOSMC_E_NULL = 17,              /* a null pointer (config, K, P, storage, size) */
  DHOSMC_E_STORAGE_TOO_SMALL = 18, /* fewer bytes than dhosmc_storage_size */
  DHOSMC_E_STORAGE_ALIGN = 19      /* storage not aligned to DHOSMC_STORAGE_ALIGN */
};

/* A controller's parameters. Fields a kind does not use are ignored (not checked). */
typedef struct dhosmc_config {
  int kind;          /* DHOSMC_DELAYED or DHOSMC_ILF */
  int n;             /* order, 1..20 */
  const double* K;   /* n gains, K = Y X⁻¹ */
  const double* P;   /* n×n, row-major, symmetric, P ≻ 0, P G_r + G_r P ≻ 0 */
  double step;       /* h > 0, the nominal sampling step (seconds); ILF explicit: ≥ 0 */
  double chi;        /* delayed: χ > 1 */
  double eta;        /* delayed: η, a positive multiple of step (seconds) */
  double psi_min;    /* delayed: a floor on Ψ, ≥ 0 (0: none) */
  double v_min;      /* ILF: ≥ 0 */
  double v_max;      /* ILF: > 0, ≥ v_min (inf: none) */
  double u_max;      /* |u| ≤ u_max, > 0 (inf: none) */
  int semi_implicit; /* 0: u = K D_r(λ⁻¹) y; 1: the semi-implicit law */
  int on_nonfinite;  /* DHOSMC_HOLD or DHOSMC_ZERO */
} dhosmc_config;

typedef struct dhosmcf_config {
  int kind;
  int n;
  const float* K;
  const float* P;
  float step;
  float chi;
  float eta;
  float psi_min;
  float v_min;
  float v_max;
  float u_max;
  int semi_implicit;
  int on_nonfinite;
} dhosmcf_config;

/* What a step computed besides u (optional). */
typedef struct dhosmc_info {
  double V;       /* V_y(y_k); 0 when the sample was not used */
  double psi;     /* λ of the feedback: Ψ (delayed) or the clamped V (ILF); 0 when not used */
  int iterations; /* evaluations of q by the norm */
} dhosmc_info;

typedef struct dhosmcf_info {
  float V;
  float psi;
  int iterations;
} dhosmcf_info;

/* Defaults: delayed, n = 0 (to set), K = P = NULL, step = 0 (to set), chi = 1.1, eta = 0.1,
 * psi_min = 0, v_min = 0, v_max = inf, u_max = inf, explicit law, hold. */
void dhosmc_config_default(dhosmc_config* config);
void dhosmcf_config_default(dhosmcf_config* config);

/* Checks the config as init does; *bytes = the storage it needs (0 on an error). */
int dhosmc_storage_size(const dhosmc_config* config, size_t* bytes);
int dhosmcf_storage_size(const dhosmcf_config* config, size_t* bytes);

/* Validates the config and builds the controller in storage (bytes long, aligned to
 * DHOSMC_STORAGE_ALIGN), reset. On an error the storage, if large enough for the header and
 * aligned, is marked uninitialized (a step on it returns DHOSMC_STATUS_INVALID). */
int dhosmc_init(void* storage, size_t bytes, const dhosmc_config* config);
int dhosmcf_init(void* storage, size_t bytes, const dhosmcf_config* config);

/* One sample: y (n values) at time t (seconds, double even for float: a float clock loses the
 * step after minutes). *u gets the control; info (may be NULL) gets V, Ψ and the iteration
 * count. Returns the DHOSMC_STATUS_* bits: kernel.h's rules (a t not after the last sample is
 * rejected, u held; a non-finite y, or one whose V overflows the scalar, gives u held or 0 and
 * feeds nothing; an early sample is merged into its bin; a gap holds V; a u beyond the scalar's
 * range saturates at ±u_max, or ±the largest finite value, flagged SATURATED), or
 * DHOSMC_STATUS_INVALID. u is finite with |u| ≤ u_max whatever the input. */
unsigned dhosmc_step(void* storage, double t, const double* y, double* u, dhosmc_info* info);
unsigned dhosmcf_step(void* storage, double t, const float* y, float* u, dhosmcf_info* info);

/* Back to the state after init (empty window, u held = 0, no time seen). */
int dhosmc_reset(void* storage);
int dhosmcf_reset(void* storage);

/* η/h + 1 (1 for the ILF HOSMC), or −1 for a storage that is not initialized. */
int dhosmc_window_length(const void* storage);
int dhosmcf_window_length(const void* storage);

/* A short reason for an init/storage_size/reset status, naming the parameter. */
const char* dhosmc_status_string(int status);
/* The meaning of the lowest step status bit set ("ok" for 0). */
const char* dhosmc_step_status_string(unsigned bits);

#ifdef __cplusplus
}
#endif

#endif /* DHOSMC_H */
