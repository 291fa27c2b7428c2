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


def killed_sweep(path: Path, out: Path, args: list, first_line: str) -> dict[int, bytes]:
    """Start ``hil sweep`` on ``path``, SIGKILL it once its first run has landed (its
    ``first_line`` on stderr) and return its processes of that moment (pid: command
    line), after waiting (bounded: 60 s) for them to be gone; asserts none is left."""
    proc = subprocess.Popen(HIL + ["sweep", str(path), "--out", str(out), "--workers", "2",
                                   "--progress", "lines", *args],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    try:
        assert proc.stderr.readline().startswith(first_line)     # workers and boards are up
        children = descendants(proc.pid)
        named = {p: _cmdline(p) for p in children}
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        assert wait_gone(children, timeout_s=60.0) == set()
    finally:
        proc.kill()
        proc.wait()
        proc.stderr.close()
    return named


def test_sigkill_of_a_sweep_ends_its_workers_and_boards(write_sweep, tmp_path):
    path = write_sweep(GRID_2X2.replace('values = [0.0, 3.0]', 'values = [0.0, 1.0, 2.0, 3.0]'))
    children = killed_sweep(path, tmp_path / "out", ["--no-plots"], "run 1/8 ")
    assert len(children) >= 2, children                      # at least a worker and its board


def test_sigkill_of_a_sweep_ends_its_plot_worker(write_sweep, tmp_path):
    """The sweep's plot worker, started before the runs, dies with the sweep as its run
    workers do (hil/sweep/plot_worker.py)."""
    children = killed_sweep(write_sweep(GRID_2X2), tmp_path / "out", [], "run 1/4 ")
    assert len([p for p, cmd in children.items() if b"hil.sweep.plot_worker" in cmd]) == 1, children


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def test_a_record_is_delivered_before_the_runs_plots_are_drawn(monkeypatch, tmp_path):
    """An interrupted sweep threw away failed runs that had flown but were still
    plotting (issue 29, defect 9): the worker now sends the record first. Here the
    "plots" wait for the parent to say it has the record (bounded: 60 s)."""
    import hil.sweep.task
    from hil.sweep.local_pool import LocalPool
    go_r, go_w = os.pipe()
    drawn = tmp_path / "drawn"

    def fake(task, warm=True, deliver=None):
        record = {"index": task["index"], "run_id": task["run_id"], "exit_code": 1}
        deliver(record)
        select.select([go_r], [], [], 60.0)
        drawn.write_text("plots")
        return record
    monkeypatch.setattr(hil.sweep.task, "run_task", fake)    # forked workers see it
    pool = LocalPool(1)
    try:
        records = pool.run([{"index": 0, "run_id": "r0"}])
        assert next(records)["exit_code"] == 1
        assert not drawn.exists()                # the record came while the plots were drawn
        os.write(go_w, b"x")
        assert list(records) == []
    finally:
        pool.close()                             # waits for the plots of the idle worker
        os.close(go_r)
        os.close(go_w)
    assert drawn.read_text() == "plots"


def test_run_task_delivers_a_failed_runs_record_before_its_plots(tmp_path):
    from hil.sweep.task import run_task
    seen = []
    task = {"index": 0, "run_id": "r0", "base": str(Path(__file__).resolve().parents[2] / "bench.toml"),
            "overrides": ["scenario.duration_s=3"], "run_dir": str(tmp_path / "runs" / "00000-r0"),
            "keep": "failed", "plot_failed": True}
    record = run_task(task, deliver=lambda r: seen.append((r["exit_code"], sorted(p.name for p in
                                                            (tmp_path / "runs" / "00000-r0").glob("*.png")))))
    assert seen == [(1, [])]                     # 3 s cannot make the switches: failed, no plots yet
    assert record["exit_code"] == 1
    assert {p.name for p in (tmp_path / "runs" / "00000-r0").glob("*.png")} == {"ground_track.png", "fig7_4.png"}
