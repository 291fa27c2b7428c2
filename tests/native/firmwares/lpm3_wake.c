/* RX wake from LPM3: main sleeps in LPM3; the RX interrupt keeps the byte and clears
 * the low-power bits of the SR it returns to, so main wakes, sends the byte plus one and
 * sleeps again. Expected: for each byte b received, main (at the next barrier's main
 * pass, not in the interrupt) sends b + 1; while asleep, main does nothing. */
#include <msp430x14x.h>

volatile unsigned char got;
volatile unsigned int wakes;

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    UTCTL0 = SSEL0;
    UBR00 = 0x03;
    UMCTL0 = 0x4A;
    IE1 |= URXIE0;
    for (;;) {
        __bis_SR_register(LPM3_bits + GIE);   /* sleep until an interrupt wakes us */
        wakes++;
        while (!(IFG1 & UTXIFG0));
        TXBUF0 = (unsigned char)(got + 1);
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void wake_rx(void)
{
    got = RXBUF0;
    __bic_SR_register_on_exit(LPM3_bits);
}
