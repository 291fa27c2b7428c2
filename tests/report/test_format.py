"""Figures as people read them: unit, precision, alignment (hil/report/format.py)."""
import re

import pytest

from hil.report import format as fmt

# The figures of the default run as summary.json holds them (raw floats, as issue 17
# quotes the old terminal output).
SUMMARY = {
    "scenario": "thesis-hil-square", "complete": True, "error": None, "passed": False,
    "epochs": 130, "sim_seconds": 130.0, "wall_seconds": 0.2402, "real_time_factor": 541.2,
    "startup_seconds": 0.064, "waypoint_switches": [{"index": 1, "t_s": 12.0}, {"index": 2, "t_s": 27.0}],
    "cross_track_rms_m": 10.846308997760996, "cross_track_max_m": 29.63193473689114,
    "altitude_rms_m": 1.0317459033489673, "telemetry_records": 130, "telemetry_errors": 0,
    "telemetry_resyncs": 0, "dac_vs_telemetry_max_deg": 0.10729773906262885,
    "firmware_findings": [{"t_s": 117.11, "kind": "zero-division", "where": "vectorField", "count": 3},
                          {"t_s": 117.11, "kind": "nan-to-int", "where": "voltageOut", "count": 23}],
    "criteria": [
        {"name": "min_waypoint_switches", "limit": 8, "value": 2, "passed": False},
        {"name": "cross_track_rms_max_m", "limit": 20.0, "value": 10.846308997760996, "passed": True},
        {"name": "dac_vs_telemetry_max_deg", "limit": 0.5, "value": 0.10729773906262885, "passed": True},
        {"name": "altitude_rms_max_m", "limit": 10.0, "value": None, "passed": False},
    ],
}


@pytest.mark.parametrize("value, decimals, text", [
    (10.846308997760996, 2, "10.85"),     # the figure issue 17 quotes, to the nearest 0.01
    (1.2560739669470201e-14, 2, "0.00"),  # the old output printed this as 1.2560739669470201e-14
    (-1e-9, 2, "0.00"),                   # no "-0.00"
    (-3.14159, 1, "-3.1"),
    (8, 0, "8"), (0, 0, "0"),
    (None, 2, "n/a"), (float("nan"), 2, "n/a"), (float("inf"), 2, "n/a"),
])
def test_number(value, decimals, text):
    assert fmt.number(value, decimals) == text


def test_criteria_with_unit_and_the_limit_at_the_same_precision():
    texts = {t.name: t for t in fmt.criteria_texts(SUMMARY)}
    assert texts["cross_track_rms_max_m"].message() == "cross_track_rms_max_m: 10.85 m (limit <= 20.00 m)"
    assert texts["min_waypoint_switches"].message() == "min_waypoint_switches: 2 (limit >= 8)"
    assert texts["dac_vs_telemetry_max_deg"].message() == "dac_vs_telemetry_max_deg: 0.11 deg (limit <= 0.50 deg)"
    assert texts["altitude_rms_max_m"].message() == "altitude_rms_max_m: n/a (limit <= 10.00 m)"
    assert [t.mark for t in texts.values()] == ["FAIL", "pass", "pass", "FAIL"]


def test_a_criterion_not_declared_takes_its_unit_from_its_name():
    t = fmt.criterion_text({"name": "min_airspeed_mps", "limit": 20, "value": 21.234, "passed": True})
    assert t.message() == "min_airspeed_mps: 21.23 m/s (limit >= 20.00 m/s)"


def test_failed_criteria_listed_first():
    lines = fmt.failed_criteria_message(SUMMARY).splitlines()
    assert [line.split(":")[0] for line in lines] == [
        "[FAIL] min_waypoint_switches", "[FAIL] altitude_rms_max_m",
        "[pass] cross_track_rms_max_m", "[pass] dac_vs_telemetry_max_deg"]


def test_summary_text_no_raw_floats_and_aligned(tmp_path):
    text = fmt.summary_text(SUMMARY, tmp_path)
    assert not re.search(r"\d\.\d{4,}", text), text          # no float printed in full
    assert "10.846" not in text and "e-14" not in text
    lines = text.splitlines()
    # The headline names what failed, in the order evaluated.
    assert lines[0] == "scenario thesis-hil-square: FAILED: min_waypoint_switches, altitude_rms_max_m"
    figure_lines = [line for line in lines if line.startswith("  ") and not line.startswith("  [")]
    # Every number ends in the same column, whatever its unit or width.
    ends = {m.end() for line in figure_lines for m in [re.search(r"(?<=\s)(\d+(\.\d+)?|n/a)(?=[x ]|$)", line)]}
    assert len(ends) == 1, figure_lines
    assert any(line.split() == ["cross-track", "RMS", "10.85", "m"] for line in figure_lines)
    assert any(line.split() == ["real-time", "factor", "541x"] for line in figure_lines)
    assert any(line.split()[:3] == ["firmware", "findings", "26"] for line in figure_lines)  # 3 + 23
    crit = [line for line in lines if line.startswith("  [")]
    assert len(crit) == 4 and len({line.index("<=") if "<=" in line else line.index(">=") for line in crit}) == 1
    assert lines[-1] == f"FAILED: min_waypoint_switches, altitude_rms_max_m  outputs: {tmp_path}"


def test_summary_text_lists_report_and_plots_that_exist(tmp_path):
    (tmp_path / "report.html").write_text("x")
    (tmp_path / "fig7_4.png").write_bytes(b"x")
    lines = fmt.summary_text(SUMMARY, tmp_path).splitlines()
    assert lines[-2:] == [f"  report: {tmp_path / 'report.html'}", f"  plot: {tmp_path / 'fig7_4.png'}"]


@pytest.mark.parametrize("summary, error, state", [
    ({"complete": True, "passed": True}, None, "PASSED"),
    ({"complete": True, "passed": False}, None, "FAILED"),
    ({"complete": False, "passed": False}, None, "ERROR"),
    ({"complete": True, "passed": True}, "t = 3.00 s: link closed", "ERROR"),
])
def test_status(summary, error, state):
    assert fmt.status(summary, error) == state


def test_no_ground_impact_reads_as_none_or_when():
    ok = fmt.criterion_text({"name": "no_ground_impact", "limit": 0, "value": 0, "passed": True})
    hit = fmt.criterion_text({"name": "no_ground_impact", "limit": 0, "value": 1, "passed": False}, 57.34)
    assert (ok.value, ok.relation, ok.limit) == ("none", "=", "none")
    assert hit.message() == "no_ground_impact: at 57.3 s (limit = none)"


@pytest.mark.parametrize("window, sim_s, text", [
    # bench.toml's run: settled at 2 s, the switch onto the last waypoint at 117 s.
    ({"from_s": 2.0, "to_s": 116.0, "epochs": 115, "settle_s": 2.0, "ends_at_s": 117.0}, 130.0,
     "t = 2-116 s, 115 of 130 epochs, 88 % (from 2 s, the loop closed, to the switch onto the last waypoint "
     "at 117 s); the 13 s flown after it are not scored"),
    # The same pattern flown for an hour: 3 % of it is scored (115 / 3600).
    ({"from_s": 2.0, "to_s": 116.0, "epochs": 115, "settle_s": 2.0, "ends_at_s": 117.0}, 3600.0,
     "t = 2-116 s, 115 of 3600 epochs, 3 % (from 2 s, the loop closed, to the switch onto the last waypoint "
     "at 117 s); the 3483 s flown after it are not scored"),
    ({"from_s": 2.0, "to_s": 19.0, "epochs": 18, "settle_s": 2.0, "ends_at_s": None}, 20.0,
     "t = 2-19 s, 18 of 20 epochs, 90 % (from 2 s, the loop closed, to the end of the run: the last waypoint "
     "was not reached)"),
])
def test_the_scoring_window_in_words(window, sim_s, text):
    summary = {"scoring_window": window, "sim_seconds": sim_s, "epochs": round(sim_s)}
    assert fmt.scoring_text(summary) == text
    assert fmt.scoring_text({"scoring_window": {"epochs": 0}}) == ""


def test_the_terminal_tells_the_faults_the_pilot_and_the_window(tmp_path):
    summary = dict(SUMMARY, scoring_window={"from_s": 2.0, "to_s": 116.0, "epochs": 115, "settle_s": 2.0,
                                            "ends_at_s": 117.0},
                   faults_injected=[{"kind": "ir_bias", "start_s": 3.0, "end_s": 5.0, "pair": "pitch", "bias_v": 0.05},
                                    {"kind": "uart_garbage", "start_s": 6.0, "end_s": 6.0, "nbytes": 17},
                                    {"kind": "wind_step", "start_s": 40.0, "end_s": None, "north_mps": 3.0}],
                   pilot_override={"windows": [{"switch_off_s": 30.0, "switch_on_s": 40.0, "line_low_s": 30.123,
                                                "line_high_s": 40.125, "findings": []}],
                                   "findings": [{"kind": "telemetry-during-override", "t_s": 30.123,
                                                 "text": "3 telemetry records went out during 9 fixes with the "
                                                         "line low"}]})
    lines = fmt.summary_text(summary, tmp_path).splitlines()
    assert lines[lines.index("faults injected:") + 1:lines.index("pilot override:")] == [
        "  ir_bias 3.00-5.00 s (pair = pitch, bias_v = 0.05)", "  uart_garbage at 6.00 s (nbytes = 17)",
        "  wind_step from 40.00 s to the end (north_mps = 3.0)"]
    assert lines[lines.index("pilot override:") + 1:lines.index("pilot override:") + 3] == [
        "  switch off 30.00-40.00 s: line low 30.123-40.125 s",
        "  finding at 30.12 s: 3 telemetry records went out during 9 fixes with the line low"]
    assert any(line.startswith("scored: t = 2-116 s, 115 of 130 epochs") for line in lines)
    # The findings of the default run come after the last waypoint: said beside them.
    assert any("first at t = 117 s" in line and "after the last waypoint" in line for line in lines)
