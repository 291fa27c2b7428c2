/* stdio.h for the native board: formatting as the target reads its arguments; printf
 * and puts write to the board's stderr. */
#ifndef __HIL_STDIO_H
#define __HIL_STDIO_H
#include <stddef.h>
#include <stdarg.h>
#define EOF (-1)
int snprintf(char *, size_t, const char *, ...) __asm__("__hil_snprintf");
int sprintf(char *, const char *, ...) __asm__("__hil_sprintf");
int vsnprintf(char *, size_t, const char *, va_list) __asm__("__hil_vsnprintf");
int vsprintf(char *, const char *, va_list) __asm__("__hil_vsprintf");
int printf(const char *, ...) __asm__("__hil_printf");
int puts(const char *) __asm__("__hil_puts");
int putchar(int) __asm__("__hil_putchar");
#endif
