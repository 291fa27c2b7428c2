"""Flat-earth nonlinear 6-DOF equations of motion (thesis ch. 3, eqs. 3.1-3.19).

Conventions (Stevens & Lewis): NED earth axes, body axes x forward / y right wing /
z down, 3-2-1 Euler angles. ``Re2b`` (eq. 2.7) maps NED components to body components,
so body -> NED uses its transpose; ``Rb2w`` (eq. 2.8) maps body to wind axes, so the
wind-axis forces ``[-D, +Y, -L]`` and moments (eq. 3.13) go to body axes with its
transpose. See ``docs/dynamics.md`` for where this differs from the Appendix B MATLAB.

The kernels (:func:`derivative_tuple`, :func:`aero_tuple`) take and return plain float
tuples and use only the ``math`` module, so they are cheap in CPython and could be
compiled by numba unchanged. The parameters come as ``AircraftParams.packed``.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from hil.dynamics.params import AEROSONDE, AircraftParams

_sin = math.sin
_cos = math.cos
_atan2 = math.atan2
_asin = math.asin
_sqrt = math.sqrt


class State(NamedTuple):
    """The 12 states of eq. 3.6, in the order the integrator uses."""

    n_m: float
    e_m: float
    d_m: float
    phi_rad: float
    theta_rad: float
    psi_rad: float
    u_mps: float  # inertial velocity along body x
    v_mps: float
    w_mps: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float


class Controls(NamedTuple):
    """Inputs of the model: surface deflections (trailing edge down / right positive as
    the Aerosonde derivatives define them) and thrust along body x."""

    aileron_rad: float
    elevator_rad: float
    rudder_rad: float
    thrust_n: float


class AeroForces(NamedTuple):
    """Aerodynamic forces and moments at one state."""

    drag_n: float  # wind axes, along -x_w
    side_n: float  # wind axes, along +y_w
    lift_n: float  # wind axes, along -z_w
    fx_n: float  # body axes
    fy_n: float
    fz_n: float
    l_nm: float  # body-axis rolling moment
    m_nm: float
    n_nm: float


class Outputs(NamedTuple):
    """Derived outputs of eqs. 3.17-3.19."""

    airspeed_mps: float
    alpha_rad: float
    beta_rad: float
    altitude_m: float  # -D: height above the NED origin
    vn_mps: float  # ground (inertial) velocity, NED
    ve_mps: float
    vd_mps: float
    ground_speed_mps: float  # horizontal
    course_rad: float  # atan2(Ve, Vn), in (-pi, pi]
    flight_path_rad: float  # gamma, positive climbing
    dynamic_pressure_pa: float


def re2b_tuple(phi, theta, psi):
    """Elements r11, r12, ..., r33 of Re2b (eq. 2.7), NED -> body, row by row."""
    sph = _sin(phi)
    cph = _cos(phi)
    sth = _sin(theta)
    cth = _cos(theta)
    sps = _sin(psi)
    cps = _cos(psi)
    sphsth = sph * sth
    cphsth = cph * sth
    return (cth * cps, cth * sps, -sth,
            sphsth * cps - cph * sps, sphsth * sps + cph * cps, sph * cth,
            cphsth * cps + sph * sps, cphsth * sps - sph * cps, cph * cth)


def derivative_tuple(s, c, w, k):
    """Right-hand side of the 12 state equations (eqs. 3.1-3.16).

    ``s``: 12 states (see :class:`State`), ``c``: (aileron, elevator, rudder rad,
    thrust N), ``w``: wind N/E/D (m/s), ``k``: ``AircraftParams.packed``.
    Returns the 12 time derivatives as a tuple. Airspeed must be > 0 and |theta| < 90 deg.
    The force model is written inline rather than in a helper: this runs four times per
    RK4 step and a call per stage costs about a sixth of the step.
    """
    (_n, _e, _d, phi, theta, psi, u, v, ww, p, q, r) = s
    da, de, dr, thrust = c
    wn, we, wd = w
    (mass, g, half_rho_s, span, chord, k_induced,
     c1, c2, c3, c4, c5, c6, c7, c8, c9,
     cl0, cla, clde, clq,
     cd0, cl_min_drag, cdde, cdda, cddr,
     cyb, cyda, cydr, cyp, cyr,
     cm0, cma, cmde, cmq,
     clb, clda, cldr, clp, clr,
     cnb, cnda, cndr, cnp, cnr) = k
    (r11, r12, r13, r21, r22, r23, r31, r32, r33) = re2b_tuple(phi, theta, psi)
    # Velocity relative to the air mass, airspeed and aerodynamic angles (eqs. 3.17-3.19).
    ur = u - (r11 * wn + r12 * we + r13 * wd)
    vr = v - (r21 * wn + r22 * we + r23 * wd)
    wr = ww - (r31 * wn + r32 * we + r33 * wd)
    uw = _sqrt(ur * ur + wr * wr)
    vt = _sqrt(uw * uw + vr * vr)
    alpha = _atan2(wr, ur)
    sb = vr / vt
    beta = _asin(sb)
    cb = uw / vt
    if uw > 0.0:
        ca = ur / uw
        sa = wr / uw
    else:
        ca = 1.0
        sa = 0.0
    # Coefficient build-up, eqs. 3.9-3.11 and 3.14-3.16.
    qbar_s = half_rho_s * vt * vt
    hb = 0.5 * span / vt
    hc = 0.5 * chord / vt
    c_lift = cl0 + cla * alpha + clde * de + hc * clq * q
    dcl = c_lift - cl_min_drag
    c_drag = cd0 + dcl * dcl * k_induced + cdde * de + cdda * da + cddr * dr
    c_side = cyb * beta + cydr * dr + cyda * da + hb * (cyp * p + cyr * r)
    c_roll = clb * beta + clda * da + cldr * dr + hb * (clp * p + clr * r)
    c_pitch = cm0 + cma * alpha + cmde * de + hc * cmq * q
    c_yaw = cnb * beta + cnda * da + cndr * dr + hb * (cnp * p + cnr * r)
    drag = qbar_s * c_drag
    side = qbar_s * c_side
    lift = qbar_s * c_lift
    lw = qbar_s * span * c_roll
    mw = qbar_s * chord * c_pitch
    nw = qbar_s * span * c_yaw
    # Wind axes -> body with Rb2w^T: forces [-D, +Y, -L] (eq. 3.8), moments (eq. 3.13).
    cacb = ca * cb
    casb = ca * sb
    sacb = sa * cb
    sasb = sa * sb
    fx = -drag * cacb - side * casb + lift * sa
    fy = -drag * sb + side * cb
    fz = -drag * sacb - side * sasb - lift * ca
    l_b = cacb * lw - casb * mw - sa * nw
    m_b = sb * lw + cb * mw
    n_b = sacb * lw - sasb * mw + ca * nw
    # Eq. 3.4: (aero + thrust) / m + Re2b [0 0 g] - omega x V.
    inv_m = 1.0 / mass
    udot = (fx + thrust) * inv_m + r13 * g + r * v - q * ww
    vdot = fy * inv_m + r23 * g + p * ww - r * u
    wdot = fz * inv_m + r33 * g + q * u - p * v
    # Eq. 3.3 (inertia matrix with -Jxz off the diagonal).
    pdot = (c1 * r + c2 * p) * q + c3 * l_b + c4 * n_b
    qdot = c5 * p * r - c6 * (p * p - r * r) + c7 * m_b
    rdot = (c8 * p - c2 * r) * q + c4 * l_b + c9 * n_b
    # Eq. 3.2; r23 = sin(phi)cos(theta), r33 = cos(phi)cos(theta), r13 = -sin(theta).
    inv_cth2 = 1.0 / (r23 * r23 + r33 * r33)
    qs_rc_cth = q * r23 + r * r33  # (Q sin phi + R cos phi) cos theta
    phidot = p - r13 * qs_rc_cth * inv_cth2
    psidot = qs_rc_cth * inv_cth2
    thetadot = (q * r33 - r * r23) * _sqrt(inv_cth2)
    # Eq. 3.1 with Re2b^T (body -> NED).
    ndot = r11 * u + r21 * v + r31 * ww
    edot = r12 * u + r22 * v + r32 * ww
    ddot = r13 * u + r23 * v + r33 * ww
    return (ndot, edot, ddot, phidot, thetadot, psidot, udot, vdot, wdot, pdot, qdot, rdot)


def _check_len(name, seq, n):
    try:
        size = len(seq)
    except TypeError:
        raise TypeError(f"{name} must be a sequence of {n} floats, got {type(seq).__name__}") from None
    if size != n:
        raise ValueError(f"{name} must have {n} elements, got {size}")


def _air_relative(state, wind_ned_mps):
    (r11, r12, r13, r21, r22, r23, r31, r32, r33) = re2b_tuple(
        float(state[3]), float(state[4]), float(state[5]))
    wn, we, wd = (float(x) for x in wind_ned_mps)
    return (float(state[6]) - (r11 * wn + r12 * we + r13 * wd),
            float(state[7]) - (r21 * wn + r22 * we + r23 * wd),
            float(state[8]) - (r31 * wn + r32 * we + r33 * wd))


def derivative(state, controls, wind_ned_mps=(0.0, 0.0, 0.0), params: AircraftParams = AEROSONDE) -> State:
    """Time derivative of the state (eqs. 3.1-3.4), with input checks.

    Parameters
    ----------
    state : 12 floats (see :class:`State`)
    controls : (aileron rad, elevator rad, rudder rad, thrust N)
    wind_ned_mps : wind velocity N, E, D (m/s)
    params : airframe data

    Returns
    -------
    State holding the derivatives (m/s, rad/s, m/s^2, rad/s^2).
    """
    _check_len("state", state, 12)
    _check_len("controls", controls, 4)
    _check_len("wind_ned_mps", wind_ned_mps, 3)
    return State(*derivative_tuple(tuple(map(float, state)), tuple(map(float, controls)),
                                   tuple(map(float, wind_ned_mps)), params.packed))


def aero_forces(state, controls, wind_ned_mps=(0.0, 0.0, 0.0), params: AircraftParams = AEROSONDE) -> AeroForces:
    """Aerodynamic forces (N) and moments (N m) at a state; see :class:`AeroForces`.

    Recovered from :func:`derivative` by solving eqs. 3.3-3.4 for the applied force and
    moment (m (Vdot - g_b + omega x V) - T, J omegadot + omega x J omega), so the force
    model has a single definition, the one the integrator uses.
    """
    d = derivative(state, controls, wind_ned_mps, params)
    (_n, _e, _d, phi, theta, psi, u, v, w, p, q, r) = (float(x) for x in state)
    thrust = float(controls[3])
    mass, g = params.mass_kg, params.gravity_m_s2
    (_r11, _r12, r13, _r21, _r22, r23, _r31, _r32, r33) = re2b_tuple(phi, theta, psi)
    fx = mass * (d.u_mps - r13 * g - r * v + q * w) - thrust
    fy = mass * (d.v_mps - r23 * g - p * w + r * u)
    fz = mass * (d.w_mps - r33 * g - q * u + p * v)
    jx, jy, jz, jxz = params.jx_kg_m2, params.jy_kg_m2, params.jz_kg_m2, params.jxz_kg_m2
    hx, hy, hz = jx * p - jxz * r, jy * q, jz * r - jxz * p  # J omega
    pd, qd, rd = d.p_rad_s, d.q_rad_s, d.r_rad_s
    l_b = jx * pd - jxz * rd + q * hz - r * hy
    m_b = jy * qd + r * hx - p * hz
    n_b = jz * rd - jxz * pd + p * hy - q * hx
    ur, vr, wr = _air_relative(state, wind_ned_mps)
    vt = _sqrt(ur * ur + vr * vr + wr * wr)
    # [-D, Y, -L] = Rb2w [fx, fy, fz]; the rows of Rb2w are the wind axes in body axes.
    drag = -(ur * fx + vr * fy + wr * fz) / vt
    uw = _sqrt(ur * ur + wr * wr)
    ca, sa = ur / uw, wr / uw
    cb, sb = uw / vt, vr / vt
    side = -ca * sb * fx + cb * fy - sa * sb * fz
    lift = sa * fx - ca * fz
    return AeroForces(drag, side, lift, fx, fy, fz, l_b, m_b, n_b)


def outputs(state, wind_ned_mps=(0.0, 0.0, 0.0), params: AircraftParams = AEROSONDE) -> Outputs:
    """Derived outputs (eqs. 3.17-3.19) of a state in a wind; see :class:`Outputs`."""
    _check_len("state", state, 12)
    _check_len("wind_ned_mps", wind_ned_mps, 3)
    return outputs_tuple(tuple(map(float, state)), tuple(map(float, wind_ned_mps)), params.rho_kg_m3)


def outputs_tuple(s, w, rho_kg_m3: float) -> Outputs:
    """:func:`outputs` of a state ``s`` (12 floats) in a wind ``w`` (3 floats) and air
    of density ``rho_kg_m3``, without the input checks: the loop calls it at every
    stretch of physics steps."""
    (r11, r12, r13, r21, r22, r23, r31, r32, r33) = re2b_tuple(s[3], s[4], s[5])
    wn, we, wd = w
    u, v, ww = s[6], s[7], s[8]
    # The air-relative velocity (as _air_relative), then the ground velocity, with the
    # same rotation.
    ur = u - (r11 * wn + r12 * we + r13 * wd)
    vr = v - (r21 * wn + r22 * we + r23 * wd)
    wr = ww - (r31 * wn + r32 * we + r33 * wd)
    vt = _sqrt(ur * ur + vr * vr + wr * wr)
    dn = r11 * u + r21 * v + r31 * ww
    de = r12 * u + r22 * v + r32 * ww
    dd = r13 * u + r23 * v + r33 * ww
    ground = _sqrt(dn * dn + de * de)
    return Outputs(vt, _atan2(wr, ur), _asin(vr / vt) if vt > 0.0 else 0.0, -s[2],
                   dn, de, dd, ground, _atan2(de, dn), _atan2(-dd, ground),
                   0.5 * rho_kg_m3 * vt * vt)
