"""``--keep failed``: a run flies lean, and one that failed flies again with its logs.

A passed run's logs would only be deleted, so every run is flown first with
``output.logs = false``; a failed one is then flown again, lock-step and so the same
flight, with every log into its directory. What the user gets must be what one flight
with its logs gives: the same files, the same bytes but for the wall clock.
"""
from __future__ import annotations

import json
from pathlib import Path

import hil.sweep.task as task_mod
from hil.sweep.task import run_task

FAILS = ["criteria.min_waypoint_switches=99", "scenario.duration_s=12"]   # 12 s cannot make 99 switches
PASSES = ["scenario.duration_s=130"]
#: What differs between two flights of one run: the wall clock, and what quotes it.
WALL = ("wall_seconds", "real_time_factor", "startup_seconds")


def task(tmp_path, name, overrides, keep):
    from tests.sweep.conftest import REPO
    return {"index": 0, "run_id": name, "base": str(REPO / "bench.toml"), "overrides": overrides,
            "run_dir": str(tmp_path / name), "keep": keep, "link": "memory", "plot_failed": False}


def flights(monkeypatch):
    """Count the flights run_task makes, and with which keep (the worker's odds new)."""
    monkeypatch.setattr(task_mod, "_ODDS", task_mod.FailureOdds())
    made = []
    inner = task_mod._fly

    def counted(task, run_dir, keep, boards):
        made.append(keep)
        return inner(task, run_dir, keep, boards)
    monkeypatch.setattr(task_mod, "_fly", counted)
    return made


def test_a_failed_run_is_kept_as_one_flight_with_its_logs_would_be(tmp_path, monkeypatch):
    made = flights(monkeypatch)
    kept = run_task(task(tmp_path, "kept", FAILS, "failed"))
    assert made == ["none", "failed"]             # lean, then again with its logs
    monkeypatch.undo()
    whole = run_task(task(tmp_path, "whole", FAILS, "all"))
    assert kept["exit_code"] == whole["exit_code"] == 1 and kept["warnings"] == ""
    a, b = tmp_path / "kept", tmp_path / "whole"
    assert sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
    for name in ("io.log", "uart0-rx.bin", "uart0-tx.bin", "states.csv", "epochs.csv", "gps.nmea", "track.gpx"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert {k: v for k, v in sa.items() if k not in WALL} == {k: v for k, v in sb.items() if k not in WALL}
    # The row is the first (lean) flight's, and it says what the kept directory says.
    assert {k: v for k, v in kept["summary"].items() if k not in WALL} == {k: v for k, v in sa.items() if k not in WALL}
    assert kept["track"] == whole["track"]


def test_a_passed_run_flies_once_and_leaves_nothing(tmp_path, monkeypatch):
    made = flights(monkeypatch)
    record = run_task(task(tmp_path, "passed", PASSES, "failed"))
    assert record["exit_code"] == 0 and made == ["none"]
    assert record["run_dir"] is None and not (tmp_path / "passed").exists()


def test_a_second_flight_that_does_not_repeat_the_first_is_said(tmp_path, monkeypatch):
    """Never seen (a run is lock-step), but a sweep must not hide it: the record keeps the
    first flight, and its warnings name what the kept directory's flight changed."""
    inner = task_mod._fly

    def drifting(task, run_dir, keep, boards):
        summary, error, code = inner(task, run_dir, keep, boards)
        if keep == "failed":
            summary = dict(summary, uart0_tx_sha256="0" * 64)
        return summary, error, code
    monkeypatch.setattr(task_mod, "_fly", drifting)
    record = run_task(task(tmp_path, "drift", FAILS, "failed"))
    assert record["exit_code"] == 1 and record["run_dir"] is not None
    assert "did not repeat its first flight (uart0_tx_sha256)" in record["warnings"]
    assert record["summary"]["uart0_tx_sha256"] != "0" * 64


def test_where_most_runs_fail_they_fly_with_their_logs_at_once(tmp_path, monkeypatch):
    """Flying lean first pays only while few runs fail: after the first runs, a worker
    whose runs mostly failed flies the next ones with their logs straight away. The kept
    directories are the same either way."""
    made = flights(monkeypatch)
    prior = task_mod.FailureOdds.PRIOR_RUNS      # runs flown lean first whatever
    records = [run_task(dict(task(tmp_path, f"r{i}", FAILS, "failed"), index=i)) for i in range(prior + 1)]
    assert made == ["none", "failed"] * prior + ["failed"]
    assert all(r["exit_code"] == 1 and r["warnings"] == "" for r in records)
    first, last = tmp_path / "r0", tmp_path / f"r{prior}"
    for name in ("io.log", "uart0-tx.bin", "states.csv", "epochs.csv"):
        assert (first / name).read_bytes() == (last / name).read_bytes(), name


def test_the_odds_start_again_with_each_sweep():
    odds = task_mod.FailureOdds()
    for _ in range(10):
        odds.lean_first(Path("/sweep-a/runs"))
        odds.count(True)
    assert not odds.lean_first(Path("/sweep-a/runs"))
    assert odds.lean_first(Path("/sweep-b/runs"))            # a new sweep: lean first again
    odds.count(False)
    assert odds.runs == 1 and odds.failed == 0
