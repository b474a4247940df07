/* Bare-metal start of the Cortex-M4F: the vector table, the reset handler (.data copied from its
 * load address, .bss zeroed, the FPU enabled) and semihosting exit. */
#include <stdint.h>

extern uint32_t _data_load[], _data_start[], _data_end[], _bss_start[], _bss_end[];
extern uint32_t _stack_top[];
int main(void);
void deploy_exit(int code);
void Reset_Handler(void);
void Fault_Handler(void);

#define SCB_CPACR (*(volatile uint32_t*)0xE000ED88u)

void Reset_Handler(void) {
  uint32_t *src = _data_load, *dst = _data_start;
  while (dst < _data_end) *dst++ = *src++;
  for (dst = _bss_start; dst < _bss_end;) *dst++ = 0u;
  /* CP10 and CP11 full access: without it the first VFP instruction faults. */
  SCB_CPACR |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  deploy_exit(main());
}

/* Any fault ends the run with a failure (QEMU exits 1) rather than hanging the test. */
void Fault_Handler(void) {
  deploy_exit(99);
}

/* Entries 0..15: the initial stack pointer, reset, and the system exceptions; SysTick is polled
 * and its interrupt not enabled. */
struct vector_table {
  uint32_t* stack_top;
  void (*handler[15])(void);
};
__attribute__((section(".vectors"), used)) static const struct vector_table vectors = {
    _stack_top,
    {Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, 0, 0,
     0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler, Fault_Handler}};
