/* The target's numeric model: sizes of int, long, double; 16-bit wrap of an int; a
 * float constant; atoi's 16-bit result; printf of a long. On 'W' the RX interrupt sends
 * them as text. Expected (IAR EW430 defaults): "2 4 4 4 -32768 1 -25536 123456 0.1\n" */
#include <msp430x14x.h>
#include <stdio.h>
#include <stdlib.h>

char text[64];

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
__interrupt void widths_rx(void)
{
    int big = 32767;
    long wide = 123456;
    double third = 0.1;
    char *p;
    if (RXBUF0 != 'W')
        return;
    big = big + 1;
    snprintf(text, sizeof text, "%d %d %d %d %d %d %d %ld %.1f\n", (int)sizeof(int), (int)sizeof(long),
             (int)sizeof(double), (int)sizeof(float), big, third == 0.1f, atoi("40000"), wide, third);
    for (p = text; *p; p++) {
        while (!(IFG1 & UTXIFG0));
        TXBUF0 = *p;
    }
}
