/* The C API for one scalar, included by dhosmc.c after defining
 *   R            the scalar (double, float)
 *   API(name)    the public name (dhosmc_name, dhosmcf_name)
 *   KN(name)     kernel.h's name for the scalar
 *   API_MAGIC    the word marking an initialized storage of this scalar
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

/* The C API's own checks (null, kind, n, options), then dhosmc::fixed's in its order: K finite,
 * norm_setup (filling half_log2_diag), and kernel.h's parameter rules (filling p's scalars; the
 * window's length is p->window_length). */
static int API(check_)(const API(config) * c, R* half_log2_diag, KN(ilf_params) * p) {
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
  return KN(ilf_params_init)(p, c->n, c->kind == DHOSMC_DELAYED, c->semi_implicit, c->step,
                             c->u_max, c->on_nonfinite == DHOSMC_HOLD, c->v_min, c->v_max, c->chi,
                             c->eta, c->psi_min, (double)DHOSMC_MAX_WINDOW);
}

int API(storage_size)(const API(config) * c, size_t* bytes) {
  R half_log2_diag[DHOSMC_MAX_ORDER];
  KN(ilf_params) p;
  int status;
  if (!bytes) return DHOSMC_E_NULL;
  *bytes = 0;
  status = API(check_)(c, half_log2_diag, &p);
  if (status == DHOSMC_OK) *bytes = DHOSMC_STORAGE_BYTES_OF(sizeof(R), c->n, p.window_length);
  return status;
}

int API(init)(void* storage, size_t bytes, const API(config) * c) {
  R half_log2_diag[DHOSMC_MAX_ORDER];
  KN(ilf_params) p;
  API(header_) * h;
  R* d;
  int i, n, length, status;
  if (!storage) return DHOSMC_E_NULL;
  if (!API(aligned_)(storage)) return DHOSMC_E_STORAGE_ALIGN;
  h = (API(header_)*)storage;
  if (bytes >= DHOSMC_STORAGE_HEADER) h->magic = 0; /* a failed init leaves no controller */
  status = API(check_)(c, half_log2_diag, &p);
  if (status != DHOSMC_OK) return status;
  n = c->n;
  length = p.window_length;
  if (bytes < DHOSMC_STORAGE_BYTES_OF(sizeof(R), n, length)) return DHOSMC_E_STORAGE_TOO_SMALL;
  h->kind = c->kind;
  h->n = n;
  h->window_length = length;
  h->p = p; /* the parameters as dhosmc::fixed's init sets them; rebind_ points K, P, ... */
  API(rebind_)(h);
  d = (R*)(void*)((unsigned char*)h + DHOSMC_STORAGE_HEADER);
  for (i = 0; i < n; ++i) d[i] = c->K[i];
  for (i = 0; i < n * n; ++i) d[n + i] = c->P[i];
  for (i = 0; i < n; ++i) d[n + n * n + i] = half_log2_diag[i];
  for (i = 0; i < length; ++i) d[2 * n + n * n + i] = 0;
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
