"""The board exchange names barriers by their order, so two that share a byte count on
the wire (no uart0 bytes between them) are still told apart (hil/loop/exchange.py).

Driven against the design board (board.kind = "model"): in-process, lock-step, and it
speaks revision 1 of docs/io-protocol.md as the emulator does.
"""
from hil.compose import model_board_setup
from hil.config import loads_config
from hil.link import io_protocol as iop
from hil.loop.exchange import BoardExchange
from hil.model.board import ModelBoard


def model_board(log):
    cfg = loads_config("", "<test>", ["board.kind=model", "output.plots=false"])
    return ModelBoard(model_board_setup(cfg), io_log=lambda d, lines: log.append((d, lines)))


def test_two_barriers_with_one_count_are_answered_in_turn():
    log: list = []
    ex = BoardExchange(model_board(log), write_ahead=False)
    lines: list = []
    ex.clock_to(100, lines)
    first = ex.barrier(lines)           # S 0 at tick 100
    ex.clock_to(250, lines)
    second = ex.barrier(lines)          # S 0 again, at tick 250
    assert lines == [b"T 100\n", b"S 0\n", b"T 150\n", b"S 0\n"]
    ex.send(lines, hold=False)
    # The first ack is the first barrier's: its clock reads 100 ticks (the T before it).
    assert ex.answer(first).sync == iop.SyncAck(0, 100)
    assert ex.answer(second).sync == iop.SyncAck(0, 250)


def test_waiting_for_a_later_barrier_takes_the_earlier_acks_in_passing():
    log: list = []
    ex = BoardExchange(model_board(log), write_ahead=False)
    lines: list = []
    ex.release(b"")                     # nothing on uart0: every barrier counts 0
    ordinals = [ex.barrier(lines) for _ in range(3)]
    ex.send(lines, hold=False)
    got = ex.answer(ordinals[-1])
    assert [line for line in got.lines if line[:2] == b"S "] == [b"S 0 0", b"S 0 0", b"S 0 0"]


def test_finish_stops_at_the_first_barrier_that_covers_every_byte_and_owes_nothing():
    log: list = []
    board = model_board(log)
    ex = BoardExchange(board, write_ahead=False)
    lines: list = []
    ex.release(b"")
    ex.barrier(lines)                   # S 0, covers all (no bytes at all)
    ex.send(lines, hold=False)
    got = ex.finish(500)
    # As revision 1 names it (S 0): the first ack; the finish's own ack is taken unlogged.
    assert got.sync == iop.SyncAck(0, 0)
    taken = [lines for d, lines in log if d == "<"]
    assert sum(line[:2] == b"S " for batch in taken for line in batch) == 1
    # Nothing is owed: the next collect finds no ack left over.
    assert board.collect().lines == []
