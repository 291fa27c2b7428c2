"""A real MAVProxy watching ``hil run --mavlink`` on 127.0.0.1: the names it shows.

``make test`` installs MAVProxy without its declared dependencies (OpenCV and VTK, some
300 MB, for views the console does not use): this test runs the ``mavproxy.py`` beside the
test's Python, else the one on PATH or named by ``$HIL_MAVPROXY``, and is skipped where
there is none.
The other ground-station tests use a pymavlink peer; this one checks what MAVProxy 1.8
itself makes of the vehicles (its start-up: about 1.3 s to "Waiting for heartbeat").
The reference is MAVProxy's own console text.
"""
import os
import queue
import shutil
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BESIDE = Path(sys.executable).with_name("mavproxy.py")     # the venv's, from make test
MAVPROXY = os.environ.get("HIL_MAVPROXY") or (str(BESIDE) if BESIDE.is_file() else shutil.which("mavproxy.py"))
pytestmark = pytest.mark.skipif(not MAVPROXY, reason="mavproxy.py not installed ($HIL_MAVPROXY)")
TIMEOUT_S = 60.0     # bound of every wait for MAVProxy's output


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Console:
    """MAVProxy's stdout, line by line, read on a thread (``wait_for`` is bounded)."""

    def __init__(self, proc):
        self.lines: list[str] = []
        self._queue: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, args=(proc.stdout,), daemon=True).start()

    def _read(self, stream):
        for line in stream:
            self._queue.put(line.rstrip("\n"))
        self._queue.put(None)

    def wait_for(self, text: str) -> None:
        while not any(text in line for line in self.lines):
            line = self._queue.get(timeout=TIMEOUT_S)
            if line is None:
                raise AssertionError(f"MAVProxy ended before {text!r}:\n" + "\n".join(self.lines))
            self.lines.append(line)


def test_mavproxy_names_the_mode_the_vehicles_and_the_mission(tmp_path):
    port = free_udp_port()
    proxy = subprocess.Popen([MAVPROXY, f"--master=udpin:127.0.0.1:{port}", "--non-interactive",
                              f"--state-basedir={tmp_path}"], stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)
    try:
        console = Console(proxy)
        console.wait_for("Waiting for heartbeat")
        run = subprocess.run([sys.executable, "-m", "hil", "run", str(REPO / "bench.toml"), "--out",
                              str(tmp_path / "run"), "--quiet", "--set", "scenario.duration_s=30", "--set",
                              "output.plots=false", "--mavlink", f"udpout:127.0.0.1:{port}", "--pace", "10"],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 1, run.stderr        # 30 s: too short for eight switches
        console.wait_for("DISARMED")
    finally:
        proxy.kill()
        proxy.wait(timeout=TIMEOUT_S)
    text = "\n".join(console.lines)
    for seen in ("Detected vehicle 1:1", "Mode AUTO", "ARMED", "Detected vehicle 2:1", "waypoint 1",
                 "waypoint 2", "AP: run complete: FAILED"):
        assert seen in text, seen
    assert "Mode(0x" not in text
