"""One fix of the design: guidance (ch. 5), estimators (ch. 6.1.4-6.1.5), autopilot (ch. 6).

:class:`DesignComputer` is what the model board runs where the firmware runs
``controller()``: it takes a :class:`~hil.model.measurements.Measurements` and returns
the pitch and bank commands. It is built from a configuration by
:func:`hil.compose.design_computer`; the experiments of :mod:`hil.model.experiments` use the
autopilots and estimators directly.
"""
from __future__ import annotations

from dataclasses import dataclass

from hil.model.aero import DesignAirframe
from hil.model.autopilot_fl import FlAutopilot, FlInputs
from hil.model.autopilot_pi import PiAutopilot
from hil.model.estimation import ClimbRateFilter, HighGainObserver, ObserverInputs, aoa_from_climb_rate
from hil.model.guidance import GuidanceOutput, VectorField, VectorFieldParams
from hil.model.measurements import Measurements


@dataclass(frozen=True)
class DesignCommand:
    """Commands (rad) for one fix and what they came from."""

    pitch_rad: float
    bank_rad: float
    guidance: GuidanceOutput
    gamma_rad: float | None = None    # used by the FL law (estimated or true)
    alpha_rad: float | None = None
    pitch_exact: bool | None = None   # FL: which branch of eqs. 6.12-6.13
    bank_exact: bool | None = None


class DesignComputer:
    """Guidance plus one autopilot, and for the FL autopilot its estimators.

    Parameters
    ----------
    field : VectorFieldParams
    alt_cmd_m : float
        h_d, MSL (m).
    autopilot : PiAutopilot or FlAutopilot
    airframe : DesignAirframe
    observer_gains : (epsilon, epsilon_h), used when the state is not measured
    climb_filter_s : float
    """

    def __init__(self, field: VectorFieldParams, alt_cmd_m: float, autopilot: PiAutopilot | FlAutopilot,
                 airframe: DesignAirframe, observer_gains: tuple[float, float] = (10.0, 20.0),
                 climb_filter_s: float = 0.5):
        self.field = VectorField(field)
        self.alt_cmd_m = alt_cmd_m
        self.autopilot = autopilot
        self.airframe = airframe
        self.observer_gains = observer_gains
        self.climb_filter_s = climb_filter_s
        self.reset()

    def reset(self) -> None:
        """Power-on state: first leg, integrators and estimators cleared."""
        self.field.reset()
        self.autopilot.reset()
        eps, eps_h = self.observer_gains
        self.observer = HighGainObserver(eps, eps_h, self.airframe.mass_kg, self.airframe.g_m_s2)
        self.climb = ClimbRateFilter(self.climb_filter_s)
        self.last: DesignCommand | None = None

    def fix(self, m: Measurements) -> DesignCommand:
        """Commands for one fix."""
        rate = self.autopilot.heading_rate_1_s(m.ground_speed_mps, self.airframe.g_m_s2)
        guide = self.field.update(m.north_m, m.east_m, m.course_rad, m.ground_speed_mps, rate)
        if isinstance(self.autopilot, PiAutopilot):
            bank = self.autopilot.heading.bank_rad(guide.course_field_rad, m.course_rad, guide.rate_term_rad)
            pitch = self.autopilot.altitude.pitch_rad(m.t_s, m.alt_msl_m, self.alt_cmd_m)
            cmd = DesignCommand(pitch, bank, guide)
        else:
            cmd = self._fl(self.autopilot, m, guide)
        self.last = cmd
        return cmd

    def _fl(self, autopilot: FlAutopilot, m: Measurements, guide: GuidanceOutput) -> DesignCommand:
        af = self.airframe
        v_in = m.inertial_speed_mps
        if m.alpha_rad is not None and m.gamma_rad is not None:
            alpha, gamma = m.alpha_rad, m.gamma_rad
            lift, drag = af.lift_drag_n(m.airspeed_mps, alpha)
        else:
            climb = self.climb.update(m.t_s, m.alt_msl_m)
            alpha = aoa_from_climb_rate(climb, m.airspeed_mps, m.phi_rad, m.theta_rad)
            lift, drag = af.lift_drag_n(m.airspeed_mps, alpha)
            gamma, _ = self.observer.update(m.t_s, m.alt_msl_m, ObserverInputs(
                lift, drag, m.thrust_n, m.theta_rad, m.phi_rad, v_in))
        inputs = FlInputs(af.mass_kg, af.g_m_s2, m.thrust_n, lift, drag, alpha, m.phi_rad, v_in, gamma,
                          m.course_rad, guide.course_field_rad, m.alt_msl_m, self.alt_cmd_m, guide.rate_term_rad)
        out = autopilot.command(inputs)
        return DesignCommand(out.pitch_rad, out.bank_rad, guide, gamma, alpha, out.pitch_exact, out.bank_exact)
