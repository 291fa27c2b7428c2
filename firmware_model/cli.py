"""``firmware-model``: the emulated flight computer from the command line.

``firmware-model replay EVENTS`` runs an event script (``-`` reads stdin) and prints the
board's observables; ``firmware-model replay --nmea LOG`` plays a recorded NMEA log into
the board; ``firmware-model serve`` runs the board on ptys for the bench.
"""
from __future__ import annotations

import argparse
import sys

from firmware_model.build import FRAMINGS

# Each command imports what only it needs: ``serve`` starts with every run of the bench,
# and its start-up is paid each time.


def _builds() -> dict:
    from firmware_model.build import LISTING_BUILD, TABLE_7_1_BUILD
    return {"listing": LISTING_BUILD, "table-7.1": TABLE_7_1_BUILD}


def _replay_nmea(args: argparse.Namespace) -> int:
    from firmware_model.replay_nmea import NmeaLogError, replay_nmea
    try:
        with open(args.nmea, "rb") as handle:
            data = handle.read()
    except OSError as exc:
        print(f"{args.nmea}: cannot read the NMEA log: {exc.strerror}", file=sys.stderr)
        return 2
    try:
        replay_nmea(data, sys.stdout, sys.stderr, source=args.nmea, build=_builds()[args.framing], baud=args.baud,
                    origin=args.origin)
    except NmeaLogError as exc:
        print(exc, file=sys.stderr)
        return 2
    sys.stdout.flush()
    return 0


def _replay(args: argparse.Namespace) -> int:
    if args.nmea is not None:
        if args.events is not None:
            print("firmware-model replay: give an event script or --nmea LOG, not both", file=sys.stderr)
            return 2
        return _replay_nmea(args)
    if args.events is None:
        print("firmware-model replay: expected an event script (EVENTS, or - for stdin) or --nmea LOG",
              file=sys.stderr)
        return 2
    from firmware_model.replay import EventScriptError, parse_events, replay
    source = "<stdin>" if args.events == "-" else args.events
    try:
        if args.events == "-":
            text = sys.stdin.read()
        else:
            with open(args.events, encoding="utf-8", errors="replace") as handle:
                text = handle.read()
    except OSError as exc:
        print(f"{source}: cannot read the event script: {exc.strerror}", file=sys.stderr)
        return 2
    try:
        events = parse_events(text.splitlines(), source)
    except EventScriptError as exc:
        print(exc, file=sys.stderr)
        return 2
    replay(events, sys.stdout, sys.stderr, build=_builds()[args.framing])
    sys.stdout.flush()
    return 0


def _serve(argv: list[str]) -> int:
    try:
        from firmware_model.serve_cli import add_arguments, run
    except ImportError:
        print("serve is not available", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog="firmware-model serve",
                                     description="Run the emulated board on ptys.")
    add_arguments(parser)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:   # --help or a usage error: report its status
        return int(exc.code or 0)
    return run(args)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``firmware-model`` console script; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    # The docstring's first line without its reST literal marks: --help is plain text.
    parser = argparse.ArgumentParser(prog="firmware-model", description=__doc__.splitlines()[0].replace("``", ""))
    sub = parser.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("replay", help="run an event script and print every observable")
    rp.add_argument("events", metavar="EVENTS", nargs="?", help="event script file, or - for stdin")
    rp.add_argument("--nmea", metavar="LOG", help="play a recorded NMEA log (one sentence a line, # comments) "
                    "into the board, a burst a second at the UART rate, instead of an event script")
    rp.add_argument("--baud", type=int, default=9600, help="UART0 rate for --nmea (default 9600)")
    rp.add_argument("--origin", choices=("first-fix", "listing"), default="first-fix",
                    help="--nmea: firmware origin at the log's first fix as the firmware reads it (default), "
                    "or the listing's")
    rp.add_argument("--framing", choices=sorted(FRAMINGS), default="listing",
                    help="firmware build: the listing (default) or the Table 7.1 telemetry framing")
    sub.add_parser("serve", help="run the board on ptys for the bench", add_help=False)
    sub.add_parser("native", help="build a C firmware for the native board, or check two builds", add_help=False)
    if argv and argv[0] == "serve":
        return _serve(argv[1:])
    if argv and argv[0] == "native":
        from firmware_model.native.cli import main as native_main
        return native_main(argv[1:])
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return _replay(args)
