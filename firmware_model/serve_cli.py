"""The ``firmware-model serve`` command: its options, its links and its board, around the
io server of :mod:`firmware_model.serve` (docs/io-protocol.md)."""
from __future__ import annotations

import os
import select
import signal
import sys
import time
import tty

from firmware_model.serve import BoardServer, _Fd, build_from_json


class _Stop(Exception):
    """Raised by the signal handler to leave the serve loop cleanly."""

def add_arguments(parser) -> None:
    """Declare ``serve``'s options on an argparse parser."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--pty", action="store_true",
                       help="create the ptys and print their slave paths (uart0, io; and radio "
                            "with --realtime); lock-step, it serves one hil run and exits when the "
                            "host quits")
    where.add_argument("--uart0", metavar="PATH", help="uart0 device (e.g. a pty slave)")
    parser.add_argument("--io", metavar="PATH", help="io device (required with --uart0 for lock-step)")
    parser.add_argument("--radio", metavar="PATH",
                        help="a device that gets a copy of every uart0 byte the board sends")
    parser.add_argument("--realtime", action="store_true",
                        help="run on the wall clock (ACLK 32768 Hz) instead of the host's T lines")
    parser.add_argument("--analog-v", metavar="V", nargs=4, type=float, default=(0.0, 0.0, 0.0, 0.0),
                        help="A0..A3 voltages held until the first V line (default 0 V)")
    parser.add_argument("--build-json", metavar="JSON", default="{}",
                        help="firmware build constants that differ from the listing, as a JSON object")
    parser.add_argument("--native", metavar="BUILD_DIR",
                        help="run a native firmware build (firmware-model native build) instead of the emulated "
                             "listing; its hello names the build")
    parser.add_argument("--coverage-out", metavar="DIR",
                        help="native, a --coverage build: write the gcov data (.gcda and .gcno) to DIR")
    parser.add_argument("--stats-out", metavar="FILE",
                        help="native: write the build and its timing proxy (blocks per ISR and main pass) as JSON "
                             "here when the board stops")


def _open_path(path: str, name: str, realtime: bool, blocking: bool = False) -> _Fd:
    try:
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
    except OSError as exc:
        raise SystemExit(f"firmware-model serve: cannot open {name} {path}: {exc.strerror}")
    return _Fd(fd, name, drop_when_full=realtime, blocking=blocking)


def _native_board(args):
    """The ``--native`` build's board (its gcov data to ``--coverage-out``), or None."""
    if not args.native:
        return None
    from firmware_model.native.board import NativeBoard
    from firmware_model.native.cbuild import BuildError
    try:
        native = NativeBoard(args.native)
        if args.coverage_out:
            native.coverage_to(args.coverage_out)
    except (BuildError, OSError) as exc:
        raise SystemExit(f"firmware-model serve: --native: {exc}")
    return native


def _board_factory(args, native):
    """A function making the board a power-on starts from: the emulated listing of
    ``--build-json``, or the native build (one library is one board: a power-on restores
    its statics), with the ``--analog-v`` inputs."""
    from firmware_model.board import Board
    build = build_from_json(args.build_json)

    def new_board():
        fresh = native if native is not None else Board(build=build)
        if native is not None:
            native.reset_stats()
        fresh.set_analog_inputs(*args.analog_v)
        return fresh
    return new_board


def _pty_links(realtime: bool) -> tuple:
    """(uart0, io, radio, slaves to hold) on new ptys, their slave paths printed."""
    ends = {}
    for name in ("uart0", "io") + (("radio",) if realtime else ()):
        master, slave = os.openpty()
        tty.setraw(slave)
        ends[name] = (master, slave)
        print(f"{name} {os.ttyname(slave)}", flush=True)
    if realtime:
        # A stand-in board runs on whether or not anyone is connected: its ptys come
        # and go with their users, and what nobody reads is lost, as on a wire.
        for _, slave in ends.values():
            os.close(slave)
        uart0, io, radio = (_Fd(ends[n][0], n, drop_when_full=True, reconnects=True)
                            for n in ("uart0", "io", "radio"))
        return uart0, io, radio, []
    # Hold the slaves open until the host has connected, or reads would fail with EIO.
    keep = [s for _, s in ends.values()]
    return _Fd(ends["uart0"][0], "uart0"), _Fd(ends["io"][0], "io", blocking=True), None, keep


def _links(args) -> tuple:
    """(uart0, io or None, radio or None, slaves to hold): the links the options name."""
    if args.pty:
        uart0, io, radio, keep = _pty_links(args.realtime)
    else:
        uart0 = _open_path(args.uart0, "uart0", args.realtime)
        # io None: no io link (a real uart0 alone)
        io = _open_path(args.io, "io", args.realtime, blocking=not args.realtime) if args.io else None
        radio, keep = None, []
    if args.radio:
        radio = _open_path(args.radio, "radio", True)
    return uart0, io, radio, keep


def run(args) -> int:
    """Entry point of ``firmware-model serve``; returns the exit status."""
    native = _native_board(args)
    new_board = _board_factory(args, native)
    try:
        board = new_board()
    except ValueError as exc:
        raise SystemExit(f"firmware-model serve: {exc}")

    def stop(signum, frame):
        raise _Stop()

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    uart0, io, radio, keep = _links(args)
    board.power_on()

    def powered_board():
        fresh = new_board()
        fresh.power_on()
        return fresh
    server = BoardServer(board, uart0, io, radio=radio,
                         clock=time.monotonic if args.realtime else None, new_board=powered_board)
    try:
        if keep:
            # Wait for the host's first io line, then let go of our slave copies so that
            # the host closing its side ends the serve loop.
            assert io is not None  # slaves are kept only on ptys, which always have io
            select.select([io.fd], [], [])
            for fd in keep:
                os.close(fd)
        return server.serve()
    except (_Stop, BrokenPipeError):
        return 0
    finally:
        if native is not None:
            native.dump_coverage()
            if args.stats_out:
                native.write_stats(args.stats_out)
        sys.stdout.flush()
