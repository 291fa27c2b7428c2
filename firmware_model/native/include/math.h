/* math.h for the native board: double is binary32 (IAR EW430's default), so each
 * function takes and returns a float, the float nearest its exact result. */
#ifndef __HIL_MATH_H
#define __HIL_MATH_H
#define HUGE_VAL (__builtin_huge_valf())
#define HUGE_VALF (__builtin_huge_valf())
#define INFINITY (__builtin_inff())
#define NAN (__builtin_nanf(""))
#define isnan(x) __builtin_isnan(x)
#define isinf(x) __builtin_isinf(x)
#define isfinite(x) __builtin_isfinite(x)
#define signbit(x) __builtin_signbit(x)
#define __HIL_F1(n) double n(double) __asm__("__hil_" #n "f"); float n##f(float) __asm__("__hil_" #n "f");
#define __HIL_F2(n) double n(double, double) __asm__("__hil_" #n "f"); float n##f(float, float) __asm__("__hil_" #n "f");
__HIL_F1(sin) __HIL_F1(cos) __HIL_F1(tan) __HIL_F1(asin) __HIL_F1(acos) __HIL_F1(atan)
__HIL_F1(sinh) __HIL_F1(cosh) __HIL_F1(tanh) __HIL_F1(exp) __HIL_F1(log) __HIL_F1(log10)
__HIL_F1(sqrt) __HIL_F1(fabs) __HIL_F1(floor) __HIL_F1(ceil)
__HIL_F2(atan2) __HIL_F2(pow) __HIL_F2(fmod)
double ldexp(double, int) __asm__("__hil_ldexpf");
double frexp(double, int *) __asm__("__hil_frexpf");
double modf(double, double *) __asm__("__hil_modff");
#endif
