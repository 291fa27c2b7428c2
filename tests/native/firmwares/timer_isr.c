/* Timer A interrupts: up mode from ACLK with TACCR0 = 327 (a period of 328 ticks); the
 * CCR0 interrupt (TIMERA0_VECTOR) counts, and the CCR1 interrupt (TIMERA1_VECTOR, read
 * through TAIV) at TAR = 100 counts too. Every 10th CCR0 interrupt sends its count's low
 * byte on UART0, and each CCR1 interrupt sends 'c' if TAIV read 2 (CCR1).
 * Expected (SLAU049F 11.2.3, up mode): EQU0 when TAR counts to TACCR0, i.e. at
 * 327 + 328 k ticks, EQU1 at 100 + 328 k ticks. */
#include <msp430x14x.h>

unsigned int ticks0;

static void send(unsigned char c)
{
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = c;
}

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0;
    UCTL0 = CHAR;
    TACCR0 = 327;
    TACCR1 = 100;
    TACCTL0 = CCIE;
    TACCTL1 = CCIE;
    TACTL = TASSEL_1 + MC_1 + TACLR;
    _EINT();
    for (;;) {
    }
}

#pragma vector=TIMERA0_VECTOR
__interrupt void tick0(void)
{
    ticks0++;
    if (ticks0 % 10 == 0)
        send((unsigned char)ticks0);
}

#pragma vector=TIMERA1_VECTOR
__interrupt void tick1(void)
{
    switch (__even_in_range(TAIV, 10)) {
    case 2:
        send('c');
        break;
    default:
        send('?');
        break;
    }
}
