"""The forces chapter 6.1.4 takes as known: thrust, and lift and drag as functions of
airspeed and angle of attack (Appendix B's ``C_L = C_L0 + C_Lalpha alpha``,
``C_D = C_D0 + (C_L - C_L0)^2 / (pi AR e)``, ``q = rho V^2 / 2``, ``L = q S C_L``).

The 6-DOF adds the elevator and pitch-rate lift terms (eq. 3.9); the design does not
know them, as in Appendix B's ``autopilot``.
"""
from __future__ import annotations

from dataclasses import dataclass

from hil.dynamics.params import AEROSONDE, AircraftParams

#: Start of every design experiment (Appendix B mainScript: VcI = 27.88 m/s, h = 200 m).
START_AIRSPEED_MPS = 27.88
START_ALT_M = 200.0


@dataclass(frozen=True)
class DesignAirframe:
    """Mass, gravity and the lift/drag model of the design."""

    params: AircraftParams = AEROSONDE

    @property
    def mass_kg(self) -> float:
        return self.params.mass_kg

    @property
    def g_m_s2(self) -> float:
        return self.params.gravity_m_s2

    def lift_drag_n(self, airspeed_mps: float, alpha_rad: float) -> tuple[float, float]:
        """(L, D) in N at airspeed V (m/s) and angle of attack alpha (rad)."""
        p = self.params
        qbar_s = p.half_rho_s * airspeed_mps * airspeed_mps
        c_lift = p.c_lift_0 + p.c_lift_alpha_per_rad * alpha_rad
        c_drag = p.c_drag_0 + (c_lift - p.c_lift_0) ** 2 * p.k_induced
        return qbar_s * c_lift, qbar_s * c_drag
