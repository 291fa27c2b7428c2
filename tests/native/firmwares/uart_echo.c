/* UART echo: each byte received on UART0 is sent back at once from the RX interrupt.
 * Expected: uart0 TX carries exactly the bytes of uart0 RX, in order. */
#include <msp430x14x.h>

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    P3SEL |= 0x30;                 /* P3.4/P3.5: UTXD0/URXD0 */
    ME1 |= UTXE0 + URXE0;
    UCTL0 |= CHAR;
    UTCTL0 |= SSEL0;
    UBR00 = 0x03;
    UBR10 = 0x00;
    UMCTL0 = 0x4A;
    UCTL0 &= ~SWRST;
    IE1 |= URXIE0;
    _EINT();
    for (;;) {
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void echo_rx(void)
{
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = RXBUF0;
}
