"""Chapter 6.1: the feedback-linearization autopilot, in float64.

Ground track (eqs. 6.1-6.4). With zero sideslip and low wind the trajectory model
gives ``chi_dot = L sin(phi) / (m V_in cos(gamma))`` (6.1); asking for first-order
dynamics ``chi_dot = -a_chi (chi - chi_d)`` (6.3) gives

    L sin(phi) / (m V_in cos(gamma)) = -a_chi (chi - chi_d)                   (6.4)

Altitude (eqs. 6.5-6.11). ``z1 = h - h_d``, ``z1_dot = V_in sin(gamma)`` (6.6) and

    z1_ddot = (T - D c_a + L s_a)/m sin(theta) + (D s_a + L c_a)/m cos(phi) cos(theta) - g   (6.8)

with ``c_a, s_a = cos, sin(alpha)``; asking for ``z1_ddot = v = -k1 z1 - k2 z1_dot``
(6.9-6.10) gives

    A sin(theta) + B cos(theta) = m (v + g),  A = T - D c_a + L s_a,  B = (D s_a + L c_a) cos(phi)   (6.11)

Solutions (6.12-6.14). Both have an exact solution when

    sqrt(A^2 + B^2) >= |m (v + g)|   and   |m V_in cos(gamma) a_chi (chi - chi_d) / L| <= 1   (6.12)

and then ``phi = asin(-a_chi (chi - chi_d) m V_in cos(gamma) / L)`` and
``theta = asin(m (v + g) / sqrt(A^2 + B^2)) - theta_0`` (6.13) with theta_0 the angle
of ``A sin(theta) + B cos(theta) = R sin(theta + theta_0)``, i.e. ``atan2(B, A)``.
Eq. 6.14 (and Appendix B) write theta_0 = asin(B / R) for A >= 0, which is the same,
and theta_0 + pi for A < 0, which is not (its sine is -B/R); ``pi - asin(B/R)`` is used
there, so that 6.11 holds (docs/design.md). Where an inequality fails, the first-order
expansion of that equation about phi = 0 (``L phi / (m V_in cos gamma) = -a_chi ...``) or
theta = 0 (``A theta + B = m (v + g)``) is solved instead. Both commands are then
saturated (ch. 6.1.3: 45 deg bank, 20 deg pitch).

The bank in B is the bank the aircraft has now (``FlInputs.phi_rad``, measured), not the
one being commanded: eq. 6.8 is the vertical acceleration of the present state, and
Appendix B's ``autopilot`` builds ``B1`` from ``state(4)``. The two part whenever the
FS-8 has not yet reached the command (it takes about a second and overshoots), and the
commanded bank then puts the lift where it is not: on the bench's default square that
dives the aircraft into the ground in the first turn (docs/design.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from hil.model.autopilot_pi import saturate
from hil.model.guidance import wrap_pi


@dataclass(frozen=True)
class FlGains:
    """Design parameters a_chi (1/s), k1 (1/s^2), k2 (1/s) and the saturations (rad)."""

    a_chi: float = 0.25
    k1: float = 0.18
    k2: float = 0.7
    max_bank_rad: float = math.radians(45.0)
    max_pitch_rad: float = math.radians(20.0)


@dataclass(frozen=True)
class FlInputs:
    """What the laws need at one instant (SI units, rad): measured or estimated."""

    mass_kg: float
    g_m_s2: float
    thrust_n: float
    lift_n: float
    drag_n: float
    alpha_rad: float
    phi_rad: float               # the bank the aircraft has now (B of eq. 6.11)
    v_in_mps: float
    gamma_rad: float
    course_rad: float
    course_cmd_rad: float
    alt_m: float
    alt_cmd_m: float
    rate_term_rad: float = 0.0   # eq. 5.6's term, added to chi_d - chi after the wrap


@dataclass(frozen=True)
class FlCommand:
    """The commands and how they were found."""

    bank_rad: float          # saturated
    pitch_rad: float         # saturated
    bank_raw_rad: float      # solution of 6.4 (exact or first order), before saturation
    pitch_raw_rad: float     # solution of 6.11 at the measured bank, before saturation
    bank_exact: bool         # second inequality of 6.12 held
    pitch_exact: bool        # first inequality of 6.12 held
    v_m_s2: float            # the commanded z1_ddot, eq. 6.10


def bank_solution(a_chi: float, course_error_rad: float, mass_kg: float, v_in_mps: float,
                  gamma_rad: float, lift_n: float) -> tuple[float, bool]:
    """Solve eq. 6.4 for phi (rad); ``course_error_rad`` is chi - chi_d (wrapped).

    Returns (phi, exact): exact when the second inequality of 6.12 holds, otherwise the
    first-order solution about phi = 0.
    """
    if lift_n == 0.0:
        return (0.0 if course_error_rad == 0.0 else -math.copysign(math.pi / 2, course_error_rad)), False
    x = -a_chi * course_error_rad * mass_kg * v_in_mps * math.cos(gamma_rad) / lift_n
    if abs(x) <= 1.0:
        return math.asin(x), True
    return x, False


def pitch_coefficients(thrust_n: float, lift_n: float, drag_n: float, alpha_rad: float,
                       phi_rad: float) -> tuple[float, float]:
    """(A, B) of eq. 6.11: ``A = T - D cos(alpha) + L sin(alpha)``,
    ``B = (D sin(alpha) + L cos(alpha)) cos(phi)`` (N)."""
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    return thrust_n - drag_n * ca + lift_n * sa, (drag_n * sa + lift_n * ca) * math.cos(phi_rad)


def pitch_solution(v_m_s2: float, mass_kg: float, g_m_s2: float, thrust_n: float, lift_n: float,
                   drag_n: float, alpha_rad: float, phi_rad: float) -> tuple[float, bool]:
    """Solve eq. 6.11 for theta (rad) at bank ``phi_rad``.

    Returns (theta, exact): exact (eq. 6.13) when the first inequality of 6.12 holds,
    otherwise the first-order solution about theta = 0 (0 when A = 0: the expansion has
    no theta term then).
    """
    a, b = pitch_coefficients(thrust_n, lift_n, drag_n, alpha_rad, phi_rad)
    rhs = mass_kg * (v_m_s2 + g_m_s2)
    r = math.hypot(a, b)
    if r > 0.0 and r >= abs(rhs):
        theta0 = math.atan2(b, a)                                   # eq. 6.14, see above
        return wrap_pi(math.asin(rhs / r) - theta0), True           # eq. 6.13
    if a == 0.0:
        return 0.0, False
    return (rhs - b) / a, False


def residual_6_4(phi_rad: float, inputs: FlInputs, a_chi: float) -> float:
    """Left minus right side of eq. 6.4 (rad/s), with the wrapped course error."""
    err = wrap_pi(inputs.course_rad - inputs.course_cmd_rad) - inputs.rate_term_rad
    lhs = inputs.lift_n * math.sin(phi_rad) / (inputs.mass_kg * inputs.v_in_mps * math.cos(inputs.gamma_rad))
    return lhs + a_chi * err


def residual_6_11(theta_rad: float, phi_rad: float, v_m_s2: float, inputs: FlInputs) -> float:
    """Left minus right side of eq. 6.11 divided by m (m/s^2)."""
    a, b = pitch_coefficients(inputs.thrust_n, inputs.lift_n, inputs.drag_n, inputs.alpha_rad, phi_rad)
    return (a * math.sin(theta_rad) + b * math.cos(theta_rad)) / inputs.mass_kg - inputs.g_m_s2 - v_m_s2


class FlAutopilot:
    """The two laws of chapter 6.1 with their saturations (no state of its own: the
    estimators that feed it keep theirs)."""

    def __init__(self, gains: FlGains):
        self.gains = gains

    def reset(self) -> None:
        pass

    def heading_rate_1_s(self, ground_speed_mps: float, g_m_s2: float = 9.81) -> float:
        """The rate a_chi the ground-track loop is designed for (eq. 6.3)."""
        return self.gains.a_chi

    def altitude_accel_cmd(self, inputs: FlInputs) -> float:
        """v of eq. 6.10: ``-k1 (h - h_d) - k2 V_in sin(gamma)``."""
        g = self.gains
        return -g.k1 * (inputs.alt_m - inputs.alt_cmd_m) - g.k2 * inputs.v_in_mps * math.sin(inputs.gamma_rad)

    def command(self, inputs: FlInputs, bank_override_rad: float | None = None) -> FlCommand:
        """Bank and pitch commands.

        Eq. 6.11 is solved at the measured bank ``inputs.phi_rad``. ``bank_override_rad``
        replaces the bank command of eq. 6.4 (the altitude-hold experiment of fig. 6.9
        prescribes the bank); 6.11 still takes the bank the aircraft has.
        """
        g = self.gains
        err = wrap_pi(inputs.course_rad - inputs.course_cmd_rad) - inputs.rate_term_rad
        phi_raw, phi_exact = bank_solution(g.a_chi, err, inputs.mass_kg, inputs.v_in_mps,
                                           inputs.gamma_rad, inputs.lift_n)
        phi = saturate(phi_raw, g.max_bank_rad) if bank_override_rad is None else bank_override_rad
        v = self.altitude_accel_cmd(inputs)
        theta_raw, theta_exact = pitch_solution(v, inputs.mass_kg, inputs.g_m_s2, inputs.thrust_n,
                                                inputs.lift_n, inputs.drag_n, inputs.alpha_rad, inputs.phi_rad)
        return FlCommand(phi, saturate(theta_raw, g.max_pitch_rad), phi_raw, theta_raw, phi_exact,
                         theta_exact, v)
