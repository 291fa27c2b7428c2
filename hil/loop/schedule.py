"""When each host source is next due, on one clock of ACLK ticks.

The loop stops only at physics step boundaries (``dt_s`` apart; a second is exactly
32768 ticks, so boundary ``k`` is within half a tick of its time). Each source says at
which boundary it next has something to do:

* GPS epochs, on each whole second (a fix and its bytes);
* the uart0 wire, when the next run of bytes has arrived (:class:`hil.loop.wire.Wire`);
* the safety pilot's line edges, switch changes and RC frames (hil/pilot);
* scheduled board resets (hil/faults.py);
* analog ``V`` updates and states rows, every so many steps.

The last two only read the state, and so does the wire at a run that does not complete
a fix (its barrier is acknowledged in passing, no answer awaited): the airframe can be
integrated through them in one kernel call, which gives the state at each of their
boundaries (their "stops"). So the loop integrates from a boundary to the earliest
boundary at which an *active* source is due (a fix, the run that completes it),
stopping on the way for the passive ones; with a pilot or a reset still to
come every source is active (the pilot moves the sticks and samples its window at every
boundary the loop stops at; a reset is checked at each), and so the loop stops at each.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from hil.sensors.gps import ACLK_HZ


@dataclass(frozen=True)
class StepClock:
    """Physics step boundaries and ACLK ticks.

    Parameters
    ----------
    steps_per_s : int
        Steps per second (``1 / dt_s``, whole).
    """
    steps_per_s: int

    def tick(self, k: int) -> int:
        """ACLK tick of boundary ``k``, to the nearest tick (the rounding never
        accumulates: each boundary is within half a tick of its time)."""
        sps = self.steps_per_s
        return (2 * k * ACLK_HZ + sps) // (2 * sps)

    def first_step_at(self, tick: int) -> int:
        """The first boundary whose tick is at or after ``tick``."""
        k = -(-tick * self.steps_per_s // ACLK_HZ)
        while k > 0 and self.tick(k - 1) >= tick:
            k -= 1
        while self.tick(k) < tick:
            k += 1
        return k


@dataclass(frozen=True)
class Steps:
    """The run's step counts: ``steps_per_s`` (1 / dt_s), ``total`` (the flight's last
    boundary), the periods in steps of the analog updates and the states rows, and the
    clock of their boundaries (:func:`hil.compose.steps`)."""
    steps_per_s: int
    total: int
    v_period: int
    state_period: int
    clock: StepClock

    @property
    def n_epochs(self) -> int:
        """GPS epochs of the flight (one a second, the last one possibly short)."""
        return -(-self.total // self.steps_per_s)


@dataclass(frozen=True)
class Every:
    """A source due every ``period_steps`` boundaries (from boundary 0)."""
    period_steps: int

    def next_step(self, k: int) -> int:
        """The first boundary after ``k`` at which it is due."""
        return (k // self.period_steps + 1) * self.period_steps


@dataclass(frozen=True)
class AtTick:
    """A source that says the tick it is next due at (None: never again); due at the
    first boundary at or after that tick, but never before the next one."""
    next_tick: Callable[[int], int | None]
    clock: StepClock

    def next_step(self, k: int) -> int | None:
        tick = self.next_tick(k)
        return None if tick is None else max(k + 1, self.clock.first_step_at(tick))


@dataclass(frozen=True)
class AtStep:
    """A source that says the boundary it is next due at (None: never again)."""
    next_at: Callable[[int], int | None]

    def next_step(self, k: int) -> int | None:
        step = self.next_at(k)
        return None if step is None else max(k + 1, step)


class Source:
    """A host source: when it is next due (:attr:`when`) and what it does then (:meth:`fire`).

    A subclass sets ``when`` (an :class:`Every`, :class:`AtTick` or :class:`AtStep`) and
    ``active`` (False: at some or all of its boundaries it only reads the state, so the
    airframe is integrated through them in one kernel call, which stops there for it;
    :meth:`next_active` and :meth:`passive_steps` say which). The loop fires, at
    each boundary it stops at, every source whose :meth:`is_due` says so, in the order the
    sources were registered. A new source is a subclass in a module of its own,
    registered in :meth:`hil.bench.Bench.sources`.
    """

    when: "Every | AtTick | AtStep"
    active = True

    def next_active(self, k: int) -> int | None:
        """The first boundary after ``k`` at which the source ends a stretch (default:
        when it is next due, for an active source; never, for a passive one)."""
        return self.when.next_step(k) if self.active else None

    def passive_steps(self, k: int, end: int):
        """The boundaries after ``k`` and before ``end`` at which the source is due but
        only reads the state or sends lines that need no answer (default: none for an
        active source; every ``period_steps`` for a passive one)."""
        when = self.when
        if self.active or not isinstance(when, Every):
            return ()
        return range(when.next_step(k), end, when.period_steps)

    def is_due(self, k: int) -> bool:
        """True when the source acts at boundary ``k`` (default: at every stop, where it
        looks for itself whether something has come due by then)."""
        return True

    def fire(self, stop: "Stop") -> None:
        """Do what is due at ``stop``."""
        raise NotImplementedError

    def boot_lines(self) -> list:
        """io lines the board gets before its boot (default: none)."""
        return []

    def stops_every(self) -> bool:
        """True while every stop must be a full one (the source acts at every boundary
        the loop stops at, so no passive stop may be skipped through)."""
        return False


class EverySource(Source):
    """A source due every ``period_steps`` boundaries."""

    def __init__(self, period_steps: int):
        self.when = Every(period_steps)
        self.period_steps = period_steps

    def is_due(self, k: int) -> bool:
        return k % self.period_steps == 0


class Stop:
    """What the sources due at one boundary hand the board: io lines gathered into one
    write, and the barrier the loop then waits for.

    Parameters
    ----------
    k, tick, t_s : int, int, float
        The boundary, its ACLK tick and its time (s).
    pacing : hil.loop.pacing.LockStep or hil.loop.pacing.RealTime
    announce : callable
        ``announce(name)`` names a fault acting now in the epoch's ``faults`` column.
    """

    def __init__(self, k: int, tick: int, t_s: float, pacing, announce: Callable[[str], None]):
        self.k, self.tick, self.t_s = k, tick, t_s
        self.pacing, self.announce = pacing, announce
        self.lines: list = []
        self.sync: int | None = None     # the barrier of the run completing a fix
        self.last: int | None = None     # the last barrier set
        self.await_last = False          # wait for the last barrier, not the fix's
        self.urgent = False              # the lines go now, not with the next write

    def run(self, data: bytes, end_tick: int, ends_sentence: bool, completes_fix: bool) -> None:
        """A run of uart0 bytes that has arrived by ``end_tick``: its barrier is the one
        to wait for when it completes a fix (others are acknowledged in passing)."""
        self.last = self.pacing.hand_run(data, end_tick, self.lines)
        # A sentence's end goes out at once, so that the board works on it while the
        # loop integrates; the few bytes after a fix's last '*' (its checksum) may wait.
        self.urgent = self.urgent or ends_sentence
        if completes_fix:
            self.sync = self.last

    def add_lines(self, tick: int, new: list, awaited: bool = False) -> None:
        """io lines acting at ``tick``; ``awaited``: the board's answer to them acts from
        the next boundary, so the loop waits for a barrier after them."""
        last = self.pacing.hand_lines(tick, self.lines, new, barrier=awaited)
        if awaited:
            self.last, self.await_last = last, True
            self.urgent = True

    def send(self) -> int | None:
        """Write the lines gathered; the barrier to wait for after the step, or None."""
        if self.lines:
            self.pacing.send(self.lines, self.urgent)
        return self.last if self.await_last else self.sync


class Schedule:
    """The sources of one run and the stretches they leave the airframe.

    Parameters
    ----------
    total_steps : int
        The flight's last boundary.
    sources : list of Source
        In the order they act at a boundary.
    """

    def __init__(self, total_steps: int, sources: list):
        self.total_steps = total_steps
        self.sources = sources
        self.whens = [s.when for s in sources]
        self.passive_sources = [s for s in sources if not s.active]

    def fire(self, stop: Stop, passive_only: bool = False) -> int | None:
        """Fire what is due at ``stop``; the barrier to wait for after the step, or None.

        ``passive_only``: ``stop`` is one of the passive stops of :meth:`stretch`, before
        the next boundary at which an active source is due, so only passive sources are
        looked at (the same lines: no active source can be due there)."""
        k = stop.k
        for source in self.passive_sources if passive_only else self.sources:
            if source.is_due(k):
                source.fire(stop)
        return stop.send()

    def stretch(self, k: int) -> tuple[int, list[int]]:
        """From boundary ``k``: the boundary to integrate to, and the passive stops before it."""
        end = self.total_steps
        if any(s.stops_every() for s in self.sources):
            steps = [when.next_step(k) for when in self.whens]
            return min([end, *(step for step in steps if step is not None)]), []
        for source in self.sources:
            step = source.next_active(k)
            if step is not None and step < end:
                end = step
        stops: set[int] = set()
        for source in self.passive_sources:
            stops.update(source.passive_steps(k, end))
        return end, sorted(stops)
