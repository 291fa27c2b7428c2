/* string.h for the native board (16-bit size_t). */
#ifndef __HIL_STRING_H
#define __HIL_STRING_H
#include <stddef.h>
void *memcpy(void *, const void *, size_t) __asm__("__hil_memcpy");
void *memmove(void *, const void *, size_t) __asm__("__hil_memmove");
void *memset(void *, int, size_t) __asm__("__hil_memset");
int memcmp(const void *, const void *, size_t) __asm__("__hil_memcmp");
void *memchr(const void *, int, size_t) __asm__("__hil_memchr");
size_t strlen(const char *) __asm__("__hil_strlen");
char *strcpy(char *, const char *) __asm__("__hil_strcpy");
char *strncpy(char *, const char *, size_t) __asm__("__hil_strncpy");
char *strcat(char *, const char *) __asm__("__hil_strcat");
char *strncat(char *, const char *, size_t) __asm__("__hil_strncat");
int strcmp(const char *, const char *) __asm__("__hil_strcmp");
int strncmp(const char *, const char *, size_t) __asm__("__hil_strncmp");
char *strchr(const char *, int) __asm__("__hil_strchr");
char *strrchr(const char *, int) __asm__("__hil_strrchr");
char *strstr(const char *, const char *) __asm__("__hil_strstr");
#endif
