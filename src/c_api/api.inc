/* The C API for one scalar, included by dhosmc.c after defining
 *   R            the scalar (double, float)
 *   API(name)    the public name (dhosmc_name, dhosmcf_name)
 *   KN(name)     kernel.h's name for the scalar
 *   API_MAGIC    the word marking an initialized storage of this scalar
 *   API_ETA_TOL  the relative tolerance of η/h to an integer
 * No include guard: once per scalar. */

/* The storage's header; K, P, ½ log2 P_ii and the window follow at DHOSMC_STORAGE_HEADER. */
typedef struct {
  unsigned long magic;
  const void* self; /* where the pointers in p and s point from: re-derived after a move */
  int kind, n, window_length;
  KN(ilf_params) p;
  KN(ilf_state) s;
} API(header_);

/* The header fits its space, and DHOSMC_STORAGE_ALIGN (8) is enough for it (C99 has no
 * _Alignof). */
typedef char API(header_fits_)[sizeof(API(header_)) <= DHOSMC_STORAGE_HEADER ? 1 : -1];
struct API(align_probe_) {
  char c;
  API(header_) h;
};
typedef char API(
    align_fits_)[offsetof(struct API(align_probe_), h) <= DHOSMC_STORAGE_ALIGN ? 1 : -1];

static int API(aligned_)(const void* p) {
  return (uintptr_t)p % DHOSMC_STORAGE_ALIGN == 0;
}

static void API(rebind_)(API(header_) * h) {
  R* d = (R*)(void*)((unsigned char*)h + DHOSMC_STORAGE_HEADER);
  const int n = h->n;
  h->p.K = d;
  h->p.P = d + n;
  h->p.half_log2_diag = d + n + n * n;
  h->s.win.ring = d + 2 * n + n * n;
  h->self = h;
}

/* 1 if storage holds a controller of this scalar (a successful init). */
static int API(valid_)(const void* storage) {
  const API(header_) * h;
  if (!storage || !API(aligned_)(storage)) return 0;
  h = (const API(header_)*)storage;
  return h->magic == API_MAGIC && h->n >= 1 && h->n <= DHOSMC_MAX_ORDER && h->window_length >= 1 &&
         h->window_length <= DHOSMC_MAX_WINDOW &&
         (h->kind == DHOSMC_DELAYED || h->kind == DHOSMC_ILF);
}

/* The controller in storage with its pointers valid (re-derived if it moved), or NULL. */
static API(header_) * API(get_)(void* storage) {
  API(header_) * h;
  if (!API(valid_)(storage)) return NULL;
  h = (API(header_)*)storage;
  if (h->self != (const void*)h) API(rebind_)(h);
  return h;
}

void API(config_default)(API(config) * c) {
  if (!c) return;
  c->kind = DHOSMC_DELAYED;
  c->n = 0;
  c->K = NULL;
  c->P = NULL;
  c->step = 0;
  c->chi = (R)1.1;
  c->eta = (R)0.1;
  c->psi_min = 0;
  c->v_min = 0;
  c->v_max = (R)INFINITY;
  c->u_max = (R)INFINITY;
  c->semi_implicit = 0;
  c->on_nonfinite = DHOSMC_HOLD;
}

/* The checks of dhosmc::fixed's init, in its order (K, P, step, u_max, then the kind's own),
 * after the C API's own (null, kind, n, options). Fills half_log2_diag (n) and the window. */
static int API(check_)(const API(config) * c, R* half_log2_diag, int* window_length) {
  int i, code;
  if (!c) return DHOSMC_E_NULL;
  if (c->kind != DHOSMC_DELAYED && c->kind != DHOSMC_ILF) return DHOSMC_E_KIND;
  if (c->n < 1 || c->n > DHOSMC_MAX_ORDER) return DHOSMC_E_ORDER;
  if (!c->K || !c->P) return DHOSMC_E_NULL;
  if ((c->semi_implicit != 0 && c->semi_implicit != 1) ||
      (c->on_nonfinite != DHOSMC_HOLD && c->on_nonfinite != DHOSMC_ZERO))
    return DHOSMC_E_OPTION;
  for (i = 0; i < c->n; ++i)
    if (!KN(finite)(c->K[i])) return DHOSMC_E_NONFINITE;
  /* norm_setup's codes 1 … 5 are DHOSMC_E_ORDER … DHOSMC_E_NOT_A_NORM. */
  code = KN(norm_setup)(c->n, c->P, half_log2_diag);
  if (code != 0) return code;
  if (!(c->step > 0) || !KN(finite)(c->step)) return DHOSMC_E_STEP;
  if (!(c->u_max > 0)) return DHOSMC_E_U_MAX;
  *window_length = 1;
  if (c->kind == DHOSMC_ILF) {
    if (!(c->v_min >= 0) || !(c->v_max > 0) || c->v_min > c->v_max) return DHOSMC_E_V_BOUNDS;
  } else {
    double ratio, rounded;
    if (!(c->chi > 1) || !KN(finite)(c->chi)) return DHOSMC_E_CHI;
    if (!(c->psi_min >= 0) || !KN(finite)(c->psi_min)) return DHOSMC_E_PSI_MIN;
    if (!(c->eta > 0) || !KN(finite)(c->eta)) return DHOSMC_E_ETA;
    ratio = (double)c->eta / (double)c->step;
    rounded = round(ratio);
    if (rounded < 1.0 || fabs(ratio - rounded) > API_ETA_TOL * ratio) return DHOSMC_E_ETA;
    if (!(rounded + 1.0 <= (double)DHOSMC_MAX_WINDOW)) return DHOSMC_E_WINDOW_TOO_LONG;
    *window_length = (int)rounded + 1;
  }
  return DHOSMC_OK;
}

int API(storage_size)(const API(config) * c, size_t* bytes) {
  R half_log2_diag[DHOSMC_MAX_ORDER];
  int length = 1, status;
  if (!bytes) return DHOSMC_E_NULL;
  *bytes = 0;
  status = API(check_)(c, half_log2_diag, &length);
  if (status == DHOSMC_OK) *bytes = DHOSMC_STORAGE_BYTES_OF(sizeof(R), c->n, length);
  return status;
}

int API(init)(void* storage, size_t bytes, const API(config) * c) {
  R half_log2_diag[DHOSMC_MAX_ORDER];
  API(header_) * h;
  R* d;
  int i, n, length = 1, status;
  if (!storage) return DHOSMC_E_NULL;
  if (!API(aligned_)(storage)) return DHOSMC_E_STORAGE_ALIGN;
  h = (API(header_)*)storage;
  if (bytes >= DHOSMC_STORAGE_HEADER) h->magic = 0; /* a failed init leaves no controller */
  status = API(check_)(c, half_log2_diag, &length);
  if (status != DHOSMC_OK) return status;
  n = c->n;
  if (bytes < DHOSMC_STORAGE_BYTES_OF(sizeof(R), n, length)) return DHOSMC_E_STORAGE_TOO_SMALL;
  h->kind = c->kind;
  h->n = n;
  h->window_length = length;
  API(rebind_)(h);
  d = (R*)(void*)((unsigned char*)h + DHOSMC_STORAGE_HEADER);
  for (i = 0; i < n; ++i) d[i] = c->K[i];
  for (i = 0; i < n * n; ++i) d[n + i] = c->P[i];
  for (i = 0; i < n; ++i) d[n + n * n + i] = half_log2_diag[i];
  for (i = 0; i < length; ++i) d[2 * n + n * n + i] = 0;
  /* The parameters as dhosmc::fixed's init_ilf and Hosmc/DelayedHosmc::init set them. */
  h->p.n = n;
  h->p.semi_implicit = c->semi_implicit;
  h->p.step = c->step;
  h->p.inv_step = (R)(1.0 / (double)c->step);
  h->p.u_max = c->u_max;
  h->p.hold_on_nonfinite = c->on_nonfinite == DHOSMC_HOLD;
  h->p.v_min = 0;
  h->p.v_max = (R)INFINITY;
  h->p.chi = 1;
  h->p.e1chi = 1;
  h->p.psi_min = 0;
  h->p.window_length = length;
  if (c->kind == DHOSMC_ILF) {
    h->p.v_min = c->v_min;
    h->p.v_max = c->v_max;
  } else {
    h->p.chi = c->chi;
    h->p.e1chi = (R)exp(1.0 - (double)c->chi);
    h->p.psi_min = c->psi_min;
  }
  KN(ilf_reset)(&h->s, h->s.win.ring, length);
  h->magic = API_MAGIC;
  return DHOSMC_OK;
}

unsigned API(step)(void* storage, double t, const R* y, R* u, API(info) * info) {
  API(header_)* h = API(get_)(storage);
  KN(step_info) k;
  unsigned status;
  R out = 0;
  if (!h || !y || !u) {
    if (u) *u = 0;
    if (info) {
      info->V = 0;
      info->psi = 0;
      info->iterations = 0;
    }
    return DHOSMC_STATUS_INVALID;
  }
  if (h->kind == DHOSMC_DELAYED)
    status = KN(delayed_step)(&h->p, &h->s, t, y, &out, &k);
  else
    status = KN(hosmc_step)(&h->p, &h->s, t, y, &out, &k);
  *u = out;
  if (info) {
    info->V = k.V;
    info->psi = k.psi;
    info->iterations = k.iterations;
  }
  return status;
}

int API(reset)(void* storage) {
  API(header_) * h;
  if (!storage) return DHOSMC_E_NULL;
  h = API(get_)(storage);
  if (!h) return DHOSMC_E_NOT_INITIALIZED;
  KN(ilf_reset)(&h->s, h->s.win.ring, h->window_length);
  return DHOSMC_OK;
}

int API(window_length)(const void* storage) {
  return API(valid_)(storage) ? ((const API(header_)*)storage)->window_length : -1;
}
