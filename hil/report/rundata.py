"""The readable contents of a run directory, for the plots, the GPX track and tools.

Everything is read back from the files the loop writes (``summary.json``, ``states.csv``,
``epochs.csv``), so a finished run or one killed half-way (a truncated last line, no
summary yet) can be redrawn. numpy only: reading a run never imports matplotlib.
"""
from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

_BOOLS = {"true": 1.0, "false": 0.0}


class PlotError(Exception):
    """A run directory with nothing to plot."""


@dataclass
class RunData:
    """The readable contents of a run directory.

    ``states`` and ``epochs`` map column name to a float array (NaN for empty or
    unreadable cells); ``partial`` is true when ``summary.json`` is missing or unreadable
    or a CSV ends in an incomplete line.
    """

    run_dir: Path
    summary: dict = field(default_factory=dict)
    states: dict[str, np.ndarray] = field(default_factory=dict)
    epochs: dict[str, np.ndarray] = field(default_factory=dict)
    partial: bool = False

    def column(self, table: str, name: str) -> np.ndarray | None:
        """A column of ``states`` or ``epochs``; None when absent or entirely NaN."""
        col = getattr(self, table).get(name)
        if col is None or not np.isfinite(col).any():
            return None
        return col

    @property
    def waypoints(self) -> list[tuple[float, float]]:
        """``summary.json`` waypoints as (north_m, east_m); malformed entries skipped."""
        out = []
        for p in self.summary.get("waypoints") or []:
            try:
                out.append((float(p[0]), float(p[1])))
            except (TypeError, ValueError, IndexError):
                continue
        return out

    @property
    def switches(self) -> list[tuple[int, float]]:
        """``summary.json`` waypoint switches as (index, t_s)."""
        out = []
        for s in self.summary.get("waypoint_switches") or []:
            try:
                out.append((int(s["index"]), float(s["t_s"])))
            except (TypeError, ValueError, KeyError):
                continue
        return out

    @property
    def override_windows(self) -> list[tuple[float, float]]:
        """``summary.json`` remote-pilot override windows as (switch off, switch on) in s."""
        out = []
        for w in (self.summary.get("pilot_override") or {}).get("windows") or []:
            try:
                out.append((float(w["switch_off_s"]), float(w["switch_on_s"])))
            except (TypeError, ValueError, KeyError):
                continue
        return out

    @property
    def fault_windows(self) -> list[tuple[str, float, float | None]]:
        """``summary.json`` injected faults as (kind, start_s, end_s); end None: to the
        end of the run, end == start: an event at one instant."""
        out = []
        for f in self.summary.get("faults_injected") or []:
            try:
                end = f.get("end_s")
                out.append((str(f["kind"]), float(f["start_s"]), None if end is None else float(end)))
            except (TypeError, ValueError, KeyError, AttributeError):
                continue
        return out

    @property
    def scoring_window(self) -> tuple[float, float | None] | None:
        """(start, end) of the scoring window in s (end None: the run ended first), from
        ``summary.json``; None when the summary does not say."""
        w = self.summary.get("scoring_window")
        if not isinstance(w, dict):
            return None
        try:
            start = float(w["settle_s"])
            end = w.get("ends_at_s")
            return start, None if end is None else float(end)
        except (TypeError, ValueError, KeyError):
            return None

    @property
    def title(self) -> str:
        sc = self.summary.get("scenario")
        name = sc.get("name") if isinstance(sc, dict) else sc
        name = str(name) if name else self.run_dir.name
        return name + (" (partial run)" if self.partial else "")


def _cell(text: str) -> float:
    t = text.strip().lower()
    if t in _BOOLS:
        return _BOOLS[t]
    try:
        return float(t)
    except ValueError:
        return math.nan


def _row(cells: list[str]) -> list[float]:
    # Most cells are plain numbers or empty: the general conversion only when one is not.
    try:
        return [float(c) if c else math.nan for c in cells]
    except ValueError:
        return [_cell(c) for c in cells]


def read_csv_columns(path: Path, max_rows: int | None = None) -> tuple[dict[str, np.ndarray], bool]:
    """Read a header-row CSV into float columns, line by line.

    Parameters
    ----------
    path : Path
    max_rows : int or None
        Keep at most about this many rows: every k-th, and the last (a long run's rows
        for a plot that has far fewer pixels); None keeps every row.

    Returns
    -------
    columns, truncated
        Column name -> array (NaN for empty cells); ``truncated`` is true when the last
        line had no line end (a killed writer) and was dropped. Rows with the wrong number
        of cells are dropped too.
    """
    if not path.is_file():
        return {}, False
    with open(path, "rb") as fh:
        fh.seek(0, io.SEEK_END)
        truncated = fh.tell() > 0
        if truncated:
            fh.seek(-1, io.SEEK_END)
            truncated = fh.read(1) != b"\n"
        fh.seek(0)
        every = 1
        if max_rows is not None:
            lines = sum(chunk.count(b"\n") for chunk in iter(lambda: fh.read(1 << 20), b""))
            every = max(1, -(-(lines - 1) // max_rows))
            fh.seek(0)
        # NUL and stray CR bytes (a file that is not a table the bench wrote) would stop
        # the csv module with an error: without them such lines are rows of the wrong
        # length, dropped as any other (issue 29).
        complete = (raw.decode("utf-8", errors="replace").replace("\0", "").replace("\r", "")
                    for raw in fh if raw.endswith(b"\n"))
        reader = csv.reader(complete)
        header = next(reader, None)
        if header is None:
            return {}, truncated
        header = [h.strip() for h in header]
        body: list[list[float]] = []
        last: list[str] | None = None
        last_kept = True
        for i, r in enumerate(reader):
            if len(r) != len(header):
                continue
            last, last_kept = r, i % every == 0
            if last_kept:
                body.append(_row(r))
        if not last_kept and last is not None:
            body.append(_row(last))
    data = np.array(body, dtype=float).reshape(len(body), len(header))
    return {name: data[:, i] for i, name in enumerate(header)}, truncated


def load_run(run_dir: str | Path, require_rows: bool = True, max_rows: int | None = None) -> RunData:
    """Read what a (possibly partial) run directory holds (at most about ``max_rows``
    rows of each CSV, see :func:`read_csv_columns`).

    Raises
    ------
    PlotError
        ``run_dir`` is not a directory, or (with ``require_rows``) neither ``states.csv``
        nor ``epochs.csv`` has a data row.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise PlotError(f"{run_dir}: not a directory")
    run = RunData(run_dir)
    try:
        run.summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
        if not isinstance(run.summary, dict):
            raise ValueError
    except (OSError, ValueError):
        run.summary, run.partial = {}, True
    run.states, cut_s = read_csv_columns(run_dir / "states.csv", max_rows)
    run.epochs, cut_e = read_csv_columns(run_dir / "epochs.csv", max_rows)
    run.partial |= cut_s or cut_e
    if require_rows and not any(len(c) for c in (*run.states.values(), *run.epochs.values())):
        raise PlotError(f"{run_dir}: no rows in states.csv or epochs.csv")
    return run
