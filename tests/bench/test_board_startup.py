"""Starting the emulated board: its own start-up timeout, nothing left behind on failure."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

import hil.boards as boards
from hil.boards import STARTUP_TIMEOUT_S, BoardFailure, EmulatedBoard, board_command

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"


def open_fds() -> set:
    return set(os.listdir("/proc/self/fd"))


@pytest.fixture
def started(monkeypatch):
    """The board processes EmulatedBoard starts, to look at them afterwards."""
    procs = []
    real_popen = subprocess.Popen

    def popen(*args, **kw):
        proc = real_popen(*args, **kw)
        procs.append(proc)
        return proc
    monkeypatch.setattr(boards.subprocess, "Popen", popen)
    return procs


def test_a_board_without_hello_in_time_is_killed_and_its_links_closed(started, tmp_path):
    before = open_fds()
    with pytest.raises(BoardFailure, match="no hello from the board"):
        EmulatedBoard(stderr_path=tmp_path / "board-stderr.log", startup_timeout_s=0.0)
    (proc,) = started
    assert proc.poll() is not None          # killed and reaped, not left running
    assert open_fds() == before             # both ptys and the stderr file closed


def test_a_board_that_dies_at_start_up_says_why(started, tmp_path):
    before = open_fds()
    with pytest.raises(BoardFailure) as failure:
        EmulatedBoard('{"h_d": 40000}', stderr_path=tmp_path / "board-stderr.log")
    message = str(failure.value)
    assert "exited with status" in message and "expected a 16-bit C int, got 40000" in message
    assert "\n" not in message and "Traceback" not in message
    assert started[0].poll() is not None and open_fds() == before


def test_the_hello_wait_is_not_the_hung_board_watchdog(started):
    # A watchdog far shorter than any process start-up: the hello still has its own,
    # generous wait, so a loaded machine does not fail the start.
    assert STARTUP_TIMEOUT_S >= 30
    board = EmulatedBoard(timeout_s=1e-6)
    try:
        assert board.hello is not None and board.hello.lockstep
    finally:
        board.close()
    assert started[0].poll() == 0           # asked to quit, it quit


def test_the_board_runs_on_the_standard_library_alone():
    cmd, env = board_command("{}", "/dev/null", "/dev/null")
    assert cmd[:2] == [sys.executable, "-S"]
    # The same interpreter flags and path run the golden replay byte for byte: the
    # emulator needs nothing from site-packages.
    replay = subprocess.run([sys.executable, "-S", "-m", "firmware_model", "replay",
                             str(GOLDEN / "straight-north-20s.events")],
                            env=env, capture_output=True, timeout=60)
    assert replay.returncode == 0 and replay.stderr == b""
    assert replay.stdout == (GOLDEN / "straight-north-20s.out").read_bytes()


def test_the_exit_wait_reaps_a_process_that_quit_and_times_out_on_one_that_did_not():
    done = subprocess.Popen([sys.executable, "-c", "raise SystemExit(7)"])
    boards._wait_exit(done, 60.0)
    assert done.returncode == 7                      # reaped, with its status
    stuck = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        with pytest.raises(subprocess.TimeoutExpired):
            boards._wait_exit(stuck, 0.0)
        assert stuck.poll() is None
    finally:
        stuck.kill()
        stuck.wait()
