#ifndef __HIL_CTYPE_H
#define __HIL_CTYPE_H
int isdigit(int) __asm__("__hil_isdigit");
int isspace(int) __asm__("__hil_isspace");
int isalpha(int) __asm__("__hil_isalpha");
int isalnum(int) __asm__("__hil_isalnum");
int isupper(int) __asm__("__hil_isupper");
int islower(int) __asm__("__hil_islower");
int isxdigit(int) __asm__("__hil_isxdigit");
int isprint(int) __asm__("__hil_isprint");
int ispunct(int) __asm__("__hil_ispunct");
int iscntrl(int) __asm__("__hil_iscntrl");
int toupper(int) __asm__("__hil_toupper");
int tolower(int) __asm__("__hil_tolower");
#endif
