/* What the native board does that the host sees, in the order it happened, and the
 * firmware's function names for findings and crash reports. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hil_native.h"

/* Records: kind byte, then TX0 <byte>, SPI <p5out> <byte>, P5 <value>, or FINDING
 * <length lo> <length hi> <text>. */
static uint8_t *buffer;
static size_t used, capacity;

static uint8_t *room(size_t n)
{
    if (used + n > capacity) {
        size_t want = capacity ? capacity * 2 : 4096;
        while (want < used + n) want *= 2;
        uint8_t *grown = realloc(buffer, want);
        if (grown == NULL) { fputs("native board: out of memory for events\n", stderr); abort(); }
        buffer = grown;
        capacity = want;
    }
    uint8_t *at = buffer + used;
    used += n;
    return at;
}

HIL_HIDDEN void hil_event(int kind, unsigned a, unsigned b)
{
    uint8_t *at = room(kind == EV_SPI ? 3 : 2);
    at[0] = (uint8_t)kind;
    at[1] = (uint8_t)a;
    if (kind == EV_SPI) at[2] = (uint8_t)b;
}

HIL_HIDDEN void hil_finding(const char *fmt, ...)
{
    char text[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    size_t len = (size_t)n < sizeof text ? (size_t)n : sizeof text - 1;
    uint8_t *at = room(3 + len);
    at[0] = EV_FINDING;
    at[1] = (uint8_t)len;
    at[2] = (uint8_t)(len >> 8);
    memcpy(at + 3, text, len);
}

/* The host takes the records: a pointer to them and their length; hil_events_clear()
 * once copied. */
const uint8_t *hil_events(size_t *length)
{
    *length = used;
    return buffer;
}

void hil_events_clear(void) { used = 0; }

/* ---- names of the firmware's functions ------------------------------------------------- */
/* Set by the host from the build's symbol list (static functions included, which the
 * dynamic symbol table lacks): offsets from the library's base, sorted. */
static const uint64_t *sym_offsets;
static const char *const *sym_names;
static size_t sym_count;
static uintptr_t lib_base;

void hil_set_symbols(const uint64_t *offsets, const char *const *names, size_t count)
{
    Dl_info info;
    if (dladdr((void *)hil_set_symbols, &info)) lib_base = (uintptr_t)info.dli_fbase;
    sym_offsets = offsets;
    sym_names = names;
    sym_count = count;
}

/* The firmware function containing pc, or NULL (safe in a signal handler). */
HIL_HIDDEN const char *hil_function_at(uintptr_t pc)
{
    if (!sym_count || pc < lib_base) return NULL;
    uint64_t off = pc - lib_base;
    size_t lo = 0, hi = sym_count;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (sym_offsets[mid] <= off) lo = mid; else hi = mid;
    }
    return sym_offsets[lo] <= off ? sym_names[lo] : NULL;   /* NULL: a runtime function */
}
