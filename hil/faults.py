"""Fault injection in simulated time, from ``[faults]`` (seeded: same seed, same faults).

Each fault kind acts through a wrapper around the component it alters, and only there:

* :class:`WireFaults`: the uart0 wire, both ways (loss, bit flips, garbage, cuts);
* :class:`FaultyReceiver`: the GPS receiver model (latency, noise, sentence sets, time
  decimals, satellites, time jumps, leap seconds, dropouts, glitches);
* :class:`IrFaults`: the IR pairs of the world (bias, Vmax, noise);
* :class:`WindFaults`: the wind (steps, gusts);
* :class:`BoardResets`: the board (a reset line at its time; a loop source of its own);
* :class:`SwitchGlitches`: the safety pilot's switch channel (its glitches are drawn
  with the channel's frames, hil/pilot/switch.py; this names them).

Each wrapper owns the ``[faults]`` kinds in its ``KINDS`` and announces those acting at
a time (:meth:`Announcer.announce`); :class:`FaultPlan` builds the wrappers from the
configuration and gathers their announcements for the epoch's ``faults`` column; every
fault that acts is logged in ``injected`` (summary.json). A new fault kind: its wrapper
here (or a field and a kind of one), its section in the configuration and its test.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from hil.link import io_protocol as iop
from hil.loop.schedule import AtStep, Source, Stop
from hil.sensors.gps import Dropout, Glitch

_PAIR_INDEX = {"roll": 0, "pitch": 1, "vertical": 2}


def _inside(w, t_s: float) -> bool:
    end = w.end_s if w.end_s is not None else math.inf
    return w.start_s <= t_s < end


class Announcer:
    """A wrapper's own faults, as the configuration schedules them
    (:meth:`hil.config.FaultsConfig.schedule` entries of the kinds in ``KINDS``)."""

    KINDS: tuple[str, ...] = ()

    def __init__(self, f):
        self.events = [e for e in f.schedule() if e["kind"] in self.KINDS]

    def announce(self, t_s: float) -> list[tuple[float, str]]:
        """The faults acting in the epoch from ``t_s`` as (start_s, kind), in schedule
        order: a window while it lasts, an event in the epoch that contains it."""
        out = []
        for entry in self.events:
            start, end = entry["start_s"], entry["end_s"]
            if start == end:
                if t_s <= start < t_s + 1.0:
                    out.append((start, entry["kind"]))
            elif start <= t_s and (end is None or t_s < end):
                out.append((start, entry["kind"]))
        return out


class WireFaults(Announcer):
    """The uart0 wire: what reaches the board's RX pin and the ground station.

    Parameters
    ----------
    f : hil.config.FaultsConfig
    seed : int
        Each direction draws from its own stream of it.
    """

    KINDS = ("uart_rx_loss_rate", "uart_rx_bitflip_rate", "uart_tx_loss_rate", "uart_tx_bitflip_rate",
             "uart_garbage", "uart_cut")

    def __init__(self, f, seed: int):
        super().__init__(f)
        self.cfg = f
        self._rng = {"rx": np.random.default_rng([seed, 101]), "tx": np.random.default_rng([seed, 102])}
        self._garbage_done: set = set()

    @property
    def alters_rx(self) -> bool:
        """True if any fault changes the bytes on their way into the board."""
        f = self.cfg
        return bool(f.uart_rx_loss_rate or f.uart_rx_bitflip_rate
                    or any(w.direction == "rx" for w in f.uart_garbage)
                    or any(w.direction in ("rx", "both") for w in f.uart_cut))

    def _pass(self, t_s: float, data: bytes, direction: str, loss: float, flip: float) -> bytes:
        f, rng = self.cfg, self._rng[direction]
        if any(_inside(w, t_s) and w.direction in (direction, "both") for w in f.uart_cut):
            return b""
        out = data
        if loss or flip:
            arr = np.frombuffer(data, dtype=np.uint8).copy()
            if flip:
                # Each of the 8 data bits flips independently with probability ``flip``.
                bits = rng.random((arr.size, 8)) < flip
                arr ^= np.packbits(bits, axis=1, bitorder="little")[:, 0]
            if loss:
                arr = arr[rng.random(arr.size) >= loss]
            out = arr.tobytes()
        for i, w in enumerate(f.uart_garbage):
            if w.direction == direction and i not in self._garbage_done and t_s >= w.t_s:
                self._garbage_done.add(i)
                out = rng.integers(0, 256, w.nbytes, dtype=np.uint8).tobytes() + out
        return out

    def to_board(self, t_s: float, data: bytes) -> bytes:
        """Bytes as they reach the board's RX pin (host -> board)."""
        f = self.cfg
        return self._pass(t_s, data, "rx", f.uart_rx_loss_rate, f.uart_rx_bitflip_rate)

    def from_board(self, t_s: float, data: bytes) -> bytes:
        """Bytes as they reach the ground station (board -> host, the radio link)."""
        f = self.cfg
        return self._pass(t_s, data, "tx", f.uart_tx_loss_rate, f.uart_tx_bitflip_rate)


class FaultyReceiver(Announcer):
    """The GPS receiver model with the receiver faults of each fix set before it is made.

    Parameters
    ----------
    f : hil.config.FaultsConfig
    receiver : hil.sensors.gps.GpsReceiver or None
        Its configuration at construction is the fault-free one; None: given later
        (:meth:`wrap`).
    """

    KINDS = ("gps_latency", "gps_noise", "gps_sentence_set", "gps_time_decimals", "gps_satellites",
             "gps_time_jump", "gps_leap_second", "gps_dropout", "gps_glitch")

    def __init__(self, f, receiver=None):
        super().__init__(f)
        self.cfg = f
        self._effects: dict = {}    # the fault effects now in force
        if receiver is not None:
            self.wrap(receiver)

    def wrap(self, receiver) -> "FaultyReceiver":
        """Wrap ``receiver`` (its configuration now is the fault-free one)."""
        self.receiver, self.base = receiver, receiver.config
        self._effects = {}
        return self

    def effects(self, t_s: float) -> dict:
        """What the receiver does differently for the fix at ``t_s``: keys
        ``extra_latency_s``, ``extra_pos_noise_m``, ``extra_vel_noise_mps``,
        ``sentence_set``, ``time_decimals``, ``num_sats`` and ``hdop``, ``utc_offset_s``
        (time jumps so far), ``leap_second_s`` (the first leap second so far; one is
        modelled), ``dropouts`` and ``glitches`` (the receiver model's
        :class:`~hil.sensors.gps.Dropout` and :class:`~hil.sensors.gps.Glitch` windows
        in force) (absent: normal)."""
        f = self.cfg
        out = {}
        lat = sum(w.extra_s for w in f.gps_latency if _inside(w, t_s))
        if lat:
            out["extra_latency_s"] = lat
        pos = math.sqrt(sum(w.pos_m ** 2 for w in f.gps_noise if _inside(w, t_s)))
        vel = math.sqrt(sum(w.vel_mps ** 2 for w in f.gps_noise if _inside(w, t_s)))
        if pos:
            out["extra_pos_noise_m"] = pos
        if vel:
            out["extra_vel_noise_mps"] = vel
        for w in f.gps_sentence_set:
            if _inside(w, t_s):
                out["sentence_set"] = w.sentences
        for w in f.gps_time_decimals:
            if _inside(w, t_s):
                out["time_decimals"] = w.decimals
        for w in f.gps_satellites:
            if _inside(w, t_s):
                out["num_sats"], out["hdop"] = w.num_sats, w.hdop
        jump = sum(w.jump_s for w in f.gps_time_jump if w.t_s <= t_s)
        if jump:
            out["utc_offset_s"] = jump
        leaps = [w.t_s for w in f.gps_leap_second if w.t_s <= t_s]
        if leaps:
            out["leap_second_s"] = min(leaps)
        dropouts = tuple(Dropout(w.start_s, w.end_s, w.mode) for w in f.gps_dropout if _inside(w, t_s))
        if dropouts:
            out["dropouts"] = dropouts
        # up_m is up; the receiver's glitch offset is down (dd_m).
        glitches = tuple(Glitch(w.start_s, w.end_s, w.north_m, w.east_m, -w.up_m) for w in f.gps_glitch
                         if _inside(w, t_s))
        if glitches:
            out["glitches"] = glitches
        return out

    def set_time(self, t_s: float) -> None:
        """Put the faults of ``t_s`` in force (a new configuration only when they change)."""
        fx = self.effects(t_s)
        if fx == self._effects:
            return
        self._effects = fx
        gps = self.base
        self.receiver.config = dataclasses.replace(
            gps,
            latency_s=gps.latency_s + fx.get("extra_latency_s", 0.0),
            pos_noise_m=math.hypot(gps.pos_noise_m, fx.get("extra_pos_noise_m", 0.0)),
            vel_noise_mps=math.hypot(gps.vel_noise_mps, fx.get("extra_vel_noise_mps", 0.0)),
            sentence_set=fx.get("sentence_set", gps.sentence_set),
            time_decimals=fx.get("time_decimals", gps.time_decimals),
            num_sats=fx.get("num_sats", gps.num_sats), hdop=fx.get("hdop", gps.hdop),
            utc_offset_s=gps.utc_offset_s + fx.get("utc_offset_s", 0.0),
            leap_second_s=fx.get("leap_second_s", gps.leap_second_s),
            dropouts=gps.dropouts + fx.get("dropouts", ()), glitches=gps.glitches + fx.get("glitches", ()))

    def epoch(self, t_s: float, *truth):
        """The fix at ``t_s`` (:meth:`hil.sensors.gps.GpsReceiver.epoch`), made with the
        faults of ``t_s`` in force."""
        self.set_time(t_s)
        return self.receiver.epoch(t_s, *truth)

    def observe(self, t_s: float, *truth) -> None:
        self.receiver.observe(t_s, *truth)


class IrFaults(Announcer):
    """The IR pairs' faults, put into the world for each epoch (1 s resolution).

    Parameters
    ----------
    f : hil.config.FaultsConfig
    base_noise_v : float
        ``[ir] noise_v``: window noise adds to it in quadrature.
    """

    KINDS = ("ir_bias", "ir_noise", "ir_vmax")

    def __init__(self, f, base_noise_v: float):
        super().__init__(f)
        self.cfg, self.base_noise_v = f, base_noise_v

    def bias_v(self, t_s: float) -> list[float]:
        """Voltage added to the roll, pitch and vertical pairs at ``t_s`` (V)."""
        out = [0.0, 0.0, 0.0]
        for w in self.cfg.ir_bias:
            if _inside(w, t_s):
                out[_PAIR_INDEX[w.pair]] += w.bias_v
        return out

    def noise_v(self, t_s: float) -> list[float]:
        """Extra noise (standard deviation, V) on the roll, pitch and vertical pairs."""
        out = [0.0, 0.0, 0.0]
        for w in self.cfg.ir_noise:
            if _inside(w, t_s):
                for i in (_PAIR_INDEX.values() if w.pair == "all" else (_PAIR_INDEX[w.pair],)):
                    out[i] = math.hypot(out[i], w.noise_v)
        return out

    def vmax_v(self, t_s: float) -> dict:
        """Pairs whose Vmax differs during a window: {pair: vmax_v}."""
        return {w.pair: w.vmax_v for w in self.cfg.ir_vmax if _inside(w, t_s)}

    def apply(self, t_s: float, world) -> None:
        """Set the pairs of ``world`` (:meth:`hil.world.World.set_ir_faults`) for ``t_s``."""
        base = self.base_noise_v
        world.set_ir_faults(self.bias_v(t_s), self.vmax_v(t_s),
                            [math.hypot(base, extra) for extra in self.noise_v(t_s)])


class WindFaults(Announcer):
    """Wind steps and gusts on top of the steady wind ``base_ned_mps`` (m/s, NED)."""

    KINDS = ("wind_step", "wind_gust")

    def __init__(self, f, base_ned_mps: tuple = (0.0, 0.0, 0.0)):
        super().__init__(f)
        self.cfg, self.base_ned_mps = f, base_ned_mps

    @property
    def varies(self) -> bool:
        return bool(self.cfg.wind_step or self.cfg.wind_gust)

    def wind(self, t_s: float) -> tuple:
        """Wind (m/s, NED) at ``t_s``: the steady wind plus steps taken and gusts blowing."""
        n, e, d = self.base_ned_mps
        for w in self.cfg.wind_step:
            if t_s >= w.t_s:
                n, e, d = n + w.north_mps, e + w.east_mps, d + w.down_mps
        for w in self.cfg.wind_gust:
            if _inside(w, t_s):
                # 1-cosine gust: zero at both ends of the window, the amplitude at its middle.
                shape = 0.5 * (1.0 - math.cos(2.0 * math.pi * (t_s - w.start_s) / (w.end_s - w.start_s)))
                n, e, d = n + shape * w.north_mps, e + shape * w.east_mps, d + shape * w.down_mps
        return (n, e, d)


class BoardResets(Announcer, Source):
    """Resets of the board at their times: a source of its own, due in the step in
    which the next reset falls (a reset line at the boundary before it).

    Parameters
    ----------
    f : hil.config.FaultsConfig
    steps_per_s : int
        Physics steps per second.
    """

    KINDS = ("board_reset",)

    def __init__(self, f, steps_per_s: int = 100):
        super().__init__(f)
        self._times = [w.t_s for w in f.board_reset]
        self._done: set = set()
        self.steps_per_s = steps_per_s
        self.when = AtStep(lambda k: self._next_step())

    def _next_step(self) -> int | None:
        t_s = self.next_s()
        return None if t_s is None else int(t_s * self.steps_per_s)

    def stops_every(self) -> bool:
        """A reset still to come is looked for at every stop."""
        return self.next_s() is not None

    def fire(self, stop: Stop) -> None:
        """The reset line, for a reset due before the next boundary; named in the epoch."""
        if self.due((stop.k + 1) / self.steps_per_s):
            stop.add_lines(stop.tick, [iop.RESET_LINE])
            stop.announce("board_reset")

    def due(self, until_s: float) -> bool:
        """True once for each reset scheduled before ``until_s`` (s)."""
        due = False
        for i, t_s in enumerate(self._times):
            if i not in self._done and t_s < until_s:
                self._done.add(i)
                due = True
        return due

    def next_s(self) -> float | None:
        """Time of the next board reset still to come (s), or None."""
        times = [t for i, t in enumerate(self._times) if i not in self._done]
        return min(times) if times else None


class SwitchGlitches(Announcer):
    """The switch channel's glitches (drawn with its frames, hil/pilot/switch.py): named here."""

    KINDS = ("pilot_switch_glitch",)


class FaultPlan:
    """The faults of one run: the wrappers of the components they alter (None for a
    kind with nothing configured) and the schedule they were built from
    (:func:`hil.compose.fault_plan`).

    Parameters
    ----------
    faults : hil.config.FaultsConfig or None
    seed : int
        Scenario seed; each fault kind draws from its own stream of it.
    ir_noise_v : float
        ``[ir] noise_v``.
    wind_ned_mps : tuple
        The steady wind (m/s, NED) the wind faults add to.
    steps_per_s : int
        Physics steps per second (when a reset falls).
    """

    def __init__(self, faults=None, seed: int = 0, ir_noise_v: float = 0.0,
                 wind_ned_mps: tuple = (0.0, 0.0, 0.0), steps_per_s: int = 100):
        self.cfg = faults
        self.injected: list[dict] = [] if faults is None else faults.schedule()
        on = faults is not None
        self.wire = WireFaults(faults, seed) if on else None
        self.ir = IrFaults(faults, ir_noise_v) if on else None
        self.gps = FaultyReceiver(faults) if on else None
        wind = WindFaults(faults, wind_ned_mps) if on else None
        self.wind = wind if wind is not None and wind.varies else None
        self.resets = BoardResets(faults, steps_per_s) if on and faults.board_reset else None
        #: Every wrapper, each announcing its own faults.
        self.wrappers: list[Announcer] = [] if not on else [
            w for w in (self.wire, self.gps, self.ir, wind, self.resets, SwitchGlitches(faults)) if w is not None]

    @classmethod
    def none(cls) -> "FaultPlan":
        return cls(None)

    def receiver(self, receiver):
        """``receiver`` with its faults (itself when the run has none)."""
        return receiver if self.gps is None else self.gps.wrap(receiver)

    @property
    def alters_rx(self) -> bool:
        """True if any fault changes the bytes on their way into the board."""
        return self.wire is not None and self.wire.alters_rx

    def begin_epoch(self, t_s: float, world) -> list[str]:
        """At an epoch's start: set the IR pairs' faults of ``world`` (windows act at 1 s
        resolution); the names of the faults acting in the epoch."""
        if self.ir is not None:
            self.ir.apply(t_s, world)
        return self.active(t_s)

    def active(self, t_s: float) -> list[str]:
        """Names of the faults acting at ``t_s``, for the epochs.csv ``faults`` column:
        each wrapper's announcements, in the order of the run's fault schedule (by start
        time, then kind)."""
        acting = [a for w in self.wrappers for a in w.announce(t_s)]
        acting.sort(key=lambda a: (a[0], a[1]))     # stable: a kind's windows keep their order
        return [kind for _, kind in acting]
