/* An interrupt that never returns: on 'H' the RX interrupt loops for ever; any other
 * byte is echoed. Expected: bytes before 'H' echoed, then an endless-loop finding naming
 * stuck_rx, the board hung (later bytes not echoed) until a reset. */
#include <msp430x14x.h>

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    IE1 |= URXIE0;
    _EINT();
    for (;;) {
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void stuck_rx(void)
{
    unsigned char c = RXBUF0;
    if (c == 'H')
        for (;;) {
        }
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = c;
}
