/* msp430.h (TI, msp430-gcc): the device header of the part being built, the MSP430F149. */
#include <msp430x14x.h>
