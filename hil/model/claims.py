"""What the thesis says of each chapter 6 figure, as data, and whether the experiment bears it out.

Every :class:`Claim` names the page or equation it comes from, the quantity measured on
the experiment's result and the interval in which the claim holds. The thesis gives its
statements in words ("tightly grouped", "well damped", "less than three feet") and its
figures' axes; where a word needs a number, the claim's text says which one was taken.
:func:`evaluate` returns the JSON rows ``hil design`` writes (``holds`` and the measured
value per claim); the figure's caption lists the claims that do not hold.
docs/design.md explains each one that does not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from hil.model.aero import START_AIRSPEED_MPS

if TYPE_CHECKING:
    from hil.model.experiments import ExperimentResult

G_M_S2 = 9.81   # Appendix B's g

#: A 3 s rise read as 3 s +- 10 %; "well damped" as at most 10 % overshoot (a damping
#: ratio of about 0.6 or more); "reaches" a step as within the 2 % settling band.
RISE_TOLERANCE = 0.1
WELL_DAMPED_OVERSHOOT_PCT = 10.0
REACHED_FRACTION = 0.02
FT_PER_M = 1.0 / 0.3048


@dataclass(frozen=True)
class Claim:
    """One statement of the thesis about one figure.

    ``measure`` maps the experiment's result to a number, or to a (min, max) pair for an
    axis range; the claim holds when every number lies in ``[low, high]`` (None: open).
    """

    key: str
    text: str
    source: str
    unit: str
    measure: Callable[[ExperimentResult], float | tuple[float, float]]
    low: float | None = None
    high: float | None = None

    def evaluate(self, result: ExperimentResult) -> dict:
        value = self.measure(result)
        values = value if isinstance(value, tuple) else (value,)
        holds = all(math.isfinite(v) and (self.low is None or v >= self.low)
                    and (self.high is None or v <= self.high) for v in values)
        measured = [round(float(v), 3) for v in values] if isinstance(value, tuple) else round(float(value), 3)
        return {"key": self.key, "claim": self.text, "source": self.source, "holds": bool(holds),
                "measured": measured, "unit": self.unit,
                "low": None if self.low is None else round(self.low, 6),
                "high": None if self.high is None else round(self.high, 6)}


def _range(*names: str) -> Callable[[ExperimentResult], tuple[float, float]]:
    """(min, max) over the series ``names``."""
    def measure(r: ExperimentResult) -> tuple[float, float]:
        return (min(float(np.min(r.series[n])) for n in names), max(float(np.max(r.series[n])) for n in names))
    return measure


def _lookup(figures: dict, path: tuple[str, ...]) -> Any:
    for p in path:
        figures = figures[p]
    return figures


def _figure(*path: str) -> Callable[[ExperimentResult], float]:
    """A figure of merit; NaN (never holds) where it is None, e.g. a rise never reached."""
    def measure(r: ExperimentResult) -> float:
        x = _lookup(r.figures, path)
        return math.nan if x is None else float(x)
    return measure


def _steady_fraction(step_param: str, *path: str) -> Callable[[ExperimentResult], float]:
    """|steady error| at ``figures[path]`` as a fraction of the step ``params[step_param]``."""
    def measure(r: ExperimentResult) -> float:
        return abs(float(_lookup(r.figures, path)["steady_error"])) / float(r.params[step_param])
    return measure


def _time_constants(r: ExperimentResult, lo: float, hi: float) -> list[float]:
    return [m["time_constant_s"] for k, m in r.figures.items()
            if k.startswith("step_") and lo <= float(k[5:-4]) <= hi]


def _spread(lo: float, hi: float) -> Callable[[ExperimentResult], float]:
    def measure(r: ExperimentResult) -> float:
        taus = _time_constants(r, lo, hi)
        return max(taus) / min(taus)
    return measure


def _degrades(r: ExperimentResult) -> float:
    return min(_time_constants(r, 46.0, 360.0)) / max(_time_constants(r, 15.0, 45.0))


def _slowest_small_angle_ratio(r: ExperimentResult) -> float:
    """Smallest time constant at P = 0.25 over the small-angle one at P = 1.5 (V / (g P))."""
    return min(_time_constants(r, 0.0, 360.0)) / (START_AIRSPEED_MPS / (G_M_S2 * 1.5))


def _ft_max(controller: str) -> Callable[[ExperimentResult], float]:
    return lambda r: r.figures[controller]["altitude_deviation_m"]["max_abs"] * FT_PER_M


def _rise_claim(controller: str, label: str) -> Claim:
    return Claim(f"{controller}_rise_3s", f"{label} tuned for a 3 s rise (10-90 %, read as 3 s +- 10 %)",
                 "p. 36; fig. 6.8 caption, p. 38", "s", _figure(controller, "rise_time_s"),
                 3.0 * (1 - RISE_TOLERANCE), 3.0 * (1 + RISE_TOLERANCE))


def _damped_claim(controller: str, label: str) -> list[Claim]:
    return [Claim(f"{controller}_well_damped", f"{label}: a well-damped step response (overshoot at most "
                  f"{WELL_DAMPED_OVERSHOOT_PCT:g} %)", "p. 36", "%", _figure(controller, "overshoot_pct"),
                  None, WELL_DAMPED_OVERSHOOT_PCT),
            Claim(f"{controller}_reaches_step", f"{label} reaches the desired altitude (steady error within "
                  f"{REACHED_FRACTION:.0%} of the step)", "p. 36, fig. 6.8", "fraction of the step",
                  _steady_fraction("alt_step_m", controller), None, REACHED_FRACTION)]


CLAIMS: dict[str, tuple[Claim, ...]] = {
    "fig6.3": (
        Claim("gamma_on_axis", "actual flight-path angle within the figure's +-15 deg axis", "fig. 6.3, p. 34",
              "deg", _range("gamma_deg"), -15.0, 15.0),
        Claim("gamma_hat_on_axis", "estimated flight-path angle within the same axis", "fig. 6.3, p. 34", "deg",
              _range("gamma_hat_deg"), -15.0, 15.0),
        Claim("h_on_axis", "actual and estimated altitude within the 140-220 m axis", "fig. 6.3, p. 34", "m",
              _range("h_m", "h_hat_m"), 140.0, 220.0),
        Claim("gamma_converges", "the estimate converges to the actual flight-path angle (after 1 s within "
              "1.5 deg, 5 % of the axis)", "eqs. 6.20-6.25, p. 33", "deg",
              _figure("gamma_error_deg_after_1s", "max_abs"), None, 1.5),
    ),
    "fig6.4": (
        Claim("ground_track_reaches_step", "the ground track reaches the desired step (steady error within "
              f"{REACHED_FRACTION:.0%} of it)", "sec. 6.2, p. 33; fig. 6.4", "fraction of the step",
              _steady_fraction("course_step_deg", "ground_track"), None, REACHED_FRACTION),
        Claim("ground_track_on_axis", "ground track within the figure's 0-40 deg axis", "fig. 6.4, p. 34", "deg",
              _range("chi_deg"), 0.0, 40.0),
        Claim("altitude_reaches_step", "the altitude reaches the desired step (steady error within "
              f"{REACHED_FRACTION:.0%} of it)", "sec. 6.2, p. 33; fig. 6.4", "fraction of the step",
              _steady_fraction("alt_step_m", "altitude"), None, REACHED_FRACTION),
        Claim("altitude_on_axis", "altitude within the figure's 195-215 m axis", "fig. 6.4, p. 34", "m",
              _range("h_m"), 195.0, 215.0),
    ),
    "fig6.5": (
        Claim("reaches_step", "the P heading hold reaches a 15 deg step (steady error within "
              f"{REACHED_FRACTION:.0%} of it)", "p. 35", "fraction of the step",
              _steady_fraction("step_deg", "ground_track"), None, REACHED_FRACTION),
        Claim("first_order", "the ground-track response approximates the first-order form of eq. 6.3 "
              "(overshoot at most 2 %)", "eq. 6.3; p. 36", "%", _figure("ground_track", "overshoot_pct"), None, 2.0),
    ),
    "fig6.6": (
        Claim("grouped_15_45", "responses tightly grouped for steps of 15 to 45 deg (time constants within "
              "a factor 1.25)", "p. 36", "max/min", _spread(15.0, 45.0), None, 1.25),
        Claim("degrades_beyond_45", "slower for larger steps (every time constant beyond 45 deg above those up "
              "to 45 deg)", "p. 36", "ratio", _degrades, 1.0, None),
    ),
    "fig6.7": (
        Claim("constant_time_constant", "a constant time constant for all step sizes (within a factor 1.1)",
              "p. 36", "max/min", _spread(0.0, 360.0), None, 1.1),
        Claim("larger_time_constant", "a larger time constant than with P = 1.5 (above V / (g 1.5))", "p. 36",
              "ratio", _slowest_small_angle_ratio, 1.0, None),
    ),
    "fig6.8": (_rise_claim("fl", "FL"), _rise_claim("pi", "PI"), *_damped_claim("fl", "FL"),
               *_damped_claim("pi", "PI")),
    "fig6.9": (
        Claim("fl_under_3ft", "FL altitude oscillations less than three feet", "p. 38", "ft", _ft_max("fl"),
              None, 3.0),
        Claim("pi_under_3ft", "PI altitude oscillations less than three feet", "p. 38", "ft", _ft_max("pi"),
              None, 3.0),
    ),
}


def evaluate(result: ExperimentResult) -> list[dict]:
    """The claims about ``result``'s figure, each with ``holds`` and the measured value."""
    return [c.evaluate(result) for c in CLAIMS.get(result.name, ())]


def caption(rows: list[dict]) -> str:
    """One line per claim that does not hold (empty when all hold)."""
    out = []
    for row in rows:
        if not row["holds"]:
            m = row["measured"]
            shown = "%g to %g" % tuple(m) if isinstance(m, list) else "%g" % m
            out.append(f"Does not hold: {row['claim']} ({row['source']}): measured {shown} {row['unit']}")
    return "\n".join(out)
