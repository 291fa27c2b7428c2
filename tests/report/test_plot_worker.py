"""The plot worker: a process that imports matplotlib while a run flies, then draws."""
import pytest

from hil.report.plot_worker import PlotFailed, PlotWorker

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"   # PNG spec, section 5.2


def test_worker_draws_both_figures(run_dir):
    worker = PlotWorker()
    try:
        worker.draw(run_dir)
        paths = worker.result()
    finally:
        worker.stop()
    assert [p.name for p in paths] == ["ground_track.png", "fig7_4.png"]
    assert all(p.parent == run_dir.resolve() and p.read_bytes()[:8] == PNG_SIGNATURE for p in paths)
    assert worker.proc.returncode == 0 and not list(run_dir.glob("*.tmp"))


def test_worker_says_why_there_is_nothing_to_plot(tmp_path):
    worker = PlotWorker()
    try:
        worker.draw(tmp_path)
        with pytest.raises(PlotFailed, match="no rows in states.csv or epochs.csv"):
            worker.result()
    finally:
        worker.stop()


def test_a_worker_not_needed_is_ended():
    worker = PlotWorker()
    worker.stop()
    assert worker.proc.returncode is not None and worker.proc.stdout.closed


def test_ctrl_c_does_not_reach_the_worker(tmp_path):
    """Ctrl-C reaches the whole process group: the worker printed a KeyboardInterrupt
    traceback on the run's stderr (issue 29, defect 9). It ignores SIGINT from before its
    start, so the signal sent at once changes nothing; the host stops it itself."""
    import os
    import signal
    worker = PlotWorker()
    try:
        os.kill(worker.proc.pid, signal.SIGINT)
        worker.draw(tmp_path)
        with pytest.raises(PlotFailed, match="no rows in states.csv or epochs.csv"):
            worker.result()             # it answered: the signal did not end it
    finally:
        worker.stop()
    assert worker.proc.returncode == 0


def test_a_home_that_cannot_hold_matplotlibs_files_leaves_no_directory_per_run(tmp_path, monkeypatch, run_dir):
    """With ~/.config a file (unwritable for any user, root included) matplotlib made a
    fresh matplotlib-* directory in the temporary directory at each run and the worker,
    which leaves with os._exit, never removed it (issue 29, defect 14). Two runs now share
    one directory of this user's."""
    import tempfile
    home, tmp = tmp_path / "home", tmp_path / "tmp"
    home.mkdir()
    tmp.mkdir()
    (home / ".config").write_text("a file, not a directory")
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.delenv("MPLCONFIGDIR", raising=False)
    monkeypatch.setattr(tempfile, "tempdir", None)      # gettempdir() reads TMPDIR again
    for _ in range(2):
        worker = PlotWorker()
        try:
            worker.draw(run_dir)
            assert len(worker.result()) == 2
        finally:
            worker.stop()
    import os
    assert sorted(p.name for p in tmp.iterdir()) == [f"hil-matplotlib-{os.getuid()}"]
