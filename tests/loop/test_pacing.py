"""The two pacing strategies answer the same calls, each doing something
(hil/loop/pacing.py). Driven on an injected clock and a stand-in board: no sleeping,
no wall clock."""
from hil.boards import Collected
from hil.link import io_protocol as iop
from hil.loop.pacing import LockStep, RealTime


class Clock:
    def __init__(self, now_s=100.0):
        self.now_s, self.slept = now_s, []

    def monotonic(self):
        return self.now_s

    def sleep(self, s):
        self.slept.append(s)
        self.now_s += s


class Board:
    """What a real board's handle does with what the strategies give it."""
    io = None

    def __init__(self):
        self.uart0, self.io_lines, self.collects = [], [], 0

    def send_uart0(self, data):
        self.uart0.append(data)

    def send_io_lines(self, lines, hold=False):
        self.io_lines.extend(lines)

    def collect(self, **kw):
        self.collects += 1
        return Collected()


def test_real_time_writes_bytes_as_they_come_and_reads_at_each_step_s_end():
    clock, board = Clock(now_s=0.0), Board()
    rt = RealTime(board, 9600, clock, wall_start=0.0)
    rt.fix_made(b"$GPGGA,1*7A\r\n", 0, None)
    lines: list = []
    # 9600 baud, 10 bits a byte: 13 bytes take 13/960 s = 443.7 ticks; by tick 1000
    # every byte has arrived, handed over as one run.
    runs = rt.due_runs(1000)
    assert runs == [(0, 13)]
    assert rt.hand_run(b"$GPGGA,1*7A\r\n", 1000, lines) is None and board.uart0 == [b"$GPGGA,1*7A\r\n"]
    assert rt.hand_lines(1000, lines, [b"V 1 2 3 4\n"], barrier=True) is None
    assert lines == [b"V 1 2 3 4\n"]          # no T, no S: the board keeps its own time
    rt.send(lines, urgent=False)
    assert board.io_lines == [b"V 1 2 3 4\n"]
    # The step ends 10 ms after the start: sleep 10 ms, then read.
    rt.answer(None, idle=None, end_s=0.01)
    assert clock.slept == [0.01] and board.collects == 1 and list(rt.lateness_s) == [0.0]
    # A step reached 5 ms late is not waited for, and its lateness is noted.
    clock.now_s = 0.025
    rt.answer(None, idle=None, end_s=0.02)
    assert clock.slept == [0.01] and abs(rt.lateness_s[1] - 0.005) < 1e-9   # float sums: 1e-9 s


def test_lock_step_moves_the_board_clock_and_sets_a_barrier_per_run():
    board = Board()
    ls = LockStep(board, 9600, write_ahead=True)
    ls.fix_made(b"$GPGGA,1*7A\r\n", 0, None)
    assert board.uart0 == [b"$GPGGA,1*7A\r\n"]          # written ahead, at once
    lines: list = []
    first = ls.hand_run(b"$GPGGA,1*", 400, lines)
    second = ls.hand_lines(450, lines, [iop.digital_line(2, 0, 0)], barrier=True)
    assert (first, second) == (0, 1)
    assert lines == [b"T 400\n", b"S 9\n", b"T 50\n", b"G 2.0 0\n", b"S 9\n"]
    assert ls.answer(None, idle=None, end_s=0.01) is None and board.collects == 0
    assert ls.lateness_s == ()
