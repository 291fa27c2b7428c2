"""When each host source is next due, on one clock of ACLK ticks.

The loop stops only at physics step boundaries (``dt_s`` apart; a second is exactly
32768 ticks, so boundary ``k`` is within half a tick of its time). Each source says at
which boundary it next has something to do:

* GPS epochs, on each whole second (a fix and its bytes);
* the uart0 wire, when the next run of bytes has arrived (:class:`hil.loop.wire.Wire`);
* the safety pilot's line edges, switch changes and RC frames (hil/pilot);
* scheduled board resets (hil/faults.py);
* analog ``V`` updates and states rows, every so many steps.

The last two only read the state: the airframe can be integrated through them in one
kernel call, which gives the state at each of their boundaries (their "stops"). So
the loop integrates from a boundary to the earliest boundary at which an *active*
source is due, stopping on the way for the passive ones; with a pilot or a reset still to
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


def flight_steps(scenario) -> tuple[int, int]:
    """(physics steps per second, steps of the whole flight) of ``[scenario]``."""
    steps_per_s = round(1.0 / scenario.dt_s)
    return steps_per_s, round(scenario.duration_s * steps_per_s)


@dataclass(frozen=True)
class Steps:
    """The run's step counts: ``steps_per_s`` (1 / dt_s), ``total`` (the flight's last
    boundary), the periods in steps of the analog updates and the states rows, and the
    clock of their boundaries."""
    steps_per_s: int
    total: int
    v_period: int
    state_period: int
    clock: StepClock

    @classmethod
    def of(cls, cfg) -> "Steps":
        """From ``[scenario]``, ``[ir] update_hz`` and ``[output]`` (the configuration
        guarantees the rates divide the step rate; no states rows at all, but the
        first, when the logs are not written)."""
        sps, total = flight_steps(cfg.scenario)
        out = cfg.output
        state_period = max(1, round(sps / out.states_rate_hz)) if out.logs else total + 1
        return cls(sps, total, round(sps / cfg.ir.update_hz), state_period, StepClock(sps))

    @property
    def n_epochs(self) -> int:
        """GPS epochs of the flight (one a second, the last one possibly short)."""
        return -(-self.total // self.steps_per_s)


@dataclass(frozen=True)
class Every:
    """A source due every ``period_steps`` boundaries (from boundary 0)."""
    period_steps: int

    def due(self, k: int) -> bool:
        return k % self.period_steps == 0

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


class Schedule:
    """The sources of one run and the stretches they leave the airframe.

    Parameters
    ----------
    total_steps : int
        The flight's last boundary.
    active : list
        Sources with ``next_step(k)`` whose action may change what the airframe feels.
    passive : list of Every
        Sources that only read the state at their boundaries.
    all_active : callable
        ``all_active()`` True while every stop must be a full one (see the module docstring).
    """

    def __init__(self, total_steps: int, active: list, passive: list, all_active: Callable[[], bool]):
        self.total_steps = total_steps
        self.active, self.passive = active, passive
        self.all_active = all_active

    def _next(self, sources: list, k: int) -> int:
        """The first boundary after ``k`` at which one of ``sources`` is due (at most the end)."""
        nxt = self.total_steps
        for source in sources:
            step = source.next_step(k)
            if step is not None and step < nxt:
                nxt = step
        return nxt

    def stretch(self, k: int) -> tuple[int, list[int]]:
        """From boundary ``k``: the boundary to integrate to, and the passive stops before it."""
        if self.all_active():
            return self._next(self.active + self.passive, k), []
        end = self._next(self.active, k)
        stops: set[int] = set()
        for p in self.passive:
            stops.update(range(p.next_step(k), end, p.period_steps))
        return end, sorted(stops)
