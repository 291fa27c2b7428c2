"""One run of a sweep, as a worker process executes it: a plain function of plain data.

:func:`run_task` is what every executor calls (a local pool worker or a Dask task), so a
run's outputs do not depend on where it ran. It never raises for a run that fails: a
failed criterion, a board failure or an unexpected error is a record with its exit code.
"""
from __future__ import annotations

import contextlib
import csv
import io
import math
import shutil
import sys
import time
from pathlib import Path
from typing import Callable

from hil.sweep.coverage import keep_run_coverage
from hil.sweep.spare import SpareBoards

KEEP_CHOICES = ("failed", "all", "none")
#: This worker process's board between runs (one sweep's runs directory; made on first use).
_SPARES: SpareBoards | None = None
#: Ground-track points kept per run for the overlay plot (one per fix is plenty).
TRACK_POINTS_MAX = 2000


def _track(run_dir: Path) -> list[list[float]]:
    """North/east (m) of each fix from the run's epochs.csv, or [] when there is none."""
    path = run_dir / "epochs.csv"
    if not path.is_file():
        return []
    out = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            try:
                n, e = float(row["north_m"]), float(row["east_m"])
            except (KeyError, TypeError, ValueError):
                continue
            if math.isfinite(n) and math.isfinite(e):
                out.append([round(n, 2), round(e, 2)])
    step = max(1, len(out) // TRACK_POINTS_MAX)
    return out[::step]


def preload() -> None:
    """Import what a run imports on its first flight (the loop, its reports, the board
    package of a memory link): workers forked after this inherit them instead of each
    spending about 0.2 CPU-s on its first run importing them."""
    import hil.bench  # noqa: F401
    import hil.bounded  # noqa: F401
    import hil.faults  # noqa: F401
    import hil.groundstation.context  # noqa: F401
    import hil.guidance  # noqa: F401
    import hil.loop.gps  # noqa: F401
    import hil.loop.params  # noqa: F401
    import hil.report.html  # noqa: F401
    import hil.report.progress  # noqa: F401
    import hil.report.summary  # noqa: F401
    import hil.world_setup  # noqa: F401
    from hil.link.inprocess import load_board_package
    load_board_package()


def run_task(task: dict, warm: bool = True, deliver: Callable[[dict], None] | None = None) -> dict:
    """Fly one run of a sweep and return its record.

    Parameters
    ----------
    task : dict
        ``index``, ``run_id``, ``base`` (bench file), ``overrides`` (``--set`` strings),
        ``run_dir``, ``keep`` (``failed``, ``all`` or ``none``) and ``link`` (``board.link``
        before the overrides; absent: the base file's).
    warm : bool
        Load the compiled kernel first (once per process; bit-identical to the Python
        one). False: a run flown while the pool's parent loads it (see local_pool).
    deliver : callable or None
        Called with the record as soon as it is known, before the plots of a kept
        failed run are drawn: a sweep interrupted meanwhile keeps the run (local_pool).

    Returns
    -------
    dict
        ``index``, ``run_id``, ``exit_code`` (0 passed, 1 a criterion failed, 2 the
        configuration was refused, 3 board/link or other failure), ``error``, ``summary``
        (the run's summary.json, or {}), ``track`` (north/east pairs, m), ``wall_s``,
        ``run_dir`` (None when not kept) and ``warnings`` (what the run printed).
    """
    from hil.dynamics import jit

    # A worker flies many runs: the compiled kernel (bit-identical to the Python one)
    # pays for its load once per process, from the first run on.
    if warm:
        jit.kernel_for(None)
    run_dir = Path(task["run_dir"])
    boards = _spare_boards(run_dir.parent)
    t0 = time.monotonic()
    keep = task.get("keep", "failed")
    # A run directory left by an interrupted attempt is not this run's: start clean.
    if run_dir.exists():
        shutil.rmtree(run_dir)
    printed = io.StringIO()
    with contextlib.redirect_stderr(printed):
        summary, error, exit_code = _fly_kept(task, run_dir, keep, boards, printed)
    track = _track(run_dir)
    kept = run_dir.exists() and (keep == "all" or (keep == "failed" and exit_code != 0))
    if run_dir.exists() and not kept:
        shutil.rmtree(run_dir, ignore_errors=True)
    record = {"index": task["index"], "run_id": task["run_id"], "exit_code": exit_code, "error": error,
              "summary": summary, "track": track, "wall_s": round(time.monotonic() - t0, 4),
              "run_dir": str(run_dir) if kept else None, "warnings": printed.getvalue()}
    if deliver is not None:
        deliver(record)
    if kept and exit_code != 0 and task.get("plot_failed", True):
        with contextlib.redirect_stderr(printed):
            note = _plot(run_dir)
        if note:
            if deliver is not None:     # the record has gone: say it where the sweep's user sees it
                sys.stderr.write(f"hil sweep: run {task['index']}: {note}")
            record["warnings"] += note
    return record


def _spare_boards(runs_dir: Path) -> SpareBoards:
    """This worker's board for the sweep whose runs directory is ``runs_dir``.

    A worker of a long-lived cluster may fly several sweeps: its board is per sweep. Its
    runs on ptys share board processes, renewed between runs (hil/sweep/spare.py).
    """
    global _SPARES
    if _SPARES is None or _SPARES.scratch_dir != runs_dir:
        if _SPARES is not None:
            _SPARES.close()
        _SPARES = SpareBoards(runs_dir)
    return _SPARES


def _fly(task: dict, run_dir: Path, keep: str, boards: SpareBoards) -> tuple[dict, str | None, int]:
    """Load the run's configuration and fly it into ``run_dir``.

    Returns
    -------
    (dict, str or None, int)
        The run's summary ({} when it never flew), its error and its exit code: 2 the
        configuration was refused, 3 an unexpected error (a defect in a run is a lost
        run, never a lost sweep).
    """
    from hil.config import ConfigError, load_config
    from hil.runner import run_bench
    try:
        # A run nobody keeps writes what its record needs (summary.json, epochs.csv).
        lean = ["output.logs=false"] if keep == "none" else []
        link = [f"board.link={task['link']}"] if task.get("link") else []
        cfg = load_config(task["base"], [*link, *task["overrides"], "output.plots=false", *lean])
        # A passed run of --keep failed is deleted: no track.kml or report.html for it.
        reports = None if keep == "all" else (lambda s: not s.get("passed"))
        result = run_bench(cfg, run_dir, progress="none", boards=boards, reports=reports)
    except ConfigError as exc:
        return {}, str(exc), 2
    except Exception as exc:
        return {}, f"{type(exc).__name__}: {exc}", 3
    return result.summary, result.error, result.exit_code


#: Summary fields two flights of one run may differ in: the wall clock's.
WALL_FIELDS = ("wall_seconds", "real_time_factor", "startup_seconds")


def _flight(summary: dict) -> dict:
    """What a run's summary says of its flight: all but the wall clock and the board
    process's pid."""
    out = {k: v for k, v in summary.items() if k not in WALL_FIELDS}
    if isinstance(out.get("board"), dict):
        out["board"] = {k: v for k, v in out["board"].items() if k != "pid"}
    return out


def _fly_kept(task: dict, run_dir: Path, keep: str, boards: SpareBoards, printed: io.StringIO) -> tuple:
    """Fly the run for ``keep``; returns what :func:`_fly` returns.

    ``--keep failed``: while most of the sweep's runs pass (:class:`FailureOdds`) a run
    flies lean first (a passed run's logs would only go), and one that failed flies
    again with its logs into its directory: a run is lock-step, so the second flight is
    the first (docs/sweeps.md, "--keep"); a warning goes to ``printed`` where it was not.
    """
    lean_first = keep == "failed" and _ODDS.lean_first(run_dir.parent)
    flown = _fly(task, run_dir, "none" if lean_first else keep, boards)
    keep_run_coverage(run_dir, run_dir.parent.parent, task["run_id"])     # a native board's, for the merge
    summary, _, exit_code = flown
    if keep == "failed":
        _ODDS.count(exit_code != 0)
    if lean_first and exit_code != 0 and run_dir.exists():
        printed.write(_fly_again(task, run_dir, boards, summary, exit_code))
    return flown


class FailureOdds:
    """Whether a ``--keep failed`` run should fly lean first, from this worker's runs of
    the sweep so far.

    A kept run with its logs costs about 1.4 lean runs (benchmarks/bench_floor.py), so
    flying lean first and a failed run again costs ``1 + 1.4 f`` lean runs for a share
    ``f`` of failures, against 1.4 for every run with its logs: lean first pays while
    fewer than :attr:`SWITCH_AT` (0.3) of the runs fail. Either way the files are the same.
    """

    SWITCH_AT = 0.3
    #: Runs flown lean first whatever their outcome, before the share counts: one, so
    #: that a sweep whose runs all fail flies only each worker's first run twice.
    PRIOR_RUNS = 1

    def __init__(self):
        self.sweep_dir: Path | None = None
        self.runs = self.failed = 0

    def lean_first(self, runs_dir: Path) -> bool:
        if runs_dir != self.sweep_dir:           # a worker of a long-lived cluster: another sweep
            self.sweep_dir, self.runs, self.failed = runs_dir, 0, 0
        return self.runs < self.PRIOR_RUNS or self.failed <= self.SWITCH_AT * self.runs

    def count(self, failed: bool) -> None:
        self.runs += 1
        self.failed += failed


#: This worker process's odds (per sweep).
_ODDS = FailureOdds()


def _fly_again(task: dict, run_dir: Path, boards: SpareBoards, first: dict, exit_code: int) -> str:
    """Fly a failed run of ``--keep failed`` again, with its logs, into ``run_dir``;
    returns a warning line where the second flight did not repeat the first (``first``,
    its summary, and its ``exit_code``): its record stays the first flight's, the
    directory is the second's ("" when they agree)."""
    shutil.rmtree(run_dir)
    summary, _, again = _fly(task, run_dir, "failed", boards)
    first, summary = _flight(first), _flight(summary)
    differs = sorted(k for k in {*first, *summary} if first.get(k) != summary.get(k))
    if again == exit_code and not differs:
        return ""
    what = ", ".join(differs[:6]) + (" ..." if len(differs) > 6 else "") if differs else f"exit {again}"
    return (f"flown again with its logs, the run did not repeat its first flight ({what}): its row is the "
            f"first flight's, {run_dir.name} the second's\n")


def _plot(run_dir: Path) -> str:
    """Draw a kept failed run's plots and its report.html with them; returns a warning
    line when they could not be drawn ("" when they were: the record matters more than
    its pictures)."""
    try:
        from hil.report.html import write_report
        from hil.report.plots import plot_run
        plot_run(run_dir)
        write_report(run_dir)   # report.html with the plots now drawn
    except Exception as exc:
        return f"no plots: {exc}\n"
    return ""
