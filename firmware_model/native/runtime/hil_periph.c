/* The MSP430F149's peripherals behind the native board's register file.
 *
 * The same rules as the emulated board's models in firmware_model/mcu/ (each block
 * names the Python module it follows, and tests/firmware_model/test_native_periph.py
 * runs the same cases on both); written in C because a call into Python at each
 * register access would cost more than the firmware's own work.
 *
 * The firmware reads and writes registers as memory; the build's -fsanitize=thread
 * puts a call before each volatile access. A read may have an effect first (reading
 * RXBUF clears its flag); a write is acted on at the next call (the value has landed).
 */
#include <math.h>
#include <string.h>

#include "hil_native.h"

HIL_HIDDEN uint64_t hil_io_count;

static uint8_t shadow[HIL_SFR_BYTES];   /* register values as last acted on */
static int pending_addr = -1;           /* a register write that has not been acted on */
static unsigned pending_size;
static double analog_v[4];
static uint8_t pins[7];                 /* levels driven onto P1..P6 from outside */
static int adc_armed;                   /* adc12.py: ENC 0 -> 1 re-arms a timer-triggered sequence */
static int out1;                        /* timer_a.py: the OUT1 level */
static uint64_t prescale_ticks;         /* ACLK ticks since the last timer clock */
static unsigned mpy_op1_addr = A_MPY;   /* which operand-1 register was written last */

#define NEVER (1ull << 62)

static const unsigned port_in[7] = {0, A_P1IN, A_P2IN, A_P3IN, A_P4IN, A_P5IN, A_P6IN};

/* ---- ports (mcu/ports.py) ------------------------------------------------------------ */
static void update_in(int port)
{
    unsigned in = port_in[port];
    uint8_t out = reg8(in + 1), dir = reg8(in + 2);
    uint8_t new = (uint8_t)((out & dir) | (pins[port] & ~dir));
    uint8_t old = shadow[in];
    if (new == old) return;
    if (port <= 2) {
        unsigned ifg = in + 3, ies = in + 4;
        uint8_t rising = (uint8_t)(new & ~old), falling = (uint8_t)(old & ~new);
        set8(ifg, (uint8_t)(reg8(ifg) | (rising & ~reg8(ies)) | (falling & reg8(ies))));
        shadow[ifg] = reg8(ifg);
    }
    set8(in, new);
    shadow[in] = new;
}

static int port_of(unsigned addr)
{
    for (int p = 1; p <= 6; p++)
        if (addr >= port_in[p] && addr < port_in[p] + (p <= 2 ? 7u : 4u)) return p;
    return 0;
}

HIL_HIDDEN int periph_drive_pin(int port, int bit, int level)
{
    if (port < 1 || port > 2 || bit < 0 || bit > 7) return -1;
    pins[port] = (uint8_t)(level ? pins[port] | 1u << bit : pins[port] & ~(1u << bit));
    update_in(port);
    hil_io_count++;
    cpu_take_interrupts();
    return 0;
}

/* ---- ADC12 (mcu/adc12.py) ------------------------------------------------------------ */
static int voltage_to_code(double vin_v, double vr_plus_v)
{
    double n = floor(4095 * (vin_v - 0.0) / (vr_plus_v - 0.0) + 0.5);
    return n < 0 ? 0 : (n > 4095 ? 4095 : (int)n);
}

static void adc_trigger(void)
{
    uint16_t ctl0 = reg16(A_ADC12CTL0), ctl1 = reg16(A_ADC12CTL1);
    if (!((ctl0 & B_ADC12ON) && (ctl0 & B_ENC) && adc_armed)) return;
    unsigned conseq = (ctl1 >> 1) & 3, x = (ctl1 >> 12) & 0xF;
    uint16_t ifg = reg16(A_ADC12IFG);
    double vref_v = (ctl0 & B_REF2_5V) ? 2.5 : 1.5;
    for (int n = 0; n < 16; n++) {
        uint8_t mctl = reg8(A_ADC12MCTL0 + x);
        unsigned inch = mctl & 0xF;
        double vin_v = inch < 4 ? analog_v[inch] : (inch >= 11 ? 3.3 / 2 : 0.0);
        double vr_plus_v = ((mctl >> 4) & 3) == 1 ? vref_v : 3.3;
        set16(A_ADC12MEM0 + 2 * x, (uint16_t)voltage_to_code(vin_v, vr_plus_v));
        ifg |= (uint16_t)(1u << x);
        if (conseq == 0 || conseq == 2 || (mctl & B_EOS)) break;
        x = (x + 1) % 16;
    }
    set16(A_ADC12IFG, ifg);
    memcpy(shadow + A_ADC12MEM0, (const void *)(__hil_sfr + A_ADC12MEM0), 32);
    shadow[A_ADC12IFG] = reg8(A_ADC12IFG);
    shadow[A_ADC12IFG + 1] = reg8(A_ADC12IFG + 1);
    if ((conseq == 0 || conseq == 1) && ((ctl1 >> 10) & 3) != 0) adc_armed = 0;
    hil_io_count++;
}

HIL_HIDDEN void periph_set_analog(const double v[4]) { memcpy(analog_v, v, sizeof analog_v); }

/* ---- Timer_A (mcu/timer_a.py) -------------------------------------------------------- */
static int out1_after(int out, unsigned mode, int equ1, int equ0)
{
    if (equ1) {
        if (mode == 1 || mode == 3) out = 1;
        else if (mode == 2 || mode == 4 || mode == 6) out ^= 1;
        else if (mode == 5 || mode == 7) out = 0;
    }
    if (equ0) {
        if (mode == 2 || mode == 3) out = 0;
        else if (mode == 6 || mode == 7) out = 1;
    }
    return out;
}

/* Timer clocks until TAR counts to target. */
static uint64_t distance(unsigned tar, unsigned target, unsigned mode, unsigned top)
{
    if (mode == 1) {
        if (target > top) return NEVER;
        if (tar > top) return 0x10000u - tar + target;
        return target > tar ? target - tar : top - tar + 1 + target;
    }
    unsigned d = (target - tar) & 0xFFFF;
    return d ? d : 0x10000u;
}

static unsigned count(unsigned tar, uint64_t clocks, unsigned mode, unsigned top)
{
    if (mode == 1 && tar <= top) return (unsigned)((tar + clocks) % (top + 1));
    return (unsigned)((tar + clocks) & 0xFFFF);
}

/* Let aclk_ticks pass from start_ticks: the timer counts, OUT1 triggers conversions,
 * flags are set, and each request is taken at its own tick. Returns the new time. */
HIL_HIDDEN uint64_t periph_advance(uint64_t aclk_ticks, uint64_t start_ticks)
{
    uint64_t done = 0;
    for (;;) {
        uint16_t ctl = reg16(A_TACTL), top = reg16(A_TACCR0);
        unsigned mode = (ctl >> 4) & 3, div = 1u << ((ctl >> 6) & 3);
        if (((ctl >> 8) & 3) != 1 || (mode != 1 && mode != 2) || (mode == 1 && top == 0)) break;
        uint64_t left = aclk_ticks - done, clocks = (prescale_ticks + left) / div;
        unsigned tar = reg16(A_TAR);
        uint64_t d0 = distance(tar, top, mode, top), d1 = distance(tar, reg16(A_TACCR1), mode, top);
        uint64_t d2 = distance(tar, reg16(A_TACCR2), mode, top), dz = distance(tar, 0, mode, top);
        uint64_t step = d0 < d1 ? d0 : d1;
        step = step < d2 ? step : d2;
        step = step < dz ? step : dz;
        if (step > clocks) {
            set16(A_TAR, (uint16_t)count(tar, clocks, mode, top));
            prescale_ticks = (prescale_ticks + left) % div;
            break;
        }
        done += step * div - prescale_ticks;
        prescale_ticks = 0;
        set16(A_TAR, (uint16_t)count(tar, step, mode, top));
        int before = out1;
        out1 = out1_after(out1, (reg16(A_TACCTL1) >> 5) & 7, step == d1, step == d0);
        static const unsigned cctl[3] = {A_TACCTL0, A_TACCTL1, A_TACCTL2};
        const uint64_t dist[3] = {d0, d1, d2};
        for (int k = 0; k < 3; k++)
            if (step == dist[k] && !(reg16(cctl[k]) & B_CAP)) set16(cctl[k], reg16(cctl[k]) | B_CCIFG);
        if (step == dz) set16(A_TACTL, reg16(A_TACTL) | B_TAIFG);
        memcpy(shadow + A_TACTL, (const void *)(__hil_sfr + A_TACTL), 0x18);
        hil_set_now(start_ticks + done);
        if (out1 && !before && ((reg16(A_ADC12CTL1) >> 10) & 3) == 1) adc_trigger();
        cpu_take_interrupts();
    }
    return start_ticks + aclk_ticks;
}

/* ---- USART0 (mcu/usart.py) ----------------------------------------------------------- */
HIL_HIDDEN void periph_rx(uint8_t byte)
{
    if (!(reg8(A_ME1) & B_URXE0) || (reg8(A_U0CTL) & B_SWRST)) return;   /* receiver off */
    if (reg8(A_IFG1) & B_URXIFG0) set8(A_U0RCTL, reg8(A_U0RCTL) | B_OE | B_RXERR);   /* overrun */
    set8(A_U0RXBUF, byte);
    set8(A_IFG1, reg8(A_IFG1) | B_URXIFG0);
    shadow[A_U0RXBUF] = byte;
    shadow[A_IFG1] = reg8(A_IFG1);
    shadow[A_U0RCTL] = reg8(A_U0RCTL);
    hil_io_count++;
}

/* ---- register accesses ---------------------------------------------------------------- */
static void multiply(void)
{
    uint16_t op1 = reg16(mpy_op1_addr), op2 = reg16(A_OP2);
    uint32_t res = (uint32_t)reg16(A_RESHI) << 16 | reg16(A_RESLO);
    uint16_t sumext = 0;
    if (mpy_op1_addr == A_MPY) {
        res = (uint32_t)op1 * op2;
    } else if (mpy_op1_addr == A_MPYS) {
        int32_t p = (int32_t)(int16_t)op1 * (int16_t)op2;
        res = (uint32_t)p;
        sumext = p < 0 ? 0xFFFF : 0;
    } else if (mpy_op1_addr == A_MAC) {
        uint64_t sum = (uint64_t)res + (uint32_t)op1 * op2;
        res = (uint32_t)sum;
        sumext = (uint16_t)(sum >> 32);
    } else {
        int32_t p = (int32_t)(int16_t)op1 * (int16_t)op2;
        res = (uint32_t)((int32_t)res + p);
        sumext = (int32_t)res < 0 ? 0xFFFF : 0;
    }
    set16(A_RESLO, (uint16_t)res);
    set16(A_RESHI, (uint16_t)(res >> 16));
    set16(A_SUMEXT, sumext);
}

HIL_HIDDEN void periph_after_write(unsigned a, unsigned size)
{
    unsigned base = a >= 0x100 ? a & ~1u : a;
    hil_io_count++;
    switch (base) {
    case A_U0TXBUF:
        hil_event(EV_TX0, reg8(a), 0);
        set8(A_IFG1, reg8(A_IFG1) | B_UTXIFG0);     /* sent at once: the buffer is empty again */
        break;
    case A_U1TXBUF:
        hil_event(EV_SPI, reg8(A_P5OUT), reg8(a));  /* what the DAC7512 whose SYNC is low sees */
        set8(A_IFG2, reg8(A_IFG2) | B_UTXIFG1);
        break;
    case A_P5OUT:
        if (reg8(a) != shadow[a]) hil_event(EV_P5, reg8(a), 0);   /* the DAC7512 SYNC lines */
        break;
    case A_U0RXBUF: case A_U1RXBUF:
    case A_P1IN: case A_P2IN: case A_P3IN: case A_P4IN: case A_P5IN: case A_P6IN:
        set8(a, shadow[a]);                         /* read-only */
        break;
    case A_P1IES: case A_P2IES: {
        uint8_t old = shadow[a], value = reg8(a), in = reg8(a - 4);
        uint8_t up = (uint8_t)(value & ~old), down = (uint8_t)(old & ~value);
        set8(a - 1, (uint8_t)(reg8(a - 1) | (up & ~in) | (down & in)));   /* SLAU049F 9.2.6 */
        break;
    }
    case A_ADC12CTL0: {
        uint16_t old = (uint16_t)(shadow[base] | shadow[base + 1] << 8), value = reg16(base);
        if ((value & B_ENC) && !(old & B_ENC)) adc_armed = 1;
        if ((value & B_ADC12SC) && ((reg16(A_ADC12CTL1) >> 10) & 3) == 0) {
            adc_armed = 1;
            adc_trigger();
            set16(base, (uint16_t)(reg16(base) & ~B_ADC12SC));
        }
        break;
    }
    case A_TACTL:
        if (reg16(base) & B_TACLR) {
            set16(A_TAR, 0);
            prescale_ticks = 0;
            set16(base, (uint16_t)(reg16(base) & ~B_TACLR));
        }
        break;
    case A_MPY: case A_MPYS: case A_MAC: case A_MACS:
        mpy_op1_addr = base;
        break;
    case A_OP2:
        multiply();
        break;
    case A_WDTCTL: {
        uint16_t value = reg16(base);
        if ((value >> 8) != 0x5A)
            hil_finding("watchdog-password in the firmware: WDTCTL = 0x%04x written without WDTPW "
                        "(on the chip a PUC; the bench carries on)", value);
        set16(base, (uint16_t)(0x6900 | (value & 0xFF)));
        break;
    }
    default:
        break;
    }
    int port = port_of(base);
    if (port) update_in(port);
    for (unsigned k = base; k < a + size && k < HIL_SFR_BYTES; k++) shadow[k] = reg8(k);
    if (port) shadow[port_in[port]] = reg8(port_in[port]);
}

static void clear(unsigned a, uint16_t mask, int wide)
{
    uint16_t value = wide ? reg16(a) : reg8(a);
    if (!(value & mask)) return;
    value = (uint16_t)(value & ~mask);
    if (wide) set16(a, value); else set8(a, (uint8_t)value);
    shadow[a] = reg8(a);
    if (wide) shadow[a + 1] = reg8(a + 1);
    hil_io_count++;
}

/* The highest-priority enabled interrupt of Timer_A's TAIV (2 CCR1, 4 CCR2, 10 TAIFG). */
static uint16_t taiv(int take)
{
    static const struct { unsigned reg; uint16_t flag, enable, value; } src[3] = {
        {A_TACCTL1, B_CCIFG, B_CCIE, 2}, {A_TACCTL2, B_CCIFG, B_CCIE, 4}, {A_TACTL, B_TAIFG, B_TAIE, 10}};
    for (int k = 0; k < 3; k++) {
        uint16_t r = reg16(src[k].reg);
        if ((r & src[k].flag) && (r & src[k].enable)) {
            if (take) clear(src[k].reg, src[k].flag, 1);
            return src[k].value;
        }
    }
    return 0;
}

HIL_HIDDEN void periph_before_read(unsigned a, unsigned size)
{
    (void)size;
    unsigned base = a >= 0x100 ? a & ~1u : a;
    if (base == A_U0RXBUF) clear(A_IFG1, B_URXIFG0, 0);
    else if (base == A_U1RXBUF) clear(A_IFG2, B_URXIFG1, 0);
    else if (base >= A_ADC12MEM0 && base < A_ADC12MEM0 + 32) clear(A_ADC12IFG, (uint16_t)(1u << ((base - A_ADC12MEM0) / 2)), 1);
    else if (base == A_TAIV) set16(A_TAIV, taiv(1));
    else if (base == A_ADC12IV) {
        uint16_t pending = reg16(A_ADC12IFG) & reg16(A_ADC12IE), value = 0;
        for (unsigned x = 0; x < 16 && !value; x++)
            if (pending & (1u << x)) value = (uint16_t)(6 + 2 * x);
        set16(A_ADC12IV, value);
    }
}

/* ---- interrupt requests ----------------------------------------------------------------- */
HIL_HIDDEN int periph_pending_vector(void)
{
    uint8_t ifg1 = reg8(A_IFG1), ie1 = reg8(A_IE1), ifg2 = reg8(A_IFG2), ie2 = reg8(A_IE2);
    if (ifg1 & ie1 & B_URXIFG0) return V_UART0RX;
    if (ifg1 & ie1 & B_UTXIFG0) return V_UART0TX;
    if (reg16(A_ADC12IFG) & reg16(A_ADC12IE)) return V_ADC12;
    uint16_t c0 = reg16(A_TACCTL0);
    if ((c0 & B_CCIFG) && (c0 & B_CCIE)) return V_TIMERA0;
    if (taiv(0)) return V_TIMERA1;
    if (reg8(A_P1IFG) & reg8(A_P1IE)) return V_PORT1;
    if (ifg2 & ie2 & B_URXIFG1) return V_UART1RX;
    if (ifg2 & ie2 & B_UTXIFG1) return V_UART1TX;
    if (reg8(A_P2IFG) & reg8(A_P2IE)) return V_PORT2;
    return -1;
}

/* Single-source flags are reset when their interrupt is serviced (SLAU049F 13.2.6,
 * 11.2.6); multi-source ones (ADC12, TAIV, ports) are the ISR's to clear. */
HIL_HIDDEN void periph_serviced(int vector)
{
    if (vector == V_UART0RX) clear(A_IFG1, B_URXIFG0, 0);
    else if (vector == V_UART0TX) clear(A_IFG1, B_UTXIFG0, 0);
    else if (vector == V_UART1RX) clear(A_IFG2, B_URXIFG1, 0);
    else if (vector == V_UART1TX) clear(A_IFG2, B_UTXIFG1, 0);
    else if (vector == V_TIMERA0) clear(A_TACCTL0, B_CCIFG, 1);
}

HIL_HIDDEN void periph_reset(void)
{
    memset((void *)__hil_sfr, 0, HIL_SFR_BYTES);
    for (size_t k = 0; k < sizeof hil_registers / sizeof hil_registers[0]; k++) {
        if (hil_registers[k].width == 16) set16(hil_registers[k].address, hil_registers[k].reset);
        else set8(hil_registers[k].address, (uint8_t)hil_registers[k].reset);
    }
    memcpy(shadow, (const void *)__hil_sfr, HIL_SFR_BYTES);
    for (int p = 1; p <= 6; p++) update_in(p);      /* the pins keep what drives them */
    pending_addr = -1;
    adc_armed = 0;
    out1 = 0;
    prescale_ticks = 0;
    mpy_op1_addr = A_MPY;
}

/* ---- the calls the build puts before memory accesses (-fsanitize=thread) --------------- */
static inline void flush(void)
{
    if (pending_addr >= 0) {
        int a = pending_addr;
        pending_addr = -1;
        periph_after_write((unsigned)a, pending_size);
    }
}

HIL_HIDDEN void periph_flush(void) { flush(); }

/* Every access is looked at, not only those gcc marks volatile: at -O2 gcc 12 passes
 * some volatile register accesses to the plain hooks. The test is one subtraction. */
#define IN_SFR(p) ((uintptr_t)(p) - (uintptr_t)__hil_sfr < HIL_SFR_BYTES)
static inline void on_read(void *p, unsigned n)
{
    flush();
    if (IN_SFR(p)) periph_before_read((unsigned)((uintptr_t)p - (uintptr_t)__hil_sfr), n);
}

static inline void on_write(void *p, unsigned n)
{
    flush();
    if (IN_SFR(p)) { pending_addr = (int)((uintptr_t)p - (uintptr_t)__hil_sfr); pending_size = n; }
}

#define HOOKS(n) \
    HIL_HIDDEN void __tsan_volatile_read##n(void *p) { on_read(p, n); } \
    HIL_HIDDEN void __tsan_unaligned_volatile_read##n(void *p) { on_read(p, n); } \
    HIL_HIDDEN void __tsan_read##n(void *p) { on_read(p, n); } \
    HIL_HIDDEN void __tsan_unaligned_read##n(void *p) { on_read(p, n); } \
    HIL_HIDDEN void __tsan_volatile_write##n(void *p) { on_write(p, n); } \
    HIL_HIDDEN void __tsan_unaligned_volatile_write##n(void *p) { on_write(p, n); } \
    HIL_HIDDEN void __tsan_write##n(void *p) { on_write(p, n); } \
    HIL_HIDDEN void __tsan_unaligned_write##n(void *p) { on_write(p, n); }
HOOKS(1) HOOKS(2) HOOKS(4) HOOKS(8) HOOKS(16)
HIL_HIDDEN void __tsan_read_range(void *p, size_t n) { on_read(p, (unsigned)n); }
HIL_HIDDEN void __tsan_write_range(void *p, size_t n) { on_write(p, (unsigned)n); }
/* gcov's counters with -fprofile-update=atomic (a coverage build), through TSan's
 * interface: one thread, so a plain add. */
HIL_HIDDEN uint64_t __tsan_atomic64_fetch_add(volatile uint64_t *p, uint64_t v, int order)
{
    (void)order;
    uint64_t old = *p;
    *p = old + v;
    return old;
}

HIL_HIDDEN uint32_t __tsan_atomic32_fetch_add(volatile uint32_t *p, uint32_t v, int order)
{
    (void)order;
    uint32_t old = *p;
    *p = old + v;
    return old;
}

HIL_HIDDEN void __tsan_init(void) {}
HIL_HIDDEN void __tsan_func_entry(void *p) { (void)p; }
HIL_HIDDEN void __tsan_func_exit(void) {}
HIL_HIDDEN void __tsan_vptr_update(void *p, void *q) { (void)p; (void)q; }

/* ---- registers from outside the firmware ------------------------------------------------ */
/* A register as the firmware would read or write it (the effects included), for tests
 * and tools: the emulated board's registers are plain attributes, these are the same
 * registers here. A request a write raises is not taken (call no firmware). */
void hil_reg_write(unsigned addr, unsigned size, unsigned value)
{
    if (addr + size > HIL_SFR_BYTES) return;
    flush();
    if (size == 2) set16(addr, (uint16_t)value); else set8(addr, (uint8_t)value);
    periph_after_write(addr, size);
}

unsigned hil_reg_read(unsigned addr, unsigned size)
{
    if (addr + size > HIL_SFR_BYTES) return 0;
    flush();
    periph_before_read(addr, size);
    return size == 2 ? reg16(addr) : reg8(addr);
}

/* Timer A's OUT1 level (no register holds it). */
int hil_timer_out1(void) { return out1; }
