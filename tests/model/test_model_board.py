"""The design as a board (board.kind = "model") behind the bench's board handle."""
import csv
import math

import pytest

from hil.actuation.dac7512 import Dac7512Decoder
from hil.compose import model_board_setup
from hil.link import io_protocol as iop
from hil.model.actuation import command_events, dac_code
from hil.model.board import ModelBoard
from hil.model.downlink import encode_record
from hil.model.measurements import GgaFix, VtgFix, attitude_from_ir, airspeed_from_pitot
from hil.runner import run_bench
from hil.sensors.ir import IrPairParams, ir_voltages
from hil.sensors.pressure import pressure_sensor_v
from hil.telemetry import TelemetryDecoder
from hil.world import World

from conftest import bench_config


def _model_board(cfg) -> ModelBoard:
    return ModelBoard(model_board_setup(cfg))


def test_pi_model_switches_within_1_s_of_the_emulated_firmware(firmware_run, model_run):
    assert firmware_run.error is None and model_run.error is None
    fw = [w["t_s"] for w in firmware_run.summary["waypoint_switches"]]
    md = [w["t_s"] for w in model_run.summary["waypoint_switches"]]
    assert len(fw) >= 7 and len(md) >= 7
    assert all(abs(a - b) <= 1.0 for a, b in zip(fw[:7], md[:7])), (fw, md)
    assert model_run.summary["board"]["kind"] == "model" and model_run.summary["passed"]


def test_model_board_after_the_last_waypoint_keeps_flying_the_last_leg(model_run):
    rows = list(csv.DictReader(open(model_run.run_dir / "epochs.csv")))
    last_switch = model_run.summary["waypoint_switches"][-1]["t_s"]
    late = [r for r in rows if float(r["t_s"]) > last_switch + 1.0]
    assert late
    # Finite commands (the listing sends NaN), no findings, heading west on the extension
    # of the last leg (0, 400) -> (0, 0) m, within the transition zone.
    assert all(math.isfinite(float(r["roll_cmd_tlm_deg"])) for r in late)
    assert model_run.summary["firmware_findings"] == []
    assert all(abs(float(r["north_m"])) < 20.0 and float(r["east_m"]) < 0.0 for r in late[-3:])


def test_dac_events_decode_to_the_commanded_angles():
    dec = Dac7512Decoder()
    for ev in command_events(math.radians(-7.5), math.radians(30.0), 3.0, 1.65):
        if ev[0] == "P":
            dec.feed_p5(ev[1])
        else:
            dec.feed_spi(ev[1], ev[2])
    assert dec.frames_ok == 4 and dec.malformed_total == 0     # two voltageOut per axis
    pitch_plus, bank_plus, pitch_minus, bank_minus = dec.volts
    span = 3.0 - 1.65
    # VOUT = 3.3 D / 4096 of the code (int)((V + 0.02) / 3.3 * 4095) (listing voltageOut).
    assert bank_minus == pytest.approx(3.3 * 24 / 4096) and pitch_plus == pytest.approx(3.3 * 24 / 4096)
    assert math.degrees(math.asin((bank_plus - bank_minus) / span)) == pytest.approx(30.0, abs=0.1)
    assert math.degrees(math.asin((pitch_plus - pitch_minus) / span)) == pytest.approx(-7.5, abs=0.1)
    assert dac_code(0.0) == 24 and dac_code(span) == int(1.37 / 3.3 * 4095)


def test_record_decodes_with_the_bench_decoder():
    gga = GgaFix(True, 33.5647, -101.878, 992.0, "183005", "3333.8820", "10152.6800", "992.0")
    vtg = VtgFix(True, 45.0, 100.4, "045", "0100.4")
    for framing in ("listing", "table-7.1"):
        rec = encode_record(gga, vtg, (1.47, 1.6, 1.55, 3.0), 3.646, -10.0, framing)
        got = TelemetryDecoder(framing=framing).feed(rec + rec)
        assert len(got) >= 1
        r = got[0]
        assert (r.pitch_cmd_deg, r.roll_cmd_deg) == (3.646, -10.0)
        assert r.alt_msl_m == 992.0 and r.course_deg == 45.0 and r.gps_time == "183005"
        assert r.ir_roll_code == round(1.6 / 3.3 * 4095) and r.pressure_code == round(1.47 / 2.5 * 4095)


def test_sensor_inversions_recover_attitude_and_airspeed():
    roll, pitch = IrPairParams(3.0, 1.6), IrPairParams(3.0, 1.6)
    for phi_deg, theta_deg in ((30.0, 5.0), (-40.0, -8.0), (0.0, 12.0)):
        phi, theta = math.radians(phi_deg), math.radians(theta_deg)
        v_roll, v_pitch, _ = ir_voltages(phi, theta, roll=roll, pitch=pitch)    # eq. 4.1, the host's model
        got = attitude_from_ir(v_roll, v_pitch, roll, pitch)
        assert got == pytest.approx((phi, theta), abs=1e-12)
    q = 0.5 * 1.121 * 27.88 ** 2
    assert airspeed_from_pitot(pressure_sensor_v(q), 1.121) == pytest.approx(27.88, rel=1e-12)


def test_io_protocol_hello_reset_and_errors():
    board = _model_board(bench_config("board.kind=model"))
    assert board.hello.board == "model" and board.hello.lockstep
    board.send_io_lines([b"T 100\n", b"W what\n", b"S 0\n"])
    got = board.collect(until_sync=0)
    assert got.sync.aclk_ticks == 100
    assert any(isinstance(m, iop.BoardError) and "unknown message" in m.text for m in got.messages)
    board.hello = None
    board.send_io_lines([iop.RESET_LINE])
    assert board.wait_hello().board == "model"


def test_bad_checksum_is_a_finding_and_truth_mode_flies(tmp_path):
    cfg = bench_config("board.kind=model", "model.measurements=truth", "scenario.duration_s=20",
                       "model.autopilot=pi")
    result = run_bench(cfg, tmp_path / "truth")
    assert result.error is None and result.summary["epochs"] == 20
    assert result.summary["waypoint_switches"][0]["t_s"] == pytest.approx(12.0, abs=1.0)
    board = _model_board(bench_config("board.kind=model"))
    board.send_uart0(b"$GPVTG,000,T,,M,054.2,N,0100.4,K*00\r\n")
    board.send_io_lines([iop.sync_line(board.uart0_bytes_sent)])
    got = board.collect(until_sync=board.uart0_bytes_sent)
    findings = [m.text for m in got.messages if isinstance(m, iop.BoardFinding)]
    # *48 is the checksum of that body (the sentence the receiver model sent at t = 0).
    assert findings == ["nmea-checksum in model: GPVTG = *00 (computed *48: $GPVTG,000,T,,M,054.2,N,0100.4,K)"]


def test_truth_measurements_need_the_world():
    world = World(bench_config())
    from hil.model.measurements import truth_measurements
    m = truth_measurements(world, 0.0)
    assert m.gamma_rad == pytest.approx(0.0, abs=1e-9) and m.airspeed_mps == pytest.approx(27.88)
    assert m.alpha_rad == pytest.approx(m.theta_rad, abs=1e-12)     # trimmed level flight: theta = alpha


def test_fl_model_flies_the_default_square_without_ground_impact(tmp_path):
    # Eq. 6.11 at the measured bank (Appendix B's B1 with state(4)): the FS-8 lags and
    # overshoots the bank command at 1 Hz, and 6.11 at the commanded bank put the lift where
    # it was not, diving the aircraft into the ground in the first turns (42 s, 3 switches).
    cfg = bench_config("board.kind=model", "model.autopilot=fl", "model.measurements=truth")
    result = run_bench(cfg, tmp_path / "fl")
    assert result.error is None
    s = result.summary
    assert s["crashed_at_s"] is None and s["epochs"] == cfg.scenario.duration_s
    # Every leg of the square: one switch per waypoint after the first.
    assert len(s["waypoint_switches"]) == len(s["waypoints"]) - 1
