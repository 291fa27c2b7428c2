"""The MSP430F149 as the native board's shim describes it: registers, bits and vectors.

One table, from which the build writes both the firmware's device header
(``msp430x14x.h``, with the names and spellings of the IAR EW430 and msp430-gcc
headers) and the runtime's address list (``hil_regs.h``), so that the two can never
disagree. Addresses and reset values: MSP430F149 datasheet (TI SLAS272, "peripheral file
map") and the MSP430x1xx Family User's Guide (TI SLAU049F), whose chapter each block
cites; bit names and values: the device header's own definitions, which follow the
guide's register figures.

``modelled`` says which registers the runtime gives behaviour (firmware_model/native/
runtime/hil_periph.c); the others are plain memory at their address, reading back what
was written, so that a firmware touching them builds and runs.
"""
from __future__ import annotations

from dataclasses import dataclass

#: Size of the peripheral address space (0x0000-0x01FF: SFRs, 8-bit and 16-bit
#: peripherals; SLAU049F sec. 1.4).
SFR_BYTES = 0x200


@dataclass(frozen=True)
class Register:
    """One peripheral register: name, byte address, width in bits, value after PUC."""

    name: str
    address: int
    width: int
    reset: int = 0
    modelled: bool = True


def _r8(name: str, address: int, reset: int = 0, modelled: bool = True) -> Register:
    return Register(name, address, 8, reset, modelled)


def _r16(name: str, address: int, reset: int = 0, modelled: bool = True) -> Register:
    return Register(name, address, 16, reset, modelled)


#: Every register of the F149 the shim has (SLAS272 table "peripherals with byte/word
#: access"). Reset values from the guide's register tables (PUC): 0 unless listed.
REGISTERS: tuple[Register, ...] = (
    # Special function registers (SLAU049F sec. 1.4); UTXIFG0/UTXIFG1 are set after a
    # PUC (sec. 13.2.6, 14.2.6): the transmit buffers are empty.
    _r8("IE1", 0x0000), _r8("IE2", 0x0001), _r8("IFG1", 0x0002, 0x80), _r8("IFG2", 0x0003, 0x20),
    _r8("ME1", 0x0004), _r8("ME2", 0x0005),
    # Digital I/O (ch. 9); PxOUT and PxIES have no defined reset value: taken as 0.
    _r8("P3IN", 0x0018), _r8("P3OUT", 0x0019), _r8("P3DIR", 0x001A), _r8("P3SEL", 0x001B),
    _r8("P4IN", 0x001C), _r8("P4OUT", 0x001D), _r8("P4DIR", 0x001E), _r8("P4SEL", 0x001F),
    _r8("P1IN", 0x0020), _r8("P1OUT", 0x0021), _r8("P1DIR", 0x0022), _r8("P1IFG", 0x0023),
    _r8("P1IES", 0x0024), _r8("P1IE", 0x0025), _r8("P1SEL", 0x0026),
    _r8("P2IN", 0x0028), _r8("P2OUT", 0x0029), _r8("P2DIR", 0x002A), _r8("P2IFG", 0x002B),
    _r8("P2IES", 0x002C), _r8("P2IE", 0x002D), _r8("P2SEL", 0x002E),
    _r8("P5IN", 0x0030), _r8("P5OUT", 0x0031), _r8("P5DIR", 0x0032), _r8("P5SEL", 0x0033),
    _r8("P6IN", 0x0034), _r8("P6OUT", 0x0035), _r8("P6DIR", 0x0036), _r8("P6SEL", 0x0037),
    # Basic clock (ch. 4): DCOCTL = 0x60, BCSCTL1 = 0x84 after a PUC.
    _r8("DCOCTL", 0x0056, 0x60, False), _r8("BCSCTL1", 0x0057, 0x84, False), _r8("BCSCTL2", 0x0058, 0, False),
    # Comparator_A (ch. 16).
    _r8("CACTL1", 0x0059, 0, False), _r8("CACTL2", 0x005A, 0, False), _r8("CAPD", 0x005B, 0, False),
    # USART0 (ch. 13) and USART1 (ch. 14); SWRST and TXEPT are set after a PUC.
    _r8("U0CTL", 0x0070, 0x01), _r8("U0TCTL", 0x0071, 0x01), _r8("U0RCTL", 0x0072), _r8("U0MCTL", 0x0073),
    _r8("U0BR0", 0x0074), _r8("U0BR1", 0x0075), _r8("U0RXBUF", 0x0076), _r8("U0TXBUF", 0x0077),
    _r8("U1CTL", 0x0078, 0x01), _r8("U1TCTL", 0x0079, 0x01), _r8("U1RCTL", 0x007A), _r8("U1MCTL", 0x007B),
    _r8("U1BR0", 0x007C), _r8("U1BR1", 0x007D), _r8("U1RXBUF", 0x007E), _r8("U1TXBUF", 0x007F),
) + tuple(_r8(f"ADC12MCTL{x}", 0x0080 + x) for x in range(16)) + (
    # Timer_B7 (ch. 12): present, not modelled (the bench counts time with Timer_A).
    _r16("TBIV", 0x011E, 0, False),
    # Watchdog (ch. 10): reads 0x6900 after a PUC (the password byte reads 0x69).
    _r16("WDTCTL", 0x0120, 0x6900),
    # Flash controller (ch. 5): FCTL3 reads 0x9618 after a PUC.
    _r16("FCTL1", 0x0128, 0x9600, False), _r16("FCTL2", 0x012A, 0x9642, False),
    _r16("FCTL3", 0x012C, 0x9618, False),
    _r16("TAIV", 0x012E),
    # Hardware multiplier (ch. 7): writing OP2 starts the operation.
    _r16("MPY", 0x0130), _r16("MPYS", 0x0132), _r16("MAC", 0x0134), _r16("MACS", 0x0136),
    _r16("OP2", 0x0138), _r16("RESLO", 0x013A), _r16("RESHI", 0x013C), _r16("SUMEXT", 0x013E),
) + tuple(_r16(f"ADC12MEM{x}", 0x0140 + 2 * x) for x in range(16)) + (
    # Timer_A3 (ch. 11).
    _r16("TACTL", 0x0160), _r16("TACCTL0", 0x0162), _r16("TACCTL1", 0x0164), _r16("TACCTL2", 0x0166),
    _r16("TAR", 0x0170), _r16("TACCR0", 0x0172), _r16("TACCR1", 0x0174), _r16("TACCR2", 0x0176),
    _r16("TBCTL", 0x0180, 0, False),
) + tuple(_r16(f"TBCCTL{x}", 0x0182 + 2 * x, 0, False) for x in range(7)) + (
    _r16("TBR", 0x0190, 0, False),
) + tuple(_r16(f"TBCCR{x}", 0x0192 + 2 * x, 0, False) for x in range(7)) + (
    # ADC12 control (ch. 17).
    _r16("ADC12CTL0", 0x01A0), _r16("ADC12CTL1", 0x01A2), _r16("ADC12IFG", 0x01A4),
    _r16("ADC12IE", 0x01A6), _r16("ADC12IV", 0x01A8),
)

#: Other spellings of the same registers in msp430x14x.h (the listing uses the first
#: column: UCTL0, RXBUF0, TXBUF0, ...; CCTLx/CCRx are the timer's older names).
ALIASES: dict[str, str] = {
    "UCTL0": "U0CTL", "UTCTL0": "U0TCTL", "URCTL0": "U0RCTL", "UMCTL0": "U0MCTL", "UBR00": "U0BR0",
    "UBR10": "U0BR1", "RXBUF0": "U0RXBUF", "TXBUF0": "U0TXBUF",
    "UCTL1": "U1CTL", "UTCTL1": "U1TCTL", "URCTL1": "U1RCTL", "UMCTL1": "U1MCTL", "UBR01": "U1BR0",
    "UBR11": "U1BR1", "RXBUF1": "U1RXBUF", "TXBUF1": "U1TXBUF",
    "CCTL0": "TACCTL0", "CCTL1": "TACCTL1", "CCTL2": "TACCTL2", "CCR0": "TACCR0", "CCR1": "TACCR1",
    "CCR2": "TACCR2",
}

#: Bit and field names with their values (msp430x14x.h; SLAU049F register figures).
BITS: dict[str, int] = {
    # Status register (sec. 3.2.3) and low-power modes (sec. 2.3).
    "C": 0x0001, "Z": 0x0002, "N": 0x0004, "V": 0x0100, "GIE": 0x0008, "CPUOFF": 0x0010,
    "OSCOFF": 0x0020, "SCG0": 0x0040, "SCG1": 0x0080,
    "LPM0_bits": 0x0010, "LPM1_bits": 0x0050, "LPM2_bits": 0x0090, "LPM3_bits": 0x00D0,
    "LPM4_bits": 0x00F0,
    "BIT0": 0x01, "BIT1": 0x02, "BIT2": 0x04, "BIT3": 0x08, "BIT4": 0x10, "BIT5": 0x20, "BIT6": 0x40,
    "BIT7": 0x80, "BIT8": 0x0100, "BIT9": 0x0200, "BITA": 0x0400, "BITB": 0x0800, "BITC": 0x1000,
    "BITD": 0x2000, "BITE": 0x4000, "BITF": 0x8000,
    # IE1/IFG1/ME1, IE2/IFG2/ME2 (sec. 1.4).
    "WDTIE": 0x01, "OFIE": 0x02, "NMIIE": 0x10, "ACCVIE": 0x20, "URXIE0": 0x40, "UTXIE0": 0x80,
    "WDTIFG": 0x01, "OFIFG": 0x02, "NMIIFG": 0x10, "URXIFG0": 0x40, "UTXIFG0": 0x80,
    "URXE0": 0x40, "USPIE0": 0x40, "UTXE0": 0x80,
    "URXIE1": 0x10, "UTXIE1": 0x20, "URXIFG1": 0x10, "UTXIFG1": 0x20,
    "URXE1": 0x10, "USPIE1": 0x10, "UTXE1": 0x20,
    # Watchdog (ch. 10).
    "WDTIS0": 0x0001, "WDTIS1": 0x0002, "WDTSSEL": 0x0004, "WDTCNTCL": 0x0008, "WDTTMSEL": 0x0010,
    "WDTNMI": 0x0020, "WDTNMIES": 0x0040, "WDTHOLD": 0x0080, "WDTPW": 0x5A00,
    # USART control (ch. 13, 14).
    "PENA": 0x80, "PEV": 0x40, "SPB": 0x20, "CHAR": 0x10, "LISTEN": 0x08, "SYNC": 0x04, "MM": 0x02,
    "SWRST": 0x01, "CKPH": 0x80, "CKPL": 0x40, "SSEL1": 0x20, "SSEL0": 0x10, "URXSE": 0x08,
    "TXWAKE": 0x04, "STC": 0x02, "TXEPT": 0x01, "FE": 0x80, "PE": 0x40, "OE": 0x20, "BRK": 0x10,
    "URXEIE": 0x08, "URXWIE": 0x04, "RXWAKE": 0x02, "RXERR": 0x01,
    # Basic clock (ch. 4).
    "DCO0": 0x20, "DCO1": 0x40, "DCO2": 0x80, "MOD0": 0x01, "RSEL0": 0x01, "RSEL1": 0x02, "RSEL2": 0x04,
    "XT5V": 0x08, "DIVA0": 0x10, "DIVA1": 0x20, "XTS": 0x40, "XT2OFF": 0x80,
    "DIVA_0": 0x00, "DIVA_1": 0x10, "DIVA_2": 0x20, "DIVA_3": 0x30,
    "DCOR": 0x01, "DIVS0": 0x02, "DIVS1": 0x04, "SELS": 0x08, "DIVM0": 0x10, "DIVM1": 0x20,
    "SELM0": 0x40, "SELM1": 0x80, "SELM_0": 0x00, "SELM_2": 0x80, "SELM_3": 0xC0,
    "DIVS_0": 0x00, "DIVS_1": 0x02, "DIVS_2": 0x04, "DIVS_3": 0x06,
    # Timer_A (ch. 11).
    "TASSEL2": 0x0400, "TASSEL1": 0x0200, "TASSEL0": 0x0100, "ID1": 0x0080, "ID0": 0x0040,
    "MC1": 0x0020, "MC0": 0x0010, "TACLR": 0x0004, "TAIE": 0x0002, "TAIFG": 0x0001,
    "TASSEL_0": 0x0000, "TASSEL_1": 0x0100, "TASSEL_2": 0x0200, "TASSEL_3": 0x0300,
    "ID_0": 0x0000, "ID_1": 0x0040, "ID_2": 0x0080, "ID_3": 0x00C0,
    "MC_0": 0x0000, "MC_1": 0x0010, "MC_2": 0x0020, "MC_3": 0x0030,
    "CM1": 0x8000, "CM0": 0x4000, "CCIS1": 0x2000, "CCIS0": 0x1000, "SCS": 0x0800, "SCCI": 0x0400,
    "CAP": 0x0100, "OUTMOD2": 0x0080, "OUTMOD1": 0x0040, "OUTMOD0": 0x0020, "CCIE": 0x0010,
    "CCI": 0x0008, "OUT": 0x0004, "COV": 0x0002, "CCIFG": 0x0001,
    "OUTMOD_0": 0x0000, "OUTMOD_1": 0x0020, "OUTMOD_2": 0x0040, "OUTMOD_3": 0x0060,
    "OUTMOD_4": 0x0080, "OUTMOD_5": 0x00A0, "OUTMOD_6": 0x00C0, "OUTMOD_7": 0x00E0,
    "CCIS_0": 0x0000, "CCIS_1": 0x1000, "CCIS_2": 0x2000, "CCIS_3": 0x3000,
    "CM_0": 0x0000, "CM_1": 0x4000, "CM_2": 0x8000, "CM_3": 0xC000,
    # ADC12 (ch. 17).
    "ADC12SC": 0x001, "ENC": 0x002, "ADC12TOVIE": 0x004, "ADC12OVIE": 0x008, "ADC12ON": 0x010,
    "REFON": 0x020, "REF2_5V": 0x040, "MSC": 0x080, "MSH": 0x080,
    "SHT0_0": 0x0000, "SHT0_1": 0x0100, "SHT0_2": 0x0200, "SHT0_3": 0x0300, "SHT0_4": 0x0400,
    "SHT0_5": 0x0500, "SHT0_6": 0x0600, "SHT0_7": 0x0700, "SHT0_8": 0x0800, "SHT0_9": 0x0900,
    "SHT0_10": 0x0A00, "SHT0_11": 0x0B00, "SHT0_12": 0x0C00, "SHT0_13": 0x0D00, "SHT0_14": 0x0E00,
    "SHT0_15": 0x0F00,
    "SHT1_0": 0x0000, "SHT1_1": 0x1000, "SHT1_2": 0x2000, "SHT1_3": 0x3000, "SHT1_4": 0x4000,
    "SHT1_5": 0x5000, "SHT1_6": 0x6000, "SHT1_7": 0x7000, "SHT1_8": 0x8000, "SHT1_9": 0x9000,
    "SHT1_10": 0xA000, "SHT1_11": 0xB000, "SHT1_12": 0xC000, "SHT1_13": 0xD000, "SHT1_14": 0xE000,
    "SHT1_15": 0xF000,
    "ADC12BUSY": 0x0001, "CONSEQ0": 0x0002, "CONSEQ1": 0x0004, "ADC12SSEL0": 0x0008,
    "ADC12SSEL1": 0x0010, "ADC12DIV0": 0x0020, "ADC12DIV1": 0x0040, "ADC12DIV2": 0x0080,
    "ISSH": 0x0100, "SHP": 0x0200, "SHS0": 0x0400, "SHS1": 0x0800,
    "CONSEQ_0": 0x0000, "CONSEQ_1": 0x0002, "CONSEQ_2": 0x0004, "CONSEQ_3": 0x0006,
    "ADC12SSEL_0": 0x0000, "ADC12SSEL_1": 0x0008, "ADC12SSEL_2": 0x0010, "ADC12SSEL_3": 0x0018,
    "SHS_0": 0x0000, "SHS_1": 0x0400, "SHS_2": 0x0800, "SHS_3": 0x0C00,
    "CSTARTADD_0": 0x0000, "CSTARTADD_1": 0x1000, "CSTARTADD_2": 0x2000, "CSTARTADD_3": 0x3000,
    "INCH_0": 0, "INCH_1": 1, "INCH_2": 2, "INCH_3": 3, "INCH_4": 4, "INCH_5": 5, "INCH_6": 6,
    "INCH_7": 7, "INCH_8": 8, "INCH_9": 9, "INCH_10": 10, "INCH_11": 11, "INCH_12": 12,
    "INCH_13": 13, "INCH_14": 14, "INCH_15": 15,
    "SREF_0": 0x00, "SREF_1": 0x10, "SREF_2": 0x20, "SREF_3": 0x30, "SREF_4": 0x40, "SREF_5": 0x50,
    "SREF_6": 0x60, "SREF_7": 0x70, "EOS": 0x80,
}

#: Interrupt vectors as IAR EW430 numbers them: the byte offset of the vector from 0xFFE0
#: (``UART0RX_VECTOR`` is ``9 * 2u``, the word at 0xFFF2). A higher address is a higher
#: priority (SLAS272, interrupt vector table).
VECTORS: dict[str, int] = {
    "PORT2_VECTOR": 1 * 2, "UART1TX_VECTOR": 2 * 2, "UART1RX_VECTOR": 3 * 2, "PORT1_VECTOR": 4 * 2,
    "TIMERA1_VECTOR": 5 * 2, "TIMERA0_VECTOR": 6 * 2, "ADC12_VECTOR": 7 * 2, "UART0TX_VECTOR": 8 * 2,
    "UART0RX_VECTOR": 9 * 2, "WDT_VECTOR": 10 * 2, "COMPARATORA_VECTOR": 11 * 2,
    "TIMERB1_VECTOR": 12 * 2, "TIMERB0_VECTOR": 13 * 2, "NMI_VECTOR": 14 * 2, "RESET_VECTOR": 15 * 2,
}
#: msp430-gcc's spellings of the same vectors (its headers say USART where IAR says UART).
VECTOR_ALIASES: dict[str, str] = {
    "USART1TX_VECTOR": "UART1TX_VECTOR", "USART1RX_VECTOR": "UART1RX_VECTOR",
    "USART0TX_VECTOR": "UART0TX_VECTOR", "USART0RX_VECTOR": "UART0RX_VECTOR",
    "TIMER_A1_VECTOR": "TIMERA1_VECTOR", "TIMER_A0_VECTOR": "TIMERA0_VECTOR",
    "TIMER_B1_VECTOR": "TIMERB1_VECTOR", "TIMER_B0_VECTOR": "TIMERB0_VECTOR",
    "COMPARATOR_A_VECTOR": "COMPARATORA_VECTOR", "ADC_VECTOR": "ADC12_VECTOR",
}
#: Vectors the runtime can raise (the others are accepted and never requested).
RAISED_VECTORS = ("PORT2_VECTOR", "UART1TX_VECTOR", "UART1RX_VECTOR", "PORT1_VECTOR", "TIMERA1_VECTOR",
                  "TIMERA0_VECTOR", "ADC12_VECTOR", "UART0TX_VECTOR", "UART0RX_VECTOR")


def vector_number(name: str) -> int | None:
    """The IAR vector number of ``name`` (either spelling), or None if the F149 has none."""
    return VECTORS.get(VECTOR_ALIASES.get(name, name))


def vector_name(number: int) -> str:
    """The IAR name of vector ``number`` (``UART0RX_VECTOR`` for 18)."""
    return next((n for n, v in VECTORS.items() if v == number), f"vector {number}")


def device_header() -> str:
    """The text of ``msp430x14x.h`` for the firmware (IAR and msp430-gcc names)."""
    out = ["/* msp430x14x.h for the bench's native MSP430F149 board.",
           " * Written by firmware_model/native/shim.py from its register table; the names,",
           " * addresses and bits of TI's device header, registers in the board's memory. */",
           "#ifndef __HIL_MSP430X14X_H", "#define __HIL_MSP430X14X_H", "#define __MSP430F149__ 1",
           "#define __MSP430_HAS_ADC12__", "#define __MSP430_HAS_UART1__",
           "#include <in430.h>",
           f"extern volatile unsigned char __hil_sfr[{SFR_BYTES:#x}];",
           "#define __HIL_R8(a) (*(volatile unsigned char *)&__hil_sfr[(a)])",
           "#define __HIL_R16(a) (*(volatile unsigned int *)&__hil_sfr[(a)])"]
    for reg in REGISTERS:
        kind = "__HIL_R8" if reg.width == 8 else "__HIL_R16"
        out.append(f"#define {reg.name}_ {reg.address:#06x}")
        out.append(f"#define {reg.name} {kind}({reg.name}_)")
    for alias, name in ALIASES.items():
        out.append(f"#define {alias}_ {name}_")
        out.append(f"#define {alias} {name}")
    for name, value in BITS.items():
        out.append(f"#define {name} ({value:#06x})")
    out += ["#define LPM0 _BIS_SR(LPM0_bits)", "#define LPM0_EXIT _BIC_SR_IRQ(LPM0_bits)",
            "#define LPM1 _BIS_SR(LPM1_bits)", "#define LPM1_EXIT _BIC_SR_IRQ(LPM1_bits)",
            "#define LPM2 _BIS_SR(LPM2_bits)", "#define LPM2_EXIT _BIC_SR_IRQ(LPM2_bits)",
            "#define LPM3 _BIS_SR(LPM3_bits)", "#define LPM3_EXIT _BIC_SR_IRQ(LPM3_bits)",
            "#define LPM4 _BIS_SR(LPM4_bits)", "#define LPM4_EXIT _BIC_SR_IRQ(LPM4_bits)"]
    for name, number in VECTORS.items():
        out.append(f"#define {name} ({number // 2} * 2u)")
    for alias, name in VECTOR_ALIASES.items():
        out.append(f"#define {alias} {name}")
    out.append("#endif")
    return "\n".join(out) + "\n"


def runtime_header() -> str:
    """The text of ``hil_regs.h``: the runtime's register addresses, names and resets."""
    out = ["/* Register addresses for the runtime (written by firmware_model/native/shim.py). */",
           "#ifndef HIL_REGS_H", "#define HIL_REGS_H", f"#define HIL_SFR_BYTES {SFR_BYTES:#x}"]
    for reg in REGISTERS:
        out.append(f"#define A_{reg.name} {reg.address:#06x}")
    for name, value in BITS.items():
        if name.isidentifier():
            out.append(f"#define B_{name} {value:#06x}")
    for name, number in VECTORS.items():
        out.append(f"#define V_{name[:-len('_VECTOR')]} {number}")
    out.append("static const struct { unsigned short address, width, reset; const char *name; } "
               "hil_registers[] = {")
    out += [f'    {{{r.address:#06x}, {r.width}, {r.reset:#06x}, "{r.name}"}},' for r in REGISTERS]
    out += ["};", "#endif"]
    return "\n".join(out) + "\n"
