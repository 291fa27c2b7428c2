"""MAVLink addresses in pymavlink's form, checked before anything is opened."""
from __future__ import annotations

import re

DEFAULT_MAVLINK_ADDRESS = "udpout:127.0.0.1:14550"
"""Where QGroundControl and MAVProxy listen by default (UDP 14550 on this machine)."""

_NETWORK_PREFIXES = ("udpout:", "udpin:", "udp:", "udpbcast:", "tcp:", "tcpin:")
_SERIAL_RE = re.compile(r"(/dev/\S+?|COM\d+)(?:,(\d+))?$")
EXPECTED = ("udpout:HOST:PORT, udpin:HOST:PORT, tcp:HOST:PORT, tcpin:HOST:PORT "
            "or a serial device such as /dev/ttyUSB0,57600")


def parse_address(address: str) -> tuple[str, int | None]:
    """Check a pymavlink connection string; return (device, baud or None).

    Parameters
    ----------
    address : str
        ``udpout:HOST:PORT`` (send to a ground station listening there), ``udpin:HOST:PORT``
        (listen; answer whoever sends), ``udp:``, ``udpbcast:``, ``tcp:HOST:PORT``,
        ``tcpin:HOST:PORT``, or a serial device with an optional ``,BAUD``.

    Raises
    ------
    ValueError
        With a one-line message naming the address and the forms expected.
    """
    if address.startswith(_NETWORK_PREFIXES):
        rest = address.split(":", 1)[1]
        host, sep, port = rest.rpartition(":")
        if not sep or not host or not port.isdigit() or int(port) > 65535:
            raise ValueError(f"MAVLink address {address!r}: expected HOST:PORT after "
                             f"{address.split(':', 1)[0]}: (PORT 0..65535)")
        return address, None
    m = _SERIAL_RE.match(address)
    if m:
        return m.group(1), int(m.group(2)) if m.group(2) else None
    raise ValueError(f"MAVLink address {address!r} is not one of {EXPECTED} (a bare --mavlink "
                     f"takes the next word as its address: write --mavlink=ADDRESS, or put it last)")


def check_mavlink_option(ctx, param, value):
    """click callback of ``--mavlink``: a pymavlink address, or a usage error naming the
    forms meant (before click complains that the argument the flag swallowed is missing)."""
    if value is not None:
        try:
            parse_address(value)
        except ValueError as exc:
            import click
            raise click.BadParameter(str(exc)) from None
    return value


def parse_sysids(text: str) -> tuple[int, int]:
    """``--mavlink-sysid``: ``N`` (telemetry N, truth N + 1) or ``N,M``; MAVLink system ids
    are 1..255 (0 is the broadcast address).

    Raises
    ------
    ValueError
        With a one-line message saying what was expected.
    """
    parts = text.split(",")
    try:
        ids = [int(p) for p in parts]
    except ValueError:
        ids = []
    if len(ids) == 1:
        ids.append(ids[0] + 1)
    if len(ids) != 2 or not all(1 <= i <= 255 for i in ids) or ids[0] == ids[1]:
        raise ValueError(f"--mavlink-sysid {text!r}: expected N or N,M, two different system ids "
                         f"1..255 (telemetry, truth; N alone: truth N+1)")
    return ids[0], ids[1]


def check_sysid_option(ctx, param, value):
    """click callback of ``--mavlink-sysid``: (telemetry, truth) or a usage error."""
    if value is None:
        return None
    try:
        return parse_sysids(value)
    except ValueError as exc:
        import click
        raise click.BadParameter(str(exc)) from None
