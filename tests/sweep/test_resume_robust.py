"""--resume after a kill, a full disk or lost runs (issue 29, defects 4, 7, 8 and the
results.csv part of 10): results.csv and tracks.jsonl hold whole lines only, a torn
tail is dropped and its run flown again, lost and errored runs fly again, and a file
that is not this sweep's results is refused in one line.

The runs are not flown: an executor stand-in returns records (the loop never reaches
into a run, hil/sweep/run.py), so each case is exact and fast."""
from __future__ import annotations

import csv
import errno
import json
import os

import pytest

from hil.sweep import journal
from hil.sweep.executor import Executor, lost_record
from hil.sweep.journal import AppendLog
from hil.sweep.run import prepare, run_sweep
from hil.sweep.spec import SweepError
from tests.sweep.conftest import GRID_2X2


class Scripted(Executor):
    """Returns a record per task at once; ``outcome(index)`` gives its exit code (or
    "lost"); ``stop_after`` raises KeyboardInterrupt after that many records, as Ctrl-C."""

    name = "scripted"

    def __init__(self, outcome=lambda i: 1, stop_after: int | None = None):
        self.outcome, self.stop_after = outcome, stop_after
        self.flown: list[int] = []

    def run(self, tasks):
        for n, task in enumerate(tasks):
            if self.stop_after is not None and n == self.stop_after:
                raise KeyboardInterrupt
            self.flown.append(task["index"])
            code = self.outcome(task["index"])
            if code == "lost":
                yield lost_record(task, "its worker died twice (last: killed by signal 9)")
                continue
            yield {"index": task["index"], "run_id": task["run_id"], "exit_code": code, "lost": False,
                   "error": "board: hung" if code == 3 else None,
                   "summary": {"sim_seconds": 6.0, "criteria": []}, "track": [[0.0, float(task["index"])]],
                   "wall_s": 0.5, "run_dir": None, "warnings": ""}


def table(out):
    """results.csv as rows of fields, and the header."""
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


@pytest.fixture
def grid(write_sweep):
    return prepare(write_sweep(GRID_2X2))


def test_a_torn_last_row_is_dropped_and_its_run_flown_again(grid, tmp_path):
    spec, runs = grid
    out = tmp_path / "out"
    run_sweep(spec, runs, out, Scripted(stop_after=3), plots=False)
    header, done = table(out)
    assert len(done) == 3
    # The kill tore the fourth run's row and its track mid-line.
    with open(out / "results.csv", "a") as fh:
        fh.write(f"3,{runs[3].run_id},2.8,3.0,12345,1,0")
    with open(out / "tracks.jsonl", "a") as fh:
        fh.write('{"index": 3, "run_id": "')
    again = Scripted()
    result = run_sweep(spec, runs, out, again, resume=True, plots=False)
    assert again.flown == [3]
    header, done = table(out)
    assert all(len(r) == len(header) for r in done)          # before: two rows merged in one line
    assert sorted(int(r[0]) for r in done) == [0, 1, 2, 3]
    assert result.summary["totals"]["finished"] == 4 and result.summary["complete"] is True
    assert result.summary["resumed"] == {"kept": 3, "flown_again": 0, "torn_line_dropped": True}
    tracks = [json.loads(line) for line in (out / "tracks.jsonl").read_text().splitlines()]
    assert sorted(t["index"] for t in tracks) == [0, 1, 2, 3]


def test_lost_and_errored_runs_fly_again_and_the_count_is_said(grid, tmp_path):
    spec, runs = grid
    out = tmp_path / "out"
    first = run_sweep(spec, runs, out, Scripted(outcome=lambda i: {1: "lost", 2: 3}.get(i, 1)), plots=False)
    assert first.summary["totals"]["lost"] == 1 and first.summary["totals"]["errors"] == 1
    again = Scripted()
    result = run_sweep(spec, runs, out, again, resume=True, plots=False)
    assert sorted(again.flown) == [1, 2]                      # before: a lost row counted as done
    assert result.summary["resumed"]["flown_again"] == 2
    header, done = table(out)
    assert sorted(int(r[0]) for r in done) == [0, 1, 2, 3]   # one row per run, none of the old ones
    assert result.summary["totals"] == {"runs": 4, "finished": 4, "passed": 0, "failed": 4, "errors": 0, "lost": 0}
    assert len((out / "tracks.jsonl").read_text().splitlines()) == 4


def test_a_track_without_its_row_is_dropped_on_resume(grid, tmp_path):
    """The track goes first and the row makes the run done: a kill between them leaves
    a track that the resumed run's own track replaces."""
    spec, runs = grid
    out = tmp_path / "out"
    run_sweep(spec, runs, out, Scripted(stop_after=2), plots=False)
    with open(out / "tracks.jsonl", "a") as fh:
        fh.write(json.dumps({"index": 2, "run_id": runs[2].run_id, "passed": False, "track": []}) + "\n")
    run_sweep(spec, runs, out, Scripted(), resume=True, plots=False)
    tracks = [json.loads(line) for line in (out / "tracks.jsonl").read_text().splitlines()]
    assert sorted(t["index"] for t in tracks) == [0, 1, 2, 3]


def test_resume_clears_the_temporary_copies_a_killed_rewrite_left(grid, tmp_path):
    spec, runs = grid
    out = tmp_path / "out"
    run_sweep(spec, runs, out, Scripted(stop_after=2), plots=False)
    before = (out / "results.csv").read_bytes()
    for name in ("results.csv.tmp", "tracks.jsonl.tmp"):
        (out / name).write_bytes(b"half a rewrite")
    run_sweep(spec, runs, out, Scripted(), resume=True, plots=False)
    assert not (out / "results.csv.tmp").exists() and not (out / "tracks.jsonl.tmp").exists()
    header, rows = table(out)
    assert len(rows) == 4 and (out / "results.csv").read_bytes().startswith(before)


def test_a_full_disk_leaves_whole_lines_only(tmp_path, monkeypatch):
    """The write that fails half-way (ENOSPC) is cut back: the file ends after the last
    whole line, and the error names the file."""
    path = tmp_path / "results.csv"
    log = AppendLog(path)
    log.append("a,b\n")
    real_write = os.write

    def half_then_full(fd, data):
        if len(data) > 2:
            return real_write(fd, bytes(data[:2]))
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(journal.os, "write", half_then_full)
    with pytest.raises(OSError) as caught:
        log.append("1,2,3,4\n")
    log.close()
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(path)
    assert path.read_bytes() == b"a,b\n"


@pytest.mark.parametrize("garbage, problem", [
    (b"\x00\xff\xfe binary \x00\n", "not UTF-8 text"),
    (b"index,run_id\n", "its columns are not this sweep's"),
    ("@HEADER@\n0,abc,1\n", "line 2: 3 fields, expected"),
    ("@HEADER@\n@ROW@\n", "is not a run of this sweep"),
    ('@HEADER@\n"0,\x00\n', "line 2"),
])
def test_results_that_are_not_this_sweeps_are_refused_in_one_line(grid, tmp_path, garbage, problem):
    spec, runs = grid
    out = tmp_path / "out"
    run_sweep(spec, runs[:1], out, Scripted(), plots=False)
    header = (out / "results.csv").read_text().splitlines()[0]
    if isinstance(garbage, str):
        n = header.count(",") + 1
        garbage = garbage.replace("@HEADER@", header).replace("@ROW@", ",".join(["7", "feedfacecafe"] + ["1"] * (n - 2)))
        garbage = garbage.encode()
    (out / "results.csv").write_bytes(garbage)
    with pytest.raises(SweepError, match=problem) as caught:
        run_sweep(spec, runs, out, Scripted(), resume=True, plots=False)
    assert str(out / "results.csv") in str(caught.value) and "\n" not in str(caught.value)


def test_identical_runs_are_refused_up_front(write_sweep):
    """values = [1, 1] on scenario.seed gave two runs one run_id, and a sweep that could
    never complete (defect 7)."""
    path = write_sweep("""
        [sweep]
        mode = "list"
        set = ["scenario.duration_s=@DURATION@"]
        [[sweep.param]]
        key = "scenario.seed"
        values = [1, 1]
    """)
    with pytest.raises(SweepError, match=r"runs 0 and 1 are the same run"):
        prepare(path)
