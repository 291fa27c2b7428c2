"""``firmware-model serve``: the emulated board on ptys, speaking docs/io-protocol.md.

The first tests run the real command on ptys; the rest drive :class:`BoardServer` with
in-memory links and, for real time, an injected clock that jumps instead of waiting.
"""
import os
import signal
import subprocess
import sys

import pytest

from firmware_model.board import Board
from firmware_model.build import FirmwareBuild
from firmware_model.serve import MAX_LINE_BYTES, MAX_TICKS_PER_LINE, BoardServer, _Fd
from hil.link import SerialLink
from nmea.checksum import frame
from hil.link import io_protocol as iop

GGA = b"$GPGGA,183000,3333.8820,N,10152.6800,W,1,08,1.0,990.0,M,-22.0,M,,*75\r\n"
VTG = b"$GPVTG,000,T,,M,054.4,N,0100.8,K*42\r\n"
ACLK_HZ = 32768            # the MSP430F149's watch crystal (docs/io-protocol.md)
ADC_PERIOD_TICKS = 3278    # 2 * (TACCR0 + 1): one ADC12 sequence (docs/firmware-model.md)
FIRST_ADC_TICK = 1639      # TACCR0 + 1: the first rising edge of OUT1


@pytest.fixture
def served():
    proc = subprocess.Popen([sys.executable, "-m", "firmware_model", "serve", "--pty"],
                            stdout=subprocess.PIPE, text=True)
    paths = dict(proc.stdout.readline().split() for _ in range(2))
    uart0, io = SerialLink(paths["uart0"], 9600, "uart0"), SerialLink(paths["io"], 115200, "io")
    yield proc, uart0, io
    for link in (uart0, io):
        link.close()
    proc.kill()
    proc.wait()


def read_lines_until(io, prefix, buf=None):
    """io lines up to and including the first that starts with ``prefix``."""
    buf = buf or iop.LineBuffer()
    out = []
    while True:
        data = io.read(timeout_s=10.0)
        assert data, f"no {prefix!r} line from the board"
        for line in buf.feed(data):
            out.append(line)
            if line.startswith(prefix):
                return out


def test_hello_identify_and_a_whole_fix(served):
    proc, uart0, io = served
    io.write(iop.IDENTIFY_LINE)
    lines = read_lines_until(io, "H ")
    assert lines[-1] == "H firmware-model 1 lockstep"
    # Calibration: four conversions at 1639 + k * 3278 ticks, with A3 at 3.0 V.
    io.write(iop.voltages_line(2.2, 1.6, 1.6, 3.0) + iop.ticks_line(4 * 3278) + iop.sync_line(0))
    read_lines_until(io, "S 0 ")
    cal = uart0.read(timeout_s=10.0)
    # 3.0 V of 3.3 V full scale is 3722.7 codes: the ADC rounds to 3723, the packet is
    # right-aligned in five characters.
    assert cal == b"C, 3723*\r\n"
    uart0.write(GGA + VTG)
    io.write(iop.sync_line(len(GGA + VTG)))
    lines = read_lines_until(io, "S %d " % len(GGA + VTG))
    spi = [ln for ln in lines if ln.startswith("D ")]
    assert len(spi) == 8     # four DAC7512 words of two bytes each
    assert {ln.split()[1] for ln in spi} == {"ef", "df", "bf", "7f"}
    record = b""
    while len(record) < 98:
        record += uart0.read(timeout_s=10.0)
    assert len(record) == 98 and record[33:39] == b"12.345"


def test_n_makes_the_process_the_board_it_was_at_its_start(served):
    # The same calibration and fix before and after N give the same bytes on both links:
    # the clock and the barriers' byte count start again from 0, a byte the old board
    # never took is dropped, and a new hello comes first.
    _, uart0, io = served
    io.write(iop.ticks_line(0))      # the board speaks once the host has
    read_lines_until(io, "H ", buf := iop.LineBuffer())

    def calibration_and_fix():
        io.write(iop.voltages_line(2.2, 1.6, 1.6, 3.0) + iop.ticks_line(4 * 3278) + iop.sync_line(0))
        lines = read_lines_until(io, "S 0 ", buf)
        uart0.write(GGA + VTG)
        io.write(iop.sync_line(len(GGA + VTG)))
        lines += read_lines_until(io, "S %d " % len(GGA + VTG), buf)
        tx = b""
        while len(tx) < len(b"C, 3723*\r\n") + 98:
            tx += uart0.read(timeout_s=10.0)
        return lines, tx
    first = calibration_and_fix()
    # On the wire, never released by a barrier: a whole fix 500 m further north, which
    # the new board would fly to if it took it.
    north = frame("GPGGA,183000,3334.1520,N,10152.6800,W,1,08,1.0,990.0,M,-22.0,M,,").encode()
    uart0.write(north + VTG)
    io.write(b"N 1\n" + iop.NEW_BOARD_LINE)
    lines = read_lines_until(io, "H ", buf)
    assert lines[0].startswith("X 'N 1': N takes no arguments") and lines[-1] == "H firmware-model 1 lockstep"
    assert calibration_and_fix() == first


def test_a_bad_line_is_answered_with_x_and_the_board_goes_on(served):
    _, _, io = served
    io.write(b"V 1 2\nT -4\nZ\n" + iop.sync_line(0))
    lines = read_lines_until(io, "S 0 ")
    errors = [ln for ln in lines if ln.startswith("X ")]
    assert errors == ["X 'V 1 2': V needs 4 voltages, got 2; expected V a0 a1 a2 a3: four finite voltages in V",
                      "X 'T -4': tick count '-4' is not a whole number; expected T n: n ACLK ticks, "
                      f"a whole number 0..{MAX_TICKS_PER_LINE} (one hour)",
                      "X 'Z': unknown message 'Z'; expected V, G, T, S, R, I, N or Q"]


def test_digital_inputs_are_taken_on_p1_and_p2_only(served):
    _, _, io = served
    io.write(iop.digital_line(2, 0, 1) + b"G 3.0 1\nG 2.0\nG 2.0 5\n" + iop.digital_line(1, 7, 0)
             + iop.sync_line(0))
    lines = read_lines_until(io, "S 0 ")
    errors = [ln for ln in lines if ln.startswith("X ")]
    assert len(errors) == 3        # the listing has no port vector: nothing else answers
    assert errors[0].startswith("X 'G 3.0 1': port: expected 1 or 2")
    assert errors[1].startswith("X 'G 2.0': G takes a pin and a level, got 1 fields")
    assert errors[2].startswith("X 'G 2.0 5': level '5' is not 0 or 1")
    assert all(e.endswith("and level 0 or 1, e.g. G 2.0 1") for e in errors)


def test_reset_says_hello_again(served):
    _, _, io = served
    io.write(iop.RESET_LINE + iop.sync_line(0))
    lines = read_lines_until(io, "S 0 ")
    # The start-up hello, then the one after the reset, then the barrier.
    assert [ln for ln in lines if ln.startswith("H ")] == ["H firmware-model 1 lockstep"] * 2


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signals_end_serve_with_status_0(served, sig):
    proc, _, io = served
    io.write(iop.IDENTIFY_LINE)
    read_lines_until(io, "H ")
    proc.send_signal(sig)
    assert proc.wait(timeout=10) == 0


def test_quit_ends_serve_with_status_0(served):
    proc, _, io = served
    io.write(iop.QUIT_LINE)
    assert proc.wait(timeout=10) == 0


def test_unknown_build_constant_is_refused():
    proc = subprocess.run([sys.executable, "-m", "firmware_model", "serve", "--pty",
                           "--build-json", '{"h_dd": 900}'], capture_output=True, text=True, timeout=30)
    assert proc.returncode != 0 and "h_dd" in proc.stderr and "h_d" in proc.stderr


def test_a_build_the_16_bit_firmware_cannot_hold_is_one_line_not_a_traceback():
    proc = subprocess.run([sys.executable, "-m", "firmware_model", "serve", "--pty",
                           "--build-json", '{"h_d": 40000}'], capture_output=True, text=True, timeout=30)
    # int h_d: a 16-bit int holds -32768..32767
    assert proc.returncode != 0
    assert proc.stderr.splitlines() == [
        "firmware-model serve: --build-json: FirmwareBuild.h_d: expected a 16-bit C int, got 40000"]


def test_realtime_on_ptys_says_so_and_offers_a_radio_pty():
    proc = subprocess.Popen([sys.executable, "-m", "firmware_model", "serve", "--pty", "--realtime"],
                            stdout=subprocess.PIPE, text=True)
    try:
        paths = dict(proc.stdout.readline().split() for _ in range(3))
        assert set(paths) == {"uart0", "io", "radio"}
        io = SerialLink(paths["io"], 115200, "io")
        io.write(iop.IDENTIFY_LINE)
        assert read_lines_until(io, "H ")[-1] == "H firmware-model 1 realtime"
        io.write(iop.QUIT_LINE)
        assert proc.wait(timeout=10) == 0
        io.close()
    finally:
        proc.kill()
        proc.wait()


# ---- in memory ------------------------------------------------------------------------
class FakeLink:
    """An in-memory link end: chunks to read, bytes written, writes counted."""

    def __init__(self, *chunks):
        self.chunks = list(chunks)
        self.written = bytearray()
        self.writes = 0
        self.connected = True
        self.closed = False

    def fileno(self):
        return -1

    def read(self):
        if self.chunks:
            return self.chunks.pop(0)
        return None if self.closed else b""

    def write(self, data):
        self.written += data
        self.writes += 1

    def lines(self):
        return bytes(self.written).decode("ascii").splitlines()


def no_waiting(links, timeout_s):
    """Lock-step tests give the board everything up front: a wait could never end."""
    ready = [link for link in links if link.chunks or link.closed]
    assert ready, "the board would wait for input that never comes"
    return ready


def lockstep_server(*io_chunks, uart0_chunks=(), board=None):
    if board is None:
        board = Board()
        board.power_on()
    uart0, io = FakeLink(*uart0_chunks), FakeLink(*io_chunks)
    io.closed = True      # after its chunks, the host closes io: serve() returns
    return BoardServer(board, uart0, io, wait=no_waiting), uart0, io


def x_lines(io):
    return [line for line in io.lines() if line.startswith("X ")]


def test_t_with_an_absurd_count_is_answered_and_q_still_ends_the_board():
    server, _, io = lockstep_server(b"T 1000000000000\nQ\nI\n")
    assert server.serve() == 0
    assert x_lines(io) == [f"X 'T 1000000000000': tick count 1000000000000 is above the maximum of "
                           f"{MAX_TICKS_PER_LINE} per line; expected T n: n ACLK ticks, a whole number "
                           f"0..{MAX_TICKS_PER_LINE} (one hour)"]
    assert server.board.aclk_ticks == 0
    assert io.lines().count("H firmware-model 1 lockstep") == 1   # the I after Q was not read


def test_t_at_the_maximum_is_one_hour_of_board_time():
    assert MAX_TICKS_PER_LINE == 3600 * ACLK_HZ
    board = Board()          # main() not run: Timer A stopped, time passes at no cost
    server, _, io = lockstep_server(b"T %d\nS 0\n" % MAX_TICKS_PER_LINE, board=board)
    server.serve()
    assert x_lines(io) == [] and f"S 0 {MAX_TICKS_PER_LINE}" in io.lines()


@pytest.mark.parametrize("line, reason", [
    (b"V 1 2", "V needs 4 voltages, got 2"),
    (b"V 1 x 1 1", "voltage a1 'x' is not a number"),
    (b"V 1 1 1 nan", "voltage a3 'nan' is not finite"),
    (b"V inf 1 1 1", "voltage a0 'inf' is not finite"),
    (b"V 1_0 1 1 1", "voltage a0 '1_0' is not a number"),
    (b"T 1.5", "tick count '1.5' is not a whole number"),
    (b"T +5", "tick count '+5' is not a whole number"),
    (b"T", "T takes one number, got 0"),
    (b"S -5", "byte count '-5' is not a whole number"),
    (b"S 1 2", "S takes one number, got 2"),
    (b"R now", "R takes no arguments"),
    (b"G 2.0", "G takes a pin and a level, got 1 fields"),
    (b"G 2 1", "pin '2' is not port.bit"),
    (b"G 2.0 on", "level 'on' is not 0 or 1"),
    (b"G 4.1 1", "port: expected 1 or 2 (P1, P2 take digital inputs), got 4"),
    (b"G 2.9 0", "bit: expected 0..7, got 9"),
    (b"Z 1", "unknown message 'Z'; expected V, G, T, S, R, I, N or Q"),
    (b"\xff\x01", "unknown message '\\xff\\x01'"),
])
def test_x_says_what_is_wrong_in_the_protocols_words(line, reason):
    server, _, io = lockstep_server(line + b"\nS 0\n")
    server.serve()
    (x,) = x_lines(io)
    assert x.startswith("X '") and reason in x
    # the board went on: the barrier after the bad line was answered
    assert io.lines()[-1].startswith("S 0 ")
    for python_words in ("could not convert", "invalid literal", "Error", "Traceback"):
        assert python_words not in x


def test_a_negative_barrier_is_refused_not_acted_on():
    server, _, io = lockstep_server(b"S -5\n")
    server.serve()
    assert [line for line in io.lines() if line.startswith("S ")] == []
    assert len(x_lines(io)) == 1


def test_the_line_limit():
    longest = b"V 1 1 1 1" + b" " * (MAX_LINE_BYTES - 9)
    assert len(longest) == MAX_LINE_BYTES
    server, _, io = lockstep_server(longest + b"\n" + b"T" * (MAX_LINE_BYTES + 1) + b"\nS 0\n")
    server.serve()
    assert server.board._analog_v == (1.0, 1.0, 1.0, 1.0)      # 4096 bytes: accepted
    (x,) = x_lines(io)
    assert x.startswith("X 'TTTT") and f"line longer than {MAX_LINE_BYTES} bytes" in x
    assert len(x) < 300                                        # the quote is cut
    assert io.lines()[-1].startswith("S 0 ")


def test_an_over_long_line_in_pieces_is_skipped_to_its_lf():
    piece = b"V" * 3000
    server, _, io = lockstep_server(b"S 0\n" + piece, piece, piece + b" 1 1 1 1\nS 0\n")
    server.serve()
    assert server.board._analog_v == (0.0, 0.0, 0.0, 0.0)      # nothing of it was acted on
    # answered in the order of the lines: the barrier before it, the X, the barrier after
    assert [line[0] for line in io.lines()[2:]] == ["S", "X", "S"]


def test_q_ends_the_board_while_a_barrier_waits_for_uart0_bytes():
    server, _, _ = lockstep_server(b"S 100\n", b"Q\n")
    assert server.serve() == 0
    assert server.rx_total == 0


def test_a_batch_of_lines_is_answered_in_one_write_per_link():
    board = Board()
    board.power_on()
    server, uart0, io = lockstep_server(
        b"V 2.2 1.6 1.6 3.0\nT %d\nS 0\nT 1\nS 0\n" % (FIRST_ADC_TICK + 3 * ADC_PERIOD_TICKS), board=board)
    server.serve()
    # the hello (and the power-on's P f0) at start, then one write for the whole batch
    assert io.writes == 2 and uart0.writes == 1
    assert bytes(uart0.written) == b"C, 3723*\r\n"
    assert io.lines() == ["H firmware-model 1 lockstep", "P f0",
                          "S 0 %d" % (FIRST_ADC_TICK + 3 * ADC_PERIOD_TICKS),
                          "S 0 %d" % (FIRST_ADC_TICK + 3 * ADC_PERIOD_TICKS + 1)]


def protocol_lines(events) -> list:
    """docs/io-protocol.md's board-to-host lines for the board's observable events."""
    out = []
    for ev in events:
        if ev[0] == "SPI":
            out.append("D %02x %02x" % (ev[1], ev[2]))
        elif ev[0] == "P5":
            out.append("P %02x" % ev[1])
        elif ev[0] == "FINDING":
            out.append(f"E {ev[1]}")
    return out


def test_io_and_uart0_bytes_are_those_of_the_board_events_in_order():
    reference = Board()
    reference.power_on()
    reference.set_analog_inputs(2.2, 1.6, 1.6, 3.0)
    reference.advance(5 * ADC_PERIOD_TICKS)
    long_gga = b"$GPGGA," + b"0" * 70 + b"*"             # runs past GGAsentence[68]: a finding
    reference.rx(GGA + VTG + long_gga)
    reference.main_pass()
    events = reference.take_events()
    server, uart0, io = lockstep_server(
        b"V 2.2 1.6 1.6 3.0\nT %d\nS %d\n" % (5 * ADC_PERIOD_TICKS, len(GGA + VTG + long_gga)),
        uart0_chunks=[GGA, VTG + long_gga])
    server.serve()
    assert bytes(uart0.written) == bytes(ev[1] for ev in events if ev[0] == "TX0")
    expected = protocol_lines(events) + ["S %d %d" % (len(GGA + VTG + long_gga), 5 * ADC_PERIOD_TICKS)]
    assert io.lines()[1:] == expected     # after the hello; the power-on's P f0 first
    assert any(line.startswith("E out-of-bounds-write in usart0_rx") for line in expected)


def test_the_short_way_for_t_v_and_s_answers_as_handle_line_does():
    # Well-formed T, V and S lines take a short way in handle_lines; everything else,
    # odd spacing included, goes to handle_line. Line by line through handle_line alone,
    # the same script must give the same bytes on both links.
    script = [b"V 2.2 1.6 1.6 3.0", b"T %d" % (4 * ADC_PERIOD_TICKS), b"S 0",
              b"V  2.2\t1.6 1.6 3.0\r", b"T 0003000", b"T 1000000000000", b"V 1 1 1 nan",
              b"V 1_0 1 1 1", b"V 1 x 1 1", b"T +5", b"S -5", b"S 1 2", b"T\t20\r", b"",
              b"V 2.1 1.5 1.7 3.0 ", b"T %d" % MAX_TICKS_PER_LINE, b"I",
              b"T%s5" % (b" " * MAX_LINE_BYTES), b"V 1e0 1.6e0 .5 3.", b"T 2000",
              b"S %d" % len(GGA + VTG), b"T 4000", b"S %d" % len(GGA + VTG)]
    outputs = []
    for batched in (True, False):
        board = Board()
        board.power_on()
        uart0, io = FakeLink(GGA, VTG), FakeLink()
        server = BoardServer(board, uart0, io, wait=no_waiting)
        if batched:
            assert server.handle_lines(script)
        else:
            assert all(server.handle_line(line) for line in script)
        server.flush()
        outputs.append((bytes(uart0.written), io.lines()))
    (tx_batched, io_batched), (tx_alone, io_alone) = outputs
    assert len(tx_batched) == 98 + len(b"C, 3723*\r\n") and tx_batched == tx_alone
    assert len([line for line in io_batched if line.startswith("X ")]) == 8
    assert io_batched == io_alone


# ---- real time, on an injected clock ------------------------------------------------------
class Clock:
    """Seconds that move only when the test (or the server's wait) says so."""

    def __init__(self, now_s=100.0):
        self.now_s = now_s

    def __call__(self):
        return self.now_s


def realtime_server(volts=(2.2, 1.6, 1.6, 3.0), io=True):
    clock = Clock()
    board = Board()
    board.set_analog_inputs(*volts)
    board.power_on()
    uart0, radio = FakeLink(), FakeLink()
    io_link = FakeLink() if io else None
    server = BoardServer(board, uart0, io_link, radio=radio, clock=clock)
    return server, clock, uart0, io_link, radio


def at(server, clock, t_s):
    """The board's view at t_s seconds after its power-on."""
    clock.now_s = server._t0_s + t_s
    assert server.step_realtime()


def test_realtime_the_clock_drives_timer_a_and_the_calibration():
    server, clock, uart0, io, radio = realtime_server()
    last_calibration_adc_s = (FIRST_ADC_TICK + 3 * ADC_PERIOD_TICKS) / ACLK_HZ   # 0.3501 s
    at(server, clock, 0.05)                   # 1638.4 ticks: before the first conversion
    assert server.board.aclk_ticks == 1638 and server.board.firmware.jk == 0
    at(server, clock, last_calibration_adc_s - 1e-4)
    assert uart0.written == b"" and server.board.firmware.jk == 3
    at(server, clock, last_calibration_adc_s)
    # A3 held at 3.0 V: code round(4095 * 3.0 / 3.3) = 3723, as in lock-step
    assert bytes(uart0.written) == b"C, 3723*\r\n" == bytes(radio.written)


def test_realtime_v_lines_are_held_and_t_and_s_do_not_move_time():
    server, clock, uart0, io, _ = realtime_server(volts=(0.0, 0.0, 0.0, 0.0))
    at(server, clock, 0.1)                    # one calibration conversion with A3 = 0 V
    io.chunks.append(b"V 1.0 1.65 1.6 3.3\nT 999999\nS 12\n")
    at(server, clock, 0.11)
    assert server.board._analog_v == (1.0, 1.65, 1.6, 3.3)
    assert server.board.aclk_ticks == int(0.11 * ACLK_HZ)
    assert [line for line in io.lines() if line[0] in "SX"] == []
    at(server, clock, 0.4)                    # conversions 2..4 with A3 = 3.3 V: (0 + 3 * 4095) / 4
    assert bytes(uart0.written) == b"C, 3071*\r\n"


def test_realtime_a_fix_on_uart0_gives_its_record_and_dac_words_at_once():
    server, clock, uart0, io, radio = realtime_server()
    at(server, clock, 1.0)
    calibration = bytes(uart0.written)
    uart0.chunks.append(GGA + VTG)
    at(server, clock, 1.05)
    record = bytes(uart0.written)[len(calibration):]
    assert len(record) == 98 and record[33:39] == b"12.345"
    assert bytes(radio.written) == calibration + record
    assert len([line for line in io.lines() if line.startswith("D ")]) == 8


def test_realtime_the_remote_pilot_line_acts_at_once():
    """A real-time stand-in with the override build: G on io runs the port interrupt as
    it is read (docs/pilot-override.md: four DACs to code 24, the bytes 00 18)."""
    server, clock, uart0, io, _ = realtime_server()
    server.board = board = Board(FirmwareBuild(override_isr=True))
    board.set_digital_input(2, 0, 1)
    board.power_on()
    at(server, clock, 1.0)
    io.chunks.append(b"G 2.0 0\n")
    at(server, clock, 1.01)
    zeros = [line for line in io.lines() if line.startswith("D ")]
    assert zeros == [f"D {p} {b}" for p in ("ef", "df", "bf", "7f") for b in ("00", "18")]
    uart0.chunks.append(GGA + VTG)
    at(server, clock, 1.05)
    assert len([line for line in io.lines() if line.startswith("D ")]) == 8     # no fix flown
    assert not bytes(uart0.written)[10:]                                         # past the calibration: no record


def test_realtime_serve_loop_on_an_injected_clock():
    server, clock, uart0, io, _ = realtime_server()
    t0 = server._t0_s
    script = {1.0: (uart0, GGA + VTG), 2.0: (io, b"Q\n")}
    waits = []

    def wait(links, timeout_s):
        waits.append(timeout_s)
        clock.now_s += timeout_s
        for t_s, (link, data) in list(script.items()):
            if clock.now_s - t0 >= t_s:
                link.chunks.append(data)
                del script[t_s]
        return [link for link in links if link.chunks]
    server.wait = wait
    assert server.serve() == 0
    assert io.lines()[0] == "H firmware-model 1 realtime"
    out = bytes(uart0.written)
    assert out.startswith(b"C, 3723*\r\n") and len(out) == 10 + 98
    assert server.board.aclk_ticks == pytest.approx(2.0 * ACLK_HZ, abs=0.02 * ACLK_HZ)
    assert set(waits) == {0.01}


def test_a_pty_end_nobody_has_open_drops_output_and_comes_back():
    master, slave = os.openpty()
    path = os.ttyname(slave)
    os.close(slave)
    end = _Fd(master, "uart0", drop_when_full=True, reconnects=True)
    try:
        assert end.read() == b"" and not end.connected      # EIO: nobody there
        end.write(b"lost")                                  # a wire with no listener
        user = os.open(path, os.O_RDWR | os.O_NOCTTY)
        try:
            assert end.read() == b"" and end.connected
            end.write(b"x" * 200_000)                       # more than the pty holds: cut, no wait
            os.write(user, b"$")
            assert end.read() == b"$"
            assert os.read(user, 4) == b"xxxx"              # nothing from before it was opened
        finally:
            os.close(user)
    finally:
        os.close(master)


def test_realtime_n_is_refused_and_the_board_flies_on():
    server, clock, _, io, _ = realtime_server()
    at(server, clock, 0.1)
    board = server.board
    io.chunks.append(b"N\n")
    at(server, clock, 0.2)
    assert [line for line in io.lines() if line.startswith("X ")] == [
        "X 'N': N needs a lock-step board started by firmware-model serve"]
    assert server.board is board and board.aclk_ticks == int(0.2 * ACLK_HZ)


def test_lines_that_come_while_a_barrier_waits_for_uart0_are_answered_without_more_input():
    """The host sends S for bytes still on their way and, meanwhile, its next lines; the
    board reads those while it waits for the bytes. It must answer them once the bytes
    are in, not wait for the host to write again (the host waits for those answers)."""
    board = Board()
    board.power_on()
    uart0, io = FakeLink(), FakeLink(b"S 3\n")

    def wait(links, timeout_s):
        if io in links and not uart0.chunks and not io.chunks and b"T 5" not in bytes(io.written):
            io.chunks.append(b"T 5\nS 3\n")    # the host's next lines, before the bytes
            uart0.chunks.append(b"abc")
            return [io]
        return [link for link in links if link.chunks]

    server = BoardServer(board, uart0, io, wait=wait)
    server.feed(io.read())
    acks = [line for line in io.lines() if line.startswith("S ")]
    assert acks == ["S 3 0", "S 3 5"], io.lines()
