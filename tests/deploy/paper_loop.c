/* The paper's closed loop of Section 6 around a generated controller (dhosmc codegen), the same C99
 * text on the host and on the Cortex-M4F (deploy_platform.h supplies output and the timer):
 *   1. the loop: x' = Ax + b(u + d) + δ, eq. (LS), by explicit Euler at h, x0 = (0.1, 1, 3),
 *      d = sin 10t, δ = (0.03 sin 3t, 0.05 cos 5t, 0), y = x + w with the noise of the generated
 *      vectors (a 32-bit LCG); the plant integrated in double, the controller in its own scalar;
 *   2. the replay of CTRL_vectors.h: the library's inputs in, |u − u_library| out;
 *   3. with a timer: SysTick ticks around the steps (the mean over the vectors, and the slowest
 *      steps repeated from a saved state) and around a calibration loop of known length.
 * Every number is printed as the hex of its IEEE bits (exact, no printf needed on the board);
 * tests/deploy/deploy_test.py reads them. Build with -DCTRL=NAME and -I the generated folder. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "deploy_platform.h"

#include DEPLOY_STR(CTRL.h)
#include DEPLOY_STR(DEPLOY_CAT(CTRL, _vectors).h)

#define N_ORDER C(_ORDER)
#define N_SAMPLES C(_VECTORS)
typedef C(_real) real;
typedef C(_state) state;

#ifndef DEPLOY_STEP
#define DEPLOY_STEP 5e-3 /* h of Section 6; the vectors' time stamps are checked against it */
#endif
#ifndef DEPLOY_EVERY
#define DEPLOY_EVERY 1 /* print every k-th sample of the loop */
#endif
#define DEPLOY_CANDIDATES 8 /* slowest steps (by single-step ticks) timed exactly */
#define DEPLOY_REPEAT 64    /* repetitions of one step from its saved state */

/* ---- Output: hex of IEEE bits and decimal integers. ---- */

static char* put_hex(char* p, uint64_t v, int digits) {
  int i;
  for (i = digits - 1; i >= 0; --i) *p++ = "0123456789abcdef"[(v >> (4 * i)) & 15u];
  return p;
}

static char* put_double(char* p, double x) {
  uint64_t b;
  memcpy(&b, &x, sizeof b);
  *p++ = ' ';
  return put_hex(p, b, 16);
}

static char* put_uint(char* p, unsigned long v) {
  char tmp[24];
  int n = 0;
  *p++ = ' ';
  do {
    tmp[n++] = (char)('0' + (int)(v % 10u));
    v /= 10u;
  } while (v);
  while (n) *p++ = tmp[--n];
  return p;
}

static char* put_word(char* p, const char* w) {
  while (*w) *p++ = *w++;
  return p;
}

static void end_line(char* line, char* p) {
  *p++ = '\n';
  *p = '\0';
  deploy_write(line);
}

/* ---- 1. The closed loop. ---- */

/* The noise of codegen_api.md: s ← 1664525 s + 1013904223 (mod 2^32), s_0 = 12345, once per
 * component; w = 0.1 (s >> 8) 2^-24 in double; y = x + w in double, then the controller's scalar
 * (as the vectors' loop in the library does). */
static uint32_t noise_state;
static double noise(void) {
  noise_state = 1664525u * noise_state + 1013904223u;
  return 0.1 * (double)(noise_state >> 8) * 0x1p-24;
}

static void closed_loop(void) {
  static const double x0[3] = {0.1, 1.0, 3.0};
  double x[N_ORDER], dx[N_ORDER], delta[3];
  real y[N_ORDER], u = 0;
  double max_dy = 0.0; /* against the vectors' inputs: the same loop computed by the library */
  state st;
  char line[32 + 18 * (N_ORDER + 3)], *p;
  unsigned status;
  int k, i;
  for (i = 0; i < N_ORDER; ++i) x[i] = i < 3 ? x0[i] : 0.0;
  noise_state = 12345u;
  C(_reset)(&st);
  for (k = 0; k < N_SAMPLES; ++k) {
    const double t = (double)k * DEPLOY_STEP;
    for (i = 0; i < N_ORDER; ++i) {
      double dy;
      y[i] = (real)(x[i] + noise());
      dy = fabs((double)y[i] - (double)C(_vec_y)[k][i]);
      if (!(dy <= max_dy)) max_dy = dy;
    }
    status = C(_step)(&st, t, y, &u);
    if (k % DEPLOY_EVERY == 0) {
      p = put_word(line, "x");
      p = put_uint(p, (unsigned long)k);
      p = put_double(p, t);
      for (i = 0; i < N_ORDER; ++i) p = put_double(p, x[i]);
      p = put_double(p, (double)u);
      p = put_uint(p, status);
      end_line(line, p);
    }
    /* Eq. (LS): a chain of integrators, u + d enters the last one; δ = (0.03 sin 3t,
     * 0.05 cos 5t, 0) truncated or padded with zeros to n. */
    delta[0] = 0.03 * sin(3.0 * t);
    delta[1] = 0.05 * cos(5.0 * t);
    delta[2] = 0.0;
    for (i = 0; i + 1 < N_ORDER; ++i) dx[i] = x[i + 1] + (i < 3 ? delta[i] : 0.0);
    dx[N_ORDER - 1] = (double)u + sin(10.0 * t) + (N_ORDER - 1 < 3 ? delta[N_ORDER - 1] : 0.0);
    for (i = 0; i < N_ORDER; ++i) x[i] += DEPLOY_STEP * dx[i];
  }
  p = put_word(line, "loop_vs_vectors");
  p = put_double(p, max_dy);
  end_line(line, p);
}

/* ---- 2. The replay of the vectors. ---- */

static void replay(void) {
  state st;
  real u;
  double max_du = 0.0, max_u = 0.0, max_dt = 0.0;
  unsigned long mismatches = 0, first = 0, nonfinite = 0;
  char line[160], *p;
  int k;
  C(_reset)(&st);
  for (k = 0; k < N_SAMPLES; ++k) {
    const unsigned status = C(_step)(&st, C(_vec_t)[k], C(_vec_y)[k], &u);
    const double du = fabs((double)u - (double)C(_vec_u)[k]);
    const double dt = fabs(C(_vec_t)[k] - (double)k * DEPLOY_STEP);
    if (!(du <= max_du)) max_du = du; /* a NaN wins */
    if (fabs((double)C(_vec_u)[k]) > max_u) max_u = fabs((double)C(_vec_u)[k]);
    if (dt > max_dt) max_dt = dt;
    if (!((double)u - (double)u == 0.0)) ++nonfinite;
    if (status != C(_vec_status)[k] && mismatches++ == 0) first = (unsigned long)k;
  }
  p = put_word(line, "replay");
  p = put_uint(p, (unsigned long)N_SAMPLES);
  p = put_double(p, max_du);
  p = put_double(p, max_u);
  p = put_uint(p, mismatches);
  p = put_uint(p, first);
  p = put_uint(p, nonfinite);
  p = put_double(p, max_dt);
  end_line(line, p);
}

/* ---- 3. Instructions per step. ---- */

typedef unsigned (*step_fn)(state*, double, const real*, real*);

/* The same call without the controller: its ticks are subtracted. */
static unsigned no_step(state* st, double t, const real* y, real* u) {
  (void)st;
  (void)t;
  *u = y[0];
  return 0u;
}

/* Called through a volatile pointer so that both are real calls, not inlined. */
static step_fn volatile step_call = C(_step);
static step_fn volatile empty_call = no_step;
static real u_out[N_SAMPLES];

static unsigned time_all(step_fn f) {
  state st;
  unsigned t0, t1;
  int k;
  C(_reset)(&st);
  t0 = deploy_ticks();
  for (k = 0; k < N_SAMPLES; ++k) (void)f(&st, C(_vec_t)[k], C(_vec_y)[k], &u_out[k]);
  t1 = deploy_ticks();
  return deploy_elapsed(t0, t1);
}

/* Ticks of DEPLOY_REPEAT runs of step k, each from the state before it, restored into `live` by
 * a copy (which the empty call's run pays too). `before` is a copy of `live`: its window points
 * at live's ring. */
static unsigned time_repeated(state* live, const state* before, int k, step_fn f) {
  unsigned t0, t1;
  int r;
  t0 = deploy_ticks();
  for (r = 0; r < DEPLOY_REPEAT; ++r) {
    *live = *before;
    (void)f(live, C(_vec_t)[k], C(_vec_y)[k], &u_out[r]);
  }
  t1 = deploy_ticks();
  return deploy_elapsed(t0, t1);
}

static void timing(void) {
  static unsigned single[N_SAMPLES];
  int cand[DEPLOY_CANDIDATES];
  char line[160], *p;
  state st, before;
  unsigned a, b;
  int k, c, j;
  (void)deploy_ticks(); /* starts the timer */
  /* The calibration: the difference of two loops of 2·n instructions, n = 2e5 and 1e5. */
  a = deploy_calibration_loop(100000u);
  b = deploy_calibration_loop(200000u);
  p = put_word(line, "calibration");
  p = put_uint(p, 200000u);
  p = put_uint(p, b - a);
  end_line(line, p);
  a = time_all(empty_call);
  b = time_all(step_call);
  p = put_word(line, "mean");
  p = put_uint(p, (unsigned long)N_SAMPLES);
  p = put_uint(p, b);
  p = put_uint(p, a);
  end_line(line, p);
  /* Single steps (the tick is coarse): the slowest candidates, then each repeated exactly. */
  C(_reset)(&st);
  for (k = 0; k < N_SAMPLES; ++k) {
    a = deploy_ticks();
    (void)step_call(&st, C(_vec_t)[k], C(_vec_y)[k], &u_out[k]);
    single[k] = deploy_elapsed(a, deploy_ticks());
  }
  for (c = 0; c < DEPLOY_CANDIDATES; ++c) {
    int best = -1;
    for (k = 0; k < N_SAMPLES; ++k) {
      int taken = 0;
      for (j = 0; j < c; ++j) taken |= cand[j] == k;
      if (!taken && (best < 0 || single[k] > single[best])) best = k;
    }
    cand[c] = best;
  }
  for (c = 0; c < DEPLOY_CANDIDATES; ++c) {
    C(_reset)(&st);
    for (k = 0; k < cand[c]; ++k) (void)step_call(&st, C(_vec_t)[k], C(_vec_y)[k], &u_out[0]);
    before = st;
    a = time_repeated(&st, &before, cand[c], empty_call);
    b = time_repeated(&st, &before, cand[c], step_call);
    p = put_word(line, "slow");
    p = put_uint(p, (unsigned long)cand[c]);
    p = put_uint(p, (unsigned long)DEPLOY_REPEAT);
    p = put_uint(p, b);
    p = put_uint(p, a);
    p = put_uint(p, single[cand[c]]);
    end_line(line, p);
  }
}

/* DEPLOY_PROFILE_STEPS = K: only the first K steps of the vectors, each called from main, for
 * QEMU's instruction trace (deploy_test.py attributes every instruction to its function). */
#ifdef DEPLOY_PROFILE_STEPS
static void profile(void) {
  state st;
  int k;
  C(_reset)(&st);
  for (k = 0; k < DEPLOY_PROFILE_STEPS && k < N_SAMPLES; ++k)
    (void)step_call(&st, C(_vec_t)[k], C(_vec_y)[k], &u_out[k]);
}
#endif

int main(void) {
  char line[64], *p;
#ifdef DEPLOY_PROFILE_STEPS
  profile();
  deploy_write("end\n");
  return 0;
#endif
  p = put_word(line, "begin");
  p = put_uint(p, (unsigned long)N_ORDER);
  p = put_uint(p, (unsigned long)C(_WINDOW));
  p = put_uint(p, (unsigned long)sizeof(real));
  p = put_uint(p, (unsigned long)sizeof(state));
  end_line(line, p);
  closed_loop();
  replay();
  if (deploy_has_timer()) timing();
  deploy_write("end\n");
  return 0;
}
