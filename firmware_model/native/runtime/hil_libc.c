/* The C library as the firmware's compiler has it (docs/native-board.md, "Numeric
 * model"): int is 16 bits, long 32, double and float both IEEE binary32.
 *
 * The firmware's headers (firmware_model/native/include) declare each function under
 * its C name with an assembler label naming the one here, so that these never clash
 * with the host's C library, which they use. Same rules as the emulated board's
 * firmware_model/ctypes16.py: a math function is the float nearest the exact result
 * (computed in double, rounded once), atof rounds the text once (strtof), atoi wraps
 * to 16 bits.
 */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hil_native.h"

#define F1(name, f) HIL_HIDDEN float __hil_##name(float x) { return (float)f((double)x); }
#define F2(name, f) HIL_HIDDEN float __hil_##name(float x, float y) { return (float)f((double)x, (double)y); }
F1(sinf, sin) F1(cosf, cos) F1(tanf, tan) F1(asinf, asin) F1(acosf, acos) F1(atanf, atan)
F1(sinhf, sinh) F1(coshf, cosh) F1(tanhf, tanh) F1(expf, exp) F1(logf, log) F1(log10f, log10)
F1(sqrtf, sqrt) F1(fabsf, fabs) F1(floorf, floor) F1(ceilf, ceil)
F2(atan2f, atan2) F2(fmodf, fmod)
/* pow with a NaN operand gives that NaN, its sign kept (C99 Annex F, and the emulated
 * board's ctypes16.c_pow); the host's libm may return a NaN of the other sign. */
HIL_HIDDEN float __hil_powf(float x, float y)
{
    if (isnan(x) && y != 0.0f) return x;
    if (isnan(y) && x != 1.0f) return y;
    return (float)pow((double)x, (double)y);
}
HIL_HIDDEN float __hil_ldexpf(float x, int16_t e) { return (float)ldexp((double)x, e); }
HIL_HIDDEN float __hil_frexpf(float x, int16_t *e) { int k; float m = (float)frexp((double)x, &k); *e = (int16_t)k; return m; }
HIL_HIDDEN float __hil_modff(float x, float *ip) { double i; float f = (float)modf((double)x, &i); *ip = (float)i; return f; }

/* ---- stdlib ------------------------------------------------------------------------ */
static uint64_t strtol_wrapped(const char *s, char **end)
{
    const char *p = s;
    while (isspace((unsigned char)*p)) p++;
    int negative = *p == '-';
    if (*p == '-' || *p == '+') p++;
    uint64_t v = 0;
    const char *digits = p;
    while (*p >= '0' && *p <= '9') v = v * 10 + (uint64_t)(*p++ - '0');
    if (end) *end = (char *)(p == digits ? s : p);
    return negative ? (uint64_t)0 - v : v;
}

HIL_HIDDEN int16_t __hil_atoi(const char *s) { return (int16_t)strtol_wrapped(s, NULL); }
HIL_HIDDEN int32_t __hil_atol(const char *s) { return (int32_t)strtol_wrapped(s, NULL); }
HIL_HIDDEN float __hil_atof(const char *s) { return strtof(s, NULL); }
HIL_HIDDEN float __hil_strtod(const char *s, char **end) { return strtof(s, end); }
HIL_HIDDEN int32_t __hil_strtol(const char *s, char **end, int16_t base) { return (int32_t)strtol(s, end, base); }
HIL_HIDDEN uint32_t __hil_strtoul(const char *s, char **end, int16_t base) { return (uint32_t)strtoul(s, end, base); }
HIL_HIDDEN int16_t __hil_abs(int16_t x) { return (int16_t)(x < 0 ? -x : x); }
HIL_HIDDEN int32_t __hil_labs(int32_t x) { return x < 0 ? -x : x; }

/* rand: the C standard's example generator, RAND_MAX 32767 (a 16-bit int's). */
static uint32_t next_rand = 1;
HIL_HIDDEN int16_t __hil_rand(void) { next_rand = next_rand * 1103515245u + 12345u; return (int16_t)((next_rand >> 16) & 0x7FFF); }
HIL_HIDDEN void __hil_srand(uint16_t seed) { next_rand = seed; }
HIL_HIDDEN void *__hil_malloc(uint16_t n) { return malloc(n); }
HIL_HIDDEN void *__hil_calloc(uint16_t n, uint16_t size) { return calloc(n, size); }
HIL_HIDDEN void __hil_free(void *p) { free(p); }

/* ---- string ------------------------------------------------------------------------ */
HIL_HIDDEN void *__hil_memcpy(void *d, const void *s, uint16_t n) { return memcpy(d, s, n); }
HIL_HIDDEN void *__hil_memmove(void *d, const void *s, uint16_t n) { return memmove(d, s, n); }
HIL_HIDDEN void *__hil_memset(void *d, int16_t c, uint16_t n) { return memset(d, c, n); }
HIL_HIDDEN int16_t __hil_memcmp(const void *a, const void *b, uint16_t n) { return (int16_t)memcmp(a, b, n); }
HIL_HIDDEN void *__hil_memchr(const void *s, int16_t c, uint16_t n) { return memchr(s, c, n); }
HIL_HIDDEN uint16_t __hil_strlen(const char *s) { return (uint16_t)strlen(s); }
HIL_HIDDEN char *__hil_strcpy(char *d, const char *s) { return strcpy(d, s); }
HIL_HIDDEN char *__hil_strncpy(char *d, const char *s, uint16_t n) { return strncpy(d, s, n); }
HIL_HIDDEN char *__hil_strcat(char *d, const char *s) { return strcat(d, s); }
HIL_HIDDEN char *__hil_strncat(char *d, const char *s, uint16_t n) { return strncat(d, s, n); }
HIL_HIDDEN int16_t __hil_strcmp(const char *a, const char *b) { int r = strcmp(a, b); return (int16_t)(r < 0 ? -1 : r > 0); }
HIL_HIDDEN int16_t __hil_strncmp(const char *a, const char *b, uint16_t n) { int r = strncmp(a, b, n); return (int16_t)(r < 0 ? -1 : r > 0); }
HIL_HIDDEN char *__hil_strchr(const char *s, int16_t c) { return strchr(s, c); }
HIL_HIDDEN char *__hil_strrchr(const char *s, int16_t c) { return strrchr(s, c); }
HIL_HIDDEN char *__hil_strstr(const char *s, const char *t) { return strstr(s, t); }

/* ---- ctype --------------------------------------------------------------------------- */
#define CT(name) HIL_HIDDEN int16_t __hil_##name(int16_t c) { return (int16_t)(c >= 0 && c < 256 && name(c) ? 1 : 0); }
CT(isdigit) CT(isspace) CT(isalpha) CT(isalnum) CT(isupper) CT(islower) CT(isxdigit) CT(isprint)
CT(ispunct) CT(iscntrl)
HIL_HIDDEN int16_t __hil_toupper(int16_t c) { return (int16_t)(c >= 0 && c < 256 ? toupper(c) : c); }
HIL_HIDDEN int16_t __hil_tolower(int16_t c) { return (int16_t)(c >= 0 && c < 256 ? tolower(c) : c); }

/* ---- stdio: formats read with the target's sizes ------------------------------------ */
/* A conversion's length modifier as the host must read the argument: the firmware's
 * long is the host's int ("l" dropped), its long double a (promoted) float ("L"
 * dropped); "ll" stays (both 64 bits). Everything else passes as written. */
static void host_format(const char *fmt, char *out, size_t cap)
{
    size_t o = 0;
    for (const char *p = fmt; *p && o + 2 < cap; p++) {
        out[o++] = *p;
        if (*p != '%') continue;
        if (p[1] == '%') { out[o++] = *++p; continue; }
        while (p[1] && strchr("-+ #0123456789.*", p[1]) && o + 2 < cap) out[o++] = *++p;
        if (p[1] == 'l' && p[2] == 'l') { out[o++] = *++p; out[o++] = *++p; }
        else if (p[1] == 'l' || p[1] == 'L') p++;
    }
    out[o] = 0;
}

HIL_HIDDEN int16_t __hil_vsnprintf(char *s, uint16_t n, const char *fmt, va_list ap)
{
    char host[1024];
    host_format(fmt, host, sizeof host);
    return (int16_t)vsnprintf(s, n, host, ap);
}

HIL_HIDDEN int16_t __hil_snprintf(char *s, uint16_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int16_t r = __hil_vsnprintf(s, n, fmt, ap);
    va_end(ap);
    return r;
}

HIL_HIDDEN int16_t __hil_vsprintf(char *s, const char *fmt, va_list ap)
{
    char host[1024];
    host_format(fmt, host, sizeof host);
    return (int16_t)vsprintf(s, host, ap);
}

HIL_HIDDEN int16_t __hil_sprintf(char *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int16_t r = __hil_vsprintf(s, fmt, ap);
    va_end(ap);
    return r;
}

/* printf and puts: a board has no console; the text goes to the board's stderr
 * (board-stderr.log in a run directory). */
HIL_HIDDEN int16_t __hil_printf(const char *fmt, ...)
{
    char host[1024];
    host_format(fmt, host, sizeof host);
    va_list ap;
    va_start(ap, fmt);
    int r = vfprintf(stderr, host, ap);
    va_end(ap);
    return (int16_t)r;
}

HIL_HIDDEN int16_t __hil_puts(const char *s) { return (int16_t)(fputs(s, stderr) < 0 ? -1 : fputc('\n', stderr)); }
HIL_HIDDEN int16_t __hil_putchar(int16_t c) { return (int16_t)fputc(c, stderr); }
