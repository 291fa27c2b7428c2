"""The host's handle on a board: two links and the way time is driven.

A board is only ever bytes on ``uart0`` and lines on ``io``. Two kinds:

* lock-step (the emulated board, or any board whose io hello says ``lockstep``):
  the host sends ``T`` to move the board's clock and ``S`` barriers to know when the
  board has reacted; the run is byte-identical at any speed;
* real time (a real board): the host paces by the wall clock and reads what comes.
"""
from __future__ import annotations

import ctypes
import os
import select
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from hil.link import Link, LinkError, PtyLink, open_link, read_sending
from hil.link import io_protocol as iop


#: How long a board may take to say hello after it is started or opened (s), apart from
#: the hung-board watchdog (``timeout_s``): an emulated board's Python start-up takes a
#: tenth of a second on an idle machine and many times that on a loaded CI runner.
STARTUP_TIMEOUT_S = 60.0


class BoardFailure(Exception):
    """The board or one of its links stopped working; the message says what and when."""


@dataclass
class Collected:
    """What the board sent since the last collect: uart0 bytes and io lines, in order.

    ``lines`` are the board's io lines as bytes (no line end), parsed by whoever needs
    them: the loop reads the few kinds it acts on straight from the bytes.
    """
    tx0: bytes = b""
    lines: list = field(default_factory=list)
    sync: iop.SyncAck | None = None

    @property
    def messages(self) -> list:
        """The lines as message objects (:func:`hil.link.io_protocol.parse_board_line`)."""
        return [iop.parse_board_line(line.decode("ascii", "replace")) for line in self.lines]


def _libc_prctl():
    try:
        return ctypes.CDLL("libc.so.6", use_errno=True).prctl
    except (OSError, AttributeError):
        return None


# Looked up here, not in the child: between fork and exec the child may only do what
# needs no lock another thread of the host could have held (a background thread may be
# loading a shared library when a board is started).
_PRCTL = _libc_prctl()


def _die_with_parent() -> None:
    """In the child: get SIGKILL when the host dies, so no board outlives it (Linux)."""
    if _PRCTL is not None:
        _PRCTL(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _ack_count(line: bytes) -> int | None:
    """The byte count of an ``S n t`` line, or None if it is not one (such a line is
    parsed, and refused, with the other lines)."""
    if line[:2] != b"S ":
        return None
    try:
        return int(line.split()[1])
    except (IndexError, ValueError):
        return None


def _covers(count: int | None, until_sync: int | None) -> bool:
    return count is not None and until_sync is not None and count >= until_sync


def _nth_ack(lines: list, start: int, seen: int, n: int) -> tuple[int | None, int]:
    """(index of the ``n``-th ack line counted from the start of ``lines``, or None; the
    acks counted up to ``len(lines)``), resuming a count of ``seen`` acks before ``start``."""
    for i in range(start, len(lines)):
        if lines[i][:2] == b"S ":
            seen += 1
            if seen == n:
                return i, seen
    return None, seen


class BoardHandle:
    """Common part of both kinds: the two links, the io line parser, collection.

    Parameters
    ----------
    uart0, io : Link
        The links; ``io`` may be None for a real board with no bridge.
    timeout_s : float
        Wall-clock watchdog: how long to wait for the board before declaring it hung.
    io_log : callable or None
        Called as ``io_log(direction, lines)`` for the run's io.log: ``">"`` or ``"<"``
        and the lines sent or taken at once, a list of bytes (or one line, bytes or str).
    """

    lockstep = False
    #: Process id of an emulated board (None for a real one, or one in the host's process).
    pid: int | None = None
    #: Where the board's stderr goes (an emulated board's), or None.
    stderr_path: Path | None = None

    def __init__(self, uart0: Link, io: Link | None, timeout_s: float = 10.0, io_log=None):
        self.uart0, self.io = uart0, io
        self.timeout_s = timeout_s
        self.io_log = io_log
        self._new_exchange()

    def _new_exchange(self) -> None:
        """Nothing sent, read or said yet: a board just started (or renewed)."""
        self._lines = iop.LineBuffer()
        self.uart0_bytes_sent = 0
        self.hello: iop.Hello | None = None
        self._backlog: list = []   # board lines read but not yet taken by the loop
        self._io_held: list = []   # io lines kept back for the next write

    # -- host -> board -------------------------------------------------------------
    def send_uart0(self, data: bytes) -> None:
        """Put bytes on the uart0 wire (host -> board)."""
        if data:
            self.uart0.write(data)
            self.uart0_bytes_sent += len(data)

    def send_io_lines(self, lines: list, hold: bool = False) -> None:
        """Send io lines, in one write with any held before them.

        ``hold`` keeps them back until the next send: a lock-step board acts on lines
        only in their order, so lines that need no answer may wait for the next
        barrier and share its write.
        """
        if self.io is None:
            return
        if lines:
            if self.io_log is not None:
                self.io_log(">", lines)
            self._io_held.extend(lines)
        if not hold and self._io_held:
            data = b"".join(self._io_held)
            self._io_held.clear()
            self.io.write(data)

    # -- board -> host -------------------------------------------------------------
    def _read_lines(self, timeout_s: float) -> list:
        """Board lines that have arrived on io, as bytes, not yet consumed. A hello (after
        a reset) is noted as it is read."""
        assert self.io is not None
        # Queued uart0 bytes go out while we wait: a lock-step board drains uart0 only
        # at a barrier, so a long run is delivered as the board takes it (hil/link/base.py).
        lines = self._lines.feed_lines(read_sending(self.io, timeout_s, (self.uart0,)))
        for line in lines:
            if line[:2] == b"H ":
                msg = iop.parse_board_line(line.decode("ascii", "replace"))
                if isinstance(msg, iop.Hello):
                    self.hello = msg
        return lines

    def collect(self, until_sync: int | None = None, idle=None, acks: int | None = None,
                log: bool = True) -> Collected:
        """Gather what the board sent. With ``until_sync``, wait for the first ack ``S n t``
        with ``n >= until_sync``; with ``acks``, for the ``acks``-th ack among the lines not
        yet taken (how :class:`hil.loop.exchange.BoardExchange` names its barriers: by
        their order, which no two share). The board's lines up to that ack are taken,
        later ones wait for the next collect. ``log`` False: not written to io.log.

        ``idle``, if given, is called once before waiting: work the caller can do while
        the board is busy (it must not talk to the board).
        """
        got = Collected()
        pending, self._backlog = self._backlog, []
        if self.io is not None:
            pending.extend(self._read_lines(0.0))
            if until_sync is not None or acks is not None:
                at = self._wait_ack(pending, until_sync, acks, idle)
                ack = iop.parse_board_line(pending[at].decode("ascii", "replace"))
                got.sync = ack if isinstance(ack, iop.SyncAck) else None
                pending, self._backlog = pending[:at + 1], pending[at + 1:]
        if pending and log and self.io_log is not None:
            # Lines are logged when the loop takes them, not when they happen to be
            # read, so that io.log is the same bytes whatever the timing.
            self.io_log("<", pending)
        got.lines = pending
        # The board writes uart0 before it acknowledges a barrier, so after the ack
        # everything it sent for this barrier is already readable.
        got.tx0 = self.uart0.read(0.0)
        return got

    def _wait_ack(self, pending: list, until_sync: int | None, acks: int | None, idle) -> int:
        """Read into ``pending`` until the ack :meth:`collect` waits for is there; its index."""
        deadline = None
        searched = seen = 0
        while True:
            if acks is not None:
                at, seen = _nth_ack(pending, searched, seen, acks)
            else:
                at = next((i for i in range(searched, len(pending))
                           if _covers(_ack_count(pending[i]), until_sync)), None)
            if at is not None:
                return at
            searched = len(pending)
            if idle is not None:
                idle()
                idle = None
                pending.extend(self._read_lines(0.0))
                continue
            if deadline is None:
                deadline = time.monotonic() + self.timeout_s
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._backlog = pending
                what = f"S {until_sync}" if acks is None else f"number {acks} from now"
                raise BoardFailure(f"the board did not answer barrier {what} "
                                   f"within {self.timeout_s:g} s (hung?)")
            pending.extend(self._wait_io(remaining))

    def _wait_io(self, timeout_s: float) -> list:
        """Wait up to ``timeout_s`` (at most 0.5 s) for board lines; see :meth:`_read_lines`."""
        return self._read_lines(min(timeout_s, 0.5))

    def wait_hello(self, timeout_s: float | None = None) -> iop.Hello | None:
        """Wait for the board's io hello (None when there is no io link).

        ``timeout_s`` defaults to the hung-board watchdog; a board being started is given
        :data:`STARTUP_TIMEOUT_S` instead.
        """
        if self.io is None:
            return None
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + timeout_s
        pending = []
        while self.hello is None:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise BoardFailure(f"no hello from the board on {self.io.name} within "
                                   f"{timeout_s:g} s")
            pending.extend(self._wait_io(remaining))     # notes the hello as it is read
        at = next(i for i, line in enumerate(pending) if line[:2] == b"H "
                  and isinstance(iop.parse_board_line(line.decode("ascii", "replace")), iop.Hello))
        self._backlog.extend(pending[at + 1:])
        if self.io_log is not None:
            self.io_log("<", pending[:at + 1])
        return self.hello

    def close(self, kill: bool = False) -> None:
        """Release the links (``kill`` matters only for a board process)."""
        for link in (self.uart0, self.io):
            if link is not None:
                try:
                    link.close()
                except OSError:
                    pass

    def exit_status(self) -> str | None:
        """How the board process ended ("killed by signal 9"), None if running or unknown."""
        return None

    def stderr_tail(self, n_lines: int = 20) -> str:
        """The last lines of the board's stderr file ("" when it has none)."""
        if not self.stderr_path or not Path(self.stderr_path).exists():
            return ""
        lines = Path(self.stderr_path).read_text(errors="replace").splitlines()
        return "\n".join(lines[-n_lines:])


def board_command(build_json: str, uart0_path: str, io_path: str, native: dict | None = None) -> tuple[list, dict]:
    """The command line and environment that start ``firmware-model serve``.

    ``native``: the native board's ``directory`` (a firmware build), ``stats`` (where it
    writes its timing proxy when it stops) and ``coverage`` (the directory for its gcov
    data, or None).

    The emulator needs only the standard library and ships in the same distribution as
    ``hil``, so it runs from the directory that holds both with ``-S``: without
    site-packages and their ``.pth`` hooks (an editable install's import hook alone is a
    fifth of its start-up).
    """
    args = ["-m", "firmware_model", "serve", "--uart0", uart0_path, "--io", io_path,
            "--build-json", build_json]
    env = dict(os.environ)
    if native is not None:
        args += ["--native", native["directory"], "--stats-out", native["stats"]]
        if native.get("coverage"):
            args += ["--coverage-out", native["coverage"]]
    root = Path(__file__).resolve().parent.parent
    if not (root / "firmware_model" / "__main__.py").is_file():
        return [sys.executable, *args], env      # installed apart: the ordinary way
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH")]))
    return [sys.executable, "-S", *args], env


def _wait_exit(proc: subprocess.Popen, timeout_s: float) -> None:
    """``proc.wait(timeout_s)``, woken the moment the process exits: Popen's own wait with
    a timeout polls, sleeping up to 50 ms past a board that took 5 ms to quit.

    Raises
    ------
    subprocess.TimeoutExpired
        Still running after ``timeout_s`` (s).
    """
    try:
        fd = os.pidfd_open(proc.pid)        # Linux 5.3 and later
    except (AttributeError, OSError):
        proc.wait(timeout=timeout_s)
        return
    try:
        if not select.select([fd], [], [], timeout_s)[0]:
            raise subprocess.TimeoutExpired(proc.args, timeout_s)
    finally:
        os.close(fd)
    proc.wait()                             # exited: reaped at once


class EmulatedBoard(BoardHandle):
    """``firmware-model serve`` as a child process on two fresh ptys, driven lock-step.

    A board that does not say hello within ``startup_timeout_s`` (or dies first) is
    killed and its links closed before the failure is raised: nothing is left running.
    """

    lockstep = True

    def __init__(self, build_json: str = "{}", timeout_s: float = 10.0, io_log=None,
                 stderr_path: Path | None = None, startup_timeout_s: float = STARTUP_TIMEOUT_S,
                 wait: bool = True, native: dict | None = None):
        self.build_json = build_json
        self.native = native    # a native firmware build (board_command): never renewed
        uart0, io = PtyLink("uart0"), PtyLink("io")
        super().__init__(uart0, io, timeout_s, io_log)
        self.stderr_path = stderr_path
        self.proc: subprocess.Popen | None = None
        self._stderr: BinaryIO | int = subprocess.DEVNULL
        try:
            if stderr_path:
                self._stderr = open(stderr_path, "wb")
            cmd, env = board_command(build_json, uart0.slave_path, io.slave_path, native)
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=self._stderr, preexec_fn=_die_with_parent,
                                         close_fds=True, env=env)
            self.pid = self.proc.pid
        except BaseException:
            self.close(kill=True)
            raise
        if wait:
            self.become_ready(startup_timeout_s)

    def become_ready(self, startup_timeout_s: float = STARTUP_TIMEOUT_S) -> None:
        """Wait for the hello of a board started with ``wait=False`` or renewed (whose
        ``io_log`` and ``stderr_path`` its run may have set since).

        Raises
        ------
        BoardFailure
            No hello in ``startup_timeout_s`` (s), or the process died; it is killed and
            its links closed first.
        """
        try:
            self.wait_hello(startup_timeout_s)
        except (BoardFailure, LinkError) as exc:
            self.close(kill=True)
            tail = self.stderr_tail(3).replace("\n", " | ")
            raise BoardFailure(f"{exc}" + (f"; board stderr: {tail}" if tail else "")) from exc
        except BaseException:
            self.close(kill=True)
            raise
        for link in (self.uart0, self.io):
            if isinstance(link, PtyLink):
                link.release_slave()

    def renew(self) -> None:
        """Make this process a new board for another run (``N``); its hello is waited for
        by :meth:`become_ready`, as a freshly started board's is. Only after a run that
        ended cleanly (whose exchange took every ack it was owed).

        Raises
        ------
        BoardFailure, LinkError
            The board did not answer or its links are gone.
        """
        assert self.io is not None      # an emulated board always has its io link
        self.io_log = None
        self.io.write(iop.NEW_BOARD_LINE)
        self.uart0.drop_pending()       # the renewed board drops what the old one never took
        self._new_exchange()

    def _wait_io(self, timeout_s: float) -> list:
        self.check_alive()
        return super()._wait_io(timeout_s)

    def exit_status(self) -> str | None:
        code = self.proc.poll() if self.proc is not None else None
        if code is None:
            return None
        return f"killed by signal {-code}" if code < 0 else f"exited with status {code}"

    def check_alive(self) -> None:
        how = self.exit_status()
        if how is not None:
            raise BoardFailure(f"the board process {how}")

    def close(self, kill: bool = False) -> None:
        """Stop the board process: ``Q`` and a short wait, or at once with ``kill``."""
        if self.proc is not None and self.proc.poll() is None:
            if not kill and self.io is not None:
                try:
                    self.io.write(iop.QUIT_LINE)
                    _wait_exit(self.proc, 2.0)
                except (LinkError, subprocess.TimeoutExpired):
                    pass
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
        super().close()
        if not isinstance(self._stderr, int):
            self._stderr.close()


class InProcessBoard(BoardHandle):
    """The emulated (or a native) board in the host's process, on memory links
    (``board.link = "memory"``, hil/link/inprocess.py), driven lock-step as
    :class:`EmulatedBoard` is, with the same bytes on both links.

    It has said hello when made. What it answers to a write is there when the write
    returns, so a barrier not answered by then never will be: that is a failure at
    once, not after the watchdog.

    Raises
    ------
    BoardFailure
        The board could not be made (a bad build, a native library that does not load).
    """

    lockstep = True

    def __init__(self, build_json: str = "{}", timeout_s: float = 10.0, io_log=None,
                 stderr_path: Path | None = None, native: dict | None = None):
        from hil.link.inprocess import BoardStartError, InProcessServer
        try:
            self.server = InProcessServer(build_json, native, stderr_path)
        except BoardStartError as exc:
            raise BoardFailure(f"the board did not start: {exc}") from None
        self.build_json, self.native, self.stderr_path = build_json, native, stderr_path
        super().__init__(self.server.uart0, self.server.io, timeout_s, io_log)
        self.wait_hello()

    def become_ready(self, startup_timeout_s: float = STARTUP_TIMEOUT_S) -> None:
        """Ready since it was made (it said hello then)."""

    def _wait_io(self, timeout_s: float) -> list:
        lines = self._read_lines(0.0)
        if not lines:
            self.check_alive()
            raise BoardFailure("the board (in this process) had nothing more to say: it did not answer "
                               "what it was sent")
        return lines

    def exit_status(self) -> str | None:
        return self.server.stopped

    def check_alive(self) -> None:
        how = self.exit_status()
        if how is not None:
            raise BoardFailure(f"the board {how}")

    def close(self, kill: bool = False) -> None:
        """Stop the board (its native figures are written then) and close the links."""
        self.server.close()
        super().close()


class SerialBoard(BoardHandle):
    """A board on real ports (or pyserial URLs). Lock-step if its io hello says so."""

    def __init__(self, uart0_url: str, io_url: str | None, baud: int = 9600,
                 timeout_s: float = 10.0, io_log=None, io_baud: int = 115200):
        uart0 = open_link(uart0_url, baud, "uart0")
        io = open_link(io_url, io_baud, "io") if io_url else None
        super().__init__(uart0, io, timeout_s, io_log)
        if io is not None:
            self.send_io_lines([iop.IDENTIFY_LINE])
            self.wait_hello()
            self.lockstep = bool(self.hello and self.hello.lockstep)
            if not self.lockstep:
                self._reset_from_power_on()

    def _reset_from_power_on(self) -> None:
        """``R``, and wait for the new hello: a real-time board runs on between runs, so
        without it a run would inherit the last flight's waypoint index and calibration
        (an emulated board is a new process each run). docs/io-protocol.md, "A real-time
        board"."""
        self.hello = None
        self.send_io_lines([iop.RESET_LINE])
        try:
            self.wait_hello()
        except BoardFailure as exc:
            raise BoardFailure(f"{exc} after R (reset): a bridge resets the board on R and answers "
                               "with its hello (docs/io-protocol.md)") from None
