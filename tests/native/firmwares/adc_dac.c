/* ADC to DAC pass-through: Timer A (ACLK, up mode, TACCR0 = 1638, OUT1 toggle) starts
 * an A0..A3 sequence every 3278 ticks; the ADC12 interrupt sends the A1 code to the
 * DAC7512 on P5.4 as a 16-bit frame (two SPI bytes, high first, SYNC low around them).
 * Expected per conversion: P5OUT 0xef, SPI 0xef hi, SPI 0xef lo, P5OUT 0xff, with
 * code = round(4095 * V(A1) / 3.3) (AVcc reference, SLAU049F 17.2.1). */
#include <msp430x14x.h>

static unsigned int last_code;

void main(void)
{
    WDTCTL = WDTPW + WDTHOLD;
    P5SEL |= 0x0E;
    P5OUT = 0xFF;
    P5DIR |= 0xF0;
    U1CTL = CHAR + SYNC + MM + SWRST;
    U1TCTL = CKPL + SSEL1 + STC;
    U1BR0 = 0x02;
    U1BR1 = 0x00;
    U1MCTL = 0x00;
    ME2 |= USPIE1;
    U1CTL &= ~SWRST;
    P6SEL |= 0x0F;
    ADC12CTL1 = SHS_1 + SHP + CONSEQ_1;
    ADC12MCTL0 = SREF_1 + INCH_0;
    ADC12MCTL1 = INCH_1;
    ADC12MCTL2 = INCH_2;
    ADC12MCTL3 = INCH_3 + EOS;
    ADC12IE = 0x08;
    ADC12CTL0 = SHT0_8 + REF2_5V + REFON + ADC12ON + MSC + ENC;
    TACCTL1 = OUTMOD_4;
    TACCR0 = 1638;
    TACTL = TASSEL_1 + MC_1;
    _EINT();
    for (;;) {
    }
}

#pragma vector=ADC12_VECTOR
__interrupt void adc_done(void)
{
    unsigned int code = ADC12MEM1;
    (void)ADC12MEM3;               /* reading MEM3 clears the flag that requested us */
    last_code = code;
    P5OUT = ~0x10;
    TXBUF1 = (unsigned char)(code >> 8);
    TXBUF1 = (unsigned char)(code & 0xFF);
    P5OUT = 0xFF;
    ADC12CTL0 &= ~ENC;             /* a timer-triggered sequence needs ENC toggled */
    ADC12CTL0 |= ENC;
}
