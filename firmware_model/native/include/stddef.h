/* stddef.h for the native board: the MSP430's sizes (16-bit int and size_t). */
#ifndef __HIL_STDDEF_H
#define __HIL_STDDEF_H
typedef unsigned int size_t;
typedef int ptrdiff_t;
typedef unsigned int wchar_t;
#define NULL ((void *)0)
#define offsetof(type, member) __builtin_offsetof(type, member)
#endif
