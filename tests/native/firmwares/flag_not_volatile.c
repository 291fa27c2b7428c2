/* A flag set by an interrupt and polled by main, not declared volatile: at O0 main sees
 * it and answers each byte with 'A'; at O2 gcc keeps the flag in a register and main
 * never answers. Expected: `firmware-model native check` reports where O0 and O2 part. */
#include <msp430x14x.h>

int ready;

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    IE1 |= URXIE0;
    _EINT();
    for (;;) {
        if (ready == 1) {
            while (!(IFG1 & UTXIFG0));
            TXBUF0 = 'A';
            ready = 0;
        }
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void flag_rx(void)
{
    if (RXBUF0 == '*')
        ready = 1;
}
