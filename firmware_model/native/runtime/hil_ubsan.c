/* UndefinedBehaviorSanitizer's handlers for a build with --sanitize: each report is a
 * finding (an io E line) with the firmware function, file and line, and the firmware
 * carries on, as the emulated board's findings do.
 *
 * The handlers take gcc's descriptors: every one starts with the source location,
 * types are a kind, an info word (for floats the width in bits) and a quoted name.
 * Kinds are named as the emulated board names the same events (docs/firmware-model.md)
 * where there is one: nan-to-int, float-to-int-range, zero-division, int-overflow.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hil_native.h"

struct location { const char *file; uint32_t line, column; };
struct type { uint16_t kind, info; char name[]; };

static const char *function_here(void *pc)
{
    const char *name = hil_function_at((uintptr_t)pc);
    return name ? name : "the firmware";
}

/* A value as the handler receives it: inline when it fits a pointer, else by address. */
static void value_text(const struct type *t, uintptr_t handle, char *out, size_t cap)
{
    if (t->kind == 1) {           /* float */
        double v;
        if (t->info == 32) { float f; uint32_t bits = (uint32_t)handle; memcpy(&f, &bits, 4); v = f; }
        else if (t->info == 64) memcpy(&v, &handle, 8);
        else v = (double)*(const long double *)handle;
        snprintf(out, cap, "%g", v);
    } else if (t->kind == 0) {    /* integer: info bit 0 signed, info >> 1 = log2 of the width */
        unsigned bits = 1u << (t->info >> 1);
        uint64_t raw = bits <= 64 ? (uint64_t)handle : *(const uint64_t *)handle;
        if (bits < 64) raw &= (1ull << bits) - 1;
        if ((t->info & 1) && bits < 64 && (raw >> (bits - 1)) & 1) snprintf(out, cap, "%lld", (long long)(raw - (1ull << bits)));
        else if (t->info & 1) snprintf(out, cap, "%lld", (long long)raw);
        else snprintf(out, cap, "%llu", (unsigned long long)raw);
    } else {
        snprintf(out, cap, "?");
    }
}

static int is_nan(const struct type *t, uintptr_t handle)
{
    if (t->kind != 1) return 0;
    if (t->info == 32) { float f; uint32_t bits = (uint32_t)handle; memcpy(&f, &bits, 4); return isnan(f); }
    if (t->info == 64) { double d; memcpy(&d, &handle, 8); return isnan(d); }
    return 0;
}

#define AT(loc) (loc)->file, (loc)->line

struct float_cast_data { struct location loc; const struct type *from, *to; };
HIL_HIDDEN void __ubsan_handle_float_cast_overflow(struct float_cast_data *d, uintptr_t from)
{
    char v[64];
    value_text(d->from, from, v, sizeof v);
    hil_finding("%s in %s: %s %s converted to %s at %s:%u", is_nan(d->from, from) ? "nan-to-int" : "float-to-int-range",
                function_here(__builtin_return_address(0)), d->from->name, v, d->to->name, AT(&d->loc));
}

struct overflow_data { struct location loc; const struct type *type; };
HIL_HIDDEN void __ubsan_handle_divrem_overflow(struct overflow_data *d, uintptr_t lhs, uintptr_t rhs)
{
    char a[64], b[64];
    value_text(d->type, lhs, a, sizeof a);
    value_text(d->type, rhs, b, sizeof b);
    hil_finding("zero-division in %s: %s / %s (%s) at %s:%u", function_here(__builtin_return_address(0)), a, b,
                d->type->name, AT(&d->loc));
}

static void arith(struct overflow_data *d, uintptr_t lhs, uintptr_t rhs, const char *op, void *pc)
{
    char a[64], b[64];
    value_text(d->type, lhs, a, sizeof a);
    value_text(d->type, rhs, b, sizeof b);
    hil_finding("int-overflow in %s: %s %s %s overflows %s at %s:%u", function_here(pc), a, op, b, d->type->name,
                AT(&d->loc));
}

HIL_HIDDEN void __ubsan_handle_add_overflow(struct overflow_data *d, uintptr_t a, uintptr_t b) { arith(d, a, b, "+", __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_sub_overflow(struct overflow_data *d, uintptr_t a, uintptr_t b) { arith(d, a, b, "-", __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_mul_overflow(struct overflow_data *d, uintptr_t a, uintptr_t b) { arith(d, a, b, "*", __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_negate_overflow(struct overflow_data *d, uintptr_t a) { arith(d, 0, a, "-", __builtin_return_address(0)); }

struct bounds_data { struct location loc; const struct type *array, *index; };
HIL_HIDDEN void __ubsan_handle_out_of_bounds(struct bounds_data *d, uintptr_t index)
{
    char i[64];
    value_text(d->index, index, i, sizeof i);
    hil_finding("out-of-bounds in %s: index %s of %s at %s:%u", function_here(__builtin_return_address(0)), i,
                d->array->name, AT(&d->loc));
}

struct shift_data { struct location loc; const struct type *lhs, *rhs; };
HIL_HIDDEN void __ubsan_handle_shift_out_of_bounds(struct shift_data *d, uintptr_t lhs, uintptr_t rhs)
{
    char a[64], b[64];
    value_text(d->lhs, lhs, a, sizeof a);
    value_text(d->rhs, rhs, b, sizeof b);
    hil_finding("shift-out-of-bounds in %s: %s << or >> %s (%s) at %s:%u", function_here(__builtin_return_address(0)),
                a, b, d->lhs->name, AT(&d->loc));
}

struct location_only { struct location loc; };
static void simple(const char *kind, const struct location *loc, void *pc)
{
    hil_finding("%s in %s: at %s:%u", kind, function_here(pc), AT(loc));
}

struct type_mismatch_data { struct location loc; const struct type *type; unsigned char log_alignment, kind; };
HIL_HIDDEN void __ubsan_handle_type_mismatch_v1(struct type_mismatch_data *d, uintptr_t pointer)
{
    const char *fn = function_here(__builtin_return_address(0));
    if (!pointer)
        hil_finding("null-pointer in %s: a null pointer to %s used at %s:%u", fn, d->type->name, AT(&d->loc));
    else if (d->log_alignment && (pointer & ((1u << d->log_alignment) - 1)))
        hil_finding("misaligned-access in %s: pointer %#lx for %s at %s:%u", fn, (unsigned long)pointer,
                    d->type->name, AT(&d->loc));
    else   /* the object-size check: an access beyond the object the pointer points into */
        hil_finding("out-of-bounds in %s: an access to %s beyond its object at %s:%u", fn, d->type->name,
                    AT(&d->loc));
}

HIL_HIDDEN void __ubsan_handle_builtin_unreachable(struct location_only *d) { simple("unreachable", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_missing_return(struct location_only *d) { simple("missing-return", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_vla_bound_not_positive(struct location_only *d, uintptr_t v) { (void)v; simple("vla-bound", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_load_invalid_value(struct location_only *d, uintptr_t v) { (void)v; simple("invalid-value", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_nonnull_arg(struct location_only *d) { simple("null-argument", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_nonnull_return_v1(struct location_only *d, struct location *l) { (void)l; simple("null-return", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_pointer_overflow(struct location_only *d, uintptr_t a, uintptr_t b) { (void)a; (void)b; simple("pointer-overflow", &d->loc, __builtin_return_address(0)); }
HIL_HIDDEN void __ubsan_handle_invalid_builtin(struct location_only *d) { simple("invalid-builtin", &d->loc, __builtin_return_address(0)); }
