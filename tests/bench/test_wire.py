"""The uart0 wire of the loop: which bytes a lock-step board is handed at a step boundary.

The reference here walks the bytes one by one, as the rule in docs/bench.md says: the
bytes that have arrived, in runs that end just after a '*', and the rest of the queue
only once all of it has arrived.
"""
import random

from hil.loop.wire import Wire
from hil.sensors.gps import ACLK_HZ, byte_schedule


def reference_runs(data, ticks, pos, now_tick):
    runs, start, end = [], pos, pos
    while end < len(ticks) and ticks[end] <= now_tick:
        if data[end] == ord("*"):
            runs.append((start, end + 1))
            start = end + 1
        end += 1
    if end == len(ticks) and start < len(ticks):
        runs.append((start, len(ticks)))
    return runs


def random_burst(rng):
    sentences = []
    for _ in range(rng.randint(0, 3)):
        body = "".join(rng.choice("GPGAV0123456789,.") for _ in range(rng.randint(0, 40)))
        sentences.append(f"${body}*{rng.randint(0, 255):02X}\r\n")
    return "".join(sentences).encode()


def test_runs_match_the_byte_by_byte_rule():
    rng = random.Random(7)
    for trial in range(300):
        baud = rng.choice([300, 1200, 9600, 115200])     # slow rates: bursts overlap
        wire = Wire(baud)
        data, ticks, pos = b"", [], 0
        tick = 0
        for second in range(4):
            burst = random_burst(rng)
            start = second * ACLK_HZ
            wire.add(burst, start)
            data, ticks = data[pos:] + burst, ticks[pos:] + byte_schedule(burst, baud=baud, start_tick=start)
            pos = 0
            while tick < (second + 1) * ACLK_HZ:
                tick += rng.randint(1, 4000)
                ends = wire.run_end_ticks()
                if ends is not None:
                    # Every run still to come, by the same rule with all bytes arrived;
                    # the last '*' ends the run that completes the fix.
                    rest = reference_runs(data, ticks, pos, max(ticks, default=0))
                    assert ends == [ticks[end - 1] for _, end in rest]
                    stars = [ticks[end - 1] for _, end in rest if data[end - 1] == ord("*")]
                    assert wire.fix_end_tick() == (stars[-1] if stars else None)
                want = reference_runs(data, ticks, pos, tick)
                assert wire.due_runs(tick) == want, (trial, baud, tick)
                if want:
                    pos = want[-1][1]
                assert wire.data == data and wire.ticks == ticks


def test_a_real_board_gets_every_byte_that_has_arrived():
    wire = Wire(9600)
    burst = b"$GPGGA,1*00\r\n$GPVTG,2*00\r\n"
    wire.add(burst, 0)
    ticks = byte_schedule(burst, baud=9600)
    assert wire.due_bytes(ticks[3] - 1) == [(0, 3)]
    assert wire.due_bytes(ticks[3] - 1) == []
    assert wire.due_bytes(ticks[-1]) == [(3, len(burst))]
