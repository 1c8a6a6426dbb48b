/*
 * Start-up code for the Cortex-M7 example (firmware/m7/main.c): the vector table, the
 * reset handler (FPU on, .data copied, .bss zeroed, the stack painted to measure its use),
 * and the output: ARM semihosting (QEMU's -semihosting, or a debugger) when M7_SEMIHOSTING
 * is 1; without it the results stay in m7_result and the core parks in a loop.
 * Nothing of the C library's start-up is used (-nostartfiles); newlib supplies libm,
 * memcpy and memset.
 */
#include <stdint.h>

#ifndef M7_SEMIHOSTING
#define M7_SEMIHOSTING 1
#endif

/* from the linker script */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;

int main(void);
void m7_write(const char *s);
void m7_exit(int status);
unsigned long m7_stack_used(void);
void m7_reset(void);
void m7_fault(void);

#define STACK_PAINT 0x5AA5F00Du

/* The vector table: the initial stack pointer, then the handlers (ARMv7-M) */
struct vectors {
	uint32_t *sp;
	void (*handler[15])(void);
};

__attribute__((section(".vectors"), used)) static const struct vectors vectors = {
    &_estack,
    {
	m7_reset,	      /* reset */
	m7_fault,	      /* NMI */
	m7_fault,	      /* HardFault */
	m7_fault,	      /* MemManage */
	m7_fault,	      /* BusFault */
	m7_fault,	      /* UsageFault */
	0, 0, 0, 0, m7_fault, /* SVCall */
	m7_fault,	      /* DebugMonitor */
	0, m7_fault,	      /* PendSV */
	m7_fault,	      /* SysTick */
    },
};

#if M7_SEMIHOSTING
static int semihost(int op, const void *arg)
{
	register int r0 __asm__("r0") = op;
	register const void *r1 __asm__("r1") = arg;

	__asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
	return r0;
}
#endif

void m7_write(const char *s)
{
#if M7_SEMIHOSTING
	semihost(0x04, s); /* SYS_WRITE0 */
#else
	(void)s;
#endif
}

void m7_exit(int status)
{
#if M7_SEMIHOSTING
	/* SYS_EXIT: ADP_Stopped_ApplicationExit (exit status 0) or RunTimeErrorUnknown (1) */
	semihost(0x18, (const void *)(uintptr_t)(status ? 0x20023u : 0x20026u));
#else
	(void)status;
#endif
	for (;;)
		__asm__ volatile("wfi");
}

void m7_fault(void)
{
	m7_write("m7: fault\n");
	m7_exit(1);
}

/* Bytes of the stack that were written since the reset. */
unsigned long m7_stack_used(void)
{
	const uint32_t *p = &_sstack;

	while (p < &_estack && *p == STACK_PAINT)
		p++;
	return (unsigned long)((const char *)&_estack - (const char *)p);
}

/* No floating point here: the FPU is off until the first lines have run. */
void m7_reset(void)
{
	volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
	uint32_t *dst, *sp;
	const uint32_t *src;

	*cpacr |= 0xFu << 20; /* CP10, CP11: full access */
	__asm__ volatile("dsb\n\tisb" ::: "memory");
	for (src = &_sidata, dst = &_sdata; dst < &_edata;)
		*dst++ = *src++;
	for (dst = &_sbss; dst < &_ebss;)
		*dst++ = 0;
	/* paint the stack below this frame */
	__asm__ volatile("mov %0, sp" : "=r"(sp));
	for (dst = &_sstack; dst < sp - 16;)
		*dst++ = STACK_PAINT;
	m7_exit(main());
}
