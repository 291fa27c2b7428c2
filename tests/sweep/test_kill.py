"""A sweep killed with SIGKILL takes its workers and their boards with it (issue 29,
defect 3): nobody is left holding the ptys and results.csv."""
from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
from pathlib import Path

from tests.sweep.conftest import GRID_2X2

HIL = [sys.executable, "-m", "hil"]


def descendants(pid: int) -> set[int]:
    """Every process under ``pid``, from /proc (ppid is the 4th field of /proc/N/stat)."""
    parent_of = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue                    # exited meanwhile
            parent_of[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parent_of.items() if pp in frontier} - found
        found |= frontier
    return found


def wait_gone(pids: set[int], timeout_s: float) -> set[int]:
    """The pids still running after waiting up to ``timeout_s`` for each (a pidfd is
    readable once its process has ended)."""
    alive = set()
    for pid in pids:
        try:
            fd = os.pidfd_open(pid)
        except ProcessLookupError:
            continue
        try:
            if not select.select([fd], [], [], timeout_s)[0]:
                alive.add(pid)
        finally:
            os.close(fd)
    return alive


def test_sigkill_of_a_sweep_ends_its_workers_and_boards(write_sweep, tmp_path):
    path = write_sweep(GRID_2X2.replace('values = [0.0, 3.0]', 'values = [0.0, 1.0, 2.0, 3.0]'))
    proc = subprocess.Popen(HIL + ["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2",
                                   "--progress", "lines", "--no-plots"],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    try:
        assert proc.stderr.readline().startswith("run 1/8 ")     # workers and boards are up
        children = descendants(proc.pid)
        assert len(children) >= 2, children                      # at least a worker and its board
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        assert wait_gone(children, timeout_s=60.0) == set()
    finally:
        proc.kill()
        proc.wait()
        proc.stderr.close()
