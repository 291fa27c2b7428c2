"""Plots of a run directory, full and partial."""
import json
import math
import struct

import numpy as np
import pytest
from synthetic_run import SQUARE, SWITCH_POINTS_NE, SWITCHES, write_run

from hil.report import plots
from hil.report.plots import PlotError, fig7_4_figure, ground_track_figure, load_run, plot_run, unwrap_deg

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"   # PNG spec, section 5.2


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def by_gid(fig, gid):
    return [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]


def test_plot_run_writes_both_pngs(run_dir):
    paths = plot_run(run_dir)
    assert [p.name for p in paths] == ["ground_track.png", "fig7_4.png"]
    # Image size in pixels = figure size in inches x dpi (the figures are 7x7 and 8x11 in).
    assert png_size(paths[0]) == (7 * plots.PNG_DPI, 7 * plots.PNG_DPI)
    assert png_size(paths[1]) == (8 * plots.PNG_DPI, 11 * plots.PNG_DPI)
    assert all(p.stat().st_size > 10_000 for p in paths)   # drawn, not blank
    assert not list(run_dir.glob("*.tmp"))


def test_ground_track_waypoints_numbered_and_switches_on_track(run_dir):
    fig = ground_track_figure(load_run(run_dir))
    (wps,) = by_gid(fig, "waypoints")
    # 9 waypoints on 4 corners; the label lists every index at a corner
    assert sorted(map(tuple, wps.get_offsets().tolist())) == sorted({(e, n) for n, e in SQUARE})
    assert sorted(t.get_text() for t in by_gid(fig, "waypoint-label")) == ["0,4,8", "1,5", "2,6", "3,7"]
    (sw,) = by_gid(fig, "switches")
    # The points on the track at the switch times, from the analytic square (0.01 m: CSV has 6 decimals).
    assert np.allclose(sw.get_xdata(), [e for _, e in SWITCH_POINTS_NE], atol=0.01)
    assert np.allclose(sw.get_ydata(), [n for n, _ in SWITCH_POINTS_NE], atol=0.01)
    (track,) = by_gid(fig, "track")
    assert len(track.get_xdata()) == 701   # 70 s at 10 Hz, both ends
    assert fig.axes[0].get_aspect() == 1.0


def test_fig7_4_panels(run_dir):
    fig = fig7_4_figure(load_run(run_dir))
    assert len(fig.axes) == 5
    for gid in ("course-actual", "course-desired", "altitude-actual", "altitude-desired", "bank-actual",
                "bank-commanded", "pitch-actual", "pitch-commanded", "cross-track", "pitch-telemetry"):
        assert len(by_gid(fig, gid)) == 1, gid
    # roll telemetry is all NaN in the synthetic run: no telemetry markers for bank
    assert by_gid(fig, "bank-telemetry") == []
    # Every panel marks every switch time (one collection per panel).
    marks = by_gid(fig, "switch-time")
    assert len(marks) == 5
    for collection in marks:
        xs = sorted(seg[0][0] for seg in collection.get_segments())
        assert xs == [s["t_s"] for s in SWITCHES]
    # course through 270 -> 0 deg at t = 80 s is not in this 70 s run; the 0 -> 90 steps stay joined
    (course,) = by_gid(fig, "course-actual")
    assert np.isnan(course.get_ydata()).sum() == 0


def test_partial_run_still_plots(run_dir):
    text = (run_dir / "states.csv").read_text()
    (run_dir / "states.csv").write_text(text[: text.rfind("\n", 0, len(text) - 1) + 8])   # cut inside a row
    (run_dir / "summary.json").unlink()
    run = load_run(run_dir)
    assert run.partial and "(partial run)" in run.title
    assert len(run.states["t_s"]) == 700   # the cut row is dropped
    assert run.waypoints == [] and run.switches == []
    paths = plot_run(run_dir)
    assert all(p.read_bytes()[:8] == PNG_SIGNATURE for p in paths)
    fig = ground_track_figure(run)
    assert by_gid(fig, "waypoints") == [] and len(by_gid(fig, "track")) == 1


def test_summary_written_half(run_dir):
    (run_dir / "summary.json").write_text('{"scenario": "x", "waypoints": [[0, 0], [4')
    run = load_run(run_dir)
    assert run.partial and run.summary == {}


def test_missing_columns_and_empty_cells(tmp_path):
    d = tmp_path / "r"
    d.mkdir()
    (d / "epochs.csv").write_text("t_s,cross_track_m,roll_cmd_tlm_deg\n0,1.5,\n1,,2.0\n2,bad,3\n3,1,2,extra\n")
    run = load_run(d)
    assert np.array_equal(run.epochs["t_s"], [0, 1, 2])   # the row with an extra cell is dropped
    assert run.epochs["cross_track_m"][0] == 1.5 and math.isnan(run.epochs["cross_track_m"][1])
    assert math.isnan(run.epochs["cross_track_m"][2])
    assert run.column("epochs", "course_deg") is None
    fig = fig7_4_figure(run)
    assert len(by_gid(fig, "cross-track")) == 1 and by_gid(fig, "course-actual") == []
    assert len(by_gid(fig, "bank-commanded")) == 1   # telemetry is the only command source here
    assert plot_run(d)


def test_h_d_line_when_no_desired_altitude(tmp_path):
    d = tmp_path / "r"
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({"h_d_m": 992}))
    (d / "states.csv").write_text("t_s,alt_msl_m\n0,990\n1,991\n")
    (line,) = by_gid(fig7_4_figure(load_run(d)), "altitude-desired")
    assert list(line.get_ydata()) == [992, 992]


def test_nothing_to_plot(tmp_path):
    with pytest.raises(PlotError, match="no rows"):
        plot_run(tmp_path)
    (tmp_path / "states.csv").write_text("t_s,north_m\n")
    with pytest.raises(PlotError, match="no rows"):
        plot_run(tmp_path)
    with pytest.raises(PlotError, match="not a directory"):
        plot_run(tmp_path / "missing")


def test_unwrap_deg():
    # Each step the shorter way round: 355 -> 2 is +7, 10 -> 350 is -20; a NaN stays a NaN
    # and the unwrapping goes on across it.
    y = unwrap_deg(np.array([350.0, 355, 2, 10, np.nan, 350]))
    assert np.array_equal(y[[0, 1, 2, 3, 5]], [350, 355, 362, 370, 350]) and np.isnan(y[4])


def test_the_course_does_not_wrap_at_north(tmp_path):
    # The synthetic square's legs last 20 s (400 m at 20 m/s): 0, 90, 180, 270 deg, then
    # north again at 80 s and east at 100 s. Unwrapped: 360 and 450, no jump, no gap.
    d = write_run(tmp_path / "r", seconds=100)
    fig = fig7_4_figure(load_run(d))
    (course,) = by_gid(fig, "course-actual")
    t, y = course.get_xdata(), course.get_ydata()
    assert not np.isnan(y).any() and np.abs(np.diff(y)).max() == 90
    assert y[t == 90.0] == 360.0 and y[-1] == 450.0
    # The ticks read as a compass, every 90 deg.
    ax = fig.axes[0]
    assert ax.yaxis.get_major_formatter()(450.0, 0) == "90"


def test_a_long_run_is_read_every_kth_row_with_its_last(tmp_path):
    from hil.report.rundata import read_csv_columns
    path = tmp_path / "s.csv"
    path.write_text("t_s,x\n" + "".join(f"{k},{2 * k}\n" for k in range(1001)) + "1001,20")   # cut last line
    cols, cut = read_csv_columns(path, max_rows=100)
    assert cut and cols["t_s"][0] == 0 and cols["t_s"][-1] == 1000      # the cut line is not a row
    assert len(cols["t_s"]) <= 102 and np.all(np.diff(cols["t_s"]) > 0)
    assert np.array_equal(cols["x"], 2 * cols["t_s"])
    full, _ = read_csv_columns(path)
    assert len(full["t_s"]) == 1001


def test_override_windows_are_shaded_and_the_pilots_track_drawn(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    summary["pilot_override"] = {"windows": [{"switch_off_s": 20.0, "switch_on_s": 30.0},
                                             {"switch_off_s": 50.0, "switch_on_s": 55.0}, {"bad": 1}]}
    (run_dir / "summary.json").write_text(json.dumps(summary))
    run = load_run(run_dir)
    assert run.override_windows == [(20.0, 30.0), (50.0, 55.0)]     # the malformed entry skipped
    fig = fig7_4_figure(run)
    spans = by_gid(fig, "override-window")
    assert len(spans) == 5 * 2                                      # each window on each panel
    x = sorted({round(v, 6) for s in spans for v in (s.get_x(), s.get_x() + s.get_width())})
    assert x == [20.0, 30.0, 50.0, 55.0]
    (track,) = by_gid(ground_track_figure(run), "override-track")[:1]
    t = run.states["t_s"]
    drawn = np.isfinite(track.get_xdata())
    assert drawn.sum() == ((t >= 20.0) & (t < 30.0)).sum()          # the first window's rows, 10 Hz


def with_summary(run_dir, **entries):
    summary = json.loads((run_dir / "summary.json").read_text())
    summary.update(entries)
    (run_dir / "summary.json").write_text(json.dumps(summary))
    return load_run(run_dir)


def spans_x(spans):
    return sorted((round(s.get_x(), 6), round(s.get_x() + s.get_width(), 6)) for s in spans)


def test_fault_windows_and_events_are_shaded_on_every_panel(run_dir):
    run = with_summary(run_dir, faults_injected=[
        {"kind": "ir_bias", "start_s": 20.0, "end_s": 30.0, "pair": "pitch"},
        {"kind": "uart_garbage", "start_s": 40.0, "end_s": 40.0},
        {"kind": "wind_step", "start_s": 50.0, "end_s": None}])
    fig = fig7_4_figure(run)
    windows = by_gid(fig, "fault-window")
    assert len(windows) == 5 * 2
    assert set(spans_x(windows)) == {(20.0, 30.0), (50.0, 70.0)}     # to the end of the 70 s run
    events = by_gid(fig, "fault-event")
    assert len(events) == 5 and {tuple(e.get_xdata()) for e in events} == {(40.0, 40.0)}
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["waypoint switch", "fault: ir_bias", "fault: uart_garbage", "fault: wind_step"]


def test_the_scoring_window_and_which_cross_track_is_scored(run_dir):
    # Scored from 2 s to the switch at 56 s (synthetic_run.py); the 14 s after it are not.
    run = with_summary(run_dir, scoring_window={"from_s": 2.0, "to_s": 55.0, "epochs": 54, "settle_s": 2.0,
                                                "ends_at_s": 56.0})
    fig = fig7_4_figure(run)
    assert set(spans_x(by_gid(fig, "unscored"))) == {(0.0, 2.0), (56.0, 70.0)}
    assert "not scored" in [t.get_text() for t in fig.legends[0].get_texts()]
    # synthetic_run.py has no path_distance_m: only the active leg's line, said unscored.
    labels = [t.get_text() for t in fig.axes[4].get_legend().get_texts()]
    assert labels == ["to the active leg, + right (not scored)"]


@pytest.mark.parametrize("window", [True, False])
def test_what_runs_off_the_cross_track_scale_is_marked(tmp_path, window):
    # Without a scoring window (a run directory from before summary.json had one) the
    # scale ends at the last switch, 56 s, as well.
    import csv
    d = write_run(tmp_path / "r")
    rows = list(csv.reader(open(d / "epochs.csv")))
    header = rows[0] + ["path_distance_m"]
    # 1 m from the path inside the window, 500 m after it (the aircraft gone past the square)
    body = [r + [str(1.0 if float(r[0]) < 56 else 500.0)] for r in rows[1:]]
    with open(d / "epochs.csv", "w", newline="") as f:
        csv.writer(f).writerows([header, *body])
    run = with_summary(d, scoring_window={"from_s": 2.0, "to_s": 55.0, "epochs": 54, "settle_s": 2.0,
                                          "ends_at_s": 56.0} if window else None)
    fig = fig7_4_figure(run)
    lo, hi = fig.axes[4].get_ylim()
    assert hi < 10.0                          # scaled to the window: 1 m and the 0.5 m of the leg
    clipped = [c for c in by_gid(fig, "clipped") if c.get_color() == "C2"]
    assert len(clipped) == 1 and np.array_equal(clipped[0].get_xdata(), np.arange(56.0, 71.0))
    assert np.all(clipped[0].get_ydata() == hi)
    assert [a.get_text() for a in by_gid(fig, "clipped-label")] == ["500 m"]
    labels = [t.get_text() for t in fig.axes[4].get_legend().get_texts()]
    assert labels == ["to the active leg, + right (not scored)", "from the path (scored)", "off the scale"]


def test_the_desired_course_only_while_the_firmware_commands(tmp_path):
    import csv
    d = write_run(tmp_path / "r")
    rows = list(csv.reader(open(d / "epochs.csv")))
    col = rows[0].index("roll_cmd_tlm_deg")
    for r in rows[1:]:
        r[col] = "1.0" if float(r[0]) < 60 else "nan"     # NaN commands from 60 s on
    with open(d / "epochs.csv", "w", newline="") as f:
        csv.writer(f).writerows(rows)
    fig = fig7_4_figure(load_run(d))
    (desired,) = by_gid(fig, "course-desired")
    t, y = np.asarray(desired.get_xdata(), float), np.asarray(desired.get_ydata(), float)
    assert np.isfinite(y[t < 60]).all() and np.isnan(y[t >= 60]).all()
    assert "while the firmware commands" in desired.get_label()


def test_a_long_tail_after_the_window_is_cut_and_told(run_dir):
    # Window ends at 16 s, the run goes on to 70 s: 54 s after it, more than the window.
    run = with_summary(run_dir, scoring_window={"from_s": 2.0, "to_s": 15.0, "epochs": 14, "settle_s": 2.0,
                                                "ends_at_s": 16.0})
    fig = fig7_4_figure(run)
    assert fig.axes[4].get_xlim()[1] == 26.0     # 16 s + 10 s
    assert "t > 26 s not shown: the 54 s flown after the last waypoint" in fig._suptitle.get_text()
    track = ground_track_figure(run)
    (after,) = by_gid(track, "track-after")
    (scored,) = by_gid(track, "track")
    t = run.states["t_s"]
    assert np.isfinite(np.asarray(after.get_xdata(), float)).sum() == (t > 16.0).sum() + 1   # joined at one point
    assert np.isfinite(np.asarray(scored.get_xdata(), float)).sum() == (t <= 16.0).sum()


def test_the_view_keeps_to_the_pattern_when_the_flight_strays_far():
    square = [(0.0, 0.0), (400.0, 0.0), (400.0, 400.0), (0.0, 400.0)]
    inside = np.array([0.0, 200.0, 400.0])
    away_n, away_e = np.array([0.0, 200.0, 400.0, 5000.0]), np.array([0.0, 200.0, 400.0, 9000.0])
    # 400 m of pattern, 20 % beyond it on each side.
    assert plots._pattern_view(square, inside, inside, away_n, away_e) == ((-80.0, 480.0), (-80.0, 480.0))
    assert plots._pattern_view(square, inside, inside, inside, inside) is None      # all of it fits
