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
