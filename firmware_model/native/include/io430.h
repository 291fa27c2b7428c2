/* io430.h (IAR EW430): the native board has the msp430x14x.h register names only. */
#include <msp430x14x.h>
