"""Timer_A (SLAU049F ch. 11): the counter and the OUT1 output unit that triggers ADC12.

Only the ACLK clock source is modelled (the bench counts time in ACLK ticks); with
another source, or in stop or up/down mode, the counter does not move. Up mode counts
0..TACCR0 (TACCR0 = 0 halts it), continuous mode 0..0xFFFF. EQUx happens when TAR
*counts to* TACCRx. OUT1 follows OUTMOD (SLAU049F table 11-2); mode 0 (OUT bit) makes no
edges here. With the firmware's TACCR0 = 1638, TACCR1 = 0 and OUTMOD_4 (toggle), OUT1
toggles each time TAR rolls over to 0, i.e. at 1639, 3278, ... ticks after the timer is
started, and rises at 1639 + k * 3278: one ADC12 sequence every 2 * (TACCR0 + 1) ticks.
"""
from __future__ import annotations

TASSEL_1 = 0x0100  # clock source ACLK
MC_1 = 0x0010      # up mode
MC_2 = 0x0020      # continuous mode
TACLR = 0x0004
OUTMOD_4 = 0x0080  # toggle
OUT = 0x0004

_NEVER = 1 << 62


def _out1_after(out: int, mode: int, equ1: bool, equ0: bool) -> int:
    """OUT1 after EQU1 and/or EQU0 in output mode ``mode`` (SLAU049F table 11-2)."""
    if equ1:
        if mode in (1, 3):
            out = 1
        elif mode in (2, 4, 6):
            out ^= 1
        elif mode in (5, 7):
            out = 0
    if equ0:
        if mode in (2, 3):
            out = 0
        elif mode in (6, 7):
            out = 1
    return out


#: _out1_after as a table, [mode][out][equ1 + 2 * equ0], for the up-mode stepping loop.
_OUT1_AFTER = [[[_out1_after(out, mode, bool(k & 1), bool(k & 2)) for k in range(4)]
                for out in (0, 1)] for mode in range(8)]


class TimerA:
    """Registers TACTL, TAR, TACCTL0..2, TACCR0..2 and the OUT1 level."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """PUC values: everything 0, OUT1 low."""
        self.TACTL = 0
        self.TAR = 0
        self.TACCTL0 = 0
        self.TACCTL1 = 0
        self.TACCTL2 = 0
        self.TACCR0 = 0
        self.TACCR1 = 0
        self.TACCR2 = 0
        self.out1 = 0
        self._prescale_ticks = 0   # ACLK ticks since the last timer clock (input divider)

    def _distance(self, tar: int, target: int, mode: int) -> int:
        """Timer clocks until TAR counts to ``target``."""
        if mode == 1:
            top = self.TACCR0
            if target > top:
                return _NEVER
            if tar > top:            # TACCR0 lowered under TAR: it counts up through 0xFFFF
                return 0x10000 - tar + target
            return target - tar if target > tar else top - tar + 1 + target
        d = (target - tar) & 0xFFFF
        return d if d else 0x10000

    def _apply(self, equ1: bool, equ0: bool) -> None:
        self.out1 = _out1_after(self.out1, (self.TACCTL1 >> 5) & 7, equ1, equ0)

    def advance(self, aclk_ticks: int) -> list[int]:
        """Count ``aclk_ticks`` ACLK ticks.

        Returns
        -------
        list of int
            Offsets (1..aclk_ticks, ACLK ticks from now) at which OUT1 rises.
        """
        mode = (self.TACTL >> 4) & 3
        if (self.TACTL >> 8) & 3 != 1 or mode not in (1, 2) or (mode == 1 and self.TACCR0 == 0):
            return []
        div = 1 << ((self.TACTL >> 6) & 3)
        phase = self._prescale_ticks
        clocks = (phase + aclk_ticks) // div
        self._prescale_ticks = (phase + aclk_ticks) % div
        if mode == 1 and self.TAR <= self.TACCR0:
            return self._advance_up(clocks, div, phase)
        return self._advance_searching(clocks, div, phase, mode)

    def _advance_up(self, clocks: int, div: int, phase: int) -> list[int]:
        """``advance`` in up mode from inside 0..TACCR0: EQU0 and EQU1 recur every
        TACCR0 + 1 clocks, so step from event to event without searching for the next one."""
        rises: list[int] = []
        tar, top = self.TAR, self.TACCR0
        period = top + 1
        t1 = self.TACCR1
        n0 = top - tar if top > tar else period
        n1 = _NEVER if t1 > top else (t1 - tar if t1 > tar else period - tar + t1)
        if n0 > clocks and n1 > clocks:
            self.TAR = (tar + clocks) % period      # no event in this span
            return rises
        out = self.out1
        mode = (self.TACCTL1 >> 5) & 7    # the ISRs run after this returns: fixed here
        while True:
            at = n1 if n1 < n0 else n0
            if at > clocks:
                break
            before = out
            out = _OUT1_AFTER[mode][out][(at == n1) + 2 * (at == n0)]
            if out and not before:
                rises.append(at * div - phase)
            if at == n1:
                n1 += period
            if at == n0:
                n0 += period
        self.out1 = out
        self.TAR = (tar + clocks) % period
        return rises

    def _advance_searching(self, clocks: int, div: int, phase: int, mode: int) -> list[int]:
        """``advance`` elsewhere (continuous mode, or TAR above TACCR0 in up mode): to the
        nearer of the two compare events, one after the other."""
        rises: list[int] = []
        tar = self.TAR
        done = 0
        while done < clocks:
            d1 = self._distance(tar, self.TACCR1, mode)
            d0 = self._distance(tar, self.TACCR0, mode)
            step = min(d1, d0, clocks - done)
            done += step
            if mode == 1 and tar > self.TACCR0:
                tar = (tar + step) & 0xFFFF
            elif mode == 1:
                tar = (tar + step) % (self.TACCR0 + 1)
            else:
                tar = (tar + step) & 0xFFFF
            if step in (d1, d0):
                before = self.out1
                self._apply(step == d1, step == d0)
                if self.out1 and not before:
                    rises.append(done * div - phase)
        self.TAR = tar
        return rises
