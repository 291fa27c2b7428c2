"""Replay an event script on the board and print every observable.

Input, one event a line, ``#`` starts a comment::

    INIT                 main()'s initialisation (a power-on reset)
    RX hh hh ...         each byte into RXBUF0, then the UART0 RX interrupt, in turn
    ADC m0 m1 m2 m3      ADC12MEM0..3 (decimal or 0x-hex, 0..65535), then the ADC12 interrupt
    MAIN                 one pass of the while(1) body
    DUMP                 the firmware state, as lines starting with "DUMP "

Output, in the order the firmware does things: ``TX0 hh`` (TXBUF0), ``SPI pp hh``
(TXBUF1 with P5OUT), ``P5 pp`` (P5OUT took a new value); hex is two lower-case digits.
Findings go to a separate stream as ``finding: <kind> in <function>: <variable> = <value>``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, TextIO

from firmware_model.board import Board
from firmware_model.build import LISTING_BUILD, FirmwareBuild

_HEX_BYTE = re.compile(r"[0-9a-fA-F]{1,2}")
_DECIMAL = re.compile(r"[0-9]+")
_HEX = re.compile(r"0[xX][0-9a-fA-F]+")
KEYWORDS = ("INIT", "RX", "ADC", "MAIN", "DUMP")


class EventScriptError(ValueError):
    """A malformed line in an event script."""

    def __init__(self, source: str, line: int, message: str) -> None:
        super().__init__(f"{source}:{line}: {message}")
        self.source, self.line, self.message = source, line, message


@dataclass(frozen=True)
class Event:
    """One parsed event: its keyword, arguments and line number."""

    kind: str
    args: tuple
    line: int


def _adc_code(token: str, k: int) -> int | None:
    if _DECIMAL.fullmatch(token):
        value = int(token, 10)
    elif _HEX.fullmatch(token):
        value = int(token[2:], 16)
    else:
        return None
    return value if value <= 0xFFFF else None


#: Longest token a message quotes whole (a 5 MB token is cut, with its length said).
_SHOWN_CHARS = 40


def _shown(token: str) -> str:
    """A token as a message quotes it: whole, or its start and its length."""
    if len(token) <= _SHOWN_CHARS:
        return repr(token)
    return f"{token[:_SHOWN_CHARS]!r}... ({len(token)} characters)"


def parse_events(lines: Iterable[str], source: str = "EVENTS") -> list[Event]:
    """Parse an event script.

    Raises
    ------
    EventScriptError
        On the first malformed line, naming ``source``, the line number and what was expected.
    """
    events = []
    for number, raw in enumerate(lines, start=1):
        tokens = raw.split("#", 1)[0].split()
        if not tokens:
            continue
        kind, args = tokens[0].upper(), tokens[1:]
        if kind not in KEYWORDS:
            raise EventScriptError(source, number, f"unknown event {_shown(tokens[0])}; expected one of "
                                                   f"{', '.join(KEYWORDS)}")
        if kind == "RX":
            if not args:
                raise EventScriptError(source, number, "RX without bytes; expected RX hh [hh ...]")
            for token in args:
                if not _HEX_BYTE.fullmatch(token):
                    raise EventScriptError(source, number, f"RX byte {_shown(token)} is not a byte; "
                                                           "expected one or two hex digits (00..ff)")
            events.append(Event(kind, (bytes(int(t, 16) for t in args),), number))
        elif kind == "ADC":
            if len(args) != 4:
                raise EventScriptError(source, number, f"ADC with {len(args)} values; expected 4 "
                                                       "(ADC12MEM0..3)")
            codes = []
            for k, token in enumerate(args):
                code = _adc_code(token, k)
                if code is None:
                    raise EventScriptError(source, number, f"ADC12MEM{k} value {_shown(token)}; expected "
                                                           "0..65535, decimal or 0x-hex")
                codes.append(code)
            events.append(Event(kind, tuple(codes), number))
        else:
            if args:
                raise EventScriptError(source, number, f"{kind} takes no arguments, got {_shown(' '.join(args))}")
            events.append(Event(kind, (), number))
    return events


def format_observable(event: tuple) -> str:
    """One board event as a replay output line (findings as ``finding: ...``)."""
    tag = event[0]
    if tag == "TX0":
        return f"TX0 {event[1]:02x}"
    if tag == "SPI":
        return f"SPI {event[1]:02x} {event[2]:02x}"
    if tag == "P5":
        return f"P5 {event[1]:02x}"
    return f"finding: {event[1]}"


def replay(events: Iterable[Event], out: TextIO, err: TextIO,
           build: FirmwareBuild = LISTING_BUILD) -> Board:
    """Run parsed events on a new board; observables to ``out``, findings to ``err``."""
    board = Board(build=build)
    actions = {
        "INIT": lambda ev: board.power_on(),
        "RX": lambda ev: board.rx(ev.args[0]),
        "ADC": lambda ev: board.adc(*ev.args),
        "MAIN": lambda ev: board.main_pass(),
        "DUMP": lambda ev: None,
    }
    for event in events:
        actions[event.kind](event)
        lines: list[str] = []
        findings: list[str] = []
        for observable in board.take_events():
            (findings if observable[0] == "FINDING" else lines).append(format_observable(observable))
        if event.kind == "DUMP":
            lines.extend("DUMP " + text for text in board.dump())
        if lines:
            out.write("\n".join(lines) + "\n")
        if findings:
            err.write("\n".join(findings) + "\n")
    return board
