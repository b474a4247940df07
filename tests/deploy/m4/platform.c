/* The M4 side of deploy_platform.h: semihosting output and exit, the SysTick timer. */
#include <stdint.h>

#include "deploy_platform.h"

void deploy_exit(int code);

/* An ARM semihosting call (BKPT 0xAB in Thumb state): operation in r0, argument block in r1. */
static int semihost(int op, const void* arg) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUNTIME_ERROR 0x20023

void deploy_write(const char* s) {
  (void)semihost(SYS_WRITE0, s);
}

/* QEMU exits 0 for an application exit and 1 for any other reason: the code's only bit kept. */
void deploy_exit(int code) {
  for (;;)
    (void)semihost(SYS_EXIT, (const void*)(uintptr_t)(code == 0 ? ADP_STOPPED_APPLICATION_EXIT
                                                                : ADP_STOPPED_RUNTIME_ERROR));
}

#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)

int deploy_has_timer(void) {
  return 1;
}

/* SysTick counts down from its 24-bit reload on the processor clock (CLKSOURCE = 1). */
unsigned deploy_ticks(void) {
  if (!(SYST_CSR & 1u)) {
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
  }
  return 0xFFFFFFu - SYST_CVR;
}

unsigned deploy_elapsed(unsigned a, unsigned b) {
  return (b - a) & 0xFFFFFFu;
}

__attribute__((noinline)) unsigned deploy_calibration_loop(unsigned n) {
  unsigned t0, t1;
  t0 = deploy_ticks();
  __asm volatile(
      "1: subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(n)
      :
      : "cc");
  t1 = deploy_ticks();
  return deploy_elapsed(t0, t1);
}
