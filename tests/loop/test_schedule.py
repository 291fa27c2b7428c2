"""When the loop stops: each source says its next boundary, and only the active ones
end a stretch (hil/loop/schedule.py). Expected values worked out by hand from the rules
in the module docstring; exact integers, no tolerance."""
from hil.loop.schedule import AtStep, AtTick, Every, Schedule, Source, StepClock, Stop

CLOCK = StepClock(100)      # dt_s = 0.01 s


class Due(Source):
    """A source due at ``when``, recording the boundaries it is fired at."""

    def __init__(self, when, active=True, every=False, period=None):
        self.when, self.active, self.every, self.period, self.fired = when, active, every, period, []

    def is_due(self, k):
        return self.period is None or k % self.period == 0

    def fire(self, stop):
        self.fired.append(stop.k)

    def stops_every(self):
        return self.every


def sched(total, active, passive, all_active=False):
    return Schedule(total, [Due(w, every=all_active) for w in active] + [Due(w, active=False) for w in passive])


def test_boundary_ticks_are_the_nearest_tick_and_first_step_at_inverts_them():
    # 0.01 s = 327.68 ticks: boundary 1 at 328, boundary 2 at 655.36 -> 655, 100 at 32768.
    assert [CLOCK.tick(k) for k in (0, 1, 2, 100)] == [0, 328, 655, 32768]
    assert CLOCK.first_step_at(328) == 1 and CLOCK.first_step_at(329) == 2
    assert CLOCK.first_step_at(0) == 0 and CLOCK.first_step_at(32768) == 100


def test_passive_sources_become_stops_inside_the_stretch_to_the_next_active_one():
    # A fix every 100 steps, bytes due at tick 10000 (first boundary at or after: 31,
    # 30.52 steps), V every 10 steps and a row every 5.
    assert sched(1300, [Every(100), AtTick(lambda k: 10000, CLOCK)], [Every(10), Every(5)]).stretch(0) == (31, [5, 10, 15, 20, 25, 30])


def test_with_every_source_active_the_stretch_ends_at_the_first_due():
    s = sched(1300, [Every(100), AtStep(lambda k: 250)], [Every(10), Every(5)], all_active=True)
    assert s.stretch(0) == (5, [])
    assert s.stretch(249) == (250, [])


def test_a_source_due_in_the_past_is_due_at_the_next_boundary_and_the_end_caps_all():
    assert sched(42, [AtStep(lambda k: 3), AtTick(lambda k: None, CLOCK)], [Every(1000)]).stretch(7) == (8, [])
    assert sched(42, [AtTick(lambda k: None, CLOCK)], [Every(10)]).stretch(35) == (42, [40])


class Pacing:
    """Records what the stop hands the board."""

    def __init__(self):
        self.sent = []

    def hand_lines(self, tick, lines, new, barrier=False):
        lines.extend(new)
        return 7 if barrier else None

    def send(self, lines, urgent):
        self.sent.append((list(lines), urgent))


def test_the_due_sources_fire_in_their_order_and_one_write_carries_their_lines():
    class Line(Due):
        def __init__(self, text, period, awaited=False):
            super().__init__(Every(period), period=period)
            self.text, self.awaited = text, awaited

        def fire(self, stop):
            super().fire(stop)
            stop.add_lines(stop.tick, [self.text], awaited=self.awaited)
    a, b, c = Line(b"a", 2), Line(b"b", 3, awaited=True), Line(b"c", 1)
    schedule, pacing = Schedule(100, [a, b, c]), Pacing()
    # Boundary 4: a and c are due (4 % 2, 4 % 1), not b: no barrier to wait for, and
    # the write may wait for the next one (not urgent).
    assert schedule.fire(Stop(4, 1311, 0.04, pacing, print)) is None
    assert pacing.sent == [([b"a", b"c"], False)]
    # Boundary 6: all three, b's barrier (7 from the stand-in pacing) is awaited.
    assert schedule.fire(Stop(6, 1966, 0.06, pacing, print)) == 7
    assert pacing.sent[1] == ([b"a", b"b", b"c"], True)
    assert (a.fired, b.fired, c.fired) == ([4, 6], [6], [4, 6])
