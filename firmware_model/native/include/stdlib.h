/* stdlib.h for the native board (16-bit int, binary32 double). */
#ifndef __HIL_STDLIB_H
#define __HIL_STDLIB_H
#include <stddef.h>
#define RAND_MAX 32767
#define EXIT_SUCCESS 0
#define EXIT_FAILURE 1
int atoi(const char *) __asm__("__hil_atoi");
long atol(const char *) __asm__("__hil_atol");
double atof(const char *) __asm__("__hil_atof");
double strtod(const char *, char **) __asm__("__hil_strtod");
long strtol(const char *, char **, int) __asm__("__hil_strtol");
unsigned long strtoul(const char *, char **, int) __asm__("__hil_strtoul");
int abs(int) __asm__("__hil_abs");
long labs(long) __asm__("__hil_labs");
int rand(void) __asm__("__hil_rand");
void srand(unsigned int) __asm__("__hil_srand");
void *malloc(size_t) __asm__("__hil_malloc");
void *calloc(size_t, size_t) __asm__("__hil_calloc");
void free(void *) __asm__("__hil_free");
void exit(int) __asm__("__hil_exit") __attribute__((noreturn));
void abort(void) __asm__("__hil_abort") __attribute__((noreturn));
#endif
