"""When the loop stops: each source says its next boundary, and only the active ones
end a stretch (hil/loop/schedule.py). Expected values worked out by hand from the rules
in the module docstring; exact integers, no tolerance."""
from hil.loop.schedule import AtStep, AtTick, Every, Schedule, StepClock

CLOCK = StepClock(100)      # dt_s = 0.01 s


def test_boundary_ticks_are_the_nearest_tick_and_first_step_at_inverts_them():
    # 0.01 s = 327.68 ticks: boundary 1 at 328, boundary 2 at 655.36 -> 655, 100 at 32768.
    assert [CLOCK.tick(k) for k in (0, 1, 2, 100)] == [0, 328, 655, 32768]
    assert CLOCK.first_step_at(328) == 1 and CLOCK.first_step_at(329) == 2
    assert CLOCK.first_step_at(0) == 0 and CLOCK.first_step_at(32768) == 100


def test_passive_sources_become_stops_inside_the_stretch_to_the_next_active_one():
    # A fix every 100 steps, bytes due at tick 10000 (first boundary at or after: 31,
    # 30.52 steps), V every 10 steps and a row every 5.
    sched = Schedule(1300, [Every(100), AtTick(lambda k: 10000, CLOCK)], [Every(10), Every(5)],
                     all_active=lambda: False)
    assert sched.stretch(0) == (31, [5, 10, 15, 20, 25, 30])


def test_with_every_source_active_the_stretch_ends_at_the_first_due():
    sched = Schedule(1300, [Every(100), AtStep(lambda k: 250)], [Every(10), Every(5)],
                     all_active=lambda: True)
    assert sched.stretch(0) == (5, [])
    assert sched.stretch(249) == (250, [])


def test_a_source_due_in_the_past_is_due_at_the_next_boundary_and_the_end_caps_all():
    sched = Schedule(42, [AtStep(lambda k: 3), AtTick(lambda k: None, CLOCK)], [Every(1000)],
                     all_active=lambda: False)
    assert sched.stretch(7) == (8, [])
    sched = Schedule(42, [AtTick(lambda k: None, CLOCK)], [Every(10)], all_active=lambda: False)
    assert sched.stretch(35) == (42, [40])
