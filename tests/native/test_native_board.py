"""The native board runs C firmwares written here, one per behaviour (tests/native/
firmwares, each file says what it must do); expected values come from the MSP430x1xx
Family User's Guide (SLAU049F) and the C semantics of the target compiler, not from
the board."""
from __future__ import annotations

import ctypes
import signal
import subprocess
import sys

import pytest

from firmware_model.mcu.adc12 import voltage_to_code
from firmware_model.mcu.timer_a import TimerA
from tests.native.conftest import needs_gcc, tx

pytestmark = needs_gcc


def test_uart_echo_sends_back_every_byte_in_order(native_board):
    board = native_board("uart_echo")
    board.take_events()
    data = bytes(range(256)) + b"$GPGGA,hello*00\r\n"
    board.rx(data)
    assert tx(board.take_events()) == data


def test_adc_to_dac_frames_carry_the_a1_code_at_each_timer_conversion(native_board):
    board = native_board("adc_dac")
    assert board.take_events() == [("P5", 0xFF)]
    board.set_analog_inputs(0.5, 1.0, 2.0, 3.0)
    # SLAU049F 11.2.3 / table 11-2: up mode to TACCR0 = 1638, OUT1 toggling when TAR
    # counts to TACCR1 = 0, rises first 1639 ticks after start, then every 3278.
    board.advance(1638)
    assert board.take_events() == []
    board.advance(1)
    code = round(4095 * 1.0 / 3.3)            # 1240.9 -> 1241 (SLAU049F 17.2.1)
    assert board.take_events() == [("P5", 0xEF), ("SPI", 0xEF, code >> 8), ("SPI", 0xEF, code & 0xFF),
                                   ("P5", 0xFF)]
    board.set_analog_inputs(0.5, 3.3, 2.0, 3.0)
    board.advance(3277)
    assert board.take_events() == []
    board.advance(1)
    assert [e for e in board.take_events() if e[0] == "SPI"] == [("SPI", 0xEF, 0x0F), ("SPI", 0xEF, 0xFF)]
    assert board.aclk_ticks == 1639 + 3278


def test_adc_conversions_fall_where_the_emulated_boards_timer_model_puts_them(native_board):
    """One definition of the peripherals' behaviour: the native runtime's Timer A and
    ADC12 against the emulated board's Python models, same registers, same spans."""
    board = native_board("adc_dac")
    board.take_events()
    timer = TimerA()
    timer.TACCTL1, timer.TACCR0, timer.TACTL = 0x0080, 1638, 0x0100 | 0x0010   # OUTMOD_4, ACLK up mode
    volts = (0.0, 0.7071, 1.9, 3.2)
    board.set_analog_inputs(*volts)
    now, spans = 0, (5, 1634, 1, 7000, 3278, 3277, 1, 1, 20000)
    for span in spans:
        expected = [now + offset for offset in timer.advance(span)]
        seen = []
        for _ in range(span):
            board.advance(1)
            if [e for e in board.take_events() if e[0] == "SPI"]:
                seen.append(board.aclk_ticks)
        now += span
        assert seen == expected
    code = voltage_to_code(volts[1], 3.3)
    board.advance(3278)
    spi = [e[2] for e in board.take_events() if e[0] == "SPI"]
    assert spi == [code >> 8, code & 0xFF]


def test_rx_wakes_main_from_lpm3_and_main_answers_at_its_pass(native_board):
    board = native_board("lpm3_wake")
    wakes = ctypes.c_uint16.in_dll(board.lib, "wakes")
    assert board.last_stop == "lpm" and wakes.value == 0
    board.take_events()
    board.rx(b"A")
    assert tx(board.take_events()) == b""        # the ISR only wakes main
    board.main_pass()
    assert tx(board.take_events()) == b"B" and wakes.value == 1
    board.main_pass()                              # asleep again: nothing happens
    assert tx(board.take_events()) == b"" and wakes.value == 1 and board.last_stop == "lpm"
    for byte in b"xyz":
        board.rx(bytes([byte]))
        board.main_pass()
    assert tx(board.take_events()) == b"yz{" and wakes.value == 4


def test_timer_a_interrupts_come_at_the_compare_instants(native_board):
    board = native_board("timer_isr")
    board.take_events()
    # SLAU049F 11.2.3: in up mode TAR counts 0..TACCR0; EQU0 when it counts to TACCR0
    # (327, then every 328 ticks), EQU1 when it counts to TACCR1 (100, then every 328).
    board.advance(3279)
    sent = tx(board.take_events())
    ccr1_runs = len(range(100, 3280, 328))
    ccr0_runs = len(range(327, 3280, 328))
    assert ccr0_runs == 10 and sent == b"c" * ccr1_runs + bytes([10])
    assert ctypes.c_uint16.in_dll(board.lib, "ticks0").value == ccr0_runs
    proxy = board.timing_proxy()
    assert proxy["isrs"]["tick0"]["runs"] == 10 and proxy["isrs"]["tick1"]["runs"] == ccr1_runs


def test_timer_isr_results_do_not_depend_on_how_time_is_split(native_board, build_firmware):
    from firmware_model.native.board import NativeBoard
    whole = native_board("timer_isr")
    whole.advance(50_000)
    expected = tx(whole.take_events())
    pieces = NativeBoard(build_firmware("timer_isr").directory)   # the same library: a power-on resets it
    pieces.power_on()
    for _ in range(50_000 // 7):
        pieces.advance(7)
    pieces.advance(50_000 % 7)
    assert tx(pieces.take_events()) == expected and len(expected) > 100


def test_nested_interrupts_take_priority_and_nest_where_the_isr_enables_them(native_board):
    board = native_board("nested")
    board.take_events()
    board.advance(60)          # the timer's EQU0 at TAR = 50: pending, interrupts are off
    board.rx(b"x")             # pending too
    assert tx(board.take_events()) == b""
    board.main_pass()
    # RX (0xFFF2) before Timer A CCR0 (0xFFEC); the timer nests inside the RX ISR.
    assert tx(board.take_events()) == b"RTrM"


def test_an_isr_that_never_returns_is_an_endless_loop_finding_until_reset(native_board):
    board = native_board("isr_hang")
    board.take_events()
    board.rx(b"ab")
    assert tx(board.take_events()) == b"ab"
    board.rx(b"Hc")
    events = board.take_events()
    findings = [e[1] for e in events if e[0] == "FINDING"]
    assert tx(events) == b"" and board.hung
    assert len(findings) == 1 and findings[0].startswith("endless-loop in stuck_rx")
    board.main_pass()
    board.advance(1000)
    assert board.take_events() == []
    board.power_on()
    board.rx(b"d")
    assert not board.hung and tx(board.take_events()) == b"d"


_CRASH = """
import sys
from firmware_model.native.board import NativeBoard
board = NativeBoard(sys.argv[1])
board.power_on()
board.rx(sys.argv[2].encode())
board.main_pass()
print("survived")
"""


@pytest.mark.parametrize("command, sig, function, words", [
    ("S", signal.SIGSEGV, "write_null", "SIGSEGV"),
    ("F", signal.SIGFPE, "divide", "SIGFPE"),
    ("O", signal.SIGSEGV, "recurse", "stack overflow"),
])
def test_a_crash_kills_the_board_naming_the_signal_and_the_function(build_firmware, command, sig, function, words):
    directory = build_firmware("crash").directory
    proc = subprocess.run([sys.executable, "-c", _CRASH, str(directory), command], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == -sig, proc.stderr
    assert "survived" not in proc.stdout
    assert words in proc.stderr and f"in {function}" in proc.stderr


def test_sanitize_reports_undefined_behaviour_with_function_file_and_line(native_board):
    board = native_board("ub", sanitize=True)
    board.take_events()
    board.rx(b"N")
    findings = [e[1] for e in board.take_events() if e[0] == "FINDING"]
    assert any(f.startswith("zero-division in convert") and f.endswith("ub.c:12") for f in findings), findings
    assert any(f.startswith("nan-to-int in convert") and f.endswith("ub.c:12") for f in findings), findings
    board.rx(b"B")
    findings = [e[1] for e in board.take_events() if e[0] == "FINDING"]
    # The bounds check and the object-size check both see the store past table[3].
    assert findings[0].startswith("out-of-bounds in overrun: index 4 of 'unsigned char [4]'")
    assert findings and all(f.startswith("out-of-bounds in overrun") and f.endswith("ub.c:14") for f in findings)


def test_without_sanitize_the_same_firmware_reports_nothing(native_board):
    board = native_board("ub")
    board.take_events()
    board.rx(b"NB")
    assert [e for e in board.take_events() if e[0] == "FINDING"] == []


def test_the_numeric_model_is_iar_ew430s(native_board):
    board = native_board("widths")
    board.take_events()
    board.rx(b"W")
    # 16-bit int (32767 + 1 wraps), 32-bit long, double as binary32 (0.1 == 0.1f), atoi
    # wrapping to 16 bits (40000 - 65536), %ld of a 32-bit long.
    assert tx(board.take_events()) == b"2 4 4 4 -32768 1 -25536 123456 0.1\n"


def test_main_parks_when_idle_and_a_pass_costs_little(native_board):
    board = native_board("uart_echo")
    assert board.last_stop == "idle"
    for _ in range(100):
        board.main_pass()
    proxy = board.timing_proxy()["main"]
    assert proxy["runs"] == 101 and proxy["median_blocks"] <= 4
