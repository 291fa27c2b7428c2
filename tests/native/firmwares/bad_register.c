/* A register the F149 does not have (UCA0CTL1 is a USCI register of the F2xx). */
#include <msp430x14x.h>
void main(void) { UCA0CTL1 = 1; for (;;) { } }
