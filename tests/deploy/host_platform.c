/* The host side of deploy_platform.h: stdout, no timer. */
#include <stdio.h>

#include "deploy_platform.h"

void deploy_write(const char* s) {
  fputs(s, stdout);
}
int deploy_has_timer(void) {
  return 0;
}
unsigned deploy_ticks(void) {
  return 0u;
}
unsigned deploy_elapsed(unsigned a, unsigned b) {
  return b - a;
}
unsigned deploy_calibration_loop(unsigned n) {
  return n - n;
}
