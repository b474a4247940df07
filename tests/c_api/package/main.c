/* The installed C API: one sample of the paper's delayed HOSMC from a static buffer. */
#include <dhosmc.h>
#include <stdio.h>

static double mem[DHOSMC_STORAGE_BYTES(3, 21) / sizeof(double)];

int main(void) {
  static const double K[3] = {-310.4, -91.7333, -12.0};
  static const double P[9] = {60.2035, 14.0373, 1.1637, 14.0373, 3.4227,
                              0.3023,  1.1637,  0.3023, 0.0302};
  const double y[3] = {0.1, 1.0, 3.0};
  double u = 0;
  dhosmc_config c;
  int s;
  dhosmc_config_default(&c);
  c.n = 3;
  c.K = K;
  c.P = P;
  c.step = 5e-3;
  s = dhosmc_init(mem, sizeof mem, &c);
  if (s != DHOSMC_OK) {
    fprintf(stderr, "init: %s\n", dhosmc_status_string(s));
    return 1;
  }
  if (dhosmc_step(mem, 0.0, y, &u, NULL) != 0u || !(u < 0)) return 1;
  printf("u = %.6g\n", u);
  return 0;
}
