/* Port 2 interrupts: P2.0 is an input whose falling edge is selected (P2IES.0 = 1); the
 * PORT2 interrupt sends 'L' or 'H' by the pin's level, then selects the other edge and
 * clears its flag. Expected (SLAU049F 9.2.6): a rising edge with the falling one selected
 * sets no flag; low after high sends 'L', high again then sends 'H'. */
#include <msp430x14x.h>

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0;
    UCTL0 = CHAR;
    P2DIR &= ~BIT0;
    P2IES |= BIT0;
    P2IFG = 0;
    P2IE |= BIT0;
    _EINT();
    for (;;) {
    }
}

#pragma vector=PORT2_VECTOR
__interrupt void pilot_line(void)
{
    unsigned char high = P2IN & BIT0;
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = high ? 'H' : 'L';
    if (high) P2IES |= BIT0; else P2IES &= ~BIT0;
    P2IFG &= ~BIT0;
}
