"""The run directory a run writes into: made ready before anything flies.

One list, :data:`RUN_OUTPUTS`, names every file a run writes (plots, logs and reports
included). A directory that holds an earlier run's outputs is cleared of exactly those
files first, so no plot, log or report of the last run is left beside new data; files
the bench did not write are left alone.
"""
from __future__ import annotations

import os
from pathlib import Path

from hil.outlock import DirLock, DirLocked

#: Every file a run directory can hold, as the bench names them.
RUN_OUTPUTS = (
    "summary.json", "summary.json.tmp", "epochs.csv", "states.csv", "uart0-rx.bin", "uart0-tx.bin",
    "io.log", "gps.nmea", "board-stderr.log", "track.gpx", "track.kml", "mavlink.tlog",
    "ground_track.png", "fig7_4.png", "report.html", "junit.xml",
    "properties.json", "properties.json.tmp", "report.html.tmp",   # hil/report/html.py
    "track.gpx.tmp", "track.kml.tmp",   # written aside and renamed: left by a killed run
)


class RunDirError(Exception):
    """The run directory cannot be used; the message says which path and why."""


#: The locks of the run directories this process prepared, held until it exits (a run
#: directory has one writer: docs/robustness.md).
_HELD: dict[Path, DirLock] = {}


def release_run_dir(path: str | Path) -> None:
    """Give up the lock :func:`prepare_run_dir` took on ``path`` (a process that goes on
    after its run, as a test does)."""
    lock = _HELD.pop(Path(path).resolve(), None)
    if lock is not None:
        lock.release()


def make_writable_dir(path: str | Path, what: str = "the run directory") -> None:
    """Create directory ``path`` (and its parents) if need be and check it is writable.

    Raises
    ------
    RunDirError
        ``path`` or a parent is a regular file, it cannot be created, or it is not
        writable; the message names ``path`` and ``what`` it is for.
    """
    path = Path(path)
    for parent in (path, *path.parents):
        if parent.exists() and not parent.is_dir():
            problem = "is a file, not a directory" if parent == path else f"cannot be made: {parent} is a file"
            raise RunDirError(f"{path}: {problem}")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunDirError(f"{path}: cannot create {what}: {exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise RunDirError(f"{path}: {what} is not writable")


def prepare_run_dir(path: str | Path) -> list[str]:
    """Create ``path`` (and its parents) or clear an earlier run's outputs from it.

    Returns
    -------
    list of str
        The names of the earlier run's files that were removed.

    Raises
    ------
    RunDirError
        ``path`` or a parent is a regular file, it cannot be created, it is not
        writable, or another command writes into it (the message names it).
    """
    path = Path(path)
    make_writable_dir(path)
    key = path.resolve()
    if key not in _HELD:
        try:
            # Before anything is removed: the other command's files are its own.
            _HELD[key] = DirLock(path)
        except DirLocked as exc:
            raise RunDirError(str(exc)) from None
        except OSError as exc:
            raise RunDirError(f"{path}: cannot lock the run directory: {exc.strerror or exc}") from None
    removed = []
    for name in RUN_OUTPUTS:
        old = path / name
        if old.is_file() or old.is_symlink():
            try:
                old.unlink()
            except OSError as exc:
                raise RunDirError(f"{old}: cannot remove the last run's file: {exc.strerror or exc}") from None
            removed.append(name)
    return removed


def write_interrupted_reports(run_dir: str | Path, cfg) -> None:
    """An interrupted run's track.kml, properties.json and report.html, made from what it
    wrote so far: what a finished run ends with, less the plots (``hil plot RUN_DIR``
    draws them). Nothing with ``output.logs = false``, as for a finished run.

    A report that cannot be written is said on stderr: the data files matter more.
    """
    from hil.compose import run_outputs
    if not run_outputs(cfg).logs:
        return
    import click

    from hil.groundstation.kml import write_run_kml
    from hil.report.html import write_run_report
    try:
        write_run_kml(run_dir)
    except OSError as exc:
        click.echo(f"hil: no track.kml: {exc}", err=True)
    write_run_report(run_dir, cfg)
