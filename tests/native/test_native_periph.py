"""The peripherals have one definition: the native runtime's (C) and the emulated board's
(firmware_model/mcu, Python) are driven through the same register operations and must
agree after each one. The Python models hold the rules of SLAU049F as their docstrings
state them; these properties carry them over to the C."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from firmware_model.mcu.ports import Port2
from firmware_model.mcu.timer_a import TimerA
from tests.native.conftest import needs_gcc, tx

pytestmark = needs_gcc


def test_port2_edges_raise_the_port_interrupt_as_p2ies_selects(native_board):
    board = native_board("port_edge")
    board.take_events()
    board.set_digital_input(2, 0, 1)       # rising, the falling edge selected: no flag
    assert tx(board.take_events()) == b""
    board.set_digital_input(2, 0, 0)       # falling: the ISR runs at once
    board.set_digital_input(2, 0, 1)       # now the rising edge is selected
    board.set_digital_input(2, 0, 1)       # a level, not an edge
    assert tx(board.take_events()) == b"LH"
    assert board.read_register("P2IFG") == 0


_PORT_OPS = st.lists(st.one_of(
    st.tuples(st.just("drive"), st.integers(0, 7), st.integers(0, 1)),
    st.tuples(st.sampled_from(["P2IES", "P2IFG", "P2DIR", "P2OUT"]), st.integers(0, 255))), max_size=25)


# native_board is a factory: each example makes (and powers on) a board of its own.
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(ops=_PORT_OPS)
def test_port2_registers_follow_the_emulated_boards_model(native_board, ops):
    board = native_board("uart_echo")          # P2 untouched by the firmware, its interrupt off
    for bit in range(8):
        board.set_digital_input(2, bit, 0)     # the pins as a new Port2 has them
    board.write_register("P2IFG", 0)
    model = Port2()
    for op in ops:
        if op[0] == "drive":
            board.set_digital_input(2, op[1], op[2])
            model.drive(op[1], op[2])
        else:
            board.write_register(op[0], op[1])
            setattr(model, op[0], op[1])
        assert (board.read_register("P2IN"), board.read_register("P2IFG")) == (model.P2IN, model.P2IFG), op


_TIMER = st.fixed_dictionaries({
    "mode": st.sampled_from([0x0010, 0x0020]),          # MC_1 up, MC_2 continuous
    "divider": st.sampled_from([0x0000, 0x0040, 0x0080, 0x00C0]),
    "ccr0": st.integers(1, 4000), "ccr1": st.integers(0, 4000),
    "outmod": st.integers(0, 7),
    "spans": st.lists(st.integers(0, 70_000), min_size=1, max_size=12)})


# native_board is a factory: each example makes (and powers on) a board of its own.
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(t=_TIMER)
def test_timer_a_counts_and_out1_follow_the_emulated_boards_model(native_board, t):
    board = native_board("uart_echo")          # Timer A untouched by the firmware
    model = TimerA()
    ctl = 0x0100 | t["mode"] | t["divider"]    # ACLK
    for name, value in (("TACCR0", t["ccr0"]), ("TACCR1", t["ccr1"]), ("TACCTL1", t["outmod"] << 5),
                        ("TACTL", ctl)):
        board.write_register(name, value)
        setattr(model, name, value)
    for span in t["spans"]:
        board.advance(span)
        model.advance(span)
        assert (board.read_register("TAR"), board.timer_out1) == (model.TAR, model.out1), span
