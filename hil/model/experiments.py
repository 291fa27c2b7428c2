"""The chapter 6 simulation experiments, with the design in the 6-DOF world.

Each experiment flies :class:`hil.world.World` (the 6-DOF Aerosonde, the IR pairs, the
summing stage and the FS-8 inner loop of the bench) with a design autopilot closing the
outer loop every integration step (10 ms: the thesis's simulations are continuous),
its pitch and bank commands reaching the FS-8 as DAC biases ``(Vmax - Voffset) sin(angle)``
with the FS-8's own calibration, so that it holds the commanded angles. Measurements are
the true state except where the thesis estimates (fig. 6.3, 6.4: angle of attack from
the altimeter climb rate, flight-path angle from the high-gain observer, fed the true
altitude at every step). The start is trimmed level flight at 27.88 m/s, 200 m, heading
north, as Appendix B's ``mainScript``.

:func:`run_experiment` returns an :class:`ExperimentResult` (time series, figures of
merit, the parameters used, and the thesis's claims about the figure checked against
them, :mod:`hil.model.claims`); :func:`write_experiment` draws the figure and writes the
JSON. docs/design.md sets each beside the thesis's figure.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from hil.model.aero import START_AIRSPEED_MPS, START_ALT_M, DesignAirframe
from hil.model.autopilot_fl import FlAutopilot, FlGains, FlInputs
from hil.model.autopilot_pi import AltitudeHoldPI, HeadingHoldP
from hil.model.estimation import ClimbRateFilter, HighGainObserver, ObserverInputs, aoa_from_climb_rate
from hil.model.guidance import wrap_pi
from hil.model.measurements import truth_measurements

DT_S = 0.01
#: Saturations of chapter 6.1.3 and 6.3.
MAX_BANK_RAD = math.radians(45.0)
MAX_PITCH_RAD = math.radians(20.0)
#: The P/PI gains of the firmware build (kProll, kPpitch, kIpitch).
FIRMWARE_KP_ROLL, FIRMWARE_KP_PITCH, FIRMWARE_KI_PITCH = 1.5, 0.025, 0.003
#: Observer initial conditions of Appendix B mainScript (gamHatInitial, hHatInitial - h).
GAMMA_HAT_0_RAD = math.radians(15.0)
H_HAT_OFFSET_M = 5.0

EXPERIMENTS = ("fig6.3", "fig6.4", "fig6.5", "fig6.6", "fig6.7", "fig6.8", "fig6.9")


@dataclass
class ExperimentResult:
    """What one experiment produced."""

    name: str
    title: str
    params: dict
    series: dict = field(default_factory=dict)     # name -> np.ndarray (t_s first)
    figures: dict = field(default_factory=dict)    # figures of merit (JSON)
    claims: list = field(default_factory=list)     # hil.model.claims.evaluate rows

    def to_json_dict(self) -> dict:
        return {"experiment": self.name, "title": self.title, "params": self.params, "figures": self.figures,
                "thesis_claims": self.claims}


# -- the flight ---------------------------------------------------------------------------

class Flight:
    """The 6-DOF world with the outer loop in the caller's hands."""

    def __init__(self, alt_m: float = START_ALT_M, heading_deg: float = 0.0):
        from hil.config import loads_config
        from hil.world import World
        self.cfg = loads_config(f"[scenario]\nstart_alt_msl_m = {alt_m!r}\nstart_heading_deg = {heading_deg!r}\n"
                                f"start_airspeed_mps = {START_AIRSPEED_MPS!r}\n[gps]\ngeoid_sep_m = 0.0\n",
                                "<experiment>")
        self.world = World(self.cfg)
        cp = self.cfg.copilot
        self.span_v = cp.vmax_v - cp.voffset_v
        self.thrust_n = self.world.controls[3]
        self.t_s = 0.0
        self.airframe = DesignAirframe()

    def command(self, pitch_rad: float, bank_rad: float) -> None:
        """Hold these attitude commands (rad) over the next step."""
        vp, vb = self.span_v * math.sin(pitch_rad), self.span_v * math.sin(bank_rad)
        self.world.dac_override_v = (max(vp, 0.0), max(vb, 0.0), max(-vp, 0.0), max(-vb, 0.0))

    def step(self) -> None:
        self.world.step(DT_S, 1)
        self.t_s += DT_S

    def truth(self):
        return truth_measurements(self.world, self.t_s)


class Recorder:
    """Columns of a time series, appended per step."""

    def __init__(self):
        self.cols: dict[str, list] = {}

    def add(self, **values) -> None:
        for k, v in values.items():
            self.cols.setdefault(k, []).append(v)

    def arrays(self, prefix: str = "") -> dict:
        return {prefix + k: np.asarray(v, float) for k, v in self.cols.items()}


class TwoStageEstimator:
    """Fig. 6.1: angle of attack from the filtered climb rate (6.16), then the high-gain
    observer (6.20-6.21), both fed every step."""

    def __init__(self, flight: Flight, epsilon: float, epsilon_h: float, climb_filter_s: float = 0.5):
        af = flight.airframe
        self.airframe = af
        self.climb = ClimbRateFilter(climb_filter_s)
        self.observer = HighGainObserver(epsilon, epsilon_h, af.mass_kg, af.g_m_s2)
        m = flight.truth()
        self.climb.update(m.t_s, m.alt_msl_m)
        self.observer.start(m.t_s, m.alt_msl_m, GAMMA_HAT_0_RAD, m.alt_msl_m + H_HAT_OFFSET_M)
        self.alpha_hat_rad = aoa_from_climb_rate(0.0, m.airspeed_mps, m.phi_rad, m.theta_rad)

    def update(self, m, thrust_n: float):
        """Estimates (alpha_hat, gamma_hat, h_hat, lift, drag) for measurement ``m``."""
        climb = self.climb.update(m.t_s, m.alt_msl_m)
        self.alpha_hat_rad = aoa_from_climb_rate(climb, m.airspeed_mps, m.phi_rad, m.theta_rad)
        lift, drag = self.airframe.lift_drag_n(m.airspeed_mps, self.alpha_hat_rad)
        gamma_hat, h_hat = self.observer.update(m.t_s, m.alt_msl_m, ObserverInputs(
            lift, drag, thrust_n, m.theta_rad, m.phi_rad, m.inertial_speed_mps))
        return self.alpha_hat_rad, gamma_hat, h_hat, lift, drag


def _fl_inputs(flight: Flight, m, alpha, gamma, lift, drag, course_cmd, alt_cmd) -> FlInputs:
    af = flight.airframe
    return FlInputs(af.mass_kg, af.g_m_s2, flight.thrust_n, lift, drag, alpha, m.phi_rad, m.inertial_speed_mps,
                    gamma, m.course_rad, course_cmd, m.alt_msl_m, alt_cmd)


# -- figures of merit ---------------------------------------------------------------------

def step_metrics(t: np.ndarray, y: np.ndarray, y0: float, y_cmd: float, band: float = 0.02,
                 tail_s: float = 5.0) -> dict:
    """Rise time (10-90 %), overshoot (% of the step), settling time (within ``band`` of
    the step for good) and steady error (command minus the mean of the last ``tail_s``)
    of a step response from ``y0`` to ``y_cmd`` starting at t = 0."""
    step = y_cmd - y0
    x = (y - y0) / step
    t10 = _first_crossing(t, x, 0.1)
    t90 = _first_crossing(t, x, 0.9)
    tail = y[t >= t[-1] - tail_s]
    return {
        "rise_time_s": None if t10 is None or t90 is None else round(t90 - t10, 3),
        "overshoot_pct": round(max(0.0, float(np.max(x)) - 1.0) * 100.0, 2),
        "settling_time_s": _settled(t, x - 1.0, band),
        "steady_error": round(float(y_cmd - np.mean(tail)), 4),
    }


def _first_crossing(t, x, level):
    idx = np.flatnonzero(x >= level)
    if len(idx) == 0:
        return None
    i = idx[0]
    if i == 0:
        return float(t[0])
    # Linear interpolation between the samples on either side.
    return float(t[i - 1] + (level - x[i - 1]) / (x[i] - x[i - 1]) * (t[i] - t[i - 1]))


def _settled(t: np.ndarray, err: np.ndarray, band: float) -> float | None:
    """First time after which |err| stays within ``band`` (None if it never does)."""
    outside = np.flatnonzero(np.abs(err) > band)
    if len(outside) == 0:
        return 0.0
    return None if outside[-1] + 1 >= len(t) else round(float(t[outside[-1] + 1]), 3)


def _stats(err: np.ndarray) -> dict:
    return {"rms": round(float(np.sqrt(np.mean(err ** 2))), 4), "max_abs": round(float(np.max(np.abs(err))), 4)}


# -- the experiments ----------------------------------------------------------------------

def fig6_3(duration_s: float = 20.0, epsilon: float = 10.0, epsilon_h: float = 20.0) -> ExperimentResult:
    """High-gain observer estimate vs truth of the flight-path angle and the altitude,
    while the aircraft flies fig. 6.2's manoeuvre (phi = 45 deg sin t, theta = 12 deg cos t
    about trim) under the FS-8."""
    fl = Flight()
    est = TwoStageEstimator(fl, epsilon, epsilon_h)
    theta_trim = fl.world.state[4]
    rec = Recorder()
    while fl.t_s < duration_s - 1e-9:
        m = fl.truth()
        alpha_hat, gamma_hat, h_hat, _, _ = est.update(m, fl.thrust_n)
        rec.add(t_s=m.t_s, gamma_deg=math.degrees(m.gamma_rad), gamma_hat_deg=math.degrees(gamma_hat),
                h_m=m.alt_msl_m, h_hat_m=h_hat, alpha_deg=math.degrees(m.alpha_rad),
                alpha_hat_deg=math.degrees(alpha_hat))
        fl.command(theta_trim + math.radians(12.0) * math.cos(m.t_s), math.radians(45.0) * math.sin(m.t_s))
        fl.step()
    s = rec.arrays()
    a = eps_poles(epsilon, epsilon_h, START_AIRSPEED_MPS)
    after = s["t_s"] >= 1.0
    e_gamma = s["gamma_deg"] - s["gamma_hat_deg"]
    e_h = s["h_m"] - s["h_hat_m"]
    first_s = s["t_s"] < 1.0
    figures = {
        "observer_poles_1_s": [[round(p.real, 3), round(p.imag, 3)] for p in a],
        "initial_error": {"gamma_deg": round(float(e_gamma[0]), 3), "h_m": round(float(e_h[0]), 3)},
        # Time after which the error stays within 10 % of its initial value.
        "settling_10pct_s": {"gamma": _settled(s["t_s"], e_gamma, 0.1 * abs(e_gamma[0])),
                             "h": _settled(s["t_s"], e_h, 0.1 * abs(e_h[0]))},
        "gamma_hat_peaking_deg": round(float(s["gamma_hat_deg"][first_s][np.argmax(np.abs(
            s["gamma_hat_deg"][first_s]))]), 2),
        "gamma_error_deg_after_1s": _stats(e_gamma[after]),
        "h_error_m_after_1s": _stats(e_h[after]),
        "alpha_error_deg": _stats((s["alpha_deg"] - s["alpha_hat_deg"])[after]),
    }
    return ExperimentResult("fig6.3", f"High gain observer: epsilon = {epsilon:g}, epsilon_h = {epsilon_h:g}",
                            {"epsilon": epsilon, "epsilon_h": epsilon_h, "manoeuvre": "phi = 45 deg sin t, "
                             "theta = theta_trim + 12 deg cos t", "gamma_hat_0_deg": 15.0,
                             "h_hat_0_minus_h_m": H_HAT_OFFSET_M}, s, figures)


def eps_poles(epsilon: float, epsilon_h: float, v_in_mps: float, a: float = 0.0) -> np.ndarray:
    """Poles (1/s) of the observer error dynamics, eq. 6.25:
    ``s^2 + (eps_h - a) s + (eps V_in - a eps_h) = 0``."""
    return np.roots([1.0, epsilon_h - a, epsilon * v_in_mps - a * epsilon_h])


def fig6_4(duration_s: float = 40.0, a_chi: float = 0.25, k1: float = 0.18, k2: float = 0.7,
           course_step_deg: float = 30.0, alt_step_m: float = 10.0, epsilon: float = 10.0,
           epsilon_h: float = 20.0) -> ExperimentResult:
    """Output-feedback FL autopilot: simultaneous steps in desired ground track and altitude."""
    fl = Flight()
    est = TwoStageEstimator(fl, epsilon, epsilon_h)
    ap = FlAutopilot(FlGains(a_chi, k1, k2, MAX_BANK_RAD, MAX_PITCH_RAD))
    chi_cmd, h_cmd = math.radians(course_step_deg), START_ALT_M + alt_step_m
    rec = Recorder()
    exact = 0
    while fl.t_s < duration_s - 1e-9:
        m = fl.truth()
        alpha_hat, gamma_hat, _, lift, drag = est.update(m, fl.thrust_n)
        cmd = ap.command(_fl_inputs(fl, m, alpha_hat, gamma_hat, lift, drag, chi_cmd, h_cmd))
        exact += cmd.pitch_exact
        rec.add(t_s=m.t_s, chi_deg=math.degrees(m.course_rad), chi_cmd_deg=course_step_deg, h_m=m.alt_msl_m,
                h_cmd_m=h_cmd, phi_deg=math.degrees(m.phi_rad), theta_deg=math.degrees(m.theta_rad),
                pitch_cmd_deg=math.degrees(cmd.pitch_rad), bank_cmd_deg=math.degrees(cmd.bank_rad))
        fl.command(cmd.pitch_rad, cmd.bank_rad)
        fl.step()
    s = rec.arrays()
    n = len(s["t_s"])
    figures = {"ground_track": step_metrics(s["t_s"], s["chi_deg"], 0.0, course_step_deg),
               "altitude": step_metrics(s["t_s"], s["h_m"], START_ALT_M, h_cmd),
               "pitch_exact_fraction": round(exact / n, 3),
               "pitch_cmd_at_limit_fraction": round(float(np.mean(np.abs(s["pitch_cmd_deg"]) >= 19.999)), 3)}
    return ExperimentResult("fig6.4", f"Output feedback controller: a = {a_chi:g}, k1 = {k1:g}, k2 = {k2:g}",
                            {"a_chi": a_chi, "k1": k1, "k2": k2, "epsilon": epsilon, "epsilon_h": epsilon_h,
                             "course_step_deg": course_step_deg, "alt_step_m": alt_step_m}, s, figures)


def _trimmed_pi(flight: Flight, kp_pitch: float, ki_pitch: float) -> AltitudeHoldPI:
    """The PI altitude hold with its integral holding the trim pitch: the experiment starts
    trimmed, as the FL law (which solves for the trim pitch) does; from a zero integral the
    PI would first pitch 3.3 deg below trim and lose some 3 m before it caught up."""
    alt = AltitudeHoldPI(kp_pitch, ki_pitch, MAX_PITCH_RAD)
    alt.integral_m_s = flight.world.state[4] / ki_pitch
    return alt


def _heading_step(step_deg: float, kp_roll: float, duration_s: float) -> dict:
    """P heading hold (6.29) for one step of the desired ground track, PI altitude hold."""
    fl = Flight()
    heading = HeadingHoldP(kp_roll, MAX_BANK_RAD)
    alt = _trimmed_pi(fl, FIRMWARE_KP_PITCH, FIRMWARE_KI_PITCH)
    chi_cmd = math.radians(step_deg)
    rec = Recorder()
    unwrapped = 0.0
    last = None
    while fl.t_s < duration_s - 1e-9:
        m = fl.truth()
        # Course unwrapped from the start so that steps beyond 180 deg read as one curve.
        unwrapped = m.course_rad if last is None else unwrapped + wrap_pi(m.course_rad - last)
        last = m.course_rad
        bank = heading.bank_rad(chi_cmd, m.course_rad)
        pitch = alt.pitch_rad(m.t_s, m.alt_msl_m, START_ALT_M)
        rec.add(t_s=m.t_s, chi_deg=math.degrees(unwrapped), phi_deg=math.degrees(m.phi_rad),
                bank_cmd_deg=math.degrees(bank), h_m=m.alt_msl_m)
        fl.command(pitch, bank)
        fl.step()
    return rec.arrays()


def fig6_5(step_deg: float = 15.0, kp_roll: float = FIRMWARE_KP_ROLL, duration_s: float = 30.0) -> ExperimentResult:
    """P heading hold, a 15 deg step in desired ground track."""
    s = _heading_step(step_deg, kp_roll, duration_s)
    figures = {"ground_track": step_metrics(s["t_s"], s["chi_deg"], 0.0, step_deg),
               "bank_peak_deg": round(float(np.max(np.abs(s["phi_deg"]))), 3),
               "first_order_time_constant_s": _time_constant(s["t_s"], s["chi_deg"] / step_deg),
               "altitude_max_dev_m": round(float(np.max(np.abs(s["h_m"] - START_ALT_M))), 3)}
    return ExperimentResult("fig6.5", f"Proportional ground track heading hold autopilot, {step_deg:g} deg step input",
                            {"kp_roll": kp_roll, "step_deg": step_deg, "max_bank_deg": 45.0}, s, figures)


def _time_constant(t: np.ndarray, x: np.ndarray) -> float | None:
    """Time to 63.2 % of a normalised step response (s)."""
    tc = _first_crossing(t, x, 1.0 - math.exp(-1.0))
    return None if tc is None else round(tc, 3)


def _normalised(name: str, kp_roll: float, steps_deg=(15.0, 30.0, 45.0, 60.0, 90.0, 135.0),
                duration_s: float = 40.0) -> ExperimentResult:
    series, figures = {}, {}
    for step in steps_deg:
        s = _heading_step(step, kp_roll, duration_s)
        series["t_s"] = s["t_s"]
        series[f"chi_norm_{step:g}"] = s["chi_deg"] / step
        series[f"bank_cmd_deg_{step:g}"] = s["bank_cmd_deg"]
        m = step_metrics(s["t_s"], s["chi_deg"], 0.0, step)
        m["time_constant_s"] = _time_constant(s["t_s"], s["chi_deg"] / step)
        m["bank_cmd_at_limit_s"] = round(float(np.sum(np.abs(s["bank_cmd_deg"]) >= 44.999) * DT_S), 2)
        figures[f"step_{step:g}_deg"] = m
    return ExperimentResult(name, f"Proportional ground track heading hold autopilot, P = {kp_roll:g}",
                            {"kp_roll": kp_roll, "steps_deg": list(steps_deg), "max_bank_deg": 45.0},
                            series, figures)


def fig6_6() -> ExperimentResult:
    """Normalised responses to ground-track steps of several sizes, P = 1.5."""
    return _normalised("fig6.6", FIRMWARE_KP_ROLL)


def fig6_7() -> ExperimentResult:
    """Normalised responses to ground-track steps of several sizes, P = 0.25."""
    return _normalised("fig6.7", 0.25, duration_s=80.0)


def _altitude_hold(controller: str, alt_cmd_m: float, bank_of_t: Callable[[float], float], duration_s: float,
                   fl_gains: FlGains, pi_gains: tuple[float, float]) -> dict:
    """Altitude hold by FL (eq. 6.13 with the true state) or PI (6.27), the bank prescribed."""
    fl = Flight()
    if controller == "fl":
        ap = FlAutopilot(fl_gains)
    else:
        alt = _trimmed_pi(fl, *pi_gains)
    rec = Recorder()
    while fl.t_s < duration_s - 1e-9:
        m = fl.truth()
        bank = bank_of_t(m.t_s)
        if controller == "fl":
            lift, drag = fl.airframe.lift_drag_n(m.airspeed_mps, m.alpha_rad)
            pitch = ap.command(_fl_inputs(fl, m, m.alpha_rad, m.gamma_rad, lift, drag, m.course_rad, alt_cmd_m),
                               bank_override_rad=bank).pitch_rad
        else:
            pitch = alt.pitch_rad(m.t_s, m.alt_msl_m, alt_cmd_m)
        rec.add(t_s=m.t_s, h_m=m.alt_msl_m, phi_deg=math.degrees(m.phi_rad), pitch_cmd_deg=math.degrees(pitch),
                bank_cmd_deg=math.degrees(bank))
        fl.command(pitch, bank)
        fl.step()
    return rec.arrays()


#: Fig. 6.8's caption: both altitude holds "tuned for 3 second rise time" (10-90 %).
RISE_TARGET_S = 3.0
#: FL altitude loop z'' = -k1 z - k2 z' tuned with damping 0.8 (k1 = omega^2, k2 = 1.6 omega);
#: PI tuned with the firmware build's ratio ki / kp = 0.12 1/s. The thesis gives neither.
FL_DAMPING = 0.8
PI_KI_OVER_KP = FIRMWARE_KI_PITCH / FIRMWARE_KP_PITCH


def _wings_level_rise_s(controller: str, gain: float, alt_step_m: float, duration_s: float) -> float:
    """10-90 % rise (s) of the wings-level altitude step with the FL omega or the PI kp ``gain``."""
    fl_gains = FlGains(0.25, gain ** 2, 2 * FL_DAMPING * gain, MAX_BANK_RAD, MAX_PITCH_RAD)
    s = _altitude_hold(controller, START_ALT_M + alt_step_m, lambda t: 0.0, duration_s, fl_gains,
                       (gain, PI_KI_OVER_KP * gain))
    rise = step_metrics(s["t_s"], s["h_m"], START_ALT_M, START_ALT_M + alt_step_m)["rise_time_s"]
    return math.inf if rise is None else rise


@functools.cache
def tuned_altitude_gains(alt_step_m: float = 10.0, duration_s: float = 30.0) -> tuple[FlGains, tuple[float, float]]:
    """FL and PI altitude gains tuned in the 6-DOF for a 3 s rise of the wings-level step.

    Bisection on the FL omega (0.3-3 rad/s) and on the PI kp (0.005-0.1 rad/m); a larger
    gain rises faster. Deterministic: the same world and step every time.
    """
    tuned = []
    for controller, lo, hi in (("fl", 0.3, 3.0), ("pi", 0.005, 0.1)):
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            if _wings_level_rise_s(controller, mid, alt_step_m, duration_s) > RISE_TARGET_S:
                lo = mid
            else:
                hi = mid
        tuned.append(0.5 * (lo + hi))
    omega, kp = tuned
    return (FlGains(0.25, omega ** 2, 2 * FL_DAMPING * omega, MAX_BANK_RAD, MAX_PITCH_RAD),
            (kp, PI_KI_OVER_KP * kp))


def fig6_8(alt_step_m: float = 10.0, duration_s: float = 30.0) -> ExperimentResult:
    """FL vs PI altitude hold: a step in desired altitude in wings-level flight, both tuned
    for a 3 s rise (:func:`tuned_altitude_gains`)."""
    gains, pi = tuned_altitude_gains(alt_step_m, duration_s)
    series, figures = {}, {}
    for name in ("fl", "pi"):
        s = _altitude_hold(name, START_ALT_M + alt_step_m, lambda t: 0.0, duration_s, gains, pi)
        series["t_s"] = s["t_s"]
        series[f"h_m_{name}"] = s["h_m"]
        series[f"pitch_cmd_deg_{name}"] = s["pitch_cmd_deg"]
        figures[name] = step_metrics(s["t_s"], s["h_m"], START_ALT_M, START_ALT_M + alt_step_m)
    return ExperimentResult("fig6.8", "Altitude hold: step in desired altitude, wings level",
                            {"alt_step_m": alt_step_m, **_gain_params(gains, pi), "max_pitch_deg": 20.0},
                            series, figures)


def _gain_params(gains: FlGains, pi: tuple[float, float]) -> dict:
    return {"fl_k1": round(gains.k1, 5), "fl_k2": round(gains.k2, 5), "pi_kp_pitch": round(pi[0], 6),
            "pi_ki_pitch": round(pi[1], 6), "tuned_for_rise_s": RISE_TARGET_S}


def fig6_9(duration_s: float = 20.0) -> ExperimentResult:
    """FL vs PI altitude hold while the aircraft banks as phi(t) = 45 deg sin t, with the
    gains of fig. 6.8."""
    gains, pi = tuned_altitude_gains()
    series, figures = {}, {}
    for name in ("fl", "pi"):
        s = _altitude_hold(name, START_ALT_M, lambda t: math.radians(45.0) * math.sin(t), duration_s, gains, pi)
        series["t_s"] = s["t_s"]
        series[f"h_m_{name}"] = s["h_m"]
        series[f"phi_deg_{name}"] = s["phi_deg"]
        series["bank_cmd_deg"] = s["bank_cmd_deg"]
        dev = s["h_m"] - START_ALT_M
        figures[name] = {"altitude_deviation_m": _stats(dev),
                         "altitude_deviation_ft_max": round(float(np.max(np.abs(dev))) / 0.3048, 3)}
    return ExperimentResult("fig6.9", "Altitude hold: phi(t) = 45 deg sin t",
                            {"bank": "45 deg sin t", **_gain_params(gains, pi)}, series, figures)


_RUNNERS: dict[str, Callable[[], ExperimentResult]] = {
    "fig6.3": fig6_3, "fig6.4": fig6_4, "fig6.5": fig6_5, "fig6.6": fig6_6, "fig6.7": fig6_7,
    "fig6.8": fig6_8, "fig6.9": fig6_9}


def run_experiment(name: str) -> ExperimentResult:
    """Run one of :data:`EXPERIMENTS`."""
    if name not in _RUNNERS:
        raise ValueError(f"unknown experiment {name!r}; expected one of {', '.join(EXPERIMENTS)}")
    from hil.model.claims import evaluate
    result = _RUNNERS[name]()
    result.claims = evaluate(result)
    return result


def write_experiment(result: ExperimentResult, out_dir: Path) -> list[Path]:
    """``<name>.png`` (shaped like the thesis figure) and ``<name>.json`` in ``out_dir``."""
    from hil.model.experiment_plots import figure_for
    from hil.outfiles import save_figure
    from hil.report.plots import PNG_DPI
    from hil.report.writer import write_json_atomic
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = result.name.replace(".", "_")
    json_path = out_dir / f"{stem}.json"
    write_json_atomic(json_path, result.to_json_dict())
    png = out_dir / f"{stem}.png"
    save_figure(figure_for(result), png, dpi=PNG_DPI, format="png")
    return [png, json_path]

