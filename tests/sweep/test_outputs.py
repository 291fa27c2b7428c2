"""What a sweep tells its user: results.csv's failed criteria, sweep.json's limits and
worst runs, the progress lines, the pass/fail map's axes and robust scales.

Rows and records here are built by hand, so each expected value is written out; the
limits come from the repository's bench.toml as its [criteria] table states them.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from click.testing import CliRunner

from hil.sweep import plots as sweep_plots
from hil.sweep import results as res
from hil.sweep.cli import record_line, sweep
from hil.sweep.run import prepare
from tests.sweep.conftest import GRID_2X2


def record(exit_code=1, rms=11.543812291767427, criteria=(), error=None, lost=False):
    return {"index": 4, "run_id": "r4", "exit_code": exit_code, "lost": lost, "error": error,
            "summary": {"cross_track_rms_m": rms, "criteria": list(criteria)}, "wall_s": 1.0}


SWITCHES_FAIL = {"name": "min_waypoint_switches", "limit": 8, "value": 1, "passed": False}
RMS_PASS = {"name": "cross_track_rms_max_m", "limit": 20.0, "value": 11.54, "passed": True}


def test_results_csv_names_the_failed_criteria():
    run = SimpleNamespace(index=4, run_id="r4", values={}, seed=1)
    row = res.row(record(criteria=[SWITCHES_FAIL, RMS_PASS]), run, ["min_waypoint_switches", "cross_track_rms_max_m"])
    assert row["failed_criteria"] == "min_waypoint_switches" and row["passed"] == "0"
    assert row["criterion.min_waypoint_switches"] == "1"
    assert res.columns(["k"], ["c"]).index("failed_criteria") == res.columns(["k"], ["c"]).index("passed") + 1


def test_worst_lists_only_runs_that_failed_the_criterion():
    rows = [{"index": str(i), "run_id": f"r{i}", "passed": p, "failed_criteria": f,
             "criterion.cross_track_rms_max_m": str(v), "criterion.min_waypoint_switches": str(n)}
            for i, (p, f, v, n) in enumerate([
                ("1", "", 12.0, 8), ("0", "cross_track_rms_max_m", 25.0, 8), ("1", "", 19.0, 8),
                ("0", "cross_track_rms_max_m;min_waypoint_switches", 31.0, 6)])]
    worst = res.worst_runs(rows, {"cross_track_rms_max_m": False, "min_waypoint_switches": True}, {}, "b.toml")
    assert [(w["run_id"], w["value"]) for w in worst["cross_track_rms_max_m"]] == [("r3", 31.0), ("r1", 25.0)]
    assert [w["run_id"] for w in worst["min_waypoint_switches"]] == ["r3"]
    assert all(not w["passed"] for ws in worst.values() for w in ws)
    assert res.worst_runs(rows[:1], {"cross_track_rms_max_m": False}, {}, "b.toml") == {"cross_track_rms_max_m": []}


def test_sweep_json_has_the_limits(write_sweep):
    spec, _ = prepare(write_sweep(GRID_2X2))
    limits = res.criteria_limits(spec, {"min_waypoint_switches": True, "cross_track_rms_max_m": False,
                                        "no_ground_impact": False})
    # bench.toml [criteria]: min_waypoint_switches = 8, cross_track_rms_max_m = 20.0, no_ground_impact = true
    assert limits == {"min_waypoint_switches": {"limit": 8, "at_least": True},
                      "cross_track_rms_max_m": {"limit": 20.0, "at_least": False},
                      "no_ground_impact": {"limit": True, "at_least": False}}


@pytest.mark.parametrize("rec, line", [
    (record(0, criteria=[RMS_PASS]), "passed, cross-track RMS 11.54 m"),
    (record(1, criteria=[SWITCHES_FAIL, RMS_PASS]), "FAILED min_waypoint_switches, cross-track RMS 11.54 m"),
    (record(3, rms=None, error="the board did not start: /dev/x: no such port\nmore"),
     "ERROR: the board did not start: /dev/x: no such port"),
    (record(3, rms=None, error="run lost: KilledWorker", lost=True), "LOST: run lost: KilledWorker"),
    (record(3, rms=None), "ERROR: no reason recorded"),
])
def test_a_progress_line_is_rounded_and_says_why(rec, line):
    assert record_line(rec) == line


def rows_where_wind_decides(n=40, seed=5):
    """Random draws of three keys; a run fails when |wind.east_mps| > 3 (the others do
    not matter), its figure 10 m plus 10 m per m/s of east wind."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        noise, east, voff = rng.uniform(0, 3), rng.uniform(-6, 6), rng.uniform(1.5, 1.7)
        out.append({"gps.pos_noise_m": str(noise), "wind.east_mps": str(east), "ir.roll_voffset_v": str(voff),
                    "passed": "1" if abs(east) <= 3 else "0", "cross_track_rms_m": str(10 + 10 * abs(east)),
                    "altitude_rms_m": "1.0"})
    return out


SPEC = SimpleNamespace(name="mc", mode="random", keys=["gps.pos_noise_m", "ir.roll_voffset_v", "wind.east_mps"])


def test_random_draws_map_the_key_that_decides_first():
    rows = rows_where_wind_decides()
    scores = sweep_plots.key_scores(SPEC.keys, rows, "cross_track_rms_m")
    assert max(scores, key=scores.get) == "wind.east_mps"
    assert sweep_plots.map_axes(SPEC, rows, "cross_track_rms_m")[0] == "wind.east_mps"
    # Asked for: as asked.
    assert sweep_plots.map_axes(SPEC, rows, "x", ("ir.roll_voffset_v", "gps.pos_noise_m")) == \
        ["ir.roll_voffset_v", "gps.pos_noise_m"]
    # A grid keeps its first two keys.
    grid = SimpleNamespace(name="g", mode="grid", keys=SPEC.keys)
    assert sweep_plots.map_axes(grid, rows, "cross_track_rms_m") == SPEC.keys[:2]


def test_the_random_map_draws_what_its_title_says():
    fig = sweep_plots.pass_map(SPEC, rows_where_wind_decides(), "cross_track_rms_m")
    ax = fig.axes[0]
    title = ax.get_title()
    assert "(o passed, x failed; axes: the two keys that tell most of the outcome)" in title and "white" not in title
    drawn = {c.get_gid() for c in ax.collections}
    assert drawn == {"passed", "failed"}
    assert ax.get_xlabel() == "wind.east_mps"


def test_robust_scales_leave_out_the_outliers():
    # 194 runs between 10 and 12 m, 6 crashed at 78 m (as issue 28 saw): Tukey's fences
    # (Q1 - 1.5 IQR, Q3 + 1.5 IQR) keep the 194, so the scale spans 10..12 m.
    values = list(np.linspace(10.0, 12.0, 194)) + [78.0] * 6
    assert sweep_plots.robust_range(values) == (10.0, 12.0)
    assert sweep_plots.robust_range([math.nan]) is None
    rows = [{"passed": "1", "cross_track_rms_m": str(v), "altitude_rms_m": str(v)} for v in values]
    fig = sweep_plots.histograms(rows)
    ax = fig.axes[0]
    counts = [p.get_height() for p in ax.patches]
    assert len(counts) == 2 * sweep_plots.HIST_BINS and sum(counts[:sweep_plots.HIST_BINS]) == 200
    assert max(counts[:sweep_plots.HIST_BINS]) < 194                # not one bin holding nearly all
    assert ax.get_xlabel() == ("cross-track RMS (m)\n6 runs beyond the scale, counted in the end bins "
                               "(all runs: 10.00 to 78.00)")


def test_bad_map_axes_exit_2(write_sweep, tmp_path):
    res_ = CliRunner().invoke(sweep, [str(write_sweep(GRID_2X2)), "--out", str(tmp_path / "o"),
                                      "--map-axes", "wind.east_mps,nope"])
    assert res_.exit_code == 2 and "--map-axes wind.east_mps,nope: expected two different swept keys" in res_.output
    assert not (tmp_path / "o").exists()


def test_a_scheduler_that_cannot_be_reached_leaves_no_out_directory(write_sweep, tmp_path, monkeypatch):
    import hil.sweep.backends as backends

    def unreachable(scheduler, workers):
        raise RuntimeError(f"--scheduler {scheduler}: cannot connect: timed out")
    monkeypatch.setattr(backends, "make_executor", unreachable)
    res_ = CliRunner().invoke(sweep, [str(write_sweep(GRID_2X2)), "--out", str(tmp_path / "o"),
                                      "--scheduler", "tcp://127.0.0.1:9"])
    assert res_.exit_code == 2 and "cannot connect" in res_.output
    assert not (tmp_path / "o").exists()


def test_a_local_dask_cluster_does_not_want_port_8787():
    # Another cluster (here a socket on 127.0.0.1:8787, when the port is free) holds
    # distributed's default HTTP port: the local cluster takes a free one, silently.
    import socket
    import warnings
    pytest.importorskip("distributed")
    from hil.sweep.dask_pool import LOCAL, DaskExecutor
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
        holder.listen()
    except OSError:
        pass      # held already: the same situation
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            DaskExecutor(LOCAL, 1).close()
    finally:
        holder.close()
    assert not [w for w in seen if "8787" in str(w.message)]


def _worker_config(keys):
    import dask
    return {k: dask.config.get(k) for k in keys}


def test_the_local_clusters_workers_do_less_periodic_work():
    """The settings reach the worker processes themselves, which spawn with the
    parent's configuration (no profiler, monitors less often: hil/sweep/dask_pool.py)."""
    pytest.importorskip("distributed")
    from hil.sweep.dask_pool import LOCAL, QUIET_LOCAL, DaskExecutor
    executor = DaskExecutor(LOCAL, 1)
    try:
        got = executor.client.submit(_worker_config, list(QUIET_LOCAL), pure=False).result(timeout=60)
    finally:
        executor.close()
    assert got == QUIET_LOCAL and got["distributed.worker.profile.enabled"] is False



@pytest.mark.parametrize("params, refused", [
    # gps.num_sats is at most 12 (the receiver's channels, docs/config.md): runs 4 and 5.
    ({"gps.num_sats": "[6, 8, 40]", "wind.east_mps": "[0.0, 1.0]"},
     '[[sweep.param]] #1 (key = "gps.num_sats"), value 40: [gps] num_sats: expected '),
    # Each value legal alone; plots without logs are refused together (the plots are
    # drawn from states.csv): the last run alone.
    ({"output.logs": "[true, false]", "output.plots": "[false, true]"},
     '[[sweep.param]] #2 (key = "output.plots"), value True: [output] plots: expected false when logs = false'),
], ids=["a value out of range", "two keys together"])
def test_a_bad_value_in_the_last_runs_is_refused_in_one_line_before_any_run_flies(write_sweep, tmp_path, monkeypatch,
                                                                                   params, refused):
    # Exit 2 with the one line naming the file, the param and the value; no executor is
    # made and no --out directory either: nothing flew.
    import hil.sweep.backends as backends

    def never(scheduler, workers):
        raise AssertionError("an executor was made for a sweep with a refused value")
    monkeypatch.setattr(backends, "make_executor", never)
    path = write_sweep("[sweep]\n" + "".join(f'[[sweep.param]]\nkey = "{k}"\nvalues = {v}\n'
                                              for k, v in params.items()))
    res_ = CliRunner().invoke(sweep, [str(path), "--out", str(tmp_path / "o")])
    assert res_.exit_code == 2
    lines = res_.output.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"hil sweep: {path}: {refused}")
    assert not (tmp_path / "o").exists()
