"""A whole sweep: expand, validate, fly every run on an executor, tabulate, plot.

The loop never reaches into a run: it hands :func:`hil.sweep.task.run_task` plain data and
gets a record back, so a local pool and a Dask cluster give the same rows.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from hil.compose import board_link
from hil.config import load_config
from hil.outlock import DirLock, DirLocked
from hil.sweep import plot_worker
from hil.sweep import results as res
from hil.sweep.coverage import merge_coverage
from hil.sweep.journal import AppendLog
from hil.sweep.spec import RunSpec, SweepError, SweepSpec, expand, load_sweep, validate


@dataclass
class SweepResult:
    """What a sweep produced: sweep.json's content, the output directory, the exit code."""
    summary: dict
    out_dir: Path
    interrupted: bool = False

    @property
    def exit_code(self) -> int:
        """0 every run passed, 1 a run failed a criterion, 3 a run errored or was lost,
        130 interrupted."""
        if self.interrupted:
            return 130
        t = self.summary["totals"]
        if t["errors"] or t["lost"]:
            return 3
        return 0 if t["passed"] == t["runs"] else 1


def criteria_names(cfg) -> dict[str, bool]:
    """The criteria a run of ``cfg`` can report, each mapped to True for at-least limits."""
    crit = cfg.criteria
    fields = getattr(type(crit), "__struct_fields__", None) or getattr(crit, "__dataclass_fields__", {})
    return {name: name.startswith("min_") for name in fields}


def _tracks_path(out: Path) -> Path:
    return out / "tracks.jsonl"


def prepare(sweep_file: str | Path) -> tuple[SweepSpec, list[RunSpec]]:
    """Load, expand and validate a sweep file (raises :class:`SweepError`)."""
    spec = load_sweep(sweep_file)
    runs = expand(spec)
    validate(spec, runs)
    return spec, runs


def run_sweep(spec: SweepSpec, runs: list[RunSpec], out: Path, executor, keep: str = "failed",
              resume: bool = False, on_record: Callable[[dict, int, int], None] | None = None,
              plots: bool = True, map_figure: str = "cross_track_rms_m", clock=time,
              run_plots: bool = False, map_axes: tuple[str, str] | None = None,
              link: str = "memory") -> SweepResult:
    """Fly the runs not yet in ``out/results.csv`` and write the sweep's outputs.

    Parameters
    ----------
    spec, runs : from :func:`prepare`.
    out : Path
        The sweep directory (results.csv, sweep.json, tracks.jsonl, plots, runs/).
    executor : hil.sweep.executor.Executor
    keep : {"failed", "all", "none"}
        Which run directories stay under ``out/runs``.
    resume : bool
        Keep the rows already in results.csv and fly only the others; without it an
        ``out`` that already has results is refused.
    on_record : callable(record, done, total) or None
        Progress: called after each run lands.
    plots : bool
        Draw the sweep's plots.
    run_plots : bool
        Draw the plots of each kept failed run, in its worker after the run (off by
        default: they would cost as much as the runs; ``hil plot`` draws them later).
    map_axes : (str, str) or None
        The two swept keys of pass_map.png (None: chosen, :func:`hil.sweep.plots.map_axes`).
    link : {"memory", "pty"}
        ``board.link`` of every run, over the base file's (the sweep file's ``set`` and
        swept keys still win): an emulated or native board in the worker's own process
        by default (docs/sweeps.md). sweep.json says which, as ``board_link``.
    """
    out = Path(out)
    lock = _lock(out, resume)
    plotter = None
    try:
        base_cfg = load_config(spec.base, [f"board.link={link}", *spec.fixed])
        crit = criteria_names(base_cfg)
        header = res.columns(spec.keys, list(crit))
        found = _resumed(out, header, runs) if resume else res.Resumed([])
        done_ids = {r["run_id"] for r in found.rows}
        todo = [r for r in runs if r.run_id not in done_ids]
        (out / "runs").mkdir(parents=True, exist_ok=True)
        tasks = [_task(spec, r, out, keep=keep, plot_failed=run_plots, link=link) for r in todo]
        rows = list(found.rows)
        plotter = plot_worker.start() if plots else None     # imports matplotlib while the runs fly
        t0 = clock.monotonic()
        interrupted = _fly(executor, tasks, out, header, {r.index: r for r in runs}, list(crit), rows,
                           on_record=None if on_record is None else (lambda rec: on_record(rec, len(rows), len(runs))))
        rows.sort(key=lambda r: int(r["index"]))
        summary = res.sweep_summary(spec, runs, rows, crit, executor.name, clock.monotonic() - t0, interrupted)
        _add_context(summary, out, board_link(base_cfg), found if resume else None)
        res.write_json(out / "sweep.json", summary)
        if plots and rows:
            summary["plots"] = [str(p) for p in plot_worker.plots(plotter, out, spec, rows, map_figure, map_axes)]
            res.write_json(out / "sweep.json", summary)
        return SweepResult(summary, out, interrupted)
    finally:
        plot_worker.stop(plotter)
        lock.release()


def _lock(out: Path, resume: bool) -> DirLock:
    """Make the sweep directory and take its lock: one writer per sweep directory, so a
    second sweep on it is refused at once, as is a finished one's unless ``resume``
    (raises :class:`SweepError`)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        lock = DirLock(out)
    except DirLocked as exc:
        raise SweepError(str(exc)) from None
    except OSError as exc:
        raise SweepError(f"{out}: cannot use the sweep directory: {exc.strerror or exc}") from None
    if (out / "results.csv").exists() and not resume:
        lock.release()
        raise SweepError(f"{out}: already holds a sweep's results.csv: pass --resume to finish it, "
                         "or choose another --out")
    return lock


def _task(spec: SweepSpec, run: RunSpec, out: Path, **options) -> dict:
    """The plain data :func:`hil.sweep.task.run_task` flies ``run`` from, with its run
    directory under ``out/runs`` and ``options`` (keep, plot_failed, link) as they are."""
    run_dir = out / "runs" / f"{run.index:05d}-{run.run_id}"
    return {"index": run.index, "run_id": run.run_id, "base": str(spec.base.resolve()),
            "overrides": list(run.overrides), "run_dir": str(run_dir.resolve()), **options}


def _add_context(summary: dict, out: Path, board_link: str, found: res.Resumed | None) -> None:
    """What sweep.json says beside the runs' totals: the board link, what a resumed sweep
    kept (``found``; None: not resumed) and a native firmware's coverage over all runs."""
    summary["board_link"] = board_link
    if found is not None:
        summary["resumed"] = {"kept": len(found.rows), "flown_again": found.again, "torn_line_dropped": found.torn}
    coverage = merge_coverage(out)
    if coverage is not None:
        summary["coverage"] = coverage


def _resumed(out: Path, header: list[str], runs: list[RunSpec]) -> res.Resumed:
    """The rows of ``out/results.csv`` a resumed sweep keeps, with results.csv and
    tracks.jsonl cut back to them before anything is appended."""
    results_csv = out / "results.csv"
    # A sweep killed while it rewrote these leaves the temporary copy: the file itself is
    # whole (the rename had not happened), the copy goes.
    for path in (results_csv, _tracks_path(out)):
        path.with_name(path.name + ".tmp").unlink(missing_ok=True)
    found = res.resume_rows(results_csv, header, runs)
    if found.rewrite:
        # The torn line and the rows of runs to fly again go.
        res.rewrite_results(results_csv, header, found.rows)
    # A track is written before its row (the row is what makes a run done): the tracks of
    # runs without a row, and any torn line, go.
    res.keep_tracks(_tracks_path(out), {r["run_id"] for r in found.rows})
    return found


def _fly(executor, tasks: list[dict], out: Path, header: list[str], by_index: dict[int, RunSpec],
         crit: list[str], rows: list[dict], on_record: Callable[[dict], None] | None) -> bool:
    """Fly ``tasks`` on ``executor``, appending each run's track and row as it lands
    (to tracks.jsonl, results.csv and ``rows``); the executor is closed after.

    Returns
    -------
    bool
        Whether the sweep was interrupted (Ctrl-C or SIGTERM); the runs finished so far
        are kept.
    """
    table = res.ResultsTable(out / "results.csv", header)
    try:
        tracks = AppendLog(_tracks_path(out))
        try:
            for record in executor.run(tasks):
                run = by_index[record["index"]]
                row = res.row(record, run, crit)
                tracks.append(json.dumps({"index": run.index, "run_id": run.run_id, "passed": row["passed"] == "1",
                                          "track": record["track"]}) + "\n")
                table.append(row)
                rows.append(row)
                if on_record is not None:
                    on_record(record)
        finally:
            tracks.close()
    except KeyboardInterrupt:
        return True
    finally:
        table.close()
        executor.close()
        # The workers' kept boards died with them; their stderr files go too.
        for left in (out / "runs").glob(".spare-*.log"):
            left.unlink(missing_ok=True)
    return False
