/* What tests/deploy/paper_loop.c needs from where it runs: the host (host_platform.c) or the
 * Cortex-M4F under QEMU (m4/platform.c). */
#ifndef DEPLOY_PLATFORM_H
#define DEPLOY_PLATFORM_H

/* Writes a NUL-terminated line fragment. */
void deploy_write(const char* s);
/* 1 if deploy_ticks counts time (the M4's SysTick), 0 on the host. */
int deploy_has_timer(void);
/* A free-running tick counter; deploy_elapsed(a, b) is b − a modulo its width. */
unsigned deploy_ticks(void);
unsigned deploy_elapsed(unsigned a, unsigned b);
/* Runs a loop of exactly 2·n instructions (subs; bne) between two ticks reads: returns the ticks.
 */
unsigned deploy_calibration_loop(unsigned n);

/* The generated controller's names: CTRL (its --name, dhosmc_ctrl by default) and C(x) = CTRLx,
 * for the programs that include DEPLOY_STR(CTRL.h). */
#ifndef CTRL
#define CTRL dhosmc_ctrl
#endif
#define DEPLOY_STR_(x) #x
#define DEPLOY_STR(x) DEPLOY_STR_(x)
#define DEPLOY_CAT_(a, b) a##b
#define DEPLOY_CAT(a, b) DEPLOY_CAT_(a, b)
#define C(x) DEPLOY_CAT(CTRL, x)

#endif
