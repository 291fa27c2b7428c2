/* Nested enable and disable: main keeps interrupts off while it waits (polling) for a
 * byte; a Timer A CCR0 request and the byte's RX request are both pending when it turns
 * them on. The RX interrupt (higher priority, 0xFFF2 against 0xFFEC) runs first, sends
 * 'R', enables interrupts inside itself: the pending timer interrupt nests there and
 * sends 'T'; then the RX interrupt ends with 'r'. Main then sends 'M'.
 * Expected on uart0: "RTrM". msp430-gcc's attribute form declares the ISRs here. */
#include <msp430.h>

static void send(unsigned char c)
{
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = c;
}

int main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    IE1 |= URXIE0;
    TACCR0 = 50;
    TACCTL0 = CCIE;
    TACTL = TASSEL_1 + MC_1;
    __disable_interrupt();
    while (!(IFG1 & URXIFG0));     /* a byte is waiting, and (by then) the timer too */
    TACTL = TASSEL_1;              /* stop the timer: its one request stays pending */
    __enable_interrupt();
    send('M');
    for (;;) {
    }
}

void __attribute__((interrupt(USART0RX_VECTOR))) rx_first(void)
{
    (void)RXBUF0;
    send('R');
    __enable_interrupt();          /* nesting: the pending timer request is taken here */
    send('r');
}

void __attribute__((interrupt(TIMERA0_VECTOR))) timer_nested(void)
{
    send('T');
}
