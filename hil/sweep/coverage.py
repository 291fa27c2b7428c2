"""A sweep's firmware coverage: the native board's per-run coverage merged over the runs.

Each run with ``board.coverage = true`` leaves gcovr's ``coverage.json`` in its run
directory; before a run directory that is not kept goes, its tracefile is kept under
``<sweep>/coverage/`` (:func:`keep_run_coverage`), and at the end gcovr merges them into
the sweep's ``coverage.json`` and ``coverage.txt`` (:func:`merge_coverage`): which lines of
the firmware the whole envelope ran.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from hil.report.native import COVERAGE_JSON, COVERAGE_TXT, coverage_figures, gcovr

RUN_TRACES = "coverage"


def keep_run_coverage(run_dir: Path, sweep_dir: Path, run_id: str) -> None:
    """Keep a run's coverage tracefile for the sweep's merge (nothing if it has none)."""
    trace = Path(run_dir) / COVERAGE_JSON
    if trace.is_file():
        kept = Path(sweep_dir) / RUN_TRACES
        kept.mkdir(exist_ok=True)
        shutil.copy(trace, kept / f"{run_id}.json")


def merge_coverage(sweep_dir: Path) -> dict | None:
    """Merge the kept tracefiles: the sweep's coverage.json, coverage.txt and figures."""
    sweep_dir = Path(sweep_dir)
    traces = sorted((sweep_dir / RUN_TRACES).glob("*.json"))
    if not traces:
        return None
    args = [arg for t in traces for arg in ("--add-tracefile", str(t))]
    if gcovr([*args, "--json", str(sweep_dir / COVERAGE_JSON), "--txt", str(sweep_dir / COVERAGE_TXT)],
              sweep_dir) is None:
        return None
    try:
        figures = coverage_figures(json.loads((sweep_dir / COVERAGE_JSON).read_text()))
    except (OSError, ValueError):
        return None
    return {**figures, "runs": len(traces)}
