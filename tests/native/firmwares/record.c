/* A firmware of the bench's own that speaks the thesis board's telemetry: the start-up
 * calibration packet (C, the mean of four A3 codes, *, CR LF) and, per GGA + VTG pair, a
 * 98-byte record in the Appendix C layout (docs/telemetry.md) with the position, height,
 * course, speed and time copied from the sentences, the latest ADC codes, and zero pitch
 * and roll commands. It never writes the DACs, so the FS-8 alone flies the aircraft:
 * straight on, no waypoint switched. Two files: this one and record_fields.c.
 * Expected: the host decodes one record per fix and the run completes. */
#include <msp430x14x.h>
#include <string.h>
#include "record_fields.h"

static char sentence[96];
static unsigned int used;
static volatile int record_ready;
static unsigned int adc_runs;
static unsigned long a3_sum;
unsigned int codes[4];
char record[RECORD_BYTES];

static void put(unsigned char c)
{
    while (!(IFG1 & UTXIFG0));
    TXBUF0 = c;
}

static void calibration(unsigned int code)
{
    char digits[5];
    unsigned int k;
    right_aligned(digits, code);
    put('C');
    put(',');
    for (k = 0; k < 5; k++)
        put(digits[k]);
    put('*');
    put('\r');
    put('\n');
}

void main(void)
{
    unsigned int k;
    WDTCTL = WDTPW + WDTHOLD;
    P3SEL |= 0x30;
    ME1 |= UTXE0 + URXE0;
    UCTL0 = CHAR;
    UTCTL0 = SSEL0;
    UBR00 = 0x03;
    UMCTL0 = 0x4A;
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
    IE1 |= URXIE0;
    _EINT();
    for (;;) {
        if (record_ready) {
            for (k = 0; k < RECORD_BYTES; k++)
                put((unsigned char)record[k]);
            record_ready = 0;
        }
    }
}

#pragma vector=UART0RX_VECTOR
__interrupt void sentence_rx(void)
{
    unsigned char c = RXBUF0;
    if (c == '$') {
        used = 0;
        return;
    }
    if (used < sizeof sentence - 1)
        sentence[used++] = (char)c;
    if (c != '*')
        return;
    sentence[used] = 0;
    if (strncmp(sentence + 2, "GGA", 3) == 0)
        take_gga(record, sentence);
    else if (strncmp(sentence + 2, "VTG", 3) == 0) {
        take_vtg(record, sentence);
        take_codes(record, codes);
        record_ready = 1;
    }
}

#pragma vector=ADC12_VECTOR
__interrupt void codes_ready(void)
{
    codes[0] = ADC12MEM0;
    codes[1] = ADC12MEM1;
    codes[2] = ADC12MEM2;
    codes[3] = ADC12MEM3;
    if (adc_runs < 4) {
        a3_sum += codes[3];
        if (++adc_runs == 4)
            calibration((unsigned int)(a3_sum / 4));
    }
    ADC12CTL0 &= ~ENC;
    ADC12CTL0 |= ENC;
}
