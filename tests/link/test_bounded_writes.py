"""Writing to a link never waits (issue 29, defect 1): a lock-step board drains uart0 only
at its barriers, so a host that waited for a full pty buffer before sending the barrier
waited forever. What the far end does not take is queued and goes while the host waits
for the board's answer; a board that takes nothing fails within the watchdog."""
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hil.boards import BoardFailure, EmulatedBoard
from hil.link import MemoryLink, PtyLink, read_sending
from hil.link import io_protocol as iop

REPO = Path(__file__).resolve().parents[2]
#: Far more than any pty buffer (Linux: 4 KiB of line discipline plus some 64 KiB of
#: flip buffers), so that a write that waited for room would wait for ever.
BIG = 1 << 20


class FrozenClock:
    """A monotonic clock that never moves: the deadline is never reached by time."""

    def monotonic(self) -> float:
        return 0.0


def test_a_write_larger_than_the_pty_buffer_returns_at_once_and_queues_the_rest():
    link = PtyLink("uart0")
    far = os.open(link.slave_path, os.O_RDWR | os.O_NOCTTY)
    try:
        payload = bytes(i % 251 for i in range(BIG))
        link.write(payload)                  # before: blocked in select() with no timeout
        assert 0 < link.pending_out < BIG
        link.write(b"tail")                  # queued behind, in order
        got = bytearray()
        while len(got) < BIG + 4:
            got += os.read(far, 65536)
            link.send_pending()
        assert bytes(got) == payload + b"tail" and link.pending_out == 0
    finally:
        os.close(far)
        link.close()


#: A board stand-in: reads uart0 until it has all the bytes, then answers on io.
DRAIN_THEN_ANSWER = """
import os, sys
uart0, io = (os.open(p, os.O_RDWR | os.O_NOCTTY) for p in sys.argv[1:3])
total, want = 0, int(sys.argv[3])
while total < want:
    total += len(os.read(uart0, 65536))
os.write(io, b"S %d 0\\n" % total)
"""


def test_read_sending_sends_other_links_outboxes_while_it_waits():
    """The answer comes only once every queued uart0 byte has reached the far end, so
    the read returns it only if it sent the outbox while it waited."""
    uart0, io = PtyLink("uart0"), PtyLink("io")
    uart0.write(b"x" * BIG)
    assert uart0.pending_out > 0
    far = subprocess.Popen([sys.executable, "-c", DRAIN_THEN_ANSWER, uart0.slave_path, io.slave_path, str(BIG)])
    try:
        buf = iop.LineBuffer()
        lines: list = []
        while not lines:
            data = read_sending(io, 60.0, (uart0,))
            assert data, "no answer within 60 s"
            lines = buf.feed(data)
        assert lines == [f"S {BIG} 0"] and uart0.pending_out == 0
    finally:
        far.kill()
        far.wait()
        uart0.close()
        io.close()


def test_read_sending_with_no_descriptor_is_a_plain_read():
    host, board = MemoryLink.pair("io")
    board.write(b"S 0 0\n")
    assert read_sending(host, 0.0, (), clock=FrozenClock()) == b"S 0 0\n"
    assert host.pending_out == 0


def test_a_lock_step_barrier_behind_a_run_longer_than_the_pty_buffer_is_answered(tmp_path):
    board = EmulatedBoard(stderr_path=tmp_path / "board-stderr.log")
    try:
        garbage = bytes(range(1, 36)) * 3000          # 105 kB, no '$': the firmware skips it
        board.send_uart0(garbage)
        board.send_io_lines([iop.sync_line(len(garbage))])
        got = board.collect(until_sync=len(garbage))
        assert got.sync is not None and got.sync.uart0_bytes_total == len(garbage)
        assert board.uart0.pending_out == 0
    finally:
        board.close()


def test_a_board_that_takes_nothing_fails_within_the_watchdog(tmp_path):
    """The board is stopped (SIGSTOP): the barrier is never answered, and collect gives
    up after ``timeout_s`` instead of hanging on the full pty."""
    board = EmulatedBoard(stderr_path=tmp_path / "board-stderr.log", timeout_s=0.5)
    try:
        os.kill(board.pid, signal.SIGSTOP)
        board.send_uart0(b"\x01" * BIG)
        board.send_io_lines([iop.sync_line(BIG)])
        with pytest.raises(BoardFailure, match="did not answer barrier"):
            board.collect(until_sync=BIG)
    finally:
        os.kill(board.pid, signal.SIGCONT)             # so that it can be killed cleanly
        board.close(kill=True)


FIVE_BURSTS = "".join("[[faults.uart_garbage]]\nt_s = 5.0\nnbytes = 4096\n" for _ in range(5))


def test_five_4096_byte_garbage_bursts_in_one_epoch_complete(tmp_path):
    """The repro of the issue: 20 kB on uart0 in one epoch. Run as a process, bounded, so
    that a regression fails instead of hanging the suite."""
    cfg = tmp_path / "bench.toml"
    cfg.write_text((REPO / "bench.toml").read_text() + "\n" + FIVE_BURSTS)
    proc = subprocess.run([sys.executable, "-m", "hil", "run", str(cfg), "--out", str(tmp_path / "run"),
                           "--set", "scenario.duration_s=7", "--set", "output.plots=false", "--quiet"],
                          capture_output=True, text=True, timeout=300, cwd=REPO)
    assert proc.returncode == 1, proc.stderr          # 7 s is too short for the waypoint criterion
    run = tmp_path / "run"
    nmea = (run / "gps.nmea").read_bytes()
    assert len((run / "uart0-rx.bin").read_bytes()) == len(nmea) + 5 * 4096
    assert json.loads((run / "summary.json").read_text())["error"] is None
