"""A sweep's plots drawn by a process of their own, started with the sweep.

A sweep's three figures cost about 0.5 s to import matplotlib and 0.7 to 1 s to draw,
one after the other, at the end, when every run has landed and one core idles. This worker
(:class:`hil.report.plot_worker.PlotWorker`, as a run's plots have theirs) is started
before the runs: it imports matplotlib while they fly, then, asked once the rows are
all in, draws histograms.png in a forked child while it draws pass_map.png and
tracks.png (:func:`hil.sweep.plots.sweep_figures`, which ``plot_sweep`` draws
in-process). Figures in benchmarks/bench_sweep.py ("plots") and docs/sweeps.md.

The request is one line: the arguments of :func:`hil.sweep.plots.sweep_figures` (the
planned path worked out by the sweep, so that the worker loads no configuration),
pickled (the sweep's own process to its own child) and base64-encoded. A sweep's forked run
workers hold copies of the request pipe's write end, so the worker reads a line and
never waits for the end of file.
"""
from __future__ import annotations

import base64
import gc
import pickle
from pathlib import Path
from typing import NamedTuple

from hil.report.plot_worker import PlotFailed, PlotWorker, in_two, leave, serve

MODULE = "hil.sweep.plot_worker"


class PlotSpec(NamedTuple):
    """What the figures read of a sweep's :class:`hil.sweep.spec.SweepSpec`: its name,
    mode and swept keys (sent in its place, so that the worker imports nothing of the
    sweep's configuration)."""
    name: str
    mode: str
    keys: list[str]


def start() -> PlotWorker | None:
    """The worker, importing matplotlib from now on; None where it cannot be started
    (the sweep then draws in-process)."""
    try:
        return PlotWorker(MODULE)
    except OSError:
        return None


def stop(worker: PlotWorker | None) -> None:
    """End the worker, if there is one and it is still there."""
    if worker is not None:
        worker.stop()


def plots(worker: PlotWorker | None, out: Path, spec, rows, map_figure: str,
          axes: tuple[str, str] | None) -> list[Path]:
    """The sweep's plots into ``out`` (``spec`` a :class:`hil.sweep.spec.SweepSpec`,
    ``rows`` its results rows): the worker's, or drawn here where there is none or it
    did not draw them (so that a figure that cannot be drawn fails as it would
    in-process)."""
    job = (Path(out), PlotSpec(spec.name, spec.mode, list(spec.keys)), rows, map_figure, axes,
           planned_path_ne_m(spec))
    if worker is not None:
        worker.ask(base64.b64encode(pickle.dumps(job)) + b"\n")
        try:
            return worker.result()
        except PlotFailed:
            pass
    from hil.sweep.plots import plot_sweep
    return plot_sweep(*job)


def planned_path_ne_m(spec) -> list:
    """The scored waypoints (north, east, m) of the sweep's base file with its ``set``:
    the planned path tracks.png draws under the runs."""
    from hil.compose import scored_waypoints_ne_m
    from hil.config import load_config
    return scored_waypoints_ne_m(load_config(spec.base, spec.fixed))


def _draw(line: bytes) -> list[str]:
    from hil.sweep.plots import save, sweep_figures
    figures = sweep_figures(*pickle.loads(base64.b64decode(line)))
    in_two(lambda: save(figures[1]), lambda: [save(f) for f in (figures[0], figures[2])])
    return [str(path) for _, path in figures]


def main() -> int:
    # (The parent set this process to die with it before it started; see
    # hil.report.plot_worker.main for the collector.)
    gc.disable()
    import hil.sweep.plots  # noqa: F401  (the costly import, while the runs fly)
    return serve(_draw, Exception)


if __name__ == "__main__":
    leave(main())
