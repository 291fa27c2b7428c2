"""``hil telemetry decode --mavlink`` and ``listen --mavlink``: what a ground station receives.

The reference for each message is the decoded record (hil.telemetry, tested on its own
against the event script that made the golden capture); fields are compared to the
message's resolution (1e-7 deg, 1 mm, 0.01 deg, 1 cm/s). Attitudes come from records
built with attitudes known beforehand (eq. 4.1 written out in test_gcs_attitude.py).
"""
import math
from pathlib import Path

import pytest
import serial
from click.testing import CliRunner
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mav

import hil.telemetry_cli as telemetry_cli
from gcs_helpers import LSB_V, FakeClock, Receiver, codes_at, read_tlog
from hil.groundstation.attitude import IrCalibration, attitude_error_bound_rad
from hil.telemetry import Record, TelemetryDecoder
from hil.telemetry_cli import telemetry
from telemetry_streams import Fix, FirmwareStrings, assemble, calibration_packet, texts

GOLDEN = Path(__file__).parent.parent / "golden" / "telemetry" / "straight-north-20s.tx0.bin"


def records_of(data: bytes) -> list[Record]:
    dec = TelemetryDecoder()
    return [i for i in dec.feed(data) + dec.flush() if isinstance(i, Record)]


def replay(tmp_path, monkeypatch, data: bytes, *args, receiver=None, speed="1", name="capture.bin", cwd=None):
    """Decode ``data`` with --mavlink to ``receiver``, paced on a simulated clock that lets
    the receiver act as a ground station while the replay waits; from ``cwd`` (default
    ``tmp_path``)."""
    capture = tmp_path / name
    capture.write_bytes(data)
    clock = FakeClock(on_sleep=receiver.drain)
    monkeypatch.setattr(telemetry_cli, "CLOCK", clock)
    monkeypatch.chdir(cwd or tmp_path)     # where the tlog goes by default
    res = CliRunner().invoke(telemetry, ["decode", str(capture), "--speed", speed, *args,
                                         "--mavlink", receiver.address])
    assert res.exit_code == 0, res.output
    receiver.drain()
    return res, clock, capture


def test_golden_capture_as_a_vehicle(tmp_path, monkeypatch, receiver):
    _, clock, capture = replay(tmp_path, monkeypatch, GOLDEN.read_bytes(), receiver=receiver)
    recs = records_of(GOLDEN.read_bytes())
    beats = receiver.of("HEARTBEAT")
    assert {(b.type, b.autopilot) for b in beats} == {(mav.MAV_TYPE_FIXED_WING, mav.MAV_AUTOPILOT_ARDUPILOTMEGA)}
    # The name MAVProxy shows (pymavlink's mode_string_v10) is AUTO, armed or not; the
    # custom mode is ArduPlane's AUTO, 10 (ArduPlane's Mode::Number, also QGroundControl's).
    assert {mavutil.mode_string_v10(b) for b in beats} == {"AUTO"}
    assert {b.custom_mode for b in beats} == {10}
    armed = [b for b in beats if b.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED]
    assert len(armed) >= 20 and all(b.base_mode & mav.MAV_MODE_FLAG_AUTO_ENABLED for b in armed)
    assert all(b.system_status == mav.MAV_STATE_ACTIVE for b in armed)
    assert beats[-1].system_status == mav.MAV_STATE_STANDBY   # end of capture: no telemetry
    raw, pos, hud = receiver.of("GPS_RAW_INT"), receiver.of("GLOBAL_POSITION_INT"), receiver.of("VFR_HUD")
    assert len(raw) == len(pos) == len(hud) == len(recs) == 20
    for rec, r, p, h in zip(recs, raw, pos, hud):
        for msg in (r, p):
            assert abs(msg.lat / 1e7 - rec.lat_deg) <= 0.5e-7 and abs(msg.lon / 1e7 - rec.lon_deg) <= 0.5e-7
            assert abs(msg.alt / 1000 - rec.alt_msl_m) <= 0.5e-3
        assert r.fix_type == mav.GPS_FIX_TYPE_3D_FIX
        assert abs(r.cog / 100 - rec.course_deg) <= 0.005 and abs(p.hdg / 100 - rec.course_deg) <= 0.005
        assert abs(r.vel / 100 - rec.ground_speed_kmh / 3.6) <= 0.005
        assert h.groundspeed == pytest.approx(rec.ground_speed_kmh / 3.6, rel=1e-6)   # float32
        assert math.isnan(h.airspeed)        # the record's airspeed is a placeholder
    # The time base: one record per second of capture time (GPS times 183000..183019).
    assert [r.time_usec for r in raw] == [k * 1_000_000 for k in range(20)]
    assert p.relative_alt == pytest.approx((recs[-1].alt_msl_m - recs[0].alt_msl_m) * 1000, abs=1)
    cmds = receiver.of("NAMED_VALUE_FLOAT")
    assert [c.name for c in cmds[:2]] == ["pitch_cmd", "roll_cmd"]
    assert [c.value for c in cmds[0::2]] == pytest.approx([r.pitch_cmd_deg for r in recs], abs=1e-5)
    assert [c.value for c in cmds[1::2]] == pytest.approx([r.roll_cmd_deg for r in recs], abs=1e-5)
    # Paced at the capture's pace: 19 s between the first and the last of 20 records.
    assert sum(clock.sleeps) == pytest.approx(19.0, abs=1e-9)
    # The tlog beside the capture holds exactly the packets the receiver got.
    logged = read_tlog(capture.with_suffix(".tlog"))
    assert [m.get_msgbuf() for m in logged] == [m.get_msgbuf() for m in receiver.messages]


@pytest.mark.parametrize("speed, waited_s", [("4", 19 / 4), ("0.5", 38.0), ("0", 0.0)])
def test_replay_speed(tmp_path, monkeypatch, receiver, speed, waited_s):
    _, clock, _ = replay(tmp_path, monkeypatch, GOLDEN.read_bytes(), receiver=receiver, speed=speed)
    assert sum(clock.sleeps) == pytest.approx(waited_s, abs=1e-9)
    assert len(receiver.of("GPS_RAW_INT")) == 20


def test_replay_keeps_gaps_of_lost_records(tmp_path, monkeypatch, receiver):
    data = GOLDEN.read_bytes()
    recs = records_of(data)
    # Drop records 5..7: a 4 s GPS-time gap between the 5th and the 6th left.
    cut = data[:recs[5].offset] + data[recs[8].offset:]
    _, clock, _ = replay(tmp_path, monkeypatch, cut, receiver=receiver)
    assert [r.time_usec // 1_000_000 for r in receiver.of("GPS_RAW_INT")] == [*range(5), *range(8, 20)]
    assert sum(clock.sleeps) == pytest.approx(19.0, abs=1e-9)


def attitude_capture(cal_code, attitudes_deg):
    """A calibration packet and one record per (phi, theta), codes from eq. 4.1."""
    fw, out = FirmwareStrings(), calibration_packet(cal_code)
    for k, (phi, theta) in enumerate(attitudes_deg):
        roll, pitch = codes_at(math.radians(phi), math.radians(theta), vmax_v=cal_code * LSB_V)
        out += fw.record(Fix(33, 338820 + 10 * k, 101, 526800, b"990.0", b"090", b"0100.8", roll, pitch,
                             cal_code, f"1830{k:02d}", 1.0, -2.0, 3000))
    return out


ATTITUDES_DEG = [(0, 0), (10, 2), (-25, 5), (45, -8), (-45, 12), (30, -20), (5, 15)]


def test_attitude_from_the_ir_codes_within_the_stated_accuracy(tmp_path, monkeypatch, receiver):
    replay(tmp_path, monkeypatch, attitude_capture(3723, ATTITUDES_DEG), receiver=receiver)
    atts = receiver.of("ATTITUDE")
    assert len(atts) == len(ATTITUDES_DEG)
    vmax_v = 3723 * LSB_V
    for (phi, theta), att in zip(ATTITUDES_DEG, atts):
        roll_bound, pitch_bound = attitude_error_bound_rad(math.radians(phi), math.radians(theta),
                                                           IrCalibration(vmax_v))
        # float32 in the message: 1e-7 rad on top of the bound
        assert abs(att.roll - math.radians(phi)) <= roll_bound + 1e-7, phi
        assert abs(att.pitch - math.radians(theta)) <= pitch_bound + 1e-7, theta
        assert att.yaw == pytest.approx(math.pi / 2, abs=1e-6)   # course 090 stands in for yaw
    (param,) = [p for p in receiver.of("PARAM_VALUE") if p.param_id == "IR_VMAX_V"]
    assert param.param_value == pytest.approx(vmax_v, rel=1e-7)     # announced on calibration


def test_without_calibration_the_default_vmax_is_used_and_said(tmp_path, monkeypatch, receiver):
    data = attitude_capture(3723, [(20, 0)])[10:]          # the calibration packet left out
    replay(tmp_path, monkeypatch, data, receiver=receiver)
    (att,) = receiver.of("ATTITUDE")
    # The codes were made with Vmax 3.0 V (code 3723): the default 3.0 V reads them right.
    assert att.roll == pytest.approx(math.radians(20), abs=1e-3)
    assert any("no calibration packet" in t for _, t in receiver.texts())


def test_ground_station_requests_are_answered(tmp_path, monkeypatch):
    rx = Receiver(script=True)
    try:
        replay(tmp_path, monkeypatch, GOLDEN.read_bytes(), receiver=rx)
        params = rx.of("PARAM_VALUE")
        names = {p.param_id: p for p in params}
        assert set(names) == {"IR_VMAX_V", "IR_VOFF_ROLL_V", "IR_VOFF_PITCH_V"}
        assert all(p.param_count == 3 for p in params)
        assert sorted({p.param_index for p in params}) == [0, 1, 2]
        assert names["IR_VMAX_V"].param_value == pytest.approx(2599 * LSB_V, rel=1e-7)
        assert names["IR_VOFF_ROLL_V"].param_value == pytest.approx(1.6)
        # Outside a run directory no mission is known: "none".
        (count,) = rx.of("MISSION_COUNT")
        assert count.count == 0 and count.target_system == 255 and count.target_component == 190
        acks = {a.command: a.result for a in rx.of("COMMAND_ACK")}
        assert acks == {mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: mav.MAV_RESULT_ACCEPTED,
                        mav.MAV_CMD_COMPONENT_ARM_DISARM: mav.MAV_RESULT_UNSUPPORTED}
        (version,) = rx.of("AUTOPILOT_VERSION")
        assert version.capabilities & mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        assert version.capabilities & mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT
        # The ground station's heartbeat, sent with its requests, is answered at once:
        # heartbeat, the three parameters, the mission count, in the order asked.
        k = rx.messages.index(count)
        assert [m.get_type() for m in rx.messages[k - 4:k]] == ["HEARTBEAT"] + ["PARAM_VALUE"] * 3
    finally:
        rx.close()


def test_parameters_by_name_and_writes_refused(tmp_path, monkeypatch):
    rx = Receiver()
    sent = []

    def gcs():
        rx.drain()
        if rx.of("HEARTBEAT") and not sent:
            sent.append(1)
            rx.conn.mav.param_request_read_send(1, 1, b"IR_VOFF_PITCH_V", -1)
            rx.conn.mav.param_set_send(1, 1, b"IR_VMAX_V", 9.0, mav.MAV_PARAM_TYPE_REAL32)
            rx.conn.mav.mission_count_send(1, 1, 3, mav.MAV_MISSION_TYPE_MISSION)   # an upload
            rx.conn.mav.mission_request_int_send(1, 1, 0, mav.MAV_MISSION_TYPE_MISSION)
    try:
        capture = tmp_path / "c.bin"
        capture.write_bytes(GOLDEN.read_bytes())
        monkeypatch.setattr(telemetry_cli, "CLOCK", FakeClock(on_sleep=gcs))
        res = CliRunner().invoke(telemetry, ["decode", str(capture), "--mavlink", rx.address])
        assert res.exit_code == 0, res.output
        rx.drain()
        values = [(p.param_id, p.param_index) for p in rx.of("PARAM_VALUE")]
        assert ("IR_VOFF_PITCH_V", 2) in values
        (vmax,) = [p for p in rx.of("PARAM_VALUE") if p.param_id == "IR_VMAX_V"][-1:]
        assert vmax.param_value == pytest.approx(2599 * LSB_V, rel=1e-7)       # not 9.0
        assert any("read-only" in t for _, t in rx.texts())
        assert [(a.type, a.target_system) for a in rx.of("MISSION_ACK")] == [
            (mav.MAV_MISSION_DENIED, 255), (mav.MAV_MISSION_INVALID_SEQUENCE, 255)]
    finally:
        rx.close()


def test_resyncs_and_implausible_records_are_status_texts(tmp_path, monkeypatch, receiver):
    data = GOLDEN.read_bytes()
    recs = records_of(data)
    junk = b"\x01garbage\x02"
    damaged = data[:recs[3].offset] + junk + data[recs[3].offset:]
    # A record 2 km away in one second: the plausibility check flags it.
    fw = FirmwareStrings()
    far = fw.record(Fix(33, 348820, 101, 526800, b"990.0", b"000", b"0100.8", 2051, 2039, 2597,
                        "183020", 3.0, 0.0, 3011))
    replay(tmp_path, monkeypatch, damaged + far, receiver=receiver)
    texts_ = [t for _, t in receiver.texts()]
    assert f"telemetry: {len(junk)} bytes rejected before byte {recs[3].offset + len(junk)}" in texts_
    assert any("implausible: position_step" in t for t in texts_)
    assert receiver.of("STATUSTEXT")[0].severity == mav.MAV_SEVERITY_INFO


def test_a_capture_in_a_run_directory_offers_the_run_mission(tmp_path, monkeypatch):
    import json
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    square = [[33.5647, -101.878], [33.5683, -101.878], [33.5683, -101.8737]]
    # The golden capture's GPS times are 18:30:00..18:30:19: t = 0..19 s after the start.
    (run_dir / "summary.json").write_text(json.dumps({
        "waypoints_lat_lon": square, "h_d_m": 992, "start_utc_iso": "2009-08-01T18:30:00Z",
        "waypoint_switches": [{"t_s": 12.0, "index": 1}]}))
    (run_dir / "properties.json").write_text(json.dumps({"ground_alt_msl_m": 792.0}))
    rx = Receiver(script=True)
    try:
        replay(run_dir, monkeypatch, GOLDEN.read_bytes(), receiver=rx, name="uart0-tx.bin", cwd=tmp_path)
        (count,) = rx.of("MISSION_COUNT")
        items = rx.of("MISSION_ITEM_INT")
        assert count.count == 3 and [i.seq for i in items] == [0, 1, 2]
        for item, (lat, lon) in zip(items, square):
            assert (item.x, item.y) == (round(lat * 1e7), round(lon * 1e7))
            # MAV_FRAME_GLOBAL: the _INT frames are deprecated (MAVLink common.xml), the
            # message's type says the coordinates are integers.
            assert item.z == 992 and item.frame == mav.MAV_FRAME_GLOBAL
            assert item.command == mav.MAV_CMD_NAV_WAYPOINT
        # The run's progress at each record's time: to waypoint 1 until the switch at 12 s.
        current = rx.of("MISSION_CURRENT")
        assert [m.seq for m in current] == [1] * 12 + [2] * 8
        assert {(m.total, m.mission_state) for m in current} == {(3, mav.MISSION_STATE_ACTIVE)}
        assert [m.seq for m in rx.of("MISSION_ITEM_REACHED")] == [1]
        # Home on the run's ground (properties.json), not at the first fix in the air.
        (home,) = rx.of("HOME_POSITION")
        assert home.altitude == 792_000
        pos = rx.of("GLOBAL_POSITION_INT")
        assert [p.relative_alt for p in pos] == [p.alt - 792_000 for p in pos]
        # The tlog in the current directory: the run directory is left as it was.
        assert (tmp_path / "uart0-tx.tlog").is_file() and not (run_dir / "uart0-tx.tlog").exists()
    finally:
        rx.close()


def test_long_status_texts_come_in_chunks(receiver, clock, tmp_path):
    from hil.groundstation.session import open_bridge
    bridge = open_bridge(receiver.address, tmp_path / "t.tlog", clock=clock, stamp_us=lambda: 0,
                         calibration=IrCalibration(), params={})
    text = "x" * 50 + "y" * 50 + "z" * 7
    bridge.statustext(text)
    bridge.statustext("a" * 100)
    bridge.close()
    chunks = receiver.drain()[:6]
    assert [(c.id, c.chunk_seq) for c in chunks] == [(1, 0), (1, 1), (1, 2), (2, 0), (2, 1), (2, 2)]
    assert "".join(c.text for c in chunks[:3]) == text
    assert "".join(c.text for c in chunks[3:]) == "a" * 100 and chunks[5].text == ""


def test_listen_sends_mavlink_beside_its_capture(tmp_path, monkeypatch, receiver):
    real = serial.serial_for_url
    data = GOLDEN.read_bytes()

    def opened_with_data(url, **kw):
        port = real(url, **kw)
        port.write(data)
        return port
    monkeypatch.setattr(telemetry_cli.serial, "serial_for_url", opened_with_data)
    monkeypatch.setattr(telemetry_cli, "CLOCK", FakeClock())
    res = CliRunner().invoke(telemetry, ["listen", "--port", "loop://", "--out", str(tmp_path), "--count", "20",
                                         "--mavlink", receiver.address])
    assert res.exit_code == 0, res.output
    receiver.drain()
    assert len(receiver.of("GPS_RAW_INT")) == 20
    (tlog,) = tmp_path.glob("uart0-*.tlog")
    (raw,) = tmp_path.glob("uart0-*.bin")
    assert tlog.stem == raw.stem
    assert [m.get_msgbuf() for m in read_tlog(tlog)] == [m.get_msgbuf() for m in receiver.messages]


@pytest.mark.parametrize("args, message", [
    (["--mavlink", "bench.toml"], "is not one of udpout:HOST:PORT"),
    (["--mavlink", "udpout:127.0.0.1:99999"], "expected HOST:PORT"),
    (["--mavlink", "udpout:127.0.0.1:9", "--tlog", "/nonexistent/dir/x.tlog"], "cannot write /nonexistent"),
    (["--kml", "/nonexistent/dir/x.kml"], "cannot write /nonexistent/dir/x.kml"),
    (["--kml", "out.kml", "--date", "1 Aug"], "--date '1 Aug': expected YYYY-MM-DD"),
    (["--speed", "-1"], "--speed"),
])
def test_bad_ground_station_options_are_one_line_errors(tmp_path, args, message):
    capture = tmp_path / "c.bin"
    capture.write_bytes(assemble(texts()))
    res = CliRunner().invoke(telemetry, ["decode", str(capture), "--speed", "0", *args])
    assert res.exit_code == 2 and message in res.output
    assert "Traceback" not in res.output and isinstance(res.exception, SystemExit)


def test_empty_capture_with_mavlink_is_a_clear_error(tmp_path, receiver):
    capture = tmp_path / "empty.bin"
    capture.write_bytes(b"")
    res = CliRunner().invoke(telemetry, ["decode", str(capture), "--mavlink", receiver.address])
    assert res.exit_code == 2 and "is empty" in res.output and isinstance(res.exception, SystemExit)


def test_a_paced_replay_says_how_far_it_is(tmp_path, monkeypatch, receiver):
    # One record a second on the simulated clock: a line every 5 s (PROGRESS_S), after
    # the 6th, 11th and 16th record; the capture is read whole at once (one chunk).
    res, _, _ = replay(tmp_path, monkeypatch, GOLDEN.read_bytes(), receiver=receiver)
    size_mb = GOLDEN.stat().st_size / 1e6
    lines = [line for line in res.output.splitlines() if "sent over MAVLink" in line]
    assert lines == [f"{tmp_path / 'capture.bin'}: 100 % read ({size_mb:.1f} of {size_mb:.1f} MB), 20 records, "
                     f"{n} of them sent over MAVLink" for n in (6, 11, 16)]


def test_a_long_decode_says_how_far_it_is(tmp_path, monkeypatch):
    class Slow:
        """A wall clock on which each look takes 5 s: every chunk is a progress line."""
        now = 0.0

        def monotonic(self):
            self.now += 5.0
            return self.now
    data = GOLDEN.read_bytes()
    capture = tmp_path / "capture.bin"
    capture.write_bytes(data)
    monkeypatch.setattr(telemetry_cli, "CLOCK", Slow())
    monkeypatch.setattr(telemetry_cli, "CHUNK_BYTES", len(data) // 4 + 1)     # four chunks
    res = CliRunner().invoke(telemetry, ["decode", str(capture)])
    assert res.exit_code == 0, res.output
    shares = [int(line.split(": ")[1].split(" %")[0]) for line in res.output.splitlines() if "% read" in line]
    assert len(shares) == 4 and shares == sorted(shares) and shares[-1] == 100
