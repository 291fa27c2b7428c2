"""One writer per output directory (issue 29, defect 5): a second ``hil run`` or
``hil sweep`` on a directory in use is refused at once, naming the holder; the lock
goes with its holder, however it dies."""
from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hil.outlock import LOCK_NAME, DirLock, DirLocked
from hil.rundir import RunDirError, prepare_run_dir, release_run_dir
from hil.sweep.run import prepare, run_sweep
from hil.sweep.spec import SweepError
from tests.sweep.conftest import GRID_2X2

REPO = Path(__file__).resolve().parents[2]
#: A holder: takes the lock, says so on stdout, and keeps it until its stdin closes.
HOLD = ("import sys; from hil.outlock import DirLock; lock = DirLock(sys.argv[1]); "
        "print('held', flush=True); sys.stdin.read()")


@pytest.fixture
def holder(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(d)], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, cwd=REPO)
    assert proc.stdout.readline() == "held\n"
    yield d, proc
    proc.kill()
    proc.wait()
    proc.stdin.close()
    proc.stdout.close()


def test_a_second_hil_run_on_a_directory_in_use_is_refused_naming_the_holder(holder):
    d, proc = holder
    (d / "summary.json").write_text("the holder's")
    run = subprocess.run([sys.executable, "-m", "hil", "run", "bench.toml", "--out", str(d),
                          "--set", "scenario.duration_s=3", "--set", "output.plots=false", "--quiet"],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr
    assert lines[0].startswith(f"hil: {d}: in use by pid {proc.pid} (")
    assert (d / "summary.json").read_text() == "the holder's"       # nothing of it removed


def test_a_second_sweep_on_a_directory_in_use_is_refused_naming_the_holder(holder, write_sweep):
    d, proc = holder
    spec, runs = prepare(write_sweep(GRID_2X2))
    with pytest.raises(SweepError, match=rf"{d}: in use by pid {proc.pid} \("):
        run_sweep(spec, runs, d, executor=None, resume=True, plots=False)
    assert not (d / "results.csv").exists()


def test_the_lock_dies_with_its_holder(holder):
    d, proc = holder
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with DirLock(d):                         # the lock file is still there, and free
        assert (d / LOCK_NAME).read_text().startswith("pid ")


def test_one_process_holds_a_run_directory_once(tmp_path):
    d = tmp_path / "run"
    prepare_run_dir(d)
    try:
        prepare_run_dir(d)                   # the same process again: its own lock
        with pytest.raises(DirLocked, match="in use by pid"):
            DirLock(d)
    finally:
        release_run_dir(d)
    with pytest.raises(RunDirError, match="in use by pid"), DirLock(d):
        prepare_run_dir(d)
