/* A firmware that crashes: on 'S' the RX interrupt writes through a null pointer
 * (SIGSEGV; so does 'G', the first letter of every NMEA sentence's type after "$GP"),
 * on 'F' it divides by zero (SIGFPE on the host), on 'O' main recurses without end (a
 * stack overflow). Expected: the board process dies by that signal and
 * its stderr names the signal and the firmware function (write_null, divide, recurse). */
#include <msp430x14x.h>

volatile unsigned char command;
volatile int divisor;
int *volatile nowhere;

void write_null(void) { *nowhere = 1; }

int divide(int x) { return x / divisor; }

unsigned int recurse(unsigned int n)
{
    volatile unsigned char pad[64];
    pad[0] = (unsigned char)n;
    return recurse(n + 1) + pad[0];
}

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    IE1 |= URXIE0;
    _EINT();
    for (;;) {
        if (command == 'O')
            recurse(0);
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void crash_rx(void)
{
    command = RXBUF0;
    if (command == 'S' || command == 'G')
        write_null();
    if (command == 'F')
        TXBUF0 = (unsigned char)divide(7);
}
