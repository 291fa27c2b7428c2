"""The closed loop end to end: host process, board process, two ptys, lock-step."""
import hashlib
import math

import pytest

from hil.runner import run_bench

from bench_helpers import config, read_csv, read_summary

SUMMARY_KEYS = {
    "scenario", "sim_seconds", "wall_seconds", "real_time_factor", "epochs", "waypoint_switches",
    "cross_track_rms_m", "cross_track_max_m", "altitude_rms_m", "telemetry_records",
    "telemetry_errors", "dac_vs_telemetry_max_deg", "firmware_findings", "criteria", "passed",
    "uart0_tx_sha256",
}


def test_default_run_flies_both_laps_of_the_square(default_run):
    s = default_run.summary
    assert default_run.error is None and default_run.exit_code == 0
    assert SUMMARY_KEYS <= set(s)
    assert s["epochs"] == 130 and s["sim_seconds"] == pytest.approx(130.0, abs=1e-9)
    switches = s["waypoint_switches"]
    assert [w["index"] for w in switches] == list(range(1, 9))
    # One 400 m leg at 27.88 m/s takes about 14.3 s plus the turn: the switches come
    # 12-20 s apart (a loose physical bound, not the measured value).
    gaps = [b["t_s"] - a["t_s"] for a, b in zip(switches, switches[1:])]
    assert all(12.0 <= g <= 20.0 for g in gaps), gaps
    assert s["passed"] and all(c["passed"] for c in s["criteria"])


def test_altitude_is_held_near_h_d_and_cross_track_settles_after_turns(default_run):
    rows = read_csv(default_run.run_dir / "epochs.csv")
    alt = [float(r["alt_msl_m"]) for r in rows]
    assert max(abs(a - 992.0) for a in alt[:117]) < 5.0   # 5 m: loose bound on the P/PI hold
    xt = {int(float(r["t_s"])): float(r["cross_track_m"]) for r in rows}
    switches = [int(w["t_s"]) for w in default_run.summary["waypoint_switches"]]
    for t_switch in switches[:-1]:
        # 8-12 s after a switch the aircraft is back on the leg (within 10 m).
        assert min(abs(xt[t]) for t in range(t_switch + 8, t_switch + 13)) < 10.0


def test_nan_commands_after_the_eighth_switch_are_findings(default_run):
    s = default_run.summary
    t_last_switch = s["waypoint_switches"][-1]["t_s"]
    findings = s["firmware_findings"]
    assert findings, "the listing's 0/0 after the last waypoint must be reported"
    assert all(f["t_s"] >= t_last_switch - 1.0 for f in findings)
    kinds = {(f["kind"], f["where"].split(":")[0]) for f in findings}
    assert ("zero-division", "vectorField") in kinds
    assert any(kind == "nan-to-int" for kind, _ in kinds)
    rows = read_csv(default_run.run_dir / "epochs.csv")
    late = [r for r in rows if float(r["t_s"]) > t_last_switch + 1.5]
    assert late and all(math.isnan(float(r["roll_cmd_tlm_deg"])) for r in late)


def test_dac_and_telemetry_commands_agree(default_run):
    rows = read_csv(default_run.run_dir / "epochs.csv")
    checked = 0
    for r in rows[2:110]:
        if r["dac_minus_tlm_roll_deg"]:
            # DAC codes are 12-bit over 3.3 V: 0.8 mV, about 0.04 deg of bank at 1.35 V
            # span; the telemetry string has 2-3 decimals. 0.5 deg covers both.
            assert abs(float(r["dac_minus_tlm_roll_deg"])) < 0.5
            assert abs(float(r["dac_minus_tlm_pitch_deg"])) < 0.5
            checked += 1
    assert checked > 100


def test_run_directory_holds_every_output(default_run):
    d = default_run.run_dir
    for name in ("summary.json", "epochs.csv", "states.csv", "uart0-rx.bin", "uart0-tx.bin",
                 "io.log", "gps.nmea", "track.gpx", "board-stderr.log"):
        assert (d / name).exists(), name
    tx = (d / "uart0-tx.bin").read_bytes()
    assert hashlib.sha256(tx).hexdigest() == default_run.summary["uart0_tx_sha256"]
    # Calibration packet (10 bytes) then one 98-byte record per fix.
    assert len(tx) == 10 + 98 * 130
    assert tx[:2] == b"C," and tx[7:10] == b"*\r\n"
    nmea = (d / "gps.nmea").read_text().splitlines()
    assert len(nmea) == 2 * 130 and nmea[0].startswith("$GPGGA,183000,") and nmea[1].startswith("$GPVTG,")
    assert (d / "uart0-rx.bin").read_bytes() == "".join(l + "\r\n" for l in nmea).encode()
    states = read_csv(d / "states.csv")
    assert len(states) == 1300  # 10 Hz over 130 s
    io_log = (d / "io.log").read_text().splitlines()
    assert any(" < D " in line for line in io_log) and any(" > V " in line for line in io_log)


def test_same_config_and_seed_give_the_same_bytes(tmp_path):
    cfg = config("scenario.duration_s=15", "gps.pos_noise_m=3.0", "ir.noise_v=0.01")
    a = run_bench(cfg, tmp_path / "a")
    b = run_bench(cfg, tmp_path / "b")
    for name in ("uart0-tx.bin", "uart0-rx.bin", "epochs.csv", "states.csv", "io.log", "gps.nmea"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    assert a.summary["uart0_tx_sha256"] == b.summary["uart0_tx_sha256"]
    c = run_bench(config("scenario.duration_s=15", "gps.pos_noise_m=3.0", "ir.noise_v=0.01",
                         "scenario.seed=2"), tmp_path / "c")
    assert c.summary["uart0_tx_sha256"] != a.summary["uart0_tx_sha256"]


def test_table_7_1_build_is_decoded_with_its_framing(tmp_path):
    result = run_bench(config("scenario.duration_s=6", 'firmware.framing="table-7.1"'), tmp_path)
    tx = (tmp_path / "uart0-tx.bin").read_bytes()
    records = tx[10:]
    assert len(records) == 98 * 6
    assert all(records[i] == ord("J") and records[i + 96:i + 98] == b"\r\n" for i in range(0, len(records), 98))
    assert result.summary["telemetry_records"] == 6 and result.summary["telemetry_errors"] == 0


def test_summary_json_is_valid_json_without_nan(default_run):
    text = (default_run.run_dir / "summary.json").read_text()
    assert "NaN" not in text
    assert read_summary(default_run.run_dir)["complete"] is True


def test_untrimmed_start_is_level_with_surfaces_at_zero(tmp_path):
    run_bench(config("scenario.duration_s=3", "scenario.start_trimmed=false"), tmp_path)
    first = read_csv(tmp_path / "states.csv")[0]
    assert float(first["theta_deg"]) == 0.0 and float(first["alpha_deg"]) == pytest.approx(0.0, abs=1e-9)
    assert float(first["elevator_deg"]) == 0.0
    trimmed = tmp_path / "trimmed"
    run_bench(config("scenario.duration_s=3"), trimmed)
    assert float(read_csv(trimmed / "states.csv")[0]["theta_deg"]) == pytest.approx(3.2987, abs=1e-3)


# The default run's uart0 capture (every byte the emulated board sent) as main produced
# it before the loop was made faster (issue #11). The board's bytes are a function of
# the whole flight, so any change to the flight, however small, changes this hash.
DEFAULT_RUN_TX_SHA256 = "889b12a68a6cf3625aae2686dcdb80fb621f3a9852abce2966720ce1b64cc999"


def test_default_run_is_the_flight_it_always_was(default_run):
    assert default_run.summary["uart0_tx_sha256"] == DEFAULT_RUN_TX_SHA256


def test_figures_of_merit_are_those_of_epochs_csv(default_run):
    """The summary accumulates its figures as the rows are written: they must be what the
    definition (docs/bench.md) gives from the rows of the file."""
    s = default_run.summary
    rows = read_csv(default_run.run_dir / "epochs.csv")
    assert len(rows) == s["epochs"]
    n_legs = len(s["waypoints"]) - 1
    end_s = s["waypoint_switches"][n_legs - 1]["t_s"]
    pattern = [r for r in rows if 2.0 <= float(r["t_s"]) < end_s]
    path = [float(r["path_distance_m"]) for r in pattern]
    alt = [float(r["alt_msl_m"]) - float(r["alt_desired_m"]) for r in pattern]
    dac = [abs(float(r[c])) for r in pattern for c in ("dac_minus_tlm_pitch_deg", "dac_minus_tlm_roll_deg")
           if r[c]]
    assert s["cross_track_rms_m"] == pytest.approx(math.sqrt(sum(v * v for v in path) / len(path)), rel=1e-12)
    assert s["cross_track_max_m"] == max(abs(v) for v in path)
    assert s["altitude_rms_m"] == pytest.approx(math.sqrt(sum(v * v for v in alt) / len(alt)), rel=1e-12)
    assert s["dac_vs_telemetry_max_deg"] == max(dac)
    assert [c.name for c in default_run.criteria] == [c["name"] for c in s["criteria"]]
    assert default_run.passed and default_run.flight.epochs == 130


def test_a_silent_second_still_sends_its_held_lines(tmp_path, monkeypatch):
    """Held T and V lines go with the next sentence's end; when the receiver is silent
    (no bytes for seconds) they go at the start of each second instead of piling up."""
    from hil.link.pty_link import PtyLink
    writes = []
    original = PtyLink.write

    def counting(self, data):
        if self.name.split()[0] == "io":
            writes.append(data)
        original(self, data)
    monkeypatch.setattr(PtyLink, "write", counting)
    cfg = config("scenario.duration_s=10", 'faults.gps_dropout=[{start_s=3.0,end_s=8.0,mode="silence"}]')
    run_bench(cfg, tmp_path / "run")
    # Each write carries at most about a second of analog updates (ten V lines).
    assert max(w.count(b"V ") for w in writes) <= 11
    assert len(writes) >= 2 * 5 + 5      # five seconds with fixes, five silent ones


def test_bytes_written_ahead_are_the_bytes_handed_over_run_by_run(tmp_path, monkeypatch):
    """With no fault on the wire a fix's bytes go onto the uart0 pty in one write, the
    barriers releasing them run by run; written at each run instead, every file is the
    same."""
    from hil.faults import FaultPlan
    from hil.link.pty_link import PtyLink
    writes = []
    original = PtyLink.write

    def counting(self, data):
        if data != b"Q\n":             # the quit line at the end is not the loop's
            writes.append(self.name.split()[0])
        original(self, data)
    monkeypatch.setattr(PtyLink, "write", counting)
    cfg = config("scenario.duration_s=10")
    run_bench(cfg, tmp_path / "ahead")
    ahead = list(writes)
    writes.clear()
    monkeypatch.setattr(FaultPlan, "alters_rx", property(lambda self: True))
    run_bench(cfg, tmp_path / "per-run")
    for name in ("uart0-rx.bin", "uart0-tx.bin", "io.log", "epochs.csv", "states.csv", "gps.nmea", "track.gpx"):
        assert (tmp_path / "ahead" / name).read_bytes() == (tmp_path / "per-run" / name).read_bytes(), name
    # One uart0 write per fix; per fix at most two io writes (the end of each of the
    # two sentences, the first with the last second's held lines), the boot and the
    # end besides.
    assert ahead.count("uart0") == 10 and writes.count("uart0") > 10
    assert ahead.count("io") <= 2 * 10 + 2
