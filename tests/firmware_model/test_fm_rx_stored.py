"""``Board.rx`` takes the bytes the RX interrupt only stores in one go
(``Firmware.usart0_rx_stored``): the board must end exactly as one interrupt per byte
leaves it, for any bytes split any way, on either build.

The reference is the interrupt itself, run once per byte (the loop ``Board.rx`` was
before the shortcut); what is compared is everything observable: the events (TX0, SPI,
P5, findings, in order), the firmware's whole state (``Board.dump``), the RX interrupt's
own variables and the hang flag. Exact equality, no tolerance.
"""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_model.board import Board
from firmware_model.build import FirmwareBuild
from firmware_model.listing import Hang
from fm_helpers import gga, vtg

#: What a GPS line can carry: whole sentences, pieces of them, the bytes that end or
#: start one, foreign sentences, and noise.
PIECES = [gga(), vtg(), gga(talker="GN"), vtg(course="271", talker="GN"), gga()[:30], vtg()[10:],
          b"$GPRMC,1,2,3*00\r\n", b"$GP", b"$", b"*", b"\r\n", b",,,,", b"$GPVTG,000,T*"]


def one_interrupt_per_byte(board: Board, data: bytes) -> None:
    fw, u0 = board.firmware, board.mcu.U0
    for byte in data:
        if board.hung:
            return
        u0.RXBUF0 = byte
        try:
            fw.usart0_rx()
        except Hang as hang:
            board._hang(hang)
        fw.end_entry()


def powered(build: FirmwareBuild, vtg_len: int | None, count: int) -> Board:
    board = Board(build)
    board.power_on()
    for _ in range(4):
        board.adc(0, 0, 0, 2000)
    if vtg_len is not None:
        board.firmware.VTGsentence = bytearray(vtg_len)     # a buffer the sentence overruns
    board.firmware.count = count
    return board


def observed(board: Board) -> tuple:
    fw = board.firmware
    return (board.take_events(), board.dump(), fw.check, fw.it, fw.count, board.mcu.U0.RXBUF0,
            bytes(fw.GGAsentence), bytes(fw.VTGsentence), bytes(fw.sentenceType), board.hung)


@settings(max_examples=300, deadline=None)
@given(pieces=st.lists(st.one_of(st.sampled_from(PIECES), st.binary(max_size=40)), max_size=12),
       cuts=st.lists(st.integers(min_value=0, max_value=400), max_size=8),
       override=st.booleans(), vtg_len=st.sampled_from([None, 30]),
       count=st.sampled_from([0, -3, -9, 60, 0x7FFE]))
def test_stored_bytes_leave_the_board_as_one_interrupt_per_byte(pieces, cuts, override, vtg_len, count):
    data = b"".join(pieces)
    build = FirmwareBuild(override_isr=override)
    fast, slow = powered(build, vtg_len, count), powered(build, vtg_len, count)
    edges = sorted({min(c, len(data)) for c in cuts} | {0, len(data)})
    for a, b in zip(edges, edges[1:]):      # split as a link may deliver them
        fast.rx(data[a:b])
        one_interrupt_per_byte(slow, data[a:b])
    assert observed(fast) == observed(slow)


def test_a_sentence_is_stored_in_few_steps(board, monkeypatch):
    # The shortcut is taken: a GGA and a VTG sentence run the interrupt itself only for
    # the bytes it must see (the '$', the five of sentenceType, the '*' and what follows
    # up to the next '$'), not for the ~60 stored bytes of each.
    calls = []
    isr = board.firmware.usart0_rx
    monkeypatch.setattr(board.firmware, "usart0_rx", lambda: calls.append(1) or isr())
    data = gga() + vtg()
    board.rx(data)
    # Per sentence: '$', 5 sentenceType bytes, '*', and 4 after it ('hh\r\n', ignored
    # one at a time only when they end the data, else in one stretch before the '$').
    assert len(calls) <= 2 * (1 + 5 + 1 + 1) + 4
    # GGAsentence[5+count++] = RXBUF0 for each byte after "$GPGGA" up to its '*'.
    sentence = gga()
    body = sentence[6:sentence.index(b"*") + 1]
    assert bytes(board.firmware.GGAsentence[5:5 + len(body)]) == body
    assert any(ev[0] == "SPI" for ev in board.take_events())    # the VTG '*' ran the controller
