"""``firmware-model replay --nmea LOG``: a recorded NMEA log into the board alone.

The log is plain text, one sentence a line, ``#`` comment lines allowed (gpsd's
regression logs); other lines (binary protocol bytes) are skipped. Sentences are grouped
into bursts by the second of their time field (GGA, RMC, GLL, ZDA, GNS, GST, GBS,
PGRMF); the bursts go out a second apart after the board's boot time (the log's own
gaps kept), each byte arriving at UART speed from the second boundary, with Timer A and
the ADC running in between on analog inputs held level (A0 0 V, the IR pairs at their
level-flight 1.6 V), and a pass of main()'s loop after each sentence's ``*`` (as the
bench's barriers run it). The host bench plays logs the same way (hil/sensors/capture.py,
docs/gps-and-nmea.md).

Output: the replay observables (``TX0 hh``, ``SPI pp hh``, ``P5 pp``, as ``replay``
prints them), each burst opened by a ``# burst`` comment line, then a ``# summary``
line; findings go to stderr as ``finding: ...``.
"""
from __future__ import annotations

import dataclasses
from typing import TextIO

from firmware_model.board import Board
from firmware_model.build import LISTING_BUILD, FirmwareBuild
from firmware_model.replay import format_observable

ACLK_HZ = 32768
UART_BITS_PER_BYTE = 10
#: Held analog inputs while the log plays: A0 (pressure) 0 V, IR pairs level (eq. 4.1 Voffset).
LEVEL_INPUTS_V = (0.0, 1.6, 1.6, 1.6)
_TIME_FIELD = {"GGA": 1, "RMC": 1, "ZDA": 1, "GNS": 1, "GST": 1, "GBS": 1, "GLL": 5, "PGRMF": 4}


class NmeaLogError(ValueError):
    """A log that cannot be replayed (the message names the file)."""


def _second(body: str) -> int | None:
    fields = body.split("*", 1)[0].split(",")
    kind = fields[0] if fields[0].startswith("P") else fields[0][2:5]
    index = _TIME_FIELD.get(kind)
    if index is None or index >= len(fields) or not fields[index][:6].isdigit() or len(fields[index]) < 6:
        return None
    t = fields[index]
    return int(t[0:2]) * 3600 + int(t[2:4]) * 60 + int(t[4:6])


def read_bursts(data: bytes, source: str) -> tuple[list[tuple[int, int, bytes]], int]:
    """The log's bursts as (second offset, first line, bytes), and the lines skipped."""
    bursts: list[list] = []
    second = previous = None
    skipped = 0
    for number, raw in enumerate(data.split(b"\n"), start=1):
        line = raw.rstrip(b"\r")
        if not line or line.startswith(b"#"):
            continue
        if line[:1] not in (b"$", b"!") or b"*" not in line or not all(32 <= c < 127 for c in line):
            skipped += 1
            continue
        stamp = _second(line[1:].decode("ascii"))
        if not bursts or (stamp is not None and second is not None and stamp != second):
            if bursts:
                step = 1 if stamp is None or previous is None else (stamp - previous) % 86400
                offset = bursts[-1][0] + (step if 0 < step <= 3600 else 1)
            else:
                offset = 0
            bursts.append([offset, number, b""])
        if stamp is not None:
            second = previous = stamp
        bursts[-1][2] += line + b"\r\n"
    if not bursts:
        raise NmeaLogError(f"{source}: no NMEA sentence in the log (expected lines starting with '$')")
    return [tuple(b) for b in bursts], skipped


def first_fix(data: bytes) -> tuple[float, float] | None:
    """(latitude, longitude) of the log's first GGA with a fix, north/east positive."""
    for raw in data.split(b"\n"):
        f = raw.decode("ascii", "replace").split("*", 1)[0].split(",")
        if len(f) > 6 and f[0][3:6] == "GGA" and f[6] not in ("", "0"):
            try:
                lat = int(f[2][:2]) + float(f[2][2:]) / 60.0
                lon = int(f[4][:3]) + float(f[4][3:]) / 60.0
            except ValueError:
                continue
            return (-lat if f[3] == "S" else lat, -lon if f[5] == "W" else lon)
    return None


def replay_nmea(data: bytes, out: TextIO, err: TextIO, *, source: str = "LOG",
                build: FirmwareBuild = LISTING_BUILD, baud: int = 9600, boot_s: float = 0.5,
                origin: str = "first-fix", board=None) -> Board:
    """Play a log into a new board; observables to ``out``, findings and notes to ``err``.

    ``origin = "first-fix"`` builds the firmware with its origin at the log's first fix
    as the firmware reads it (every latitude north, every longitude west: the listing
    ignores the hemisphere letters); ``"listing"`` keeps the build's origin. ``board``:
    a board to play into instead (a native build: its origin is in its source).
    """
    bursts, skipped = read_bursts(data, source)
    if skipped:
        err.write(f"{source}: {skipped} lines that are not NMEA sentences skipped\n")
    if board is None:
        board = Board(build=_at_first_fix(data, source, build, err) if origin == "first-fix" else build)
    board.power_on()
    board.set_analog_inputs(*LEVEL_INPUTS_V)
    counts = {"TX0": 0, "SPI": 0, "FINDING": 0}

    def drain() -> None:
        lines: list[str] = []
        findings: list[str] = []
        for event in board.take_events():
            counts[event[0]] = counts.get(event[0], 0) + 1
            (findings if event[0] == "FINDING" else lines).append(format_observable(event))
        if lines:
            out.write("\n".join(lines) + "\n")
        if findings:
            err.write("\n".join(findings) + "\n")

    boot = round(boot_s * ACLK_HZ)
    board.advance(boot)
    drain()
    now = boot
    num = UART_BITS_PER_BYTE * ACLK_HZ
    for index, (offset, line, payload) in enumerate(bursts):
        start = max(boot + offset * ACLK_HZ, now)
        out.write(f"# burst {index + 1} (line {line}) at t={start / ACLK_HZ:.6f} s: {len(payload)} bytes\n")
        for k, byte in enumerate(payload):
            due = start + -(-(k + 1) * num // baud)
            if due > now:
                board.advance(due - now)
                now = due
            board.rx(bytes((byte,)))
            if byte == 0x2A:       # '*': the firmware acts on a sentence; main() then sends what it made
                board.main_pass()
        board.main_pass()
        drain()
    board.advance(ACLK_HZ)      # a second for the last burst's answer
    drain()
    out.write(f"# summary: {len(bursts)} bursts, {counts['TX0']} bytes on TXBUF0, {counts['SPI']} SPI bytes, "
              f"{counts['FINDING']} findings, hung={int(board.hung)}\n")
    return board


def _at_first_fix(data: bytes, source: str, build: FirmwareBuild, err: TextIO) -> FirmwareBuild:
    """``build`` with its origin at the log's first fix as the firmware reads it (said on
    ``err`` when the hemisphere letters it drops matter); unchanged without a fix."""
    fix = first_fix(data)
    if fix is None:
        return build
    lat, lon = fix
    if lat < 0 or lon > 0:
        err.write(f"{source}: first fix ({lat:.5f}, {lon:.5f}) is not in the NW quarter: the firmware drops "
                  f"the hemisphere letters and reads it as ({abs(lat):.5f}, {-abs(lon):.5f})\n")
    # FirmwareBuild keeps the listing's convention: longitude west positive.
    return dataclasses.replace(build, origin_lat_deg=abs(lat), origin_lon_deg=abs(lon))
