/* The C API from C99: the paper's Section 6 loop (chain of three integrators, Euler, h = 5e-3)
 * with the delayed HOSMC in double and in float, the exact decay dV/dt = −ρ of the ILF HOSMC, a
 * storage moved with memcpy mid-run, and a refusal of each bad input. Exit 0 when all hold. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dhosmc.h"

static int failures = 0;
#define CHECK(c)                                                      \
  do {                                                                \
    if (!(c)) {                                                       \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #c); \
      ++failures;                                                     \
    }                                                                 \
  } while (0)

/* The paper's design (n = 3, ρ = 2). */
static const double K3[3] = {-310.4, -91.7333, -12.0};
static const double P3[9] = {60.2035, 14.0373, 1.1637, 14.0373, 3.4227,
                             0.3023,  1.1637,  0.3023, 0.0302};
static const double h = 5e-3;

/* Uniform [0, 1): a 64-bit LCG, the same sequence everywhere. */
static unsigned long long rng_state = 1;
static double uniform(void) {
  rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* Storage: doubles, hence aligned to 8. */
static double mem[DHOSMC_STORAGE_BYTES(3, 21) / sizeof(double)];
static double mem2[DHOSMC_STORAGE_BYTES(3, 21) / sizeof(double)];
static double memf[DHOSMCF_STORAGE_BYTES(3, 21) / sizeof(double) + 1];

/* One Euler step of ẋ = Ax + b(u + d) + δ (Section 6). */
static void plant(double* x, double t, double u, int disturbed) {
  const double d = disturbed ? sin(10 * t) : 0, d1 = disturbed ? 0.03 * sin(3 * t) : 0,
               d2 = disturbed ? 0.05 * cos(5 * t) : 0;
  const double x0 = x[0] + h * (x[1] + d1), x1 = x[1] + h * (x[2] + d2), x2 = x[2] + h * (u + d);
  x[0] = x0;
  x[1] = x1;
  x[2] = x2;
}

static void paper_config(dhosmc_config* c) {
  dhosmc_config_default(c);
  c->n = 3;
  c->K = K3;
  c->P = P3;
  c->step = h;
  c->chi = 1.1;
  c->eta = 0.1;
}

/* Section 6's loop, delayed HOSMC, double and float side by side: both converge, and agree. */
static void paper_loop(void) {
  dhosmc_config c;
  dhosmcf_config cf;
  float Kf[3], Pf[9];
  double x[3] = {0.1, 1.0, 3.0}, xf[3] = {0.1, 1.0, 3.0}, late = 0, latef = 0, du = 0;
  size_t bytes = 0;
  int k, i;
  paper_config(&c);
  CHECK(dhosmc_storage_size(&c, &bytes) == DHOSMC_OK);
  CHECK(bytes == DHOSMC_STORAGE_BYTES(3, 21));
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_OK);
  CHECK(dhosmc_window_length(mem) == 21); /* η/h + 1 */
  dhosmcf_config_default(&cf);
  for (i = 0; i < 3; ++i) Kf[i] = (float)K3[i];
  for (i = 0; i < 9; ++i) Pf[i] = (float)P3[i];
  cf.n = 3;
  cf.K = Kf;
  cf.P = Pf;
  cf.step = (float)h;
  cf.chi = 1.1f;
  cf.eta = 0.1f;
  CHECK(dhosmcf_storage_size(&cf, &bytes) == DHOSMC_OK && bytes == DHOSMCF_STORAGE_BYTES(3, 21));
  CHECK(dhosmcf_init(memf, sizeof memf, &cf) == DHOSMC_OK);
  for (k = 0; k < 2000; ++k) {
    const double t = k * h;
    double y[3], u = 0;
    float yf[3], uf = 0;
    dhosmc_info info;
    unsigned s;
    for (i = 0; i < 3; ++i) {
      const double w = 0.1 * uniform(); /* 0.1 rnd(1), the same draw for both loops */
      y[i] = x[i] + w;
      yf[i] = (float)(xf[i] + w);
    }
    s = dhosmc_step(mem, t, y, &u, &info);
    CHECK(s == 0u);
    CHECK(isfinite(u) && info.V > 0 && info.psi >= info.V);
    CHECK(dhosmcf_step(memf, t, yf, &uf, NULL) == 0u);
    if (k < 200) du = fmax(du, fabs(u - uf) / (1 + fabs(u)));
    plant(x, t, u, 1);
    plant(xf, t, uf, 1);
    if (t >= 9.0) {
      late = fmax(late, fabs(x[0]));
      latef = fmax(latef, fabs(xf[0]));
    }
  }
  /* Theorem 3's ISS: x1 stays in a neighbourhood of 0 set by the noise 0.1 rnd(1) (mean 0.05,
   * so x1 ≈ −0.05 on average): the last second stays within the noise's range 0.1. */
  printf(
      "paper loop: max |x1| over t in [9, 10]: double %.3g, float %.3g; first second max "
      "|u - uf|/(1 + |u|) = %.3g\n",
      late, latef, du);
  CHECK(late < 0.1 && latef < 0.1);
  /* Float follows double while the trajectories have not yet parted (a few float ulp per step). */
  CHECK(du < 1e-3);
}

/* The ILF HOSMC of the closed-form design without disturbance or noise: dV/dt = −ρ = −2 exactly
 * in continuous time (V(x(t)) = V(x0) − 2t until x = 0), so over 0.5 s Euler with h = 5e-3
 * loses 1 to O(h). */
static void ilf_decay(void) {
  dhosmc_config c;
  double x[3] = {0.1, 1.0, 3.0}, V0 = 0, V1 = 0;
  int k;
  paper_config(&c);
  c.kind = DHOSMC_ILF;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_OK);
  CHECK(dhosmc_window_length(mem) == 1);
  for (k = 0; k <= 100; ++k) {
    const double t = k * h;
    double u = 0;
    dhosmc_info info;
    CHECK(dhosmc_step(mem, t, x, &u, &info) == 0u);
    if (k == 0) V0 = info.V;
    if (k == 100) V1 = info.V;
    plant(x, t, u, 0);
  }
  printf("ILF decay: V(0) = %.6g, V(0.5) = %.6g, rate %.4f (rho = 2)\n", V0, V1, 2 * (V0 - V1));
  CHECK(V0 > 1.5); /* x reaches 0 at V0/2 > 0.75 s */
  CHECK(fabs(2 * (V0 - V1) - 2.0) < 0.04);
}

/* A storage copied with memcpy mid-run continues bit for bit (no pointer into itself survives). */
static void moved_storage(void) {
  dhosmc_config c;
  double x[3] = {0.1, 1.0, 3.0};
  int k, same = 1;
  paper_config(&c);
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_OK);
  for (k = 0; k < 400; ++k) {
    const double t = k * h;
    double u = 0, u2 = 0;
    if (k == 150) memcpy(mem2, mem, sizeof mem);
    CHECK(dhosmc_step(mem, t, x, &u, NULL) == 0u);
    if (k >= 150) {
      CHECK(dhosmc_step(mem2, t, x, &u2, NULL) == 0u);
      same = same && memcmp(&u, &u2, sizeof u) == 0;
    }
    plant(x, t, u, 1);
  }
  CHECK(same);
  /* The original does not see the copy's steps: its own state is intact. */
  CHECK(dhosmc_reset(mem) == DHOSMC_OK && dhosmc_reset(mem2) == DHOSMC_OK);
}

/* Each bad input: its status, nothing built, no crash. */
static void refusals(void) {
  dhosmc_config c;
  double P[9], u = 1, y[3] = {1, 0, 0};
  unsigned char raw[DHOSMC_STORAGE_BYTES(3, 21) + 16];
  size_t bytes = 99;
  int i;
  paper_config(&c);
  CHECK(dhosmc_init(NULL, sizeof mem, &c) == DHOSMC_E_NULL);
  CHECK(dhosmc_init(mem, sizeof mem, NULL) == DHOSMC_E_NULL);
  CHECK(dhosmc_storage_size(&c, NULL) == DHOSMC_E_NULL);
  CHECK(dhosmc_storage_size(NULL, &bytes) == DHOSMC_E_NULL && bytes == 0);
  c.K = NULL;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_NULL);
  /* After a failed init the storage holds no controller. */
  CHECK(dhosmc_step(mem, 0.0, y, &u, NULL) == DHOSMC_STATUS_INVALID && u == 0);
  CHECK(dhosmc_reset(mem) == DHOSMC_E_NOT_INITIALIZED);
  CHECK(dhosmc_window_length(mem) == -1);
  paper_config(&c);
  c.n = 0;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_ORDER);
  c.n = 21;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_ORDER);
  paper_config(&c);
  c.kind = 7;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_KIND);
  paper_config(&c);
  c.on_nonfinite = 2;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_OPTION);
  for (i = 0; i < 9; ++i) P[i] = P3[i];
  paper_config(&c);
  c.P = P;
  P[4] = NAN;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_NONFINITE);
  P[4] = P3[4];
  P[1] += 1e-3; /* P[3] not: asymmetric */
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_NOT_SYMMETRIC);
  P[1] = P3[1];
  P[0] = -P3[0];
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_NOT_POSITIVE);
  paper_config(&c);
  c.chi = 1.0;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_CHI);
  c.chi = INFINITY;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_CHI);
  paper_config(&c);
  c.eta = 0.1234; /* 24.68 steps */
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_ETA);
  c.eta = 1e4; /* 2e6 steps */
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_WINDOW_TOO_LONG);
  paper_config(&c);
  c.step = -h;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_STEP);
  paper_config(&c);
  c.u_max = 0;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_U_MAX);
  paper_config(&c);
  c.kind = DHOSMC_ILF;
  c.v_min = 2;
  c.v_max = 1;
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_E_V_BOUNDS);
  paper_config(&c);
  CHECK(dhosmc_init(mem, DHOSMC_STORAGE_BYTES(3, 21) - 1, &c) == DHOSMC_E_STORAGE_TOO_SMALL);
  /* raw + 1 or raw + 9: one of them is misaligned whatever raw's own alignment. */
  CHECK(dhosmc_init(raw + 1, sizeof raw - 8, &c) == DHOSMC_E_STORAGE_ALIGN ||
        dhosmc_init(raw + 9, sizeof raw - 16, &c) == DHOSMC_E_STORAGE_ALIGN);
  /* Null arguments of a step on a valid controller. */
  CHECK(dhosmc_init(mem, sizeof mem, &c) == DHOSMC_OK);
  CHECK(dhosmc_step(mem, 0.0, NULL, &u, NULL) == DHOSMC_STATUS_INVALID && u == 0);
  CHECK(dhosmc_step(mem, 0.0, y, NULL, NULL) == DHOSMC_STATUS_INVALID);
  CHECK(dhosmc_step(NULL, 0.0, y, &u, NULL) == DHOSMC_STATUS_INVALID);
  /* A double controller is not a float one. */
  CHECK(dhosmcf_reset(mem) == DHOSMC_E_NOT_INITIALIZED);
  for (i = 0; i <= 19; ++i) CHECK(strcmp(dhosmc_status_string(i), "") != 0);
  CHECK(strcmp(dhosmc_status_string(DHOSMC_E_CHI), dhosmc_status_string(DHOSMC_E_ETA)) != 0);
  CHECK(strcmp(dhosmc_step_status_string(0u), "ok") == 0);
}

int main(void) {
  paper_loop();
  ilf_decay();
  moved_storage();
  refusals();
  if (failures) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  puts("c99 program: all checks passed");
  return 0;
}
