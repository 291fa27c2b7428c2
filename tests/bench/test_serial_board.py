"""The real-board path: the same host code on ports and URLs instead of its own ptys."""
import subprocess
import sys

from bench_helpers import config, read_csv
from firmware_model.board import Board
from hil.bench import Bench
from hil.boards import BoardHandle, SerialBoard
from hil.link import MemoryLink
from hil.report.writer import RunWriter
from hil.runner import run_bench


class FakeClock:
    """A wall clock that jumps instead of waiting, so real-time pacing costs no time."""

    def __init__(self):
        self.now_s = 1000.0
        self.slept_s = 0.0

    def monotonic(self):
        return self.now_s

    def sleep(self, seconds):
        self.now_s += seconds
        self.slept_s += seconds


def test_emulator_on_ptys_behaves_as_a_lockstep_serial_board(tmp_path):
    serve = subprocess.Popen([sys.executable, "-m", "firmware_model", "serve", "--pty"],
                             stdout=subprocess.PIPE, text=True)
    try:
        paths = dict(serve.stdout.readline().split() for _ in range(2))
        serial = run_bench(config("scenario.duration_s=20", 'board.kind="serial"',
                                  f'board.uart0="{paths["uart0"]}"', f'board.io="{paths["io"]}"'),
                           tmp_path / "serial")
        assert serial.error is None
        assert serial.summary["board"]["lockstep"] is True
        assert serve.wait(timeout=30) == 0        # our side closing ends the board
    finally:
        serve.kill()
    emulated = run_bench(config("scenario.duration_s=20"), tmp_path / "emulated")
    assert serial.summary["uart0_tx_sha256"] == emulated.summary["uart0_tx_sha256"]
    assert (tmp_path / "serial" / "epochs.csv").read_bytes() == (tmp_path / "emulated" / "epochs.csv").read_bytes()


def memory_board():
    """A board with no io bridge on an in-memory uart0: bytes in, bytes out, no clock."""
    host, wire = MemoryLink.pair("uart0")
    board = Board()
    board.power_on()
    board.take_events()

    def on_bytes():
        board.rx(wire.read())
        board.main_pass()
        tx = bytes(ev[1] for ev in board.take_events() if ev[0] == "TX0")
        if tx:
            wire.write(tx)
    wire.on_receive = on_bytes
    return BoardHandle(host, None)


def test_real_time_board_without_io_closes_the_loop_through_telemetry(tmp_path):
    cfg = config("scenario.duration_s=20", 'board.kind="serial"', 'board.uart0="memory"')
    clock = FakeClock()
    writer = RunWriter(tmp_path)
    bench = Bench(cfg, memory_board(), writer, clock=clock)
    bench.run()
    summary = bench.summary(complete=True)
    writer.close()
    assert summary["board"] == {"kind": "serial", "lockstep": False, "command_source": "telemetry",
                                "pid": None}
    assert summary["telemetry_records"] == 20
    # Paced to the wall clock: the fake clock was slept through the 20 s of flight.
    assert 19.0 < clock.slept_s <= 20.0
    assert summary["timing"]["steps"] == 2000
    # The first waypoint switch (about 12 s) turns the aircraft: the bank command reached
    # the airframe through the telemetry's roll field.
    states = read_csv(tmp_path / "states.csv")
    assert max(float(r["phi_deg"]) for r in states if float(r["t_s"]) > 12) > 30.0
    rows = read_csv(tmp_path / "epochs.csv")
    assert all(r["roll_cmd_dac_deg"] == "" for r in rows)      # no io: no DAC frames to read


def test_pyserial_loop_url_is_a_board_that_never_answers(tmp_path):
    """loop:// echoes the NMEA back: the decoder finds no record and the bench says so."""
    cfg = config("scenario.duration_s=20", 'board.kind="serial"', 'board.uart0="loop://"')
    writer = RunWriter(tmp_path)
    bench = Bench(cfg, SerialBoard("loop://", None), writer, clock=FakeClock())
    try:
        bench.run()
        raise AssertionError("expected a board failure")
    except Exception as exc:
        assert "no telemetry record for 2 fixes" in str(exc)
    writer.close()
    echoed = (tmp_path / "uart0-tx.bin").read_bytes()
    assert echoed == (tmp_path / "uart0-rx.bin").read_bytes()


def test_a_real_time_board_is_reset_when_a_run_opens_it(tmp_path):
    """A real-time board runs on between runs: without R, a second ``hil run`` inherited
    the first flight's waypoint index and calibration, with no warning (issue 29, defect
    13). Opening it now sends R and waits for the new hello."""
    serve = subprocess.Popen([sys.executable, "-m", "firmware_model", "serve", "--pty", "--realtime"],
                             stdout=subprocess.PIPE, text=True)
    try:
        paths = dict(serve.stdout.readline().split()[:2] for _ in range(3))
        for _ in range(2):                  # two runs, one board process
            sent, taken = [], []
            board = SerialBoard(paths["uart0"], paths["io"],
                                io_log=lambda d, lines: (sent if d == ">" else taken).extend(
                                    [lines] if isinstance(lines, (bytes, str)) else lines))
            try:
                assert board.lockstep is False
                assert sent == [b"I\n", b"R\n"]
                assert [ln for ln in taken if ln[:2] == b"H "] == [b"H firmware-model 1 realtime"] * 2
            finally:
                board.close()
    finally:
        serve.kill()
        serve.wait()
        serve.stdout.close()


def test_a_serial_board_without_io_is_said_to_keep_its_state():
    from hil.config import config_warnings
    warnings = config_warnings(config('board.kind="serial"', 'board.uart0="/dev/ttyUSB0"'))
    assert any("cannot reset the board (R)" in w for w in warnings)
