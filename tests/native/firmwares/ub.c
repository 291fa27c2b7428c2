/* Undefined behaviour for --sanitize: on 'N' a float 0/0 is converted to int (a float
 * divide by zero, then a NaN to int); on 'B' an index past the end of a global array.
 * Expected (with --sanitize): findings zero-division and nan-to-int in convert, and
 * out-of-bounds in overrun, each with this file and its line. */
#include <msp430x14x.h>

volatile float zero;
unsigned char table[4];
volatile int index_past = 4;
int converted;

void convert(void) { converted = (int)(zero / zero); }

void overrun(void) { table[index_past] = 1; }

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
__interrupt void ub_rx(void)
{
    unsigned char c = RXBUF0;
    if (c == 'N')
        convert();
    if (c == 'B')
        overrun();
}
