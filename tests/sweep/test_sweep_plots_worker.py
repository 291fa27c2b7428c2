"""A sweep's plots, drawn by a worker started with the sweep (hil/sweep/plot_worker.py).

The worker must draw what the sweep's own process would: the same three PNGs, byte for
byte (Agg writes the same pixels and metadata for the same figure), and where it cannot,
the sweep draws them itself, so a worker that dies costs time, not pictures.
"""
from __future__ import annotations

import os
import signal

import pytest

from hil.report.plot_worker import PlotWorker
from hil.sweep import plot_worker
from hil.sweep.plots import plot_sweep
from hil.sweep.run import prepare
from tests.sweep.conftest import GRID_2X2

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"   # PNG spec, section 5.2
NAMES = ["pass_map.png", "histograms.png", "tracks.png"]


@pytest.fixture
def landed(write_sweep, tmp_path):
    """A 2 x 2 grid's spec and hand-made rows and tracks, as a sweep leaves them: the
    figures need no flown runs, only what results.csv and tracks.jsonl hold."""
    spec, runs = prepare(write_sweep(GRID_2X2))
    rows = []
    for i, run in enumerate(runs):
        rows.append({**{k: str(v) for k, v in run.values.items()}, "index": str(run.index), "run_id": run.run_id,
                     "passed": "1" if i % 2 else "0", "cross_track_rms_m": str(5.0 + i),
                     "altitude_rms_m": str(2.0 + 0.5 * i)})
    out = tmp_path / "out"
    out.mkdir()
    (out / "tracks.jsonl").write_text("".join(
        f'{{"index": {r.index}, "run_id": "{r.run_id}", "passed": {"true" if i % 2 else "false"}, '
        f'"track": [[0.0, 0.0], [{10.0 * i}, 5.0]]}}\n' for i, r in enumerate(runs)))
    return spec, rows, out


def test_the_worker_draws_the_sweeps_own_pngs_byte_for_byte(landed, tmp_path):
    spec, rows, out = landed
    worker = plot_worker.start()
    assert worker is not None
    try:
        drawn = plot_worker.plots(worker, out, spec, rows, "cross_track_rms_m", None)
    finally:
        worker.stop()
    assert [p.name for p in drawn] == NAMES
    assert worker.proc.returncode == 0           # it drew them: not the fallback
    by_worker = {p.name: p.read_bytes() for p in drawn}
    here = tmp_path / "here"
    here.mkdir()
    (here / "tracks.jsonl").write_bytes((out / "tracks.jsonl").read_bytes())
    alone = plot_sweep(here, spec, rows, "cross_track_rms_m", None, plot_worker.planned_path_ne_m(spec))
    assert all(by_worker[p.name][:8] == PNG_SIGNATURE for p in alone)
    assert {p.name: p.read_bytes() for p in alone} == by_worker
    assert not list(out.glob("*.tmp"))


def test_a_worker_that_died_leaves_the_plots_to_the_sweep(landed):
    spec, rows, out = landed
    worker = plot_worker.start()
    os.kill(worker.proc.pid, signal.SIGKILL)
    worker.proc.wait()
    try:
        drawn = plot_worker.plots(worker, out, spec, rows, "cross_track_rms_m", None)
    finally:
        worker.stop()
    assert [p.name for p in drawn] == NAMES and all(p.read_bytes()[:8] == PNG_SIGNATURE for p in drawn)


def test_a_figure_the_worker_cannot_draw_fails_as_it_does_in_process(landed, tmp_path):
    """The worker answers with the error; the sweep then draws in-process, where the
    same error is raised as without a worker (here: the run directory is gone)."""
    spec, rows, out = landed
    gone = tmp_path / "gone"
    worker = plot_worker.start()
    try:
        with pytest.raises(OSError, match="gone"):
            plot_worker.plots(worker, gone, spec, rows, "cross_track_rms_m", None)
    finally:
        worker.stop()
    assert worker.proc.returncode == 0       # it answered (with the error), then left


def test_no_worker_draws_in_process(landed):
    spec, rows, out = landed
    drawn = plot_worker.plots(None, out, spec, rows, "cross_track_rms_m", None)
    assert [p.name for p in drawn] == NAMES


def test_a_request_line_with_no_end_of_file_is_enough():
    """A sweep's forked run workers hold copies of the request pipe: the worker answers
    after one line without waiting for the pipe to close."""
    worker = PlotWorker(plot_worker.MODULE)
    try:
        assert worker.proc.stdin is not None and worker.proc.stdout is not None
        worker.proc.stdin.write(b"not base64 of a pickle\n")
        worker.proc.stdin.flush()                # the pipe stays open
        answer = worker.proc.stdout.readline()
    finally:
        worker.stop()
    assert b'"error"' in answer


def test_a_sweep_that_fails_leaves_no_worker_behind(write_sweep, tmp_path, monkeypatch):
    from hil.sweep.executor import Executor
    from hil.sweep.run import run_sweep
    started = []

    def start():
        worker = PlotWorker(plot_worker.MODULE)
        started.append(worker)
        return worker

    class Broken(Executor):
        def run(self, tasks):
            raise RuntimeError("the cluster went away")
            yield
    monkeypatch.setattr(plot_worker, "start", start)
    spec, runs = prepare(write_sweep(GRID_2X2))
    with pytest.raises(RuntimeError, match="went away"):
        run_sweep(spec, runs, tmp_path / "out", Broken())
    assert len(started) == 1 and started[0].proc.returncode is not None
