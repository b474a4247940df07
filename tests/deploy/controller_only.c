/* The generated controller alone on the Cortex-M4F, to measure what it costs in flash and RAM:
 * deploy_test.py links this twice, with and without DEPLOY_BASELINE, and takes the difference
 * (the controller's code and constants, the libm/libgcc functions it pulls in, its state and
 * any static data those bring, such as newlib's errno). Never run. */
#include "deploy_platform.h"

#include DEPLOY_STR(CTRL.h)

/* Volatile inputs and outputs: nothing can be folded away. */
volatile double t_in;
volatile C(_real) y_in[C(_ORDER)];
volatile C(_real) u_out;
volatile unsigned status_out;

#ifndef DEPLOY_BASELINE
static C(_state) state;
#endif

int main(void) {
  C(_real) y[C(_ORDER)], u;
  int i;
#ifndef DEPLOY_BASELINE
  C(_reset)(&state);
#endif
  for (;;) {
    for (i = 0; i < C(_ORDER); ++i) y[i] = y_in[i];
#ifndef DEPLOY_BASELINE
    status_out = C(_step)(&state, t_in, y, &u);
#else
    u = y[0];
    (void)t_in;
    status_out = 0u;
#endif
    u_out = u;
    if (status_out == 0xFFFFFFFFu) break;
  }
  deploy_write("unreachable\n");
  return 0;
}
