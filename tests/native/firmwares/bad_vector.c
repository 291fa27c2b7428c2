/* An ISR for a vector the F149 lacks (USCI is on the F2xx): refused, naming it. */
#include <msp430x14x.h>
void main(void) { for (;;) { } }
#pragma vector=USCIAB0RX_VECTOR
__interrupt void usci_rx(void) { }
