"""hil compare: back-to-back report of two run directories."""
import csv
import json
import math
import re

import pytest
from click.testing import CliRunner

from hil.cli import main
from hil.report.compare import compare_runs, load_compare_run, track_distance_m

import numpy as np

SQUARE = [[0, 0], [400, 0], [400, 400], [0, 400], [0, 0]]
EPOCH_COLUMNS = ["t_s", "north_m", "east_m", "alt_msl_m", "pitch_cmd_dac_deg", "roll_cmd_dac_deg",
                 "pitch_cmd_tlm_deg", "roll_cmd_tlm_deg"]


def square(t_s, speed=20.0):
    s = speed * t_s % 1600.0
    leg, d = divmod(s, 400.0)
    return [(d, 0.0), (400.0, d), (400.0 - d, 400.0), (0.0, 400.0 - d)][int(leg)]


def write_run(path, seconds=60, east_shift_m=0.0, pitch_step=(None, 0.0), alt_offset_m=0.0,
              switches=((1, 16.0), (2, 36.0), (3, 56.0)), findings=(), nan_roll_from=None):
    """A point on the 400 m square at 20 m/s: fixes every second, states at 10 Hz."""
    path.mkdir(parents=True)
    (path / "summary.json").write_text(json.dumps({
        "scenario": "synthetic", "board": {"kind": "synthetic"}, "waypoints": SQUARE, "epochs": seconds,
        "waypoint_switches": [{"index": i, "t_s": t} for i, t in switches], "firmware_findings": list(findings)}))
    with open(path / "epochs.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(EPOCH_COLUMNS)
        for t in range(seconds):
            n, e = square(t)
            pitch = 2.0 + (pitch_step[1] if pitch_step[0] is not None and t >= pitch_step[0] else 0.0)
            roll = "nan" if nan_roll_from is not None and t >= nan_roll_from else 10.0 * math.sin(t / 5)
            w.writerow([t, n, e + east_shift_m, 992.0 + math.sin(t / 7) + alt_offset_m, pitch, roll, pitch, roll])
    with open(path / "states.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "north_m", "east_m"])
        for k in range(seconds * 10):
            n, e = square(k / 10)
            w.writerow([k / 10, n, e + east_shift_m])
    return path


def run_cli(*args):
    return CliRunner().invoke(main, ["compare", *map(str, args)])


def test_a_run_against_itself_is_zero_difference_and_exit_0(tmp_path, model_run):
    for run_dir in (write_run(tmp_path / "a"), model_run.run_dir):
        res = run_cli(run_dir, run_dir, "--json")
        assert res.exit_code == 0, res.output
        rep = json.loads(res.output)
        assert rep["within_tolerances"] and rep["exceeded"] == []
        for key in ("pitch_cmd_deg", "bank_cmd_deg", "alt_m"):
            assert rep[key]["max_abs"] == 0.0 and rep[key]["rms"] == 0.0 and rep[key]["first_beyond"] is None
        assert rep["track"]["max_m"] == 0.0 and rep["waypoint_switches"]["max_abs_dt_s"] == 0.0
        assert rep["findings"] == {"only_in_a": [], "only_in_b": []}


def test_controlled_differences_are_reported(tmp_path):
    a = write_run(tmp_path / "a")
    b = write_run(tmp_path / "b", east_shift_m=3.0, pitch_step=(25, 1.0), alt_offset_m=0.5,
                  switches=((1, 16.0), (2, 38.0), (3, 56.0)),
                  findings=[{"t_s": 40.1, "kind": "nan-to-int", "where": "voltageOut: vOut = nan (converted to 0)",
                             "count": 2, "last_t_s": 41.1}])
    res = run_cli(a, b, "--json", "--out", tmp_path / "cmp")
    assert res.exit_code == 1, res.output
    rep = json.loads(res.output)
    # Pitch: +1 deg from t = 25 s on, beyond the 0.5 deg tolerance from that fix.
    assert rep["pitch_cmd_deg"]["max_abs"] == pytest.approx(1.0)
    assert rep["pitch_cmd_deg"]["rms"] == pytest.approx(math.sqrt(35 / 60))
    assert rep["pitch_cmd_deg"]["first_beyond"] == {"t_s": 25.0, "a": 2.0, "b": 3.0}
    assert rep["bank_cmd_deg"]["max_abs"] == 0.0
    # Altitude +0.5 m everywhere: inside the 2 m tolerance.
    assert rep["alt_m"]["max_abs"] == pytest.approx(0.5) and rep["alt_m"]["first_beyond"] is None
    # Tracks 3 m apart (the square shifted east): geometric and same-time distance.
    assert rep["track"]["max_m"] == pytest.approx(3.0, abs=1e-9)
    assert rep["track"]["same_time_separation_max_m"] == pytest.approx(3.0)
    sw = rep["waypoint_switches"]
    assert sw["max_abs_dt_s"] == 2.0 and [p["dt_s"] for p in sw["pairs"]] == [0.0, 2.0, 0.0]
    assert rep["findings"]["only_in_b"] == [{"kind": "nan-to-int", "where": "voltageOut: vOut", "first_t_s": 40.1}]
    assert len(rep["exceeded"]) == 3     # pitch, switches, findings (track 3 m < 5 m)
    assert (tmp_path / "cmp" / "compare.json").is_file() and (tmp_path / "cmp" / "compare.png").stat().st_size > 0
    # Looser command and switch tolerances: only the finding is left.
    res = run_cli(a, b, "--tolerance", "command_deg=1.5", "--tolerance", "switch_s=2")
    assert res.exit_code == 1 and "findings in one run only" in res.output
    assert "pitch command: max 1.00 deg" in res.output      # the declared 2 decimals of an angle
    # Beyond the default tolerance the first fix's values are rounded the same way.
    res = run_cli(a, b)
    assert "first beyond tolerance: t = 25 s (A 2.00 deg, B 3.00 deg)" in res.output
    assert not re.search(r"\d\.\d{4,}", res.output)          # no raw float anywhere


def test_nan_in_one_run_is_beyond_any_tolerance_and_span_pattern_stops_at_the_path_end(tmp_path):
    a = write_run(tmp_path / "a", switches=((1, 16.0), (2, 36.0), (3, 56.0), (4, 50.0)))
    b = write_run(tmp_path / "b", nan_roll_from=52, switches=((1, 16.0), (2, 36.0), (3, 56.0), (4, 50.0)))
    rep = compare_runs(load_compare_run(a), load_compare_run(b))
    assert rep["bank_cmd_deg"]["fixes_nan_in_one"] == 8 and rep["bank_cmd_deg"]["first_beyond"]["t_s"] == 52.0
    assert rep["bank_cmd_deg"]["first_beyond"]["b"] is None and not rep["within_tolerances"]
    # The square has 4 legs; the fourth switch (t = 50 s) ends the pattern.
    rep = compare_runs(load_compare_run(a), load_compare_run(b), span="pattern")
    assert rep["fixes"] == 50 and rep["within_tolerances"]


def test_bad_input_exits_2_with_one_line(tmp_path):
    a = write_run(tmp_path / "a")
    short = write_run(tmp_path / "short", seconds=30)
    (tmp_path / "empty").mkdir()
    cases = [(a, tmp_path / "missing", "no such directory"), (a, tmp_path / "empty", "no summary.json"),
             (a, short, "the runs differ in length"),
             (a, a, "--tolerance", "speed=1", "expected NAME=VALUE")]
    for *args, message in cases:
        res = CliRunner().invoke(main, ["compare", *map(str, args)])
        assert res.exit_code == 2, res.output
        assert res.stdout == "" and len(res.stderr.splitlines()) == 1 and message in res.stderr, res.stderr


def test_track_distance_is_to_the_nearest_segment():
    b = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    a = np.array([[3.0, 5.0], [5.0, 12.0], [-4.0, -3.0]])
    np.testing.assert_allclose(track_distance_m(a, b), [3.0, 2.0, 5.0])
