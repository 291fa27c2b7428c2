/* stdint.h for the native board: the MSP430's widths. */
#ifndef __HIL_STDINT_H
#define __HIL_STDINT_H
typedef signed char int8_t;
typedef unsigned char uint8_t;
typedef int int16_t;
typedef unsigned int uint16_t;
typedef long int32_t;
typedef unsigned long uint32_t;
typedef long long int64_t;
typedef unsigned long long uint64_t;
typedef long long intptr_t;            /* host pointers are 64 bits (docs/native-board.md) */
typedef unsigned long long uintptr_t;
typedef int8_t int_least8_t; typedef uint8_t uint_least8_t;
typedef int16_t int_least16_t; typedef uint16_t uint_least16_t;
typedef int32_t int_least32_t; typedef uint32_t uint_least32_t;
typedef int16_t int_fast8_t; typedef uint16_t uint_fast8_t;
typedef int16_t int_fast16_t; typedef uint16_t uint_fast16_t;
typedef int32_t int_fast32_t; typedef uint32_t uint_fast32_t;
typedef int64_t intmax_t; typedef uint64_t uintmax_t;
#define INT8_MIN (-128)
#define INT8_MAX 127
#define UINT8_MAX 255
#define INT16_MIN (-32767 - 1)
#define INT16_MAX 32767
#define UINT16_MAX 65535u
#define INT32_MIN (-2147483647L - 1)
#define INT32_MAX 2147483647L
#define UINT32_MAX 4294967295uL
#define INT64_MAX 9223372036854775807LL
#define INT64_MIN (-9223372036854775807LL - 1)
#define UINT64_MAX 18446744073709551615uLL
#define INT8_C(x) (x)
#define UINT8_C(x) (x##u)
#define INT16_C(x) (x)
#define UINT16_C(x) (x##u)
#define INT32_C(x) (x##L)
#define UINT32_C(x) (x##uL)
#endif
