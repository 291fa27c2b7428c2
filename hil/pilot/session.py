"""One run's safety pilot: switch, F2012 line, sticks, and the report of what happened.

The whole switch channel of the run is known from the configuration (windows, glitches,
seed), so the F2012's line is computed up front as a list of edges in ACLK ticks. The
loop asks at each step boundary it stops at (:meth:`PilotSession.hand_over`) for the
edges now due, which it gives the board as io ``G`` lines at their own ticks, and lets
the pilot move the sticks (once per RC frame while the switch is off). The session
samples what it needs for ``pilot_override`` in summary.json as it goes.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Any

from hil.actuation.dac7512 import DAC_STEPS, DAC_VDD_V
from hil.pilot import PILOT_PIN
from hil.pilot.f2012 import F2012Params, LineEdge, line_edges
from hil.pilot.pilots import AircraftView, HomeParams, HomePilot, LevelPilot, ScriptPilot, StickEntry
from hil.pilot.switch import FRAME_HZ, SwitchGlitch, SwitchPwm, Window, frame_tick, pulse_widths_us, switch_off
from hil.sensors.gps import ACLK_HZ


#: Net DAC bias (V+ - V-, V) up to which an axis counts as unbiased: two DAC7512 steps.
ZERO_BIAS_V = 2 * DAC_VDD_V / DAC_STEPS


@dataclass(frozen=True)
class PilotSetup:
    """Everything the session takes from the configuration (:func:`hil.compose.pilot_setup`)."""

    mode: str = "level"
    windows: tuple[Window, ...] = ()
    sticks: tuple[StickEntry, ...] = ()
    glitches: tuple[SwitchGlitch, ...] = ()
    pwm: SwitchPwm = SwitchPwm()
    f2012: F2012Params = F2012Params()
    home: HomeParams = HomeParams()
    duration_s: float = 130.0
    seed: int = 1


@dataclass
class _WindowStats:
    """What one override window showed, sampled at the pilot's frames."""

    roll_error_max_rad: float = 0.0
    pitch_error_max_rad: float = 0.0
    roll_error_last_rad: float | None = None
    pitch_error_last_rad: float | None = None
    bias_max_v: list = field(default_factory=lambda: [0.0, 0.0])     # pitch, bank
    bias_samples: int = 0


def _s(tick: int | None) -> float | None:
    return None if tick is None else round(tick / ACLK_HZ, 4)


class PilotSession:
    """The pilot side of one run.

    Parameters
    ----------
    setup : PilotSetup
    trim_theta_rad : float
        The level-flight pitch attitude (the "home" pilot flies about it).
    """

    def __init__(self, setup: PilotSetup, trim_theta_rad: float = 0.0):
        self.setup = setup
        n_frames = int(math.floor(setup.duration_s * FRAME_HZ)) + 1
        widths, self.glitched_frames = pulse_widths_us(n_frames, setup.windows, setup.glitches, setup.pwm,
                                                       setup.seed)
        self.initial_line = 0 if switch_off(0.0, setup.windows) else 1
        #: Every change of the F2012's line over the run, in tick order.
        self.edges: list[LineEdge] = line_edges(widths, setup.f2012, self.initial_line)
        self._edge_ticks = [e.tick for e in self.edges]
        self._next_edge = 0
        self.pilot: LevelPilot | ScriptPilot | HomePilot
        if setup.mode == "script":
            self.pilot = ScriptPilot(setup.sticks)
        elif setup.mode == "home":
            self.pilot = HomePilot(setup.home, trim_theta_rad)
        else:
            self.pilot = LevelPilot()
        self._switch_ticks = sorted({round(t * ACLK_HZ) for w in setup.windows for t in (w.start_s, w.end_s)})
        self._board_line = self.initial_line   # the level the board has been given
        self._handed_tick = -1                 # boundary at which it was given
        self._flying: int | None = None        # index of the window the pilot flies in
        self._demand = (0.0, 0.0)
        self._stats = [_WindowStats() for _ in setup.windows]

    # -- the loop's questions --------------------------------------------------------------
    def boot_level(self) -> int:
        """The line's level before the first fix (the board is told it at boot)."""
        return self.initial_line

    def hand_over(self, b: int, t_s: float, world) -> list[LineEdge]:
        """At the step boundary ``b`` (tick; ``t_s`` its time): the line edges due by
        now, in tick order, for the board; the pilot moves the sticks of ``world``'s
        FS-8 and the window's figures are sampled."""
        due = []
        edges = self.edges
        while self._next_edge < len(edges) and edges[self._next_edge].tick <= b:
            due.append(edges[self._next_edge])
            self._next_edge += 1
        if due:
            self._board_line, self._handed_tick = due[-1].level, b
        window = next((i for i, w in enumerate(self.setup.windows) if w.start_s <= t_s < w.end_s), None)
        demand = (0.0, 0.0)
        if window is not None:
            view = _view(t_s, world)
            if self._flying != window:
                self.pilot.take_over(view)
                self._flying = window
            demand = self.pilot.demand_rad(view)
            self._sample(self._stats[window], b, view, demand, world)
        else:
            self._flying = None
        if demand != self._demand:
            world.set_stick_demand(*demand)
            self._demand = demand
        return due

    def next_tick(self, b: int, t_s: float) -> int | None:
        """The next tick after ``b`` at which the session has something to do: a line
        edge, a switch change, an RC frame while the pilot flies."""
        out = []
        if self._next_edge < len(self.edges):
            out.append(self.edges[self._next_edge].tick)
        out += [t for t in self._switch_ticks if t > b][:1]
        if switch_off(t_s, self.setup.windows):
            k = b * FRAME_HZ // ACLK_HZ
            while frame_tick(k) <= b:
                k += 1
            out.append(frame_tick(k))
        return min(out) if out else None

    def line_at(self, tick: int) -> int:
        """The F2012's line at ``tick`` (the last edge at or before it)."""
        i = bisect.bisect_right(self._edge_ticks, tick)
        return self.edges[i - 1].level if i else self.initial_line

    def line_low_between(self, t0_s: float, t1_s: float) -> bool:
        """True if the line is low at some time in [t0_s, t1_s) (s)."""
        t0, t1 = round(t0_s * ACLK_HZ), round(t1_s * ACLK_HZ)
        # The edges alternate: low at t0, or any edge after t0 and before t1 falls or follows a fall.
        return self.line_at(t0) == 0 or bisect.bisect_left(self._edge_ticks, t1) > bisect.bisect_right(
            self._edge_ticks, t0)

    def epoch_columns(self, t_s: float) -> dict:
        """The epochs.csv columns at a fix instant: switch (1 on, 0 off) and line level."""
        return {"pilot_switch": 0 if switch_off(t_s, self.setup.windows) else 1,
                "pilot_line": self.line_at(round(t_s * ACLK_HZ))}

    def _sample(self, st: _WindowStats, b: int, view: AircraftView, demand, world) -> None:
        roll_err = view.phi_rad - demand[0]
        pitch_err = view.theta_rad - demand[1]
        st.roll_error_max_rad = max(st.roll_error_max_rad, abs(roll_err))
        st.pitch_error_max_rad = max(st.pitch_error_max_rad, abs(pitch_err))
        st.roll_error_last_rad, st.pitch_error_last_rad = roll_err, pitch_err
        # The board's answer to an edge acts from the boundary after the one it was
        # handed over at (docs/bench.md): judge the bias from then on.
        if self._board_line == 0 and b > self._handed_tick:
            pp, bp, pm, bm = world.dac_outputs_v()
            st.bias_max_v[0] = max(st.bias_max_v[0], abs(pp - pm))
            st.bias_max_v[1] = max(st.bias_max_v[1], abs(bp - bm))
            st.bias_samples += 1

    # -- the report ------------------------------------------------------------------------
    def _low_intervals(self) -> list[tuple[int, int | None]]:
        """(falling tick, rising tick or None) of every time the line was low."""
        out: list[tuple[int, int | None]] = []
        low = 0 if self.initial_line == 0 else None
        for e in self.edges:
            if e.level == 0:
                low = e.tick
            elif low is not None:
                out.append((low, e.tick))
                low = None
        if low is not None:
            out.append((low, None))
        return out

    def summary(self, epoch_rows: list[dict]) -> dict:
        """``pilot_override`` of summary.json: one entry per override window, the line's
        other drops (switch glitches) and the findings."""
        f2012 = self.setup.f2012
        # The F2012 answers a switch change within its debounce (plus the frame it falls in).
        slack_ticks = frame_tick(f2012.debounce_frames + 1)
        intervals = self._low_intervals()
        taken: set = set()
        windows: list[dict] = []
        findings: list[dict] = []
        for i, w in enumerate(self.setup.windows):
            start, end = round(w.start_s * ACLK_HZ), round(w.end_s * ACLK_HZ)
            low = next(((lo, hi) for lo, hi in intervals if start <= lo < end + slack_ticks), None)
            st = self._stats[i]
            entry: dict[str, Any] = {"switch_off_s": w.start_s, "switch_on_s": w.end_s,
                     "line_low_s": _s(low[0]) if low else None, "line_high_s": _s(low[1]) if low else None}
            wf: list[dict[str, Any]] = []
            if low is None:
                wf.append({"kind": "line-never-low", "t_s": w.start_s,
                           "text": f"the F2012 never dropped the line: the switch was off {w.end_s - w.start_s:g} s, "
                                   f"its debounce is {f2012.debounce_frames} frames"})
            else:
                taken.add(low)
                lo_s = low[0] / ACLK_HZ
                hi_s = math.inf if low[1] is None else low[1] / ACLK_HZ
                # Fixes whose whole second the line was low: the firmware had been told.
                fixes = [r for r in epoch_rows if r["t_s"] >= lo_s and r["t_s"] + 1.0 <= hi_s and r.get("fix_sent")]
                records = sum(int(r.get("tlm_records") or 0) for r in fixes)
                pitch_v, bank_v = st.bias_max_v
                entry.update({
                    "dac_bias_max_v": {"pitch": round(pitch_v, 5), "bank": round(bank_v, 5)},
                    "bias_samples": st.bias_samples, "fixes": len(fixes), "telemetry_records": records})
                if max(pitch_v, bank_v) > ZERO_BIAS_V:
                    wf.append({"kind": "bias-during-override", "t_s": round(lo_s, 4),
                               "text": f"the firmware kept biasing the FS-8 while the pilot had the switch: "
                                       f"up to {bank_v:.3f} V on bank, {pitch_v:.3f} V on pitch"})
                if records:
                    wf.append({"kind": "telemetry-during-override", "t_s": round(lo_s, 4),
                               "text": f"{records} telemetry records went out during {len(fixes)} fixes with the "
                                       "line low"})
            entry.update({
                "max_roll_error_deg": round(math.degrees(st.roll_error_max_rad), 3),
                "max_pitch_error_deg": round(math.degrees(st.pitch_error_max_rad), 3),
                "roll_error_end_deg": _deg(st.roll_error_last_rad),
                "pitch_error_end_deg": _deg(st.pitch_error_last_rad),
                "findings": wf})
            windows.append(entry)
            findings += wf
        drops = [{"line_low_s": _s(lo), "line_high_s": _s(hi)} for lo, hi in intervals if (lo, hi) not in taken]
        return {"mode": self.setup.mode, "pin": f"P{PILOT_PIN[0]}.{PILOT_PIN[1]}",
                "threshold_us": f2012.threshold_us, "debounce_frames": f2012.debounce_frames,
                "windows": windows, "line_edges": len(self.edges), "glitched_frames": self.glitched_frames,
                "line_drops": drops, "findings": findings}


def _deg(x: float | None) -> float | None:
    return None if x is None else round(math.degrees(x), 3)


def _view(t_s: float, world) -> AircraftView:
    s = world.state
    return AircraftView(t_s, s[0], s[1], world.alt_msl_m(), world.outputs().course_rad, s[3], s[4])

