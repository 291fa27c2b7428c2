"""``hil run --mavlink --pace``: a bench run as two vehicles, paced for watching, same bytes.

Two 14 s runs of the default bench against the emulated board, with an IR bias window and
garbage on the board's TX line: one with the ground-station hook (MAVLink to a scripted
receiver, paced at real time on a simulated clock), one without; and the watched run again
with ``output.logs = false`` (no uart0-tx.bin written). References: the run's own files
(states.csv for the truth, uart0-tx.bin decoded here for the telemetry, summary.json for
the waypoints). A run decodes its telemetry once: the hook, track.kml and the summary
take the loop's decoding of the downlink (a second decoder made during a run fails it).
"""
import contextlib
import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mav

from gcs_helpers import FakeClock, Receiver, read_tlog
from hil.config import loads_config
from hil.groundstation import GroundStationError
from hil.groundstation.session import RunGroundStation
from hil.runner import run_bench
from hil.telemetry import Record, TelemetryDecoder

REPO = Path(__file__).resolve().parents[2]
DURATION_S = 14
FAULTS = """
[[faults.ir_bias]]
start_s = 3.0
end_s = 5.0
pair = "pitch"
bias_v = 0.05

[[faults.uart_garbage]]
t_s = 6.0
nbytes = 17
direction = "tx"
"""


def config(*overrides):
    text = (REPO / "bench.toml").read_text() + FAULTS
    return loads_config(text, "bench.toml", [f"scenario.duration_s={DURATION_S}", "output.plots=false", *overrides])


@contextlib.contextmanager
def one_decoding():
    """Fails (AssertionError) unless the block makes exactly one TelemetryDecoder: the
    run's own, which every consumer of the telemetry shares."""
    made = []
    real_init = TelemetryDecoder.__init__

    def counted(self, *args, **kwargs):
        made.append(self)
        real_init(self, *args, **kwargs)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(TelemetryDecoder, "__init__", counted)
        yield
    assert len(made) == 1, f"the run decoded its telemetry {len(made)} times"


def watched_run(cfg, run_dir):
    """A run with the hook: MAVLink to a scripted receiver, paced on a simulated clock."""
    rx = Receiver(script=True)
    clock = FakeClock(on_sleep=rx.drain)
    with one_decoding():
        hook = RunGroundStation(cfg, run_dir, rx.address, pace=1.0, clock=clock)
        result = run_bench(cfg, run_dir, on_epoch=hook)
        hook.close(result)
    rx.drain()
    return rx, clock, result


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    cfg = config()
    watched, plain, blind = (tmp_path_factory.mktemp(n) for n in ("watched", "plain", "blind"))
    rx, clock, result = watched_run(cfg, watched)
    with one_decoding():
        plain_result = run_bench(cfg, plain)
    blind_rx, _, blind_result = watched_run(config("output.logs=false"), blind)
    blind_rx.close()
    yield {"dir": watched, "plain": plain, "rx": rx, "clock": clock, "result": result,
           "plain_result": plain_result, "blind": blind, "blind_result": blind_result}
    rx.close()


def read_states(run_dir):
    import csv
    with open(run_dir / "states.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_pacing_changes_the_wall_clock_only(runs):
    d, p = runs["dir"], runs["plain"]
    assert runs["result"].error is None and runs["result"].summary["epochs"] == DURATION_S
    for name in ("uart0-tx.bin", "uart0-rx.bin", "io.log", "gps.nmea", "states.csv", "epochs.csv", "track.kml"):
        assert (d / name).read_bytes() == (p / name).read_bytes(), name
    assert runs["result"].summary["uart0_tx_sha256"] == runs["plain_result"].summary["uart0_tx_sha256"]
    # Real time on the simulated clock: 13 s between the first and the last epoch's end.
    assert sum(runs["clock"].sleeps) == pytest.approx(DURATION_S - 1.0, abs=1e-9)
    assert not (p / "mavlink.tlog").exists()


def test_the_ground_station_needs_no_capture_on_disk(runs):
    """Without uart0-tx.bin (output.logs = false) the ground station sends the same bytes:
    the telemetry vehicle, its rejected-bytes texts and the calibration come from the
    loop's decoding, not from the file."""
    b = runs["blind"]
    assert runs["blind_result"].error is None and not (b / "uart0-tx.bin").exists()
    assert (b / "mavlink.tlog").read_bytes() == (runs["dir"] / "mavlink.tlog").read_bytes()
    assert runs["blind_result"].summary["uart0_tx_sha256"] == runs["result"].summary["uart0_tx_sha256"]


def test_truth_is_a_second_vehicle_where_states_csv_says(runs):
    rx = runs["rx"]
    states = {round(float(r["t_s"]), 4): r for r in read_states(runs["dir"])}
    truth = rx.of("GLOBAL_POSITION_INT", sysid=2)
    assert len(truth) == DURATION_S
    for k, pos in enumerate(truth):
        row = states[float(k)]           # truth at the fix instant t = k s
        assert pos.time_boot_ms == 1000 * k
        assert abs(pos.lat / 1e7 - float(row["lat_deg"])) <= 0.5e-7 + 1e-9
        assert abs(pos.lon / 1e7 - float(row["lon_deg"])) <= 0.5e-7 + 1e-9
        assert abs(pos.alt / 1000 - float(row["alt_msl_m"])) <= 0.5e-3 + 1e-4
    atts, huds = rx.of("ATTITUDE", sysid=2), rx.of("VFR_HUD", sysid=2)
    assert len(atts) == len(huds) == DURATION_S
    for k, (att, hud, pos) in enumerate(zip(atts, huds, truth)):
        row = states[float(k)]
        # states.csv is written to 1e-6 deg, 1e-7 rad/s, 1e-5 m/s; the message holds float32.
        assert att.roll == pytest.approx(math.radians(float(row["phi_deg"])), abs=1e-6)
        assert att.pitch == pytest.approx(math.radians(float(row["theta_deg"])), abs=1e-6)
        psi = math.radians(float(row["psi_deg"]))
        assert att.yaw == pytest.approx(math.atan2(math.sin(psi), math.cos(psi)), abs=1e-6)   # heading, not course
        assert (att.rollspeed, att.pitchspeed, att.yawspeed) == pytest.approx(
            (float(row["p_rad_s"]), float(row["q_rad_s"]), float(row["r_rad_s"])), abs=1e-6)
        assert hud.airspeed == pytest.approx(float(row["airspeed_mps"]), abs=1e-4)
        # Velocity at the fix instant, also at the first epoch: against states.csv's
        # positions 0.1 s either side (a central difference; forward at t = 0, flown
        # straight). Its truncation, V w^2 dt^2 / 6, is under 0.01 m/s at the 0.35 rad/s
        # of a 45 deg turn at 28 m/s; the message holds 1 cm/s: 0.03 m/s.
        before, after = states.get(round(k - 0.1, 4), row), states[round(k + 0.1, 4)]
        dt_s = float(after["t_s"]) - float(before["t_s"])
        vn = (float(after["north_m"]) - float(before["north_m"])) / dt_s
        ve = (float(after["east_m"]) - float(before["east_m"])) / dt_s
        assert (pos.vx / 100, pos.vy / 100) == pytest.approx((vn, ve), abs=0.03), k
    assert math.hypot(truth[0].vx, truth[0].vy) / 100 == pytest.approx(27.88, abs=0.01)   # bench.toml's start
    beats = rx.of("HEARTBEAT", sysid=2)
    assert beats and all(b.type == mav.MAV_TYPE_FIXED_WING for b in beats)
    assert {p.param_id for p in rx.of("PARAM_VALUE", sysid=2)} >= {"SIM_SEED", "SIM_DT_S"}


def test_telemetry_vehicle_says_what_the_capture_says(runs):
    rx = runs["rx"]
    dec = TelemetryDecoder()
    data = (runs["dir"] / "uart0-tx.bin").read_bytes()
    recs = [i for i in dec.feed(data) + dec.flush() if isinstance(i, Record)]
    raw = rx.of("GPS_RAW_INT")
    assert len(raw) == len(recs) == DURATION_S
    for rec, msg in zip(recs, raw):
        assert abs(msg.lat / 1e7 - rec.lat_deg) <= 0.5e-7 and abs(msg.lon / 1e7 - rec.lon_deg) <= 0.5e-7
        assert abs(msg.alt / 1000 - rec.alt_msl_m) <= 0.5e-3
        assert abs(msg.cog / 100 - rec.course_deg) <= 0.005
    # The emulated board calibrated on the bench, level: Vmax 3.0 V to a code.
    (vmax,) = [p for p in rx.of("PARAM_VALUE") if p.param_id == "IR_VMAX_V"][:1]
    summary = runs["result"].summary
    assert vmax.param_value == pytest.approx(summary["calibration_packets"][0]["vmax_code"] * 3.3 / 4095, rel=1e-6)
    texts = [t for _, t in rx.texts()]
    assert "faults now: ir_bias" in texts and "faults: none now" in texts
    assert any(t.startswith("telemetry: 17 bytes rejected") for t in texts)
    assert texts[-1] == "run complete: FAILED"          # 14 s: too short for eight switches
    assert rx.of("HEARTBEAT")[-1].system_status == mav.MAV_STATE_STANDBY


def test_the_mission_is_the_waypoint_square(runs):
    rx = runs["rx"]
    summary = json.loads((runs["dir"] / "summary.json").read_text())
    (count,) = rx.of("MISSION_COUNT")
    items = rx.of("MISSION_ITEM_INT")
    assert count.count == len(summary["waypoints_lat_lon"]) == len(items) == 9
    for item, (lat, lon) in zip(items, summary["waypoints_lat_lon"]):
        assert (item.x, item.y) == (round(lat * 1e7), round(lon * 1e7)) and item.z == summary["h_d_m"]
    current = [m.seq for m in rx.of("MISSION_CURRENT")]
    switches = summary["waypoint_switches"]
    assert current[0] == 1 and len(current) == DURATION_S     # flying to waypoint 1 from the start
    assert switches and [m.seq for m in rx.of("MISSION_ITEM_REACHED")] == [s["index"] for s in switches]
    names = {p.param_id: p.param_value for p in rx.of("PARAM_VALUE")}
    assert names["FW_KP_ROLL"] == pytest.approx(1.5) and names["FW_H_D_M"] == 992


def test_the_run_tlog_reads_back_as_sent(runs):
    logged = read_tlog(runs["dir"] / "mavlink.tlog")
    assert [m.get_msgbuf() for m in logged] == [m.get_msgbuf() for m in runs["rx"].messages]
    # Stamped with the simulated UTC of the epoch: 2009-08-01T18:30:00Z + t.
    stamps = [m._timestamp for m in logged]
    assert stamps == sorted(stamps)
    assert stamps[0] == pytest.approx(1_249_151_400.0) and stamps[-1] == pytest.approx(1_249_151_400.0 + 13)


class _Bench:
    """What the hook reads of a Bench: its last epoch row, the truth at the fix, findings,
    the recorder's downlink (the decoded telemetry)."""

    def __init__(self):
        self.last_epoch_row, self.findings = None, []
        self.fix_truth = {"psi_rad": 0.0, "p_rad_s": 0.0, "q_rad_s": 0.0, "r_rad_s": 0.0, "airspeed_mps": 28.0,
                          "vn_mps": 28.0, "ve_mps": 0.0, "vd_mps": 0.0}
        self.recorder = SimpleNamespace(downlink=SimpleNamespace(last_epoch_items=[]))


def test_findings_and_faults_become_status_texts(tmp_path, receiver, clock):
    cfg = config()
    hook = RunGroundStation(cfg, tmp_path, receiver.address, clock=clock)
    bench = _Bench()
    row = {"t_s": 0.0, "north_m": 0.0, "east_m": 0.0, "alt_msl_m": 992.0, "phi_deg": 0.0, "theta_deg": 0.0,
           "course_deg": 0.0, "faults": "gps_dropout;ir_bias", "waypoint_index": 1}
    bench.last_epoch_row = row
    bench.findings.append({"t_s": 0.0, "kind": "float-to-int-nan", "where": "actuatePitch", "count": 1})
    hook(bench, 1)
    bench.last_epoch_row = dict(row, t_s=1.0, north_m=28.0, faults="")
    hook(bench, 2)
    hook.close("interrupted")
    receiver.drain()
    texts = receiver.texts()
    assert (mav.MAV_SEVERITY_WARNING, "firmware: float-to-int-nan in actuatePitch at t = 0 s") in texts
    assert (mav.MAV_SEVERITY_NOTICE, "faults now: gps_dropout, ir_bias") in texts
    assert (mav.MAV_SEVERITY_NOTICE, "faults: none now") in texts
    assert texts[-1] == (mav.MAV_SEVERITY_WARNING, "run ended: interrupted")
    first = receiver.of("GLOBAL_POSITION_INT", sysid=2)[0]
    assert first.vx == 2800 and first.vy == 0      # the fix instant's 28 m/s northwards (cm/s)


def test_the_hook_sends_the_items_it_is_given(tmp_path, receiver, clock):
    """Records handed over by the loop, with no capture in the run directory: 7 bytes of
    noise, then the first record of the golden flight (telemetry_streams.TEXTS: 33 deg
    33.8820 min N, 101 deg 52.6800 min W, 990.0 m)."""
    from telemetry_streams import TEXTS, assemble
    from hil.telemetry import TelemetryDecoder
    items = TelemetryDecoder().feed(b"\x55" * 7 + assemble(TEXTS))
    hook = RunGroundStation(config(), tmp_path, receiver.address, clock=clock)
    bench = _Bench()
    bench.recorder.downlink.last_epoch_items = items
    bench.last_epoch_row = {"t_s": 0.0, "north_m": 0.0, "east_m": 0.0, "alt_msl_m": 992.0, "phi_deg": 0.0,
                            "theta_deg": 0.0, "course_deg": 0.0, "faults": "", "waypoint_index": 0}
    hook(bench, 1)
    hook.close("interrupted")
    receiver.drain()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mavlink.tlog"]
    (raw,) = receiver.of("GPS_RAW_INT")
    # GPS_RAW_INT holds degE7 and mm: the record's 33 + 33.882/60 deg, -(101 + 52.68/60) deg.
    assert (raw.lat, raw.lon, raw.alt) == (round((33 + 33.882 / 60) * 1e7), round(-(101 + 52.68 / 60) * 1e7), 990_000)
    assert (mav.MAV_SEVERITY_WARNING, "telemetry: 7 bytes rejected before byte 7") in receiver.texts()


def test_pace_needs_the_emulated_board(tmp_path):
    with pytest.raises(GroundStationError, match="--pace"):
        RunGroundStation(config("board.kind=\"serial\"", "board.uart0=\"loop://\""), tmp_path, pace=1.0)


def test_hil_run_mavlink_from_the_command_line(tmp_path, receiver):
    proc = subprocess.run([sys.executable, "-m", "hil", "run", str(REPO / "bench.toml"), "--out", str(tmp_path),
                           "--quiet", "--set", "scenario.duration_s=3", "--set", "output.plots=false",
                           "--mavlink", receiver.address], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr          # 3 s: a criterion fails, the run is complete
    receiver.drain()
    assert len(receiver.of("GPS_RAW_INT")) == 3 and len(receiver.of("GLOBAL_POSITION_INT", sysid=2)) == 3
    assert len(read_tlog(tmp_path / "mavlink.tlog")) == len(receiver.messages)
    assert (tmp_path / "track.kml").is_file()


@pytest.mark.parametrize("args, message", [
    (["--mavlink", str(REPO / "bench.toml")], "is not one of udpout:HOST:PORT"),
    (["--pace", "0"], "--pace"),
    (["--pace", "2", "--board", "serial", "--uart0", "loop://"], "a serial board already runs in real time"),
])
def test_bad_run_options_exit_2(tmp_path, args, message):
    from click.testing import CliRunner
    from hil.cli import main
    res = CliRunner().invoke(main, ["run", str(REPO / "bench.toml"), "--out", str(tmp_path / "r"), *args])
    assert res.exit_code == 2 and message in res.output, res.output
    assert isinstance(res.exception, SystemExit) and not (tmp_path / "r" / "epochs.csv").exists()


def kml_features(path):
    """Placemarks and the waypoint folder of a KML, parsed (and schema-validated) by fastkml."""
    from fastkml import kml
    doc = kml.KML.parse(str(path)).features[0]
    marks = {f.name: f for f in doc.features if not hasattr(f, "features")}
    (folder,) = [f for f in doc.features if hasattr(f, "features")]
    return doc, marks, folder.features


def test_track_kml_has_timestamped_truth_and_telemetry(runs):
    import datetime
    d = runs["dir"]
    doc, marks, waypoints = kml_features(d / "track.kml")
    summary = json.loads((d / "summary.json").read_text())
    assert doc.name == summary["scenario"]
    start = datetime.datetime(2009, 8, 1, 18, 30, tzinfo=datetime.timezone.utc)
    truth = marks["truth (flown)"].kml_geometry.track_items
    states = read_states(d)
    assert len(truth) == len(states)
    whens = [item.when.dt for item in truth]
    assert all(a < b for a, b in zip(whens, whens[1:]))
    for item, row in zip(truth, states):
        assert item.when.dt == start + datetime.timedelta(seconds=float(row["t_s"]))
        assert (item.coord.x, item.coord.y, item.coord.z) == (
            float(row["lon_deg"]), float(row["lat_deg"]), float(row["alt_msl_m"]))
    dec = TelemetryDecoder()
    data = (d / "uart0-tx.bin").read_bytes()
    recs = [i for i in dec.feed(data) + dec.flush() if isinstance(i, Record)]
    tlm = marks["telemetry"].kml_geometry.track_items
    assert [i.when.dt for i in tlm] == [start + datetime.timedelta(seconds=k) for k in range(DURATION_S)]
    for item, rec in zip(tlm, recs):
        assert (item.coord.x, item.coord.y) == pytest.approx((rec.lon_deg, rec.lat_deg), abs=1e-9)
        assert item.coord.z == pytest.approx(rec.alt_msl_m, abs=1e-4)
    square = summary["waypoints_lat_lon"]
    path = list(marks["planned path"].kml_geometry.geometry.coords)
    assert [c for lon, lat, _ in path for c in (lat, lon)] == pytest.approx(
        [c for p in square for c in p], abs=1e-9)
    assert {p[2] for p in path} == {summary["h_d_m"]}
    assert [w.name for w in waypoints] == ["WP 0,4,8", "WP 1,5", "WP 2,6", "WP 3,7"]


def test_decode_kml_in_the_run_directory_is_the_run_kml(runs, tmp_path):
    from click.testing import CliRunner
    from hil.telemetry_cli import telemetry
    out = tmp_path / "again.kml"
    res = CliRunner().invoke(telemetry, ["decode", str(runs["dir"] / "uart0-tx.bin"), "--kml", str(out)])
    assert res.exit_code == 0, res.output
    assert out.read_bytes() == (runs["dir"] / "track.kml").read_bytes()


def test_nav_controller_output_and_home_on_the_ground(runs):
    """NAV_CONTROLLER_OUTPUT per epoch against epochs.csv (the firmware's commands from its
    record, the bench's waypoint monitor for course and cross-track); home on
    scenario.ground_alt_msl_m, so relative_alt is the height above the ground."""
    import csv
    rx = runs["rx"]
    with open(runs["dir"] / "epochs.csv", newline="") as fh:
        epochs = list(csv.DictReader(fh))
    nav = rx.of("NAV_CONTROLLER_OUTPUT")
    assert len(nav) == len(epochs) == DURATION_S
    wps = config().scenario.waypoints
    for msg, row in zip(nav, epochs):
        assert msg.nav_roll == pytest.approx(float(row["roll_cmd_tlm_deg"]), abs=1e-5)     # float32
        assert msg.nav_pitch == pytest.approx(float(row["pitch_cmd_tlm_deg"]), abs=1e-5)
        assert (msg.nav_bearing - float(row["course_desired_deg"]) + 180) % 360 - 180 == pytest.approx(0, abs=0.5)
        assert msg.xtrack_error == pytest.approx(float(row["cross_track_m"]), abs=1e-4)
        assert msg.alt_error == pytest.approx(992 - float(row["alt_msl_m"]), abs=1e-4)
        n, e = wps[int(row["waypoint_index"]) + 1]
        dn, de = n - float(row["north_m"]), e - float(row["east_m"])
        assert msg.wp_dist == round(math.hypot(dn, de))
        assert (msg.target_bearing - math.degrees(math.atan2(de, dn)) + 180) % 360 - 180 == pytest.approx(0, abs=0.5)
    for sysid in (1, 2):
        (home,) = rx.of("HOME_POSITION", sysid=sysid)
        assert home.altitude == 792_000
        pos = rx.of("GLOBAL_POSITION_INT", sysid=sysid)
        assert all(p.relative_alt == p.alt - 792_000 for p in pos)
        assert pos[0].relative_alt == pytest.approx(200_000, abs=1_000)    # 992 m over the 792 m ground


def test_the_last_switch_is_reached_and_the_mission_complete(receiver, clock, tmp_path):
    from hil.groundstation.mavlink import MissionItem
    from hil.groundstation.session import open_bridge
    from hil.groundstation.attitude import IrCalibration
    square = [MissionItem(33.56, -101.87, 992.0), MissionItem(33.57, -101.87, 992.0),
              MissionItem(33.57, -101.86, 992.0)]
    bridge = open_bridge(receiver.address, tmp_path / "t.tlog", clock=clock, stamp_us=lambda: 0,
                         calibration=IrCalibration(), params={}, mission=square)
    for seq in (1, 1, 2, 3, 3):      # 3 = len(mission): the last waypoint was reached
        bridge.mission_progress(seq)
    bridge.close()
    receiver.drain()
    assert [m.seq for m in receiver.of("MISSION_ITEM_REACHED")] == [1, 2]
    current = receiver.of("MISSION_CURRENT")
    assert [(m.seq, m.total, m.mission_state) for m in current] == [
        (1, 3, mav.MISSION_STATE_ACTIVE), (1, 3, mav.MISSION_STATE_ACTIVE), (2, 3, mav.MISSION_STATE_ACTIVE),
        (2, 3, mav.MISSION_STATE_COMPLETE), (2, 3, mav.MISSION_STATE_COMPLETE)]


def test_system_ids_from_the_command_line(tmp_path, receiver):
    proc = subprocess.run([sys.executable, "-m", "hil", "run", str(REPO / "bench.toml"), "--out", str(tmp_path),
                           "--quiet", "--set", "scenario.duration_s=2", "--set", "output.plots=false",
                           "--mavlink", receiver.address, "--mavlink-sysid", "11,21"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    receiver.drain()
    assert {m.get_srcSystem() for m in receiver.messages} == {11, 21}
    assert len(receiver.of("GPS_RAW_INT", sysid=11)) == 2 and len(receiver.of("ATTITUDE", sysid=21)) == 2


@pytest.mark.parametrize("value", ["0", "256", "3,3", "a", "1,2,3"])
def test_bad_system_ids_exit_2(tmp_path, value):
    from click.testing import CliRunner
    from hil.cli import main
    res = CliRunner().invoke(main, ["run", str(REPO / "bench.toml"), "--out", str(tmp_path / "r"),
                                    "--mavlink-sysid", value])
    assert res.exit_code == 2 and "expected N or N,M" in res.output, res.output
