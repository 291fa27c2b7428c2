/* Intrinsics of IAR EW430 (in430.h, intrinsics.h) and msp430-gcc, for the native board.
 * The status register lives in the board's CPU (firmware_model/native/runtime/hil_cpu.c).
 * The _BIS_SR family returns the status register as it was before the change, as EW430's
 * in430.h of the time declares it; the _IRQ / on_exit forms change the SR the running
 * interrupt returns to. */
#ifndef __HIL_IN430_H
#define __HIL_IN430_H
unsigned short __hil_bis_sr(unsigned short bits);
unsigned short __hil_bic_sr(unsigned short bits);
unsigned short __hil_bis_sr_on_exit(unsigned short bits);
unsigned short __hil_bic_sr_on_exit(unsigned short bits);
unsigned short __hil_get_sr(void);
void __hil_set_interrupt_state(unsigned short state);
void __hil_eint(void);
void __hil_dint(void);
void __hil_nop(void);
void __hil_delay_cycles(unsigned long cycles);
void __hil_low_power_mode(unsigned short bits);

#define __interrupt
#define __monitor
#define __raw
#define __task
#define __no_init
#define __intrinsic
#define __data16
#define __regvar

/* IAR EW430 */
#define __enable_interrupt() __hil_eint()
#define __disable_interrupt() __hil_dint()
#define __no_operation() __hil_nop()
#define __bis_SR_register(x) __hil_bis_sr(x)
#define __bic_SR_register(x) __hil_bic_sr(x)
#define __bis_SR_register_on_exit(x) __hil_bis_sr_on_exit(x)
#define __bic_SR_register_on_exit(x) __hil_bic_sr_on_exit(x)
#define __get_SR_register() __hil_get_sr()
#define __get_SR_register_on_exit() __hil_get_sr()
#define __get_interrupt_state() __hil_get_sr()
#define __set_interrupt_state(s) __hil_set_interrupt_state(s)
#define __delay_cycles(n) __hil_delay_cycles(n)
#define __even_in_range(x, max) (x)
#define __low_power_mode_0() __hil_low_power_mode(0x0010)
#define __low_power_mode_1() __hil_low_power_mode(0x0050)
#define __low_power_mode_2() __hil_low_power_mode(0x0090)
#define __low_power_mode_3() __hil_low_power_mode(0x00D0)
#define __low_power_mode_4() __hil_low_power_mode(0x00F0)
#define __low_power_mode_off_on_exit() __hil_bic_sr_on_exit(0x00F0)
#define _EINT() __hil_eint()
#define _DINT() __hil_dint()
#define _NOP() __hil_nop()
#define _BIS_SR(x) __hil_bis_sr(x)
#define _BIC_SR(x) __hil_bic_sr(x)
#define _BIS_SR_IRQ(x) __hil_bis_sr_on_exit(x)
#define _BIC_SR_IRQ(x) __hil_bic_sr_on_exit(x)
#define _OPC(x)

/* msp430-gcc (its intrinsics, and the older mspgcc spellings) */
#define __eint() __hil_eint()
#define __dint() __hil_dint()
#define __nop() __hil_nop()
#define __bis_status_register(x) __hil_bis_sr(x)
#define __bic_status_register(x) __hil_bic_sr(x)
#define __bis_status_register_on_exit(x) __hil_bis_sr_on_exit(x)
#define __bic_status_register_on_exit(x) __hil_bic_sr_on_exit(x)
#define __read_status_register() __hil_get_sr()
#define __interrupt_vec(vec) __attribute__((interrupt(vec)))
#define _BIS_SR_IRQ_GCC(x) __hil_bis_sr_on_exit(x)
#endif
