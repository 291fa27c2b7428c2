"""The board in the host's process (``board.link = "memory"``): the one place hil loads
the board package, by name.

A link is a pipe for the same bytes (docs/architecture.md). Here the pipe is a pair of
:class:`~hil.link.memory.MemoryLink` and the far end is the very ``BoardServer`` that
``firmware-model serve`` runs: it parses the same io lines and writes the same answers,
only it is driven by the host's io writes instead of by its own reads. Each io write
is acted on before the write returns, so when the host reads, everything the board had
to say about what it was sent is there. Nothing else of the board package is used, so
the host still knows the board only as bytes; the package is imported by name here and
nowhere else in hil.
"""
from __future__ import annotations

import importlib
import traceback
from pathlib import Path

from hil.link.base import LinkClosed
from hil.link.memory import MemoryLink

#: The package of the emulated board (``firmware-model``), loaded by name.
BOARD_PACKAGE = "firmware_model"


def load_board_package() -> None:
    """Import the emulated board's modules now (a sweep's process, before it forks its
    workers: each would otherwise import them on its first run)."""
    importlib.import_module(f"{BOARD_PACKAGE}.serve")
    importlib.import_module(f"{BOARD_PACKAGE}.board")


class BoardStartError(Exception):
    """The board could not be made (a bad build, a native library that does not load)."""


class _Starved(Exception):
    """A barrier waits for uart0 bytes the host never wrote: with nobody else to write
    them, it would wait for ever."""


def _never(links, timeout_s):
    raise _Starved


class _BoardEnd:
    """A memory link's board end, as ``BoardServer`` expects a descriptor."""

    connected = True

    def __init__(self, link: MemoryLink):
        self.link = link

    def fileno(self) -> int:
        return -1       # never waited on: the server's wait is :func:`_never`

    def read(self) -> bytes | None:
        """What the host wrote (b"" if nothing), None once the host end is closed."""
        try:
            return self.link.read(0.0)
        except LinkClosed:
            return None

    def write(self, data: bytes) -> None:
        self.link.write(data)


class InProcessServer:
    """A board and its io server on two memory link pairs; the host ends are
    :attr:`uart0` and :attr:`io`, and the hello is waiting on :attr:`io` already.

    Parameters
    ----------
    build_json : str
        The emulated firmware's build, as ``firmware-model serve --build-json`` takes it.
    native : dict or None
        A native build: ``directory`` and ``stats`` (written when the board stops), as
        :func:`hil.boards.board_command` takes them. Not a coverage build: gcov counts per
        process, so such a board runs in its own (hil/runner.py).
    stderr_path : Path or None
        The board's stderr file: created empty; a board that raises writes its
        traceback there, as a board process would.

    Raises
    ------
    BoardStartError
        The board could not be made.
    """

    def __init__(self, build_json: str = "{}", native: dict | None = None, stderr_path: Path | None = None):
        serve = importlib.import_module(f"{BOARD_PACKAGE}.serve")
        self.native_spec = native
        self.stderr_path = stderr_path
        if stderr_path is not None:
            open(stderr_path, "wb").close()
        self._native = None
        try:
            if native is not None:
                native_board = importlib.import_module(f"{BOARD_PACKAGE}.native.board")
                board = self._native = native_board.NativeBoard(native["directory"])
            else:
                board = importlib.import_module(f"{BOARD_PACKAGE}.board").Board(
                    build=serve.build_from_json(build_json))
            board.set_analog_inputs(0.0, 0.0, 0.0, 0.0)   # serve's --analog-v default
            board.power_on()
        except SystemExit as exc:       # build_from_json's one-line refusal
            raise BoardStartError(str(exc)) from None
        except Exception as exc:   # the board package's own errors (a native build's) included
            raise BoardStartError(f"{type(exc).__name__}: {exc}") from None
        self.uart0, board_uart0 = MemoryLink.pair("uart0")
        self.io, self._board_io = MemoryLink.pair("io")
        self._ends = (board_uart0, self._board_io)
        self.server = serve.BoardServer(board, _BoardEnd(board_uart0), _BoardEnd(self._board_io), wait=_never)
        #: How the board stopped (None while it runs), in the words of a process's exit.
        self.stopped: str | None = None
        self.server.start()
        self._board_io.on_receive = self._pump

    def _pump(self) -> None:
        """Act on what the host just wrote on io."""
        data = self._board_io.read(0.0)
        try:
            go = self.server.feed(data)
        except _Starved:
            self._stop("stopped: a barrier waits for uart0 bytes the host never wrote")
        except Exception as exc:    # a defect of the board is the board's failure, not the host's
            if self.stderr_path is not None:
                with open(self.stderr_path, "a") as fh:
                    traceback.print_exc(file=fh)
            self._stop(f"raised {type(exc).__name__}: {exc}")
        else:
            if not go:
                self._stop("exited with status 0")

    def _stop(self, how: str) -> None:
        """The board ends: what it sent stays readable, further writes find it gone."""
        self.stopped = how
        for end in self._ends:
            end.close()
        if self._native is not None:
            if self.native_spec and self.native_spec.get("stats"):
                self._native.write_stats(self.native_spec["stats"])
            self._native = None

    def close(self) -> None:
        """Stop the board (if it runs) and close the host ends."""
        if self.stopped is None:
            self._stop("exited with status 0")
        self.uart0.close()
        self.io.close()
