"""What a native board's run adds to its summary: the build, the timing proxy and the
firmware's coverage (docs/native-board.md).

The board process writes ``native.json`` (its build and blocks per ISR and main pass)
as it stops, and, for a coverage build, gcov's data into ``coverage/``; this module
turns them into summary figures, and the coverage into ``coverage.json`` (gcovr's
JSON, which a sweep merges over its runs) and a readable ``coverage.txt``.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

NATIVE_STATS = "native.json"
COVERAGE_DIR = "coverage"
COVERAGE_JSON = "coverage.json"
COVERAGE_TXT = "coverage.txt"


def gcovr(args: list[str], cwd: Path) -> str | None:
    """Run gcovr; None and a note on stderr if it cannot."""
    proc = subprocess.run([sys.executable, "-m", "gcovr", *args], capture_output=True, text=True, cwd=cwd)
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        print(f"hil: coverage report not made: gcovr: {tail}", file=sys.stderr)
        return None
    return proc.stdout


def coverage_figures(data: dict) -> dict:
    """Line and branch totals of gcovr's JSON (``files[].lines[]``)."""
    lines = covered = branches = taken = 0
    per_file = {}
    for f in data.get("files", []):
        fl = [ln for ln in f.get("lines", []) if not ln.get("gcovr/noncode")]
        n, c = len(fl), sum(1 for ln in fl if ln.get("count", 0) > 0)
        b = [br for ln in fl for br in ln.get("branches", [])]
        nb, tb = len(b), sum(1 for br in b if br.get("count", 0) > 0)
        per_file[f.get("file", "?")] = {"lines": n, "lines_covered": c, "branches": nb, "branches_taken": tb}
        lines, covered, branches, taken = lines + n, covered + c, branches + nb, taken + tb
    return {"lines": lines, "lines_covered": covered,
            "line_percent": round(100.0 * covered / lines, 1) if lines else 0.0,
            "branches": branches, "branches_taken": taken,
            "branch_percent": round(100.0 * taken / branches, 1) if branches else 0.0, "files": per_file}


def write_coverage(run_dir: Path, sources: list[str]) -> dict | None:
    """``coverage.json`` and ``coverage.txt`` of a coverage run; its figures."""
    cov = run_dir / COVERAGE_DIR
    if not any(cov.glob("*.gcda")):
        return None
    paths = [os.path.abspath(s) for s in sources]
    root = os.path.commonpath([os.path.dirname(p) for p in paths])
    only = "|".join(re.escape(p) for p in paths)
    args = ["--root", root, "--filter", only, "--object-directory", str(cov), str(cov), "--gcov-ignore-parse-errors=all"]
    if gcovr([*args, "--json", str(run_dir / COVERAGE_JSON), "--txt", str(run_dir / COVERAGE_TXT)],
              run_dir) is None:
        return None
    try:
        return coverage_figures(json.loads((run_dir / COVERAGE_JSON).read_text()))
    except (OSError, ValueError):
        return None


def native_summary(run_dir: Path, board) -> dict:
    """The ``native`` entry of a native run's summary: build, timing proxy, coverage.

    Parameters
    ----------
    run_dir : Path
    board : hil.config.BoardConfig
    """
    run_dir = Path(run_dir)
    try:
        stats = json.loads((run_dir / NATIVE_STATS).read_text())
    except (OSError, ValueError):
        return {"native": {"error": f"{NATIVE_STATS} not written: the board did not stop cleanly"}}
    entry = {"build": stats.get("build"), "key": stats.get("key"), "opt": board.opt, "sanitize": board.sanitize,
             "timing_proxy": stats.get("timing_proxy"),
             "timing_note": "basic blocks of the host build, not MSP430 cycles (docs/native-board.md)"}
    if board.coverage:
        import shlex
        figures = write_coverage(run_dir, shlex.split(board.firmware))
        entry["coverage"] = figures if figures is not None else {"error": "no coverage data"}
    return {"native": entry}
