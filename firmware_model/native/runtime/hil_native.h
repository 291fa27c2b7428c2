/* The native board's runtime: what its parts share (not seen by the firmware).
 *
 * hil_cpu.c      the CPU: main() on its own stack, interrupt delivery at basic blocks,
 *                the status register, low-power modes, idle detection, budgets;
 * hil_periph.c   the MSP430F149 peripherals behind the register file;
 * hil_libc.c     the C library as the target compiler's (16-bit int, 32-bit double);
 * hil_ubsan.c    UndefinedBehaviorSanitizer's handlers, reporting findings;
 * hil_events.c   the events the host sees (UART0 bytes, SPI bytes, P5OUT, findings).
 */
#ifndef HIL_NATIVE_H
#define HIL_NATIVE_H
#include <stdint.h>
#include <stddef.h>
#include "hil_regs.h"

#define HIL_HIDDEN __attribute__((visibility("hidden")))

extern volatile unsigned char __hil_sfr[HIL_SFR_BYTES];

static inline uint16_t reg16(unsigned a) { return (uint16_t)(__hil_sfr[a] | __hil_sfr[a + 1] << 8); }
static inline uint8_t reg8(unsigned a) { return __hil_sfr[a]; }
static inline void set16(unsigned a, uint16_t v) { __hil_sfr[a] = (uint8_t)v; __hil_sfr[a + 1] = (uint8_t)(v >> 8); }
static inline void set8(unsigned a, uint8_t v) { __hil_sfr[a] = v; }

/* events (hil_events.c) */
enum { EV_TX0 = 1, EV_SPI = 2, EV_P5 = 3, EV_FINDING = 4 };
HIL_HIDDEN void hil_event(int kind, unsigned a, unsigned b);
HIL_HIDDEN void hil_finding(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
HIL_HIDDEN const char *hil_function_at(uintptr_t pc);

/* peripherals (hil_periph.c) */
HIL_HIDDEN void periph_reset(void);
HIL_HIDDEN void periph_flush(void);                 /* act on a register write now */
HIL_HIDDEN void periph_before_read(unsigned addr, unsigned size);
HIL_HIDDEN void periph_after_write(unsigned addr, unsigned size);
HIL_HIDDEN int periph_pending_vector(void);     /* highest enabled request, or -1 */
HIL_HIDDEN void periph_serviced(int vector);      /* flags reset by servicing */
HIL_HIDDEN uint64_t periph_advance(uint64_t aclk_ticks, uint64_t start_ticks);
HIL_HIDDEN void periph_set_analog(const double v[4]);
HIL_HIDDEN void periph_rx(uint8_t byte);
HIL_HIDDEN int periph_drive_pin(int port, int bit, int level);
extern HIL_HIDDEN uint64_t hil_io_count;          /* register effects so far (idle detection) */

/* the CPU (hil_cpu.c) */
HIL_HIDDEN void cpu_take_interrupts(void);      /* deliver what is pending, at an event */
HIL_HIDDEN uint64_t cpu_now_ticks(void);
HIL_HIDDEN void hil_set_now(uint64_t aclk_ticks);

#endif
