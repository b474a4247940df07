/* The fixed-size core's arithmetic, written once in C99 for one scalar type: the homogeneous norm
 * of eq. (Q), the ILF feedback u = K D_r(λ⁻¹) y (explicit and semi-implicit), Ψ of eq. (Psi), the
 * delay window in time, the ILF and delayed HOSMC steps and Levant's differentiator.
 *
 * One text, three users, the same IEEE operations: the C++ templates of dhosmc/fixed/ (through
 * dhosmc/fixed/kernels.hpp), the C API (dhosmc.h) and the code `dhosmc codegen` writes (this file
 * pasted into the generated .c with K, P and the window baked in). No heap, no exceptions, no
 * globals; <math.h> only. Included without a guard, after defining
 *   DHOSMC_REAL      float or double
 *   DHOSMC_FN(name)  the name given to each function (a prefix: two scalars in one program)
 *   DHOSMC_M(f)      the <math.h> function f for the scalar (sqrtf or sqrt, ...)
 *   DHOSMC_IS_FLOAT  1 for float, 0 for double
 * and, for the types alone (a generated header), DHOSMC_KERNEL_TYPES_ONLY. Orders
 * 1 ≤ n ≤ DHOSMC_KERNEL_MAX_ORDER (20).
 */

#ifndef DHOSMC_KERNEL_COMMON
#define DHOSMC_KERNEL_COMMON
#define DHOSMC_KERNEL_MAX_ORDER 20
/* Status bits of a step (0: a normal sample). */
#define DHOSMC_STATUS_TIME_REJECTED 1u /* t not finite or not after the last sample: u held */
#define DHOSMC_STATUS_NONFINITE 2u     /* y has a NaN or inf: u held (or 0), window not fed */
#define DHOSMC_STATUS_EARLY 4u         /* < half a step after the last sample: merged by max */
#define DHOSMC_STATUS_GAP 8u           /* ≥ 1.5 steps after the last sample: V held over the gap */
#define DHOSMC_STATUS_SATURATED 16u    /* |u| clamped to u_max */
#define DHOSMC_STATUS_NORM_LIMIT 32u   /* the norm stopped at its iteration limit (not seen) */
#endif
#ifndef DHOSMC_KERNEL_CODES
#define DHOSMC_KERNEL_CODES
/* Codes of the parameter rules (norm_setup, ilf_params_init): dhosmc.h's DHOSMC_E_* and
 * dhosmc::fixed::Status have these values. */
#define DHOSMC_CODE_OK 0
#define DHOSMC_CODE_ORDER 1
#define DHOSMC_CODE_NONFINITE 2
#define DHOSMC_CODE_NOT_SYMMETRIC 3
#define DHOSMC_CODE_NOT_POSITIVE 4
#define DHOSMC_CODE_NOT_A_NORM 5
#define DHOSMC_CODE_CHI 6
#define DHOSMC_CODE_ETA 7
#define DHOSMC_CODE_STEP 8
#define DHOSMC_CODE_WINDOW_TOO_LONG 9
#define DHOSMC_CODE_PSI_MIN 10
#define DHOSMC_CODE_U_MAX 11
#define DHOSMC_CODE_V_BOUNDS 12
#endif

typedef DHOSMC_REAL DHOSMC_FN(real);

/* The delay window's storage (see window_add). */
typedef struct {
  DHOSMC_REAL* ring; /* length values, caller's storage */
  int length;        /* η/h + 1 */
  int head;          /* newest bin */
  int filled;        /* bins holding a value */
  DHOSMC_REAL max;   /* over the filled bins */
} DHOSMC_FN(window);

/* What the ILF laws share: the design (K, P), the sampling and the safeguards. Plain data: a
 * controller's constants (baked into generated code as static const). */
typedef struct {
  int n;
  const DHOSMC_REAL* K;              /* n gains */
  const DHOSMC_REAL* P;              /* n×n, row-major */
  const DHOSMC_REAL* half_log2_diag; /* ½ log2 P_ii (norm_setup) */
  int semi_implicit;                 /* 0: u = K_h y; 1: the semi-implicit law */
  DHOSMC_REAL step;                  /* h, the nominal sampling step */
  DHOSMC_REAL inv_step;              /* 1/h for the window's bins */
  DHOSMC_REAL u_max;                 /* saturation (inf: none) */
  int hold_on_nonfinite;             /* a non-finite y: 1 holds the last u, 0 gives u = 0 */
  /* ILF HOSMC of Theorem 1: λ = clamp(V, v_min, v_max). */
  DHOSMC_REAL v_min, v_max;
  /* Delayed HOSMC of Theorem 2: λ = Ψ = max(V, e^{1−χ} min(M, M^χ), psi_min). */
  DHOSMC_REAL chi, e1chi, psi_min;
  int window_length; /* η/h + 1 */
} DHOSMC_FN(ilf_params);

typedef struct {
  DHOSMC_FN(window) win; /* delayed HOSMC only */
  double t_last;
  int started;
  DHOSMC_REAL last_V, last_u;
  DHOSMC_REAL last_M, last_floor; /* M changes rarely: e^{1−χ} min(M, M^χ) is cached */
} DHOSMC_FN(ilf_state);

/* What a step returns besides u. */
typedef struct {
  DHOSMC_REAL V;   /* V_y(y_k) (NaN-free: 0 where the sample was not used) */
  DHOSMC_REAL psi; /* λ the feedback used: Ψ (delayed) or the clamped V (ILF) */
  int iterations;  /* of the norm */
} DHOSMC_FN(step_info);

/* Levant's differentiator (the non-recursive form; see control/differentiator.hpp). */
typedef struct {
  int k;                     /* order: estimates f, ḟ, …, f^{(k)} */
  DHOSMC_REAL tau;           /* sampling step */
  int taylor;                /* 1: Livne & Levant's discrete form; 0: explicit Euler */
  int input_order;           /* derivative order where a known input enters, −1 for none */
  DHOSMC_REAL inv_k1;        /* 1/(k + 1) */
  const DHOSMC_REAL* gain;   /* k + 1: λ̃_{k−i} L^{(i+1)/(k+1)} */
  const DHOSMC_REAL* taylor_coefficients; /* k + 2: τ^m/m! */
} DHOSMC_FN(levant_params);

#ifndef DHOSMC_KERNEL_TYPES_ONLY
/* ---- functions ---- */
/* The per-state arrays of the norm and the semi-implicit law (on the stack) hold
 * DHOSMC_KERNEL_ORDER_BOUND entries: generated code defines it as its order before this text
 * (n = 3: the norm's 122 scalars become 20), else it is the largest order. A larger n gives
 * V = NaN and the explicit law instead of overrunning them. Undefined at the end. */
#ifndef DHOSMC_KERNEL_ORDER_BOUND
#define DHOSMC_KERNEL_ORDER_BOUND DHOSMC_KERNEL_MAX_ORDER
#endif
#ifndef DHOSMC_K_INLINE
/* The norm inlined into its caller, its loops over the order unrolled: with a constant order (a
 * generated controller's) the compiler then drops the loop overhead, half of an iteration's
 * instructions on a Cortex-M4. The same operations in the same order either way. */
#if defined(__GNUC__) && !defined(__clang__)
#define DHOSMC_K_INLINE __attribute__((always_inline)) static inline
#define DHOSMC_K_UNROLL _Pragma("GCC unroll 40")
#define DHOSMC_K_UNROLL4 _Pragma("GCC unroll 4")
#elif defined(__clang__)
#define DHOSMC_K_INLINE __attribute__((always_inline)) static inline
#define DHOSMC_K_UNROLL _Pragma("unroll 40")
#define DHOSMC_K_UNROLL4 _Pragma("unroll 4")
#else
#define DHOSMC_K_INLINE static inline
#define DHOSMC_K_UNROLL
#define DHOSMC_K_UNROLL4
#endif
#endif
#if DHOSMC_IS_FLOAT
/* Halley's step below which the next iterate is accepted: e_{k+1} ≈ A e_k³ ≈ 2^-24. */
#define DHOSMC_K_TOL 0x1p-8f
#define DHOSMC_K_EPS 0x1p-23f
/* λ where λ^{-r}, r ≤ 20, cannot overflow: the fast path of the feedback. */
#define DHOSMC_K_LAMBDA_LO 0x1p-6f
#define DHOSMC_K_LAMBDA_HI 0x1p6f
#define DHOSMC_K_REAL_MAX 0x1.fffffep127f
#else
#define DHOSMC_K_TOL 0x1p-18
#define DHOSMC_K_EPS 0x1p-52
#define DHOSMC_K_LAMBDA_LO 1e-12
#define DHOSMC_K_LAMBDA_HI 1e12
#define DHOSMC_K_REAL_MAX 0x1.fffffffffffffp1023
#endif
/* Iterations of the norm's solver; the adversarial search of the tests finds far fewer. */
#define DHOSMC_K_MAX_ITERATIONS 60

/* NaN and ±inf fail x − x == 0 (no macro, so that C and C++ read the same text). */
static inline int DHOSMC_FN(finite)(DHOSMC_REAL x) {
  return x - x == (DHOSMC_REAL)0;
}

static inline int DHOSMC_FN(all_finite)(int n, const DHOSMC_REAL* y) {
  int i;
  for (i = 0; i < n; ++i)
    if (!DHOSMC_FN(finite)(y[i])) return 0;
  return 1;
}

/* ---- The parameter rules of the ILF laws, written once: the C++ templates, the dynamic classes,
 * the C API and codegen's checks all call this, so that a rule cannot differ between them. ---- */

/* Checks the scalar parameters and fills p with them (K, P and half_log2_diag are the caller's to
 * set, after its checks of K and norm_setup). Returns 0 or the code of the first rule broken, in
 * this order: the step h (finite and > 0; for the ILF HOSMC's explicit law, which does not use
 * it, 0 is allowed too), u_max > 0 (inf: none), then the law's own: for the ILF HOSMC
 * (delayed = 0) v_min ≥ 0, v_max > 0, v_min ≤ v_max; for the delayed HOSMC χ > 1 finite,
 * psi_min ≥ 0 finite, η > 0 finite and a multiple of h (to 1e-9 relative in double, 1e-5 in
 * float: η and h rounded to float), η/h + 1 ≤ capacity (the window's samples). */
static inline int DHOSMC_FN(ilf_params_init)(DHOSMC_FN(ilf_params) * p, int n, int delayed,
                                             int semi_implicit, DHOSMC_REAL step, DHOSMC_REAL u_max,
                                             int hold_on_nonfinite, DHOSMC_REAL v_min,
                                             DHOSMC_REAL v_max, DHOSMC_REAL chi, DHOSMC_REAL eta,
                                             DHOSMC_REAL psi_min, double capacity) {
  const int step_used = delayed || semi_implicit;
  double ratio, rounded;
  if (!DHOSMC_FN(finite)(step) || !(step > 0 || (!step_used && step == 0))) return DHOSMC_CODE_STEP;
  if (!(u_max > 0)) return DHOSMC_CODE_U_MAX;
  p->n = n;
  p->K = 0;
  p->P = 0;
  p->half_log2_diag = 0;
  p->semi_implicit = semi_implicit;
  p->step = step;
  p->inv_step = step > 0 ? (DHOSMC_REAL)(1.0 / (double)step) : (DHOSMC_REAL)0;
  p->u_max = u_max;
  p->hold_on_nonfinite = hold_on_nonfinite;
  p->v_min = 0;
  p->v_max = (DHOSMC_REAL)INFINITY;
  p->chi = 1;
  p->e1chi = 1;
  p->psi_min = 0;
  p->window_length = 1;
  if (!delayed) {
    if (!(v_min >= 0) || !(v_max > 0) || v_min > v_max) return DHOSMC_CODE_V_BOUNDS;
    p->v_min = v_min;
    p->v_max = v_max;
    return DHOSMC_CODE_OK;
  }
  if (!(chi > 1) || !DHOSMC_FN(finite)(chi)) return DHOSMC_CODE_CHI;
  if (!(psi_min >= 0) || !DHOSMC_FN(finite)(psi_min)) return DHOSMC_CODE_PSI_MIN;
  if (!(eta > 0) || !DHOSMC_FN(finite)(eta)) return DHOSMC_CODE_ETA;
  ratio = (double)eta / (double)step;
  rounded = round(ratio);
  if (rounded < 1.0 || fabs(ratio - rounded) > (DHOSMC_IS_FLOAT ? 1e-5 : 1e-9) * ratio)
    return DHOSMC_CODE_ETA;
  if (!(rounded + 1.0 <= capacity)) return DHOSMC_CODE_WINDOW_TOO_LONG;
  p->chi = chi;
  p->e1chi = (DHOSMC_REAL)exp(1.0 - (double)chi);
  p->psi_min = psi_min;
  p->window_length = (int)rounded + 1;
  return DHOSMC_CODE_OK;
}

/* ---- Setup (once, from P): what the norm needs besides P. ------------------------------------ */

/* Cholesky of the symmetric n×n A (row-major) in double: 1 if positive definite. */
static inline int DHOSMC_FN(positive_definite)(int n, const double* A) {
  double L[DHOSMC_KERNEL_MAX_ORDER * DHOSMC_KERNEL_MAX_ORDER];
  int i, j, k;
  for (i = 0; i < n; ++i)
    for (j = 0; j <= i; ++j) {
      double s = A[i * n + j];
      for (k = 0; k < j; ++k) s -= L[i * n + k] * L[j * n + k];
      if (i == j) {
        if (!(s > 0.0)) return 0;
        L[i * n + i] = sqrt(s);
      } else {
        L[i * n + j] = s / L[j * n + j];
      }
    }
  return 1;
}

/* 0 if P (row-major n×n) is symmetric with P ≻ 0 and P G_r + G_r P ≻ 0 (V is then a norm), else
 * 1 for the order, 2 for a non-finite entry, 3 not symmetric, 4 not positive definite, 5 for PG + GP.
 * Fills half_log2_diag[i] = ½ log2 P_ii, the cold start's estimate. */
static inline int DHOSMC_FN(norm_setup)(int n, const DHOSMC_REAL* P, DHOSMC_REAL* half_log2_diag) {
  double A[DHOSMC_KERNEL_MAX_ORDER * DHOSMC_KERNEL_MAX_ORDER], scale = 0.0;
  int i, j;
  if (n < 1 || n > DHOSMC_KERNEL_MAX_ORDER) return 1;
  for (i = 0; i < n * n; ++i) {
    if (!DHOSMC_FN(finite)(P[i])) return 2;
    if (fabs((double)P[i]) > scale) scale = fabs((double)P[i]);
  }
  for (i = 0; i < n; ++i)
    for (j = 0; j < i; ++j)
      if (fabs((double)P[i * n + j] - (double)P[j * n + i]) > 1e-12 * scale) return 3;
  for (i = 0; i < n * n; ++i) A[i] = P[i];
  if (!DHOSMC_FN(positive_definite)(n, A)) return 4;
  /* G_r = diag(n, …, 1): (PG + GP)_ij = (r_i + r_j) P_ij. */
  for (i = 0; i < n; ++i)
    for (j = 0; j < n; ++j) A[i * n + j] = (double)((n - i) + (n - j)) * (double)P[i * n + j];
  if (!DHOSMC_FN(positive_definite)(n, A)) return 5;
  for (i = 0; i < n; ++i) half_log2_diag[i] = (DHOSMC_REAL)(0.5 * log2((double)P[i * n + i]));
  return 0;
}

/* ---- Exact binary scaling (what frexp and ldexp do, inline: newlib's cost ~100 instructions
 * a call on a Cortex-M4). Type punning through a union is defined in C99 and in GNU C++. ---- */
#if DHOSMC_IS_FLOAT
typedef unsigned int DHOSMC_FN(uint_bits);
#define DHOSMC_K_MANT 23
#define DHOSMC_K_BIAS 127
#define DHOSMC_K_EMAX 0xffu
#else
typedef unsigned long long DHOSMC_FN(uint_bits);
#define DHOSMC_K_MANT 52
#define DHOSMC_K_BIAS 1023
#define DHOSMC_K_EMAX 0x7ffu
#endif
typedef union {
  DHOSMC_REAL value;
  DHOSMC_FN(uint_bits) bits;
} DHOSMC_FN(pun);
/* The scalar and its bit pattern must have one size (unsigned int is 32 bits where float is). */
typedef char DHOSMC_FN(bits_size_check)[sizeof(DHOSMC_REAL) == sizeof(DHOSMC_FN(uint_bits)) ? 1 : -1];

/* 2^e for a normal power of two (|e| < bias). */
static inline DHOSMC_REAL DHOSMC_FN(pow2)(int e) {
  DHOSMC_FN(pun) p;
  p.bits = (DHOSMC_FN(uint_bits))(e + DHOSMC_K_BIAS) << DHOSMC_K_MANT;
  return p.value;
}

/* x 2^e, rounded once, as ldexp: one multiplication while 2^e is a normal number. */
static inline DHOSMC_REAL DHOSMC_FN(scale2)(DHOSMC_REAL x, int e) {
  if (e > -DHOSMC_K_BIAS && e <= DHOSMC_K_BIAS) return x * DHOSMC_FN(pow2)(e);
  return DHOSMC_M(ldexp)(x, e);
}

/* e with |x| = m 2^e, m ∈ [½, 1), as frexp, for finite x ≠ 0. */
static inline int DHOSMC_FN(exponent)(DHOSMC_REAL x) {
  DHOSMC_FN(pun) p;
  int biased, e;
  p.value = x;
  biased = (int)((p.bits >> DHOSMC_K_MANT) & DHOSMC_K_EMAX);
  if (biased != 0) return biased - DHOSMC_K_BIAS + 1;
  (void)DHOSMC_M(frexp)(x, &e); /* subnormal: rare */
  return e;
}

/* ⌊a⌋ for |a| < 2^30. */
static inline int DHOSMC_FN(floor_int)(DHOSMC_REAL a) {
  const int k = (int)a;
  return (DHOSMC_REAL)k > a ? k - 1 : k;
}

/* ---- The homogeneous norm, eq. (Q). ----------------------------------------------------------- */

/* ln q for the far branch: q = m 2^e, log2 m ≈ 2m − 2 on [½, 1) (error < 0.09). A step from it
 * costs an iteration at most, never a wrong root: the root is where q = 1. */
static inline DHOSMC_REAL DHOSMC_FN(rough_ln)(DHOSMC_REAL q) {
  const int e = DHOSMC_FN(exponent)(q);
  const DHOSMC_REAL m = DHOSMC_FN(scale2)(q, -e);
  return ((DHOSMC_REAL)e + (DHOSMC_REAL)2 * m - (DHOSMC_REAL)2) * (DHOSMC_REAL)0.69314718055994531;
}

/* x e^d for the far branch: 2^a, a = d/ln 2 = k + f, as 2^k (1 + f) (error < 0.09). */
static inline DHOSMC_REAL DHOSMC_FN(rough_exp_times)(DHOSMC_REAL x, DHOSMC_REAL d) {
  DHOSMC_REAL a = d * (DHOSMC_REAL)1.4426950408889634;
  int k;
  if (a > (DHOSMC_REAL)60) a = (DHOSMC_REAL)60;
  if (a < (DHOSMC_REAL)-60) a = (DHOSMC_REAL)-60;
  k = DHOSMC_FN(floor_int)(a);
  return DHOSMC_FN(scale2)(x * ((DHOSMC_REAL)1 + (a - (DHOSMC_REAL)k)), k);
}

/* Float's norm takes its last step from q − 1 in twice float's precision (q_minus_one). Float's
 * rounding of q, ~u Σ|P_ij z_i z_j|, would otherwise be V's error times the root's condition
 * number κ = Σ|P_ij z_i z_j| / S_1: the worst relative error of the float norm over tests/fixed's
 * hard set is 3.8e-7 with it, 5.2e-6 without (κ ≈ 258; issue 16 asks for 2e-6). What pays for it
 * on a Cortex-M4F: the iterations before the last evaluate q, like S_1 and S_2, from its
 * polynomial's coefficients (n ≤ 12; no z, no matrix product); only the signs of q − 1 and the
 * steps depend on them, and the last step corrects their rounding (docs/deploy.md). Double: q
 * from z at every iteration, unchanged. */
#if DHOSMC_IS_FLOAT
#define DHOSMC_K_ACCURATE 1
#else
#define DHOSMC_K_ACCURATE 0
#endif
#if DHOSMC_K_ACCURATE
/* q(x) − 1 = zᵀPz − 1, z_i = ys_i x^{r_i}, to about float's rounding of the result (not of
 * Σ|P_ij z_i z_j|): the powers and z as unevaluated sums hi + lo, each product's error from a
 * fused multiply-add (one instruction on a Cortex-M4F), the terms P_ii z_i², 2 P_ij z_i z_j
 * summed from −1 with Knuth's two-sum and their errors accumulated (Ogita, Rump & Oishi's Dot2).
 * For q within [½, 2] (no overflow). */
static inline DHOSMC_REAL DHOSMC_FN(q_minus_one)(int n, const DHOSMC_REAL* P, const DHOSMC_REAL* ys,
                                                 DHOSMC_REAL x) {
  DHOSMC_REAL zh[DHOSMC_KERNEL_ORDER_BOUND], zl[DHOSMC_KERNEL_ORDER_BOUND];
  DHOSMC_REAL ph = x, pl = 0, s = -1, e = 0;
  int i, j;
  DHOSMC_K_UNROLL
  for (i = n - 1; i >= 0; --i) { /* z_i = ys_i x^{r_i}, x^{r_i} = ph + pl */
    const DHOSMC_REAL h = ph * x;
    zh[i] = ys[i] * ph;
    zl[i] = DHOSMC_M(fma)(ys[i], ph, -zh[i]) + ys[i] * pl;
    pl = DHOSMC_M(fma)(ph, x, -h) + pl * x;
    ph = h;
  }
  DHOSMC_K_UNROLL
  for (i = 0; i < n; ++i) {
    DHOSMC_K_UNROLL
    for (j = i; j < n; ++j) {
      const DHOSMC_REAL c = i == j ? P[i * n + i] : (DHOSMC_REAL)2 * P[i * n + j];
      const DHOSMC_REAL ah = zh[i] * zh[j];
      const DHOSMC_REAL al = DHOSMC_M(fma)(zh[i], zh[j], -ah) + (zh[i] * zl[j] + zl[i] * zh[j]);
      const DHOSMC_REAL th = c * ah, tl = DHOSMC_M(fma)(c, ah, -th) + c * al;
      const DHOSMC_REAL t = s + th, b = t - s;
      e += ((s - (t - b)) + (th - b)) + tl;
      s = t;
    }
  }
  return s + e;
}
#endif

/* V(y) > 0 with q(V) = yᵀ D_r(V⁻¹) P D_r(V⁻¹) y = 1; V(0) = 0; y must be finite (all_finite).
 * guess > 0 (the last sample's V) warm-starts the solve. Relative to V0 = 2^k, k the
 * single-component estimate (ys = D_r(V0⁻¹) y exactly, so nothing overflows whatever |y|), it
 * solves q(x) = zᵀPz = 1 for x = V0/V, z_i = ys_i x^{r_i}: q is increasing in x since
 * S_1 = x dq/dx = zᵀ(PG + GP)z > 0. S_1 and S_2 = x dS_1/dx, which only shape the steps, are
 * polynomials in x: Σ_m m c_m x^m and
 * Σ_m m² c_m x^m, c_m = Σ_{r_i + r_j = m} P_ij ys_i ys_j formed once per call (Horner, no pow).
 * Double evaluates q from z (the polynomial's coefficients lose more to cancellation); float
 * evaluates q = Σ_m c_m x^m too (n ≤ 12) and takes the last step from q_minus_one, z in twice
 * its precision.
 * Near the root (½ ≤ q ≤ 2): Halley's step on q(e^s) = 1, d = −2 f S_1/(2 S_1² − f S_2),
 * f = q − 1 (third order: the root's curvature where V halves between samples of a noisy loop
 * cost Newton 3 more steps); accepted once |d| ≤ DHOSMC_K_TOL. Far from it: Newton in ln x on
 * ln q, d = −ln q · q/S_1, exact in one step where one power of x dominates q, with a rough ln.
 * A bracket [lo, hi] kept from the signs of q − 1 catches any step that leaves it or is not
 * below half the step before last (geometric bisection).
 * *iterations (if not null) gets the number of evaluations of q. */
DHOSMC_K_INLINE DHOSMC_REAL DHOSMC_FN(norm)(int n, const DHOSMC_REAL* P,
                                            const DHOSMC_REAL* half_log2_diag,
                                            const DHOSMC_REAL* y,
                                          DHOSMC_REAL guess, int* iterations, unsigned* status) {
  DHOSMC_REAL ys[DHOSMC_KERNEL_ORDER_BOUND], z[DHOSMC_KERNEL_ORDER_BOUND];
  DHOSMC_REAL c1[2 * DHOSMC_KERNEL_ORDER_BOUND + 1], c2[2 * DHOSMC_KERNEL_ORDER_BOUND + 1];
#if DHOSMC_K_ACCURATE
  /* q = Σ_m c_m x^m in the iterations for n ≤ 12, the orders of the adversarial search that
   * found the worst case 15 with it; beyond (its n = 20: 26), q from z as in double. */
  DHOSMC_REAL c0[2 * DHOSMC_KERNEL_ORDER_BOUND + 1];
  const int poly = n <= 12;
#endif
  DHOSMC_REAL best = 0, x = 1, lo = 0, hi = 0;
  DHOSMC_REAL step_last = (DHOSMC_REAL)1e30, step_before = (DHOSMC_REAL)1e30; /* |Δ ln x| */
  int i, j, k, m, it, has_hi = 0, any = 0;
  /* s = max_i (log2|y_i| + ½ log2 P_ii)/r_i, with log2|y_i| ≈ e_i − ½ from y_i = m 2^{e_i}. */
  for (i = 0; i < n; ++i) {
    DHOSMC_REAL s;
    if (y[i] == (DHOSMC_REAL)0) continue;
    s = ((DHOSMC_REAL)DHOSMC_FN(exponent)(y[i]) - (DHOSMC_REAL)0.5 + half_log2_diag[i]) /
        (DHOSMC_REAL)(n - i);
    if (!any || s > best) best = s;
    any = 1;
  }
  if (iterations) *iterations = 0;
  if (!any) return 0;
  if (n > DHOSMC_KERNEL_ORDER_BOUND) return (DHOSMC_REAL)NAN;
  k = DHOSMC_FN(floor_int)(best + (DHOSMC_REAL)0.5);
  for (i = 0; i < n; ++i) ys[i] = DHOSMC_FN(scale2)(y[i], -(n - i) * k);
  if (guess > (DHOSMC_REAL)0 && DHOSMC_FN(finite)(guess)) {
    /* A guess more than 2^w away from V0, w = min(20, 60/n), starts cold: the estimate is closer
     * (and q(2^w) ≤ 2^{2nw} q(1) stays finite in float). */
    const int w = 60 / n < 20 ? 60 / n : 20;
    const DHOSMC_REAL x0 = DHOSMC_FN(scale2)((DHOSMC_REAL)1 / guess, k);
    if (x0 > DHOSMC_FN(scale2)((DHOSMC_REAL)1, -w) && x0 < DHOSMC_FN(scale2)((DHOSMC_REAL)1, w))
      x = x0;
  }
  /* m c_m and m² c_m, m = 2 … 2n (|P_ij ys_i| ≤ 2 √P_jj: no overflow of the products). */
  for (m = 2; m <= 2 * n; ++m) c1[m] = 0;
  for (i = 0; i < n; ++i) {
    c1[2 * (n - i)] += (P[i * n + i] * ys[i]) * ys[i];
    for (j = i + 1; j < n; ++j)
      c1[2 * n - i - j] += (DHOSMC_REAL)2 * ((P[i * n + j] * ys[i]) * ys[j]);
  }
  for (m = 2; m <= 2 * n; ++m) {
#if DHOSMC_K_ACCURATE
    c0[m] = c1[m];
#endif
    c1[m] *= (DHOSMC_REAL)m;
    c2[m] = (DHOSMC_REAL)m * c1[m];
  }
  for (it = 1; it <= DHOSMC_K_MAX_ITERATIONS; ++it) {
    DHOSMC_REAL q = 0, s1 = c1[2 * n], s2 = c2[2 * n], d, step, next;
    int converged, near = 0, have_s2 = 1;
#if DHOSMC_K_ACCURATE
    if (poly) { /* S_2 is needed near the root only: evaluated there */
      q = c0[2 * n];
      DHOSMC_K_UNROLL
      for (m = 2 * n - 1; m >= 2; --m) {
        q = q * x + c0[m];
        s1 = s1 * x + c1[m];
      }
      q *= x * x;
      s1 *= x * x;
      have_s2 = 0;
    } else
#endif
    {
      DHOSMC_REAL p = x;
      DHOSMC_K_UNROLL
      for (i = n - 1; i >= 0; --i) { /* z_i = ys_i x^{r_i}, r_i = n − i */
        z[i] = ys[i] * p;
        p *= x;
      }
      DHOSMC_K_UNROLL
      for (i = 0; i < n; ++i) { /* q = zᵀPz */
        DHOSMC_REAL w = 0;
        DHOSMC_K_UNROLL
        for (j = 0; j < n; ++j) w += P[i * n + j] * z[j];
        q += z[i] * w;
      }
      DHOSMC_K_UNROLL
      for (m = 2 * n - 1; m >= 2; --m) {
        s1 = s1 * x + c1[m];
        s2 = s2 * x + c2[m];
      }
      s1 *= x * x;
      s2 *= x * x;
    }
    /* q, S_1 or S_2 overflows (inf, or inf − inf = NaN) only far above the root (S_1/q and
     * S_2/q are bounded by P): an upper end, and no usable Newton step (bisect). A far step of
     * the float solve can reach x ~ 2^48. */
    if (!DHOSMC_FN(finite)(have_s2 ? q + s1 + s2 : q + s1)) {
      hi = x;
      has_hi = 1;
      s1 = 0;
    } else if (q > (DHOSMC_REAL)1) {
      hi = x;
      has_hi = 1;
    } else if (q < (DHOSMC_REAL)1) {
      lo = x;
    } else {
#if !DHOSMC_K_ACCURATE /* else q = 1 as rounded is the near branch's d = 0, then refined */
      if (iterations) *iterations = it;
      return DHOSMC_FN(scale2)((DHOSMC_REAL)1 / x, k);
#endif
    }
    if (!(s1 > (DHOSMC_REAL)0) || !(q > (DHOSMC_REAL)0)) { /* rounding or overflow: bisect */
      d = step = (DHOSMC_REAL)1e30;
      next = -(DHOSMC_REAL)1;
    } else {
      if (q >= (DHOSMC_REAL)0.5 && q <= (DHOSMC_REAL)2) {
#if DHOSMC_K_ACCURATE
        const DHOSMC_REAL f = q - (DHOSMC_REAL)1, s11 = s1 * s1;
        DHOSMC_REAL den;
        if (!have_s2) {
          DHOSMC_K_UNROLL
          for (m = 2 * n - 1; m >= 2; --m) s2 = s2 * x + c2[m];
          s2 *= x * x;
        }
        /* S_2 beyond float (it is not, for q ≤ 2 and an admissible P): Newton's step. */
        den = DHOSMC_FN(finite)(s2) ? (DHOSMC_REAL)2 * s11 - f * s2 : (DHOSMC_REAL)0;
#else
        const DHOSMC_REAL f = q - (DHOSMC_REAL)1, s11 = s1 * s1, den = (DHOSMC_REAL)2 * s11 - f * s2;
#endif
        near = 1;
        /* Halley's factor 2/(2 − f S_2/S_1²) below 2, else Newton's step. It shrinks the step
         * where q bends up ahead (S_2 ≫ S_1), as below the paper's flat region. */
        d = den > s11 ? (DHOSMC_REAL)-2 * (f * s1) / den : -f / s1;
        step = d;
      } else {
        const DHOSMC_REAL lnq = DHOSMC_FN(rough_ln)(q);
        d = -lnq * (q / s1); /* the Newton step: d ln q/d ln x = S_1/q */
        /* Below the root where q is flat (slope < 2, the least power of x: terms cancel), the
         * slope rises before the root and Newton would overshoot by orders of magnitude (the
         * paper's P, noisy y): a large step assumes the slope 2 instead. */
        step = q < (DHOSMC_REAL)1 && (DHOSMC_REAL)2 * q > s1 && d > (DHOSMC_REAL)1
                   ? (DHOSMC_REAL)-0.5 * lnq
                   : d;
      }
      /* Float, converged (the test below): the last step is taken from the accurate q − 1. */
      converged = DHOSMC_K_ACCURATE && near &&
                  (d < (DHOSMC_REAL)0 ? -d : d) * (DHOSMC_REAL)(n < 3 ? 3 : n) <=
                      (DHOSMC_REAL)3 * DHOSMC_K_TOL;
      if (converged)
        next = x;
      else if (step >= (DHOSMC_REAL)-1 && step <= (DHOSMC_REAL)1) /* e^step, error step⁶/720 */
        next = x + x * (step * ((DHOSMC_REAL)1 +
                                step * ((DHOSMC_REAL)0.5 +
                                        step * ((DHOSMC_REAL)(1.0 / 6) +
                                                step * ((DHOSMC_REAL)(1.0 / 24) +
                                                        step * (DHOSMC_REAL)(1.0 / 120))))));
      else
        next = DHOSMC_FN(rough_exp_times)(x, step);
    }
    /* A step this small is within the bracket up to rounding: accept its end (near the root
     * only: far from it an S_1 huge next to q would give a tiny d). Bisect when the step leaves
     * the bracket or, from the fifth iteration on, as in rtsafe, is not below half the step
     * before last (Newton cycling across the root, as between the near and the far branch: the
     * limit was reached). */
    /* Halley's error constant grows with the degree 2n: the tolerance shrinks as 3/n beyond
     * n = 3 (the adversarial search's ill-conditioned n = 11 needs 2^-10 in float). */
    converged = near && (d < (DHOSMC_REAL)0 ? -d : d) * (DHOSMC_REAL)(n < 3 ? 3 : n) <=
                            (DHOSMC_REAL)3 * DHOSMC_K_TOL;
#if DHOSMC_K_ACCURATE
    if (converged) {
      /* The last step from f = q − 1 in twice float's precision; S_1, S_2 only shape it. */
      const DHOSMC_REAL f = DHOSMC_FN(q_minus_one)(n, P, ys, x), s11 = s1 * s1,
                        den = (DHOSMC_REAL)2 * s11 - f * s2;
      d = den > s11 ? (DHOSMC_REAL)-2 * (f * s1) / den : -f / s1;
      next = x + x * (d * ((DHOSMC_REAL)1 +
                           d * ((DHOSMC_REAL)0.5 +
                                d * ((DHOSMC_REAL)(1.0 / 6) + d * (DHOSMC_REAL)(1.0 / 24)))));
    }
#endif
    if (!converged &&
        (!(next > lo) || (has_hi && !(next < hi)) ||
         (it > 4 && has_hi && lo > (DHOSMC_REAL)0 &&
          !((step < (DHOSMC_REAL)0 ? -step : step) <= (DHOSMC_REAL)0.5 * step_before)))) {
      /* The bracket is down to rounding: its upper end is the root. */
      if (has_hi && lo > (DHOSMC_REAL)0 && hi - lo <= (DHOSMC_REAL)4 * DHOSMC_K_EPS * hi) {
        if (iterations) *iterations = it;
        return DHOSMC_FN(scale2)((DHOSMC_REAL)1 / hi, k);
      }
      step = (DHOSMC_REAL)0.69314718055994531; /* ln 2 */
      if (!has_hi) {
        next = x * (DHOSMC_REAL)2;
      } else if (lo > (DHOSMC_REAL)0) {
        next = DHOSMC_M(sqrt)(lo * hi);
        step = (DHOSMC_REAL)0.5 * DHOSMC_FN(rough_ln)(hi / lo);
      } else {
        next = hi * (DHOSMC_REAL)0.5;
      }
    }
    x = next;
    if (converged) {
      if (iterations) *iterations = it;
      return DHOSMC_FN(scale2)((DHOSMC_REAL)1 / x, k);
    }
    step_before = step_last;
    step_last = step < (DHOSMC_REAL)0 ? -step : step;
  }
  if (status) *status |= DHOSMC_STATUS_NORM_LIMIT;
  if (iterations) *iterations = DHOSMC_K_MAX_ITERATIONS;
  return DHOSMC_FN(scale2)((DHOSMC_REAL)1 / x, k);
}

/* ---- The ILF feedback u = K D_r(λ⁻¹) y, eqs. (HOSM_ctrl), (u). -------------------------------- */

static inline DHOSMC_REAL DHOSMC_FN(feedback)(int n, const DHOSMC_REAL* K, DHOSMC_REAL lambda,
                                              const DHOSMC_REAL* y) {
  DHOSMC_REAL u = 0, p, inv;
  int i;
  /* λ = inf (V beyond the scalar's range): D_r(λ⁻¹) y = 0. */
  if (lambda == (DHOSMC_REAL)0 || !DHOSMC_FN(finite)(lambda)) return 0;
  if (lambda > DHOSMC_K_LAMBDA_LO && lambda < DHOSMC_K_LAMBDA_HI) {
    inv = (DHOSMC_REAL)1 / lambda;
    p = inv;
    for (i = n - 1; i >= 0; --i) {
      u += K[i] * (y[i] * p);
      p *= inv;
    }
    return u;
  } else { /* λ = m 2^e: y_i λ^{-r} = (y_i m^{-r}) 2^{-e r}, exactly scaled, for any λ > 0 */
    const int e = DHOSMC_FN(exponent)(lambda);
    const DHOSMC_REAL m = DHOSMC_FN(scale2)(lambda, -e);
    inv = (DHOSMC_REAL)1 / m;
    p = inv;
    for (i = n - 1; i >= 0; --i) { /* scaled first: y_i m^{-r} alone may overflow (|y_i| ≈ max) */
      u += K[i] * (DHOSMC_FN(scale2)(y[i], -e * (n - i)) * p);
      p *= inv;
    }
    return u;
  }
}

/* Semi-implicit u = K_h (I − h(A + bK_h))⁻¹ y, K_h = K D_r(λ⁻¹) (Polyakov, Efimov & Brogliato
 * 2019), in O(n): z_i = y_i + h z_{i+1} (i < n) and the last row; the explicit law where
 * 1 − h K_h·(h^{n−1−i}) is not > 0 or K_h overflows. */
static inline DHOSMC_REAL DHOSMC_FN(semi_implicit_feedback)(int n, const DHOSMC_REAL* K,
                                                            DHOSMC_REAL lambda, DHOSMC_REAL h,
                                                            const DHOSMC_REAL* y) {
  DHOSMC_REAL Kh[DHOSMC_KERNEL_ORDER_BOUND];
  DHOSMC_REAL inv, p, a = 0, b = 1, Ka = 0, Kb, den;
  int i;
  if (lambda == (DHOSMC_REAL)0) return 0;
  if (n > DHOSMC_KERNEL_ORDER_BOUND) return DHOSMC_FN(feedback)(n, K, lambda, y);
  inv = (DHOSMC_REAL)1 / lambda;
  p = inv;
  for (i = n - 1; i >= 0; --i, p *= inv) Kh[i] = K[i] * p;
  Kb = K[n - 1] * inv; /* = Kh[n − 1] */
  for (i = n - 2; i >= 0; --i) {
    a = y[i] + h * a;
    b *= h;
    Ka += Kh[i] * a;
    Kb += Kh[i] * b;
  }
  den = (DHOSMC_REAL)1 - h * Kb;
  if (!(den > (DHOSMC_REAL)0) || !DHOSMC_FN(finite)(Ka) || !DHOSMC_FN(finite)(Kb))
    return DHOSMC_FN(feedback)(n, K, lambda, y);
  return Ka + Kb * ((y[n - 1] + h * Ka) / den);
}

/* u clamped to [−u_max, u_max] (u_max = inf: none); sets the status bit when it clamps. */
static inline DHOSMC_REAL DHOSMC_FN(saturate)(DHOSMC_REAL u, DHOSMC_REAL u_max, unsigned* status) {
  if (u > u_max) {
    *status |= DHOSMC_STATUS_SATURATED;
    return u_max;
  }
  if (u < -u_max) {
    *status |= DHOSMC_STATUS_SATURATED;
    return -u_max;
  }
  return u;
}

#if DHOSMC_IS_FLOAT
/* M^χ for 0 ≤ M ≤ 1, χ > 1, without powf (newlib's costs ~230 instructions and 1.9 KB on a
 * Cortex-M4F, and differs from glibc's in the last bit): M = m 2^e, m ∈ [√½, √2), log2 m by
 * the atanh series; χ = χ_h + χ_l with χ_h of 12 bits, so that χ_h e is exact and the exponent's
 * rounding does not grow with |e|; 2^f, |f| ≤ ½, by its Taylor series to degree 7 (truncation
 * < 5e-9). A few float ulp (tests/fixed). */
static inline DHOSMC_REAL DHOSMC_FN(pow_unit)(DHOSMC_REAL M, DHOSMC_REAL chi) {
  DHOSMC_REAL m, t, t2, l2m, big, ch, a1, a2, f, y, r;
  int e, k, k2;
  if (!(M > (DHOSMC_REAL)0)) return 0;
  e = DHOSMC_FN(exponent)(M);
  m = DHOSMC_FN(scale2)(M, -e);
  if (m < (DHOSMC_REAL)0.70710678118654752) {
    m = (DHOSMC_REAL)2 * m;
    --e;
  }
  t = (m - (DHOSMC_REAL)1) / (m + (DHOSMC_REAL)1);
  t2 = t * t;
  l2m = t * (DHOSMC_REAL)2.8853900817779268 * /* 2/ln 2 */
        ((DHOSMC_REAL)1 +
         t2 * ((DHOSMC_REAL)(1.0 / 3) +
               t2 * ((DHOSMC_REAL)0.2 + t2 * ((DHOSMC_REAL)(1.0 / 7) + t2 * (DHOSMC_REAL)(1.0 / 9)))));
  /* χ log2 M below −151: M^χ is below half the least subnormal (also χ huge: −inf). */
  if (chi * ((DHOSMC_REAL)e + l2m) < (DHOSMC_REAL)-151) return 0;
  big = chi * (DHOSMC_REAL)4097; /* Dekker's split (|χ e| ≤ 302·150 here: no overflow) */
  ch = big - (big - chi);
  a1 = ch * (DHOSMC_REAL)e;                          /* exact */
  a2 = (chi - ch) * (DHOSMC_REAL)e + chi * l2m;      /* χ log2 M = a1 + a2 */
  k = DHOSMC_FN(floor_int)(a1 + (DHOSMC_REAL)0.5);
  f = (a1 - (DHOSMC_REAL)k) + a2; /* a1 − k exact */
  k2 = DHOSMC_FN(floor_int)(f + (DHOSMC_REAL)0.5);
  f -= (DHOSMC_REAL)k2;
  y = f * (DHOSMC_REAL)0.69314718055994531;
  r = (DHOSMC_REAL)1 +
      y * ((DHOSMC_REAL)1 +
           y * ((DHOSMC_REAL)0.5 +
                y * ((DHOSMC_REAL)(1.0 / 6) +
                     y * ((DHOSMC_REAL)(1.0 / 24) +
                          y * ((DHOSMC_REAL)(1.0 / 120) +
                               y * ((DHOSMC_REAL)(1.0 / 720) + y * (DHOSMC_REAL)(1.0 / 5040)))))));
  return DHOSMC_FN(scale2)(r, k + k2);
}
#endif

/* The delayed term of eq. (Psi): e^{1−χ} min(M, M^χ); M^χ ≤ M exactly when M ≤ 1. Double:
 * <math.h>'s pow (the dynamic classes' outputs); float: pow_unit. */
static inline DHOSMC_REAL DHOSMC_FN(delayed_floor)(DHOSMC_REAL M, DHOSMC_REAL chi,
                                                   DHOSMC_REAL e1chi) {
#if DHOSMC_IS_FLOAT
  return e1chi * (M <= (DHOSMC_REAL)1 ? DHOSMC_FN(pow_unit)(M, chi) : M);
#else
  return e1chi * (M <= (DHOSMC_REAL)1 ? DHOSMC_M(pow)(M, chi) : M);
#endif
}

/* ---- The delay window: M(t) = max of V_y over [t − η, t], eq. (Psi), in time. ----------------
 * Samples fall in bins of one step h counted from the previous sample: a sample 0.5h … 1.5h after
 * it is the next bin, the normal case. The window is the last η/h + 1 bins, each holding its
 * sample's V (V_y held between samples, as the loop's zero-order hold holds u). Rules, each
 * flagged in the step's status: a sample less than 0.5h after the last one joins its bin (the
 * larger V kept); a gap of g ≥ 1.5h holds the last V over the round(g/h) − 1 missed bins (the
 * window still spans η seconds of the held V); t not after the last sample is rejected. On a
 * uniform grid this is the window of the last η/h + 1 samples, bit for bit. Cost: O(1) per
 * sample, O(length) when the maximum leaves the window or after a gap. */

static inline void DHOSMC_FN(window_reset)(DHOSMC_FN(window) * w) {
  w->head = -1;
  w->filled = 0;
  w->max = 0;
}

static inline void DHOSMC_FN(window_rescan)(DHOSMC_FN(window) * w) {
  int i;
#if DHOSMC_IS_FLOAT
  /* V ≥ 0 (never −0, never NaN): its bits order as unsigned integers, one compare cheaper than
   * the FPU's on a Cortex-M4F. The same maximum. */
  DHOSMC_FN(pun) p;
  DHOSMC_FN(uint_bits) m;
  p.value = w->ring[0];
  m = p.bits;
  DHOSMC_K_UNROLL4
  for (i = 1; i < w->filled; ++i) {
    p.value = w->ring[i];
    if (p.bits > m) m = p.bits;
  }
  p.bits = m;
  w->max = p.value;
#else
  DHOSMC_REAL m = w->ring[0];
  DHOSMC_K_UNROLL4
  for (i = 1; i < w->filled; ++i)
    if (w->ring[i] > m) m = w->ring[i];
  w->max = m;
#endif
}

/* A new bin holding v. */
static inline void DHOSMC_FN(window_push)(DHOSMC_FN(window) * w, DHOSMC_REAL v) {
  const int slot = w->head + 1 == w->length ? 0 : w->head + 1;
  const int full = w->filled == w->length;
  const DHOSMC_REAL leaving = w->ring[slot];
  w->ring[slot] = v;
  w->head = slot;
  if (!full) ++w->filled;
  if (w->filled == 1 || v >= w->max)
    w->max = v;
  else if (full && leaving == w->max)
    DHOSMC_FN(window_rescan)(w);
}

/* Adds the sample v that came `bins` steps after the last one (0: same bin; 1: next; more: a gap
 * filled with the last value). Returns M. */
static inline DHOSMC_REAL DHOSMC_FN(window_add)(DHOSMC_FN(window) * w, int bins, DHOSMC_REAL v) {
  if (w->filled == 0) {
    DHOSMC_FN(window_push)(w, v);
  } else if (bins == 0) {
    if (v > w->ring[w->head]) w->ring[w->head] = v;
    if (v > w->max) w->max = v;
  } else {
    const DHOSMC_REAL held = w->ring[w->head];
    int g;
    for (g = 1; g < bins && g <= w->length; ++g) DHOSMC_FN(window_push)(w, held);
    DHOSMC_FN(window_push)(w, v);
  }
  return w->max;
}

#if DHOSMC_IS_FLOAT
typedef union {
  double value;
  unsigned long long bits;
} DHOSMC_FN(pun_double);

/* t finite (its exponent bits not all ones): what t − t == 0 tests, without soft double. */
static inline int DHOSMC_FN(finite_time)(double t) {
  DHOSMC_FN(pun_double) a;
  a.value = t;
  return ((a.bits >> 52) & 0x7ffu) != 0x7ffu;
}

/* (float)(t − t_last), the same value (or ≤ 0 where that is ≤ 0), without libgcc's soft double
 * (~96 instructions a step on a single-precision FPU): for positive normal stamps at most 2^10
 * apart in magnitude, t_last ≥ 2^-74, the significands' difference D is exact in 64 bits; below
 * 2^53 it is the double difference exactly, and D shifted to 26 … 32 bits with the bits shifted
 * out kept as a sticky bit rounds to float in one conversion as D does (round to nearest even).
 * Anything else takes the double subtraction. tests/fixed/window_test.cpp checks it bit for bit. */
static inline DHOSMC_REAL DHOSMC_FN(time_difference)(double t, double t_last) {
  DHOSMC_FN(pun_double) a, b;
  unsigned long long D;
  int ea, eb;
  a.value = t;
  b.value = t_last;
  ea = (int)(a.bits >> 52); /* the sign bit makes a negative stamp ≥ 0x800 */
  eb = (int)(b.bits >> 52);
  if (eb >= 949 && ea >= eb && ea <= eb + 10 && ea < 0x7ff) {
    if (a.bits <= b.bits) return 0; /* t ≤ t_last */
    /* One binade, the usual case: the exponents cancel. */
    if (ea == eb) {
      D = a.bits - b.bits;
    } else {
      const unsigned long long mant = 0xfffffffffffffull, one = 0x10000000000000ull;
      D = (((a.bits & mant) | one) << (ea - eb)) - ((b.bits & mant) | one);
    }
    {
      const unsigned hi = (unsigned)(D >> 32), lo = (unsigned)D;
      if (hi == 0u) return DHOSMC_FN(scale2)((DHOSMC_REAL)lo, eb - 1075);
      if (hi < 0x200000u) { /* D < 2^53 */
        const int sh = hi < 0x40u ? 6 : hi < 0x1000u ? 12 : hi < 0x40000u ? 18 : 24;
        const unsigned v = (hi << (32 - sh)) | (lo >> sh) | (unsigned)((lo << (32 - sh)) != 0u);
        return DHOSMC_FN(scale2)((DHOSMC_REAL)v, eb - 1075 + sh);
      }
    }
  }
  return (DHOSMC_REAL)(t - t_last);
}
#endif

/* Bins between the last sample and t from the time stamps: 0, 1 or the gap rounded; −1 for a t
 * that is not finite or not after the last sample. The stamps are double (a float clock loses the
 * step after minutes); their difference, a few steps, is the scalar's. */
static inline int DHOSMC_FN(bins_since)(double t, double t_last, DHOSMC_REAL inv_step, int length,
                                        unsigned* status) {
  /* dt > 0 exactly when t > t_last (also false for NaN): one soft-double operation fewer on a
   * single-precision FPU. In float it also rejects a t less than 1.4e-45 s after the last. */
#if DHOSMC_IS_FLOAT
  const DHOSMC_REAL dt = DHOSMC_FN(time_difference)(t, t_last);
#else
  const DHOSMC_REAL dt = (DHOSMC_REAL)(t - t_last);
#endif
  DHOSMC_REAL g;
  if (!(dt > (DHOSMC_REAL)0)) {
    *status |= DHOSMC_STATUS_TIME_REJECTED;
    return -1;
  }
  g = dt * inv_step;
  if (!DHOSMC_FN(finite)(g)) { /* t = +inf */
    *status |= DHOSMC_STATUS_TIME_REJECTED;
    return -1;
  }
  if (g < (DHOSMC_REAL)0.5) {
    *status |= DHOSMC_STATUS_EARLY;
    return 0;
  }
  if (g < (DHOSMC_REAL)1.5) return 1;
  *status |= DHOSMC_STATUS_GAP;
  return g > (DHOSMC_REAL)length + (DHOSMC_REAL)1 ? length + 1 : (int)(g + (DHOSMC_REAL)0.5);
}

/* ---- The controllers. ------------------------------------------------------------------------ */




static inline void DHOSMC_FN(ilf_reset)(DHOSMC_FN(ilf_state) * s, DHOSMC_REAL* ring, int length) {
  s->win.ring = ring;
  s->win.length = length;
  DHOSMC_FN(window_reset)(&s->win);
  s->t_last = 0.0;
  s->started = 0;
  s->last_V = 0;
  s->last_u = 0;
  s->last_M = -1;
  s->last_floor = 0;
}

/* The sample's time and y: −1 when rejected (u held or zero, nothing else changes), else the
 * bins since the last sample. */
static inline int DHOSMC_FN(ilf_admit)(const DHOSMC_FN(ilf_params) * p, DHOSMC_FN(ilf_state) * s,
                                       double t, const DHOSMC_REAL* y, DHOSMC_REAL* u,
                                       unsigned* status, int timed) {
  int bins = 1;
  if (!timed) {
    /* The ILF HOSMC has no window: its u does not depend on t. */
  } else if (s->started) {
    bins = DHOSMC_FN(bins_since)(t, s->t_last, p->inv_step, p->window_length, status);
#if DHOSMC_IS_FLOAT
  } else if (!DHOSMC_FN(finite_time)(t)) {
#else
  } else if (!(t - t == 0.0)) {
#endif
    *status |= DHOSMC_STATUS_TIME_REJECTED;
    bins = -1;
  }
  if (bins >= 0 && !DHOSMC_FN(all_finite)(p->n, y)) {
    *status |= DHOSMC_STATUS_NONFINITE;
    bins = -1;
  }
  if (bins < 0) *u = p->hold_on_nonfinite || (*status & DHOSMC_STATUS_TIME_REJECTED) ? s->last_u : 0;
  return bins;
}

/* log2 |x| for x ≠ 0 finite, to 0.09: |x| = m 2^e, log2 m ≈ 2m − 2 (as rough_ln). */
static inline DHOSMC_REAL DHOSMC_FN(rough_log2)(DHOSMC_REAL x) {
  const int e = DHOSMC_FN(exponent)(x);
  const DHOSMC_REAL m = DHOSMC_FN(scale2)(x < (DHOSMC_REAL)0 ? -x : x, -e);
  return (DHOSMC_REAL)e + (DHOSMC_REAL)2 * m - (DHOSMC_REAL)2;
}

/* The sign of K D_r(λ⁻¹) y when it is beyond the scalar's range: that of its largest term
 * K_i y_i λ^{-r_i}, compared by rough log2 (which cannot overflow; terms within a few binades of
 * each other are a tie, the first kept); 0 if all terms are 0. */
static inline int DHOSMC_FN(feedback_sign)(int n, const DHOSMC_REAL* K, DHOSMC_REAL lambda,
                                           const DHOSMC_REAL* y) {
  const DHOSMC_REAL l = DHOSMC_FN(rough_log2)(lambda);
  DHOSMC_REAL top = 0;
  int i, sign = 0;
  for (i = 0; i < n; ++i) {
    DHOSMC_REAL m;
    if (K[i] == (DHOSMC_REAL)0 || y[i] == (DHOSMC_REAL)0) continue;
    m = DHOSMC_FN(rough_log2)(K[i]) + DHOSMC_FN(rough_log2)(y[i]) - (DHOSMC_REAL)(n - i) * l;
    if (sign == 0 || m > top) {
      top = m;
      sign = (K[i] > (DHOSMC_REAL)0) == (y[i] > (DHOSMC_REAL)0) ? 1 : -1;
    }
  }
  return sign;
}

/* u of the law for λ, saturated. A u that overflowed the scalar (inf, or NaN from inf − inf: λ
 * far below V through v_max, or K, y near the scalar's limits) is never output: it saturates at
 * ±u_max (±the largest finite value for u_max = inf) with the sign of its largest term. */
static inline DHOSMC_REAL DHOSMC_FN(ilf_law)(const DHOSMC_FN(ilf_params) * p, DHOSMC_REAL lambda,
                                             const DHOSMC_REAL* y, unsigned* status) {
  const DHOSMC_REAL u = p->semi_implicit
                            ? DHOSMC_FN(semi_implicit_feedback)(p->n, p->K, lambda, p->step, y)
                            : DHOSMC_FN(feedback)(p->n, p->K, lambda, y);
  if (!DHOSMC_FN(finite)(u)) {
    const DHOSMC_REAL top = DHOSMC_FN(finite)(p->u_max) ? p->u_max : DHOSMC_K_REAL_MAX;
    const int sign = DHOSMC_FN(feedback_sign)(p->n, p->K, lambda, y);
    if (sign == 0) return 0; /* every term has K_i = 0 or y_i = 0 (0·inf made the NaN): u = 0 */
    *status |= DHOSMC_STATUS_SATURATED;
    return (DHOSMC_REAL)sign * top;
  }
  return DHOSMC_FN(saturate)(u, p->u_max, status);
}

/* A finite y whose V_y exceeds the scalar's range (y near its limits): treated as a non-finite
 * y (u held or 0, nothing fed), since an infinite V in the window would make Ψ infinite (or NaN
 * through e^{1−χ} M = 0·inf) for η seconds. */
static inline unsigned DHOSMC_FN(overflowed_norm)(const DHOSMC_FN(ilf_params) * p,
                                                  const DHOSMC_FN(ilf_state) * s, DHOSMC_REAL* u,
                                                  DHOSMC_FN(step_info) * info, unsigned status) {
  *u = p->hold_on_nonfinite ? s->last_u : 0;
  if (info) {
    info->V = 0;
    info->psi = 0;
  }
  return status | DHOSMC_STATUS_NONFINITE;
}

/* What both laws end a used sample with: u kept for holding, the sample's time for the window. */
static inline unsigned DHOSMC_FN(finish_step)(DHOSMC_FN(ilf_state) * s, double t, DHOSMC_REAL u,
                                              DHOSMC_REAL V, DHOSMC_REAL lambda,
                                              DHOSMC_FN(step_info) * info, unsigned status) {
  s->last_u = u;
  s->t_last = t;
  s->started = 1;
  if (info) {
    info->V = V;
    info->psi = lambda;
  }
  return status;
}

/* What both steps begin with: the bins since the last sample and V = V_y(y_k) (warm-started from
 * the last V), or −1 for a rejected sample (u set to the held value or 0). */
static inline int DHOSMC_FN(admit_and_norm)(const DHOSMC_FN(ilf_params) * p,
                                            DHOSMC_FN(ilf_state) * s, double t,
                                            const DHOSMC_REAL* y, int timed, DHOSMC_REAL* u,
                                            DHOSMC_REAL* V, DHOSMC_FN(step_info) * info,
                                            unsigned* status) {
  int it = 0;
  const int bins = DHOSMC_FN(ilf_admit)(p, s, t, y, u, status, timed);
  if (info) {
    info->V = 0;
    info->psi = 0;
    info->iterations = 0;
  }
  if (bins < 0) return bins;
  *V = DHOSMC_FN(norm)(p->n, p->P, p->half_log2_diag, y, s->last_V, &it, status);
  if (info) info->iterations = it;
  return bins;
}

/* The delayed HOSMC given V = V_y(y_k) (computed by the caller: the norm or a batch of them). */
static inline unsigned DHOSMC_FN(delayed_step_with_norm)(const DHOSMC_FN(ilf_params) * p,
                                                         DHOSMC_FN(ilf_state) * s, double t,
                                                         const DHOSMC_REAL* y, DHOSMC_REAL V,
                                                         int bins, DHOSMC_REAL* u,
                                                         DHOSMC_FN(step_info) * info,
                                                         unsigned status) {
  DHOSMC_REAL M, psi;
  if (!DHOSMC_FN(finite)(V)) return DHOSMC_FN(overflowed_norm)(p, s, u, info, status);
  if (V > (DHOSMC_REAL)0) s->last_V = V;
  /* Before t_0 the window holds V_y(y(t_0)): the first sample itself, nothing to pre-fill. */
  M = DHOSMC_FN(window_add)(&s->win, bins, V);
  if (!(M == s->last_M)) { /* M changes only when a sample enters or leaves the window */
    s->last_M = M;
    s->last_floor = DHOSMC_FN(delayed_floor)(M, p->chi, p->e1chi);
  }
  psi = V > s->last_floor ? V : s->last_floor;
  if (p->psi_min > psi) psi = p->psi_min;
  *u = DHOSMC_FN(ilf_law)(p, psi, y, &status);
  return DHOSMC_FN(finish_step)(s, t, *u, V, psi, info, status);
}

/* One sample of the delayed HOSMC: u_k for y_k at t_k; returns the status bits. */
static inline unsigned DHOSMC_FN(delayed_step)(const DHOSMC_FN(ilf_params) * p,
                                               DHOSMC_FN(ilf_state) * s, double t,
                                               const DHOSMC_REAL* y, DHOSMC_REAL* u,
                                               DHOSMC_FN(step_info) * info) {
  unsigned status = 0;
  DHOSMC_REAL V = 0;
  const int bins = DHOSMC_FN(admit_and_norm)(p, s, t, y, 1, u, &V, info, &status);
  if (bins < 0) return status;
  return DHOSMC_FN(delayed_step_with_norm)(p, s, t, y, V, bins, u, info, status);
}

/* The ILF HOSMC of Theorem 1 given V: λ = clamp(V, v_min, v_max), u = 0 at y = 0. */
static inline unsigned DHOSMC_FN(hosmc_step_with_norm)(const DHOSMC_FN(ilf_params) * p,
                                                       DHOSMC_FN(ilf_state) * s, double t,
                                                       const DHOSMC_REAL* y, DHOSMC_REAL V,
                                                       DHOSMC_REAL* u, DHOSMC_FN(step_info) * info,
                                                       unsigned status) {
  DHOSMC_REAL lambda = V;
  if (!DHOSMC_FN(finite)(V)) return DHOSMC_FN(overflowed_norm)(p, s, u, info, status);
  if (V > (DHOSMC_REAL)0) s->last_V = V;
  if (V != (DHOSMC_REAL)0) {
    if (lambda < p->v_min) lambda = p->v_min;
    if (lambda > p->v_max) lambda = p->v_max;
  }
  *u = DHOSMC_FN(ilf_law)(p, lambda, y, &status);
  return DHOSMC_FN(finish_step)(s, t, *u, V, lambda, info, status);
}

static inline unsigned DHOSMC_FN(hosmc_step)(const DHOSMC_FN(ilf_params) * p,
                                             DHOSMC_FN(ilf_state) * s, double t,
                                             const DHOSMC_REAL* y, DHOSMC_REAL* u,
                                             DHOSMC_FN(step_info) * info) {
  unsigned status = 0;
  DHOSMC_REAL V = 0;
  if (DHOSMC_FN(admit_and_norm)(p, s, t, y, 0, u, &V, info, &status) < 0) return status;
  return DHOSMC_FN(hosmc_step_with_norm)(p, s, t, y, V, u, info, status);
}

/* ---- Levant's differentiator (the non-recursive form; see control/differentiator.hpp). ------- */


/* z (k + 1 estimates) advanced by one step with the sample f and the known input; `initialized`
 * 0 sets z = (f, 0, …, 0) first. */
static inline void DHOSMC_FN(levant_update)(const DHOSMC_FN(levant_params) * p, DHOSMC_REAL* z,
                                            int* initialized, DHOSMC_REAL f, DHOSMC_REAL input) {
  DHOSMC_REAL ext[DHOSMC_KERNEL_MAX_ORDER + 2], next[DHOSMC_KERNEL_MAX_ORDER + 1];
  DHOSMC_REAL e, sg, q, qp = 1;
  int i, m;
  if (!*initialized) {
    for (i = 0; i <= p->k; ++i) z[i] = 0;
    z[0] = f;
    *initialized = 1;
  }
  e = z[0] - f;
  sg = e > (DHOSMC_REAL)0 ? (DHOSMC_REAL)1 : (e < (DHOSMC_REAL)0 ? (DHOSMC_REAL)-1 : (DHOSMC_REAL)0);
  q = DHOSMC_M(pow)(DHOSMC_M(fabs)(e), p->inv_k1); /* |e|^{(k−i)/(k+1)} = q^{k−i} */
  for (i = 0; i <= p->k; ++i) ext[i] = z[i];
  ext[p->k + 1] = 0;
  if (p->input_order >= 0) ext[p->input_order] += input;
  for (i = p->k; i >= 0; --i) {
    DHOSMC_REAL v = z[i] + p->tau * (ext[i + 1] - p->gain[i] * qp * sg);
    if (p->taylor)
      for (m = i + 2; m <= p->k + 1; ++m) v += p->taylor_coefficients[m - i] * ext[m];
    next[i] = v;
    qp *= q;
  }
  for (i = 0; i <= p->k; ++i) z[i] = next[i];
}

#undef DHOSMC_KERNEL_ORDER_BOUND
#undef DHOSMC_K_ACCURATE
#undef DHOSMC_K_TOL
#undef DHOSMC_K_EPS
#undef DHOSMC_K_REAL_MAX
#undef DHOSMC_K_LAMBDA_LO
#undef DHOSMC_K_LAMBDA_HI
#undef DHOSMC_K_MAX_ITERATIONS
#undef DHOSMC_K_MANT
#undef DHOSMC_K_BIAS
#undef DHOSMC_K_EMAX
#endif /* DHOSMC_KERNEL_TYPES_ONLY */
