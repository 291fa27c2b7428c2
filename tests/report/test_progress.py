"""Progress on stderr (hil/report/progress.py): throttled lines for logs, a labelled bar.

The wall clock is the test's own: each epoch takes the time the test says.
"""
import io

from hil.report.progress import RunProgress


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def lines_of(total, epoch_wall_s):
    out, clock = io.StringIO(), Clock()
    progress = RunProgress("lines", total, out, clock)
    for done in range(1, total + 1):
        clock.now += epoch_wall_s
        progress.update(done)
    progress.close()
    return [int(line.split()[1].split("/")[0]) for line in out.getvalue().splitlines()]


def test_an_hour_in_real_time_is_about_a_hundred_lines():
    # One epoch a wall second (a serial board): a line each 36 epochs, 1 % of 3600.
    done = lines_of(3600, 1.0)
    assert done[0] == 1 and done[-1] == 3600
    assert all(b - a >= 36 for a, b in zip(done, done[1:-1]))
    assert 95 <= len(done) <= 102


def test_a_fast_run_prints_at_most_a_line_a_wall_second():
    # Epoch times that are exact binary fractions, so the sums are exact.
    # 128 epochs a wall second, 130 epochs: the first, one a second later, the last.
    assert lines_of(130, 1 / 128) == [1, 129, 130]
    # A long lock-step run, 256 epochs a second: one line a second.
    done = lines_of(36000, 1 / 256)
    assert done[:3] == [1, 257, 513] and done[-1] == 36000 and len(done) == 142


def test_a_line_says_the_simulated_time_the_share_and_the_time_left():
    out, clock = io.StringIO(), Clock()
    progress = RunProgress("lines", 130, out, clock)
    clock.now += 0.5
    progress.update(1)
    # 0.5 s for 1 epoch: 129 more take 64.5 s, shown to the second as m:ss (round half to even)
    assert out.getvalue() == "epoch 1/130 (simulated 1 s, 1 %, 1:04 left)\n"


class Terminal(io.StringIO):
    """A stream click draws its bar on (it hides the bar on anything else)."""

    def isatty(self):
        return True


def test_the_bar_labels_its_figures():
    out, clock = Terminal(), Clock()
    progress = RunProgress("bar", 10, out, clock)       # drawn at once, at 0 of 10
    clock.now += 2.0
    progress.update(4)
    progress.close()
    text = out.getvalue()
    assert "flying" in text and "simulated 0 of 10 s" in text
    # 2 s for 4 epochs: 6 more take 3 s.
    assert "simulated 4 of 10 s, 3 s left" in text
