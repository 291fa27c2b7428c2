"""Chapter 6 autopilot laws of the design: FL (eqs. 6.1-6.14) and P/PI (eqs. 6.26-6.29)."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from hil.model.autopilot_fl import (FlAutopilot, FlGains, FlInputs, bank_solution, pitch_coefficients,
                                    pitch_solution, residual_6_4, residual_6_11)
from hil.model.autopilot_pi import AltitudeHoldPI, HeadingHoldP

M, G = 13.5, 9.81
DEG = math.radians


def inputs(**kw):
    base = dict(mass_kg=M, g_m_s2=G, thrust_n=11.0, lift_n=132.5, drag_n=11.1, alpha_rad=DEG(3.3), phi_rad=0.0,
                v_in_mps=27.88, gamma_rad=0.0, course_rad=0.0, course_cmd_rad=0.0, alt_m=200.0, alt_cmd_m=200.0)
    base.update(kw)
    return FlInputs(**base)


def num(lo, hi):
    return st.floats(lo, hi, allow_subnormal=False)


def condition_6_12(inp, phi, v, a_chi):
    """Both inequalities of eq. 6.12, written out from the thesis."""
    a, b = pitch_coefficients(inp.thrust_n, inp.lift_n, inp.drag_n, inp.alpha_rad, phi)
    err = math.remainder(inp.course_rad - inp.course_cmd_rad, 2 * math.pi)
    lat = abs(inp.mass_kg * inp.v_in_mps * math.cos(inp.gamma_rad) / inp.lift_n * a_chi * err) <= 1.0
    return math.hypot(a, b) >= abs(inp.mass_kg * (v + inp.g_m_s2)), lat


@settings(max_examples=300, deadline=None)
@given(thrust=num(0.0, 40.0), lift=num(20.0, 250.0), drag=num(2.0, 40.0), alpha=num(-0.15, 0.25),
       phi=num(-1.2, 1.2), gamma=num(-0.3, 0.3), course_err=num(-3.1, 3.1), dh=num(-50.0, 50.0),
       a_chi=num(0.05, 1.0), k1=num(0.05, 2.0), k2=num(0.1, 3.0))
def test_fl_solves_6_4_and_6_11_where_6_12_holds_and_falls_back_where_not(thrust, lift, drag, alpha, phi, gamma,
                                                                            course_err, dh, a_chi, k1, k2):
    # The raw solutions are checked; 6.11 is solved at the measured bank phi.
    ap = FlAutopilot(FlGains(a_chi, k1, k2, math.pi, math.pi))
    inp = inputs(thrust_n=thrust, lift_n=lift, drag_n=drag, alpha_rad=alpha, phi_rad=phi, gamma_rad=gamma,
                 course_rad=course_err, alt_m=200.0 + dh)
    cmd = ap.command(inp)
    pitch_ok, bank_ok = condition_6_12(inp, phi, cmd.v_m_s2, a_chi)
    assert cmd.bank_exact == bank_ok and cmd.pitch_exact == pitch_ok
    if bank_ok:
        assert cmd.bank_raw_rad == cmd.bank_rad
        assert residual_6_4(cmd.bank_rad, inp, a_chi) == pytest.approx(0.0, abs=1e-9)
    else:
        # First order about phi = 0: L phi / (m V cos gamma) = -a_chi (chi - chi_d).
        lhs = lift * cmd.bank_raw_rad / (M * inp.v_in_mps * math.cos(gamma))
        assert lhs == pytest.approx(-a_chi * course_err, rel=1e-9, abs=1e-12)
    if pitch_ok:
        assert residual_6_11(cmd.pitch_raw_rad, phi, cmd.v_m_s2, inp) == pytest.approx(0.0, abs=1e-9)
    else:
        # First order about theta = 0: A theta + B = m (v + g).
        a, b = pitch_coefficients(thrust, lift, drag, alpha, phi)
        if a == 0.0:    # no theta in the expansion either: the law gives level pitch
            assert cmd.pitch_raw_rad == 0.0
            return
        if not math.isfinite(cmd.pitch_raw_rad):    # A so small the gain 1/A overflows
            assert abs(cmd.pitch_rad) == math.pi
            return
        assert a * cmd.pitch_raw_rad + b == pytest.approx(M * (cmd.v_m_s2 + G), rel=1e-9, abs=1e-9)


def test_v_is_eq_6_10():
    ap = FlAutopilot(FlGains(0.25, 0.18, 0.7))
    inp = inputs(alt_m=195.0, gamma_rad=0.05)
    assert ap.altitude_accel_cmd(inp) == pytest.approx(-0.18 * -5.0 - 0.7 * 27.88 * math.sin(0.05))


def test_theta0_for_negative_A_solves_6_11_where_the_printed_6_14_does_not():
    # A = T - D cos(alpha) + L sin(alpha) < 0: no thrust, a negative angle of attack.
    thrust, lift, drag, alpha, phi, v = 0.0, 60.0, 20.0, DEG(-8.0), 0.0, -6.0
    a, b = pitch_coefficients(thrust, lift, drag, alpha, phi)
    assert a < 0
    theta, exact = pitch_solution(v, M, G, thrust, lift, drag, alpha, phi)
    assert exact
    inp = inputs(thrust_n=thrust, lift_n=lift, drag_n=drag, alpha_rad=alpha)
    assert residual_6_11(theta, phi, v, inp) == pytest.approx(0.0, abs=1e-9)
    # Eq. 6.14 as printed (and Appendix B): theta0 = asin(B / R) + pi.
    r = math.hypot(a, b)
    printed = math.asin(M * (v + G) / r) - (math.asin(b / r) + math.pi)
    assert abs(residual_6_11(printed, phi, v, inp)) > 1.0


def test_6_11_takes_the_measured_bank_not_the_commanded_one():
    # Trim-like forces (T 11.0 N, L 132.5 N, D 11.1 N, alpha 3.3 deg), wings level now,
    # a course error that commands about 40 deg of bank, and 3 m too high with k1 = 0.1:
    # v = -0.3 m/s^2 (eq. 6.10), m (v + g) = 13.5 * 9.51 = 128.385 N.
    # Eq. 6.11 at the measured phi = 0 (worked by hand):
    #   A = 11.0 - 11.1 cos(3.3 deg) + 132.5 sin(3.3 deg) = 11.0 - 11.0816 + 7.6272 = 7.5456 N
    #   B = 11.1 sin(3.3 deg) + 132.5 cos(3.3 deg)        = 0.6390 + 132.2803   = 132.9193 N
    #   R = 133.133 N >= 128.385 N: the exact branch (6.13), with sin(1.30) = 0.96356,
    #   asin(128.385 / 133.133) = asin(0.96433) = 1.30 + (0.96433 - 0.96356) / cos(1.30) = 1.3029,
    #   atan2(B, A) = pi/2 - atan(7.5456 / 132.9193) = 1.5708 - 0.0567 = 1.5141,
    #   theta = 1.3029 - 1.5141 = -0.2112 rad (-12.1 deg).
    # At the commanded 40 deg, B cos(40 deg) = 101.8 N and R = 102.1 N < 128.385 N: the
    # first-order branch, (128.385 - 101.8) / 7.545 = 3.5 rad, saturated at +20 deg.
    ap = FlAutopilot(FlGains(0.25, 0.1, 0.7, DEG(45), DEG(20)))
    cmd = ap.command(inputs(course_cmd_rad=0.905, alt_m=203.0))
    assert cmd.bank_rad == pytest.approx(DEG(40.0), abs=DEG(0.5))      # sin(phi) = 0.25 * 0.905 * 13.5 * 27.88 / 132.5
    assert cmd.v_m_s2 == pytest.approx(-0.3, abs=1e-12)
    assert cmd.pitch_exact
    assert cmd.pitch_raw_rad == pytest.approx(-0.2112, abs=3e-4)     # the hand value, to its 4 digits
    assert cmd.pitch_rad == cmd.pitch_raw_rad                      # inside the 20 deg limit


def test_saturation_and_bank_fallback_beyond_90_deg():
    ap = FlAutopilot(FlGains(1.0, 0.18, 0.7, DEG(45), DEG(20)))
    cmd = ap.command(inputs(course_rad=DEG(-170), alt_m=100.0))
    assert not cmd.bank_exact and cmd.bank_raw_rad > math.pi / 2
    assert cmd.bank_rad == pytest.approx(DEG(45)) and abs(cmd.pitch_rad) <= DEG(20) + 1e-15
    phi, exact = bank_solution(0.25, DEG(10), M, 27.88, 0.0, 132.5)
    assert exact and phi == pytest.approx(math.asin(-0.25 * DEG(10) * M * 27.88 / 132.5))


def test_p_heading_hold_wraps_the_error_and_saturates():
    hold = HeadingHoldP(1.5, DEG(45))
    assert hold.bank_rad(DEG(10), DEG(0)) == pytest.approx(1.5 * DEG(10))
    # 350 deg desired, 10 deg flown: the short way round is -20 deg.
    assert hold.bank_rad(DEG(350), DEG(10)) == pytest.approx(1.5 * DEG(-20))
    assert hold.bank_rad(DEG(100), DEG(0)) == pytest.approx(DEG(45))


def test_pi_altitude_hold_integrates_by_the_trapezoid_rule():
    hold = AltitudeHoldPI(0.025, 0.003, DEG(20))
    assert hold.pitch_rad(0.0, 990.0, 992.0) == pytest.approx(0.025 * 2.0)
    # error 2 m then 4 m over 1 s: integral (2 + 4) / 2 = 3 m s
    assert hold.pitch_rad(1.0, 988.0, 992.0) == pytest.approx(0.025 * 4.0 + 0.003 * 3.0)
    assert hold.pitch_rad(2.0, 500.0, 992.0) == pytest.approx(DEG(20))


def test_level_trim_is_the_edge_of_6_12():
    # With alpha, L and D taken as measured (independent of theta), the left side of 6.11
    # is largest at theta* = atan(A / B): where it meets m g in trimmed level flight. A
    # descent request has an exact solution below theta*, a climb request none (the
    # first-order branch, gain 1/A). docs/design.md: why the FL pitch law chatters.
    thrust, lift, drag, alpha = 11.03, 132.5, 11.1, DEG(3.3)
    a, b = pitch_coefficients(thrust, lift, drag, alpha, 0.0)
    theta_star = math.atan2(a, b)
    assert math.hypot(a, b) == pytest.approx(M * G, rel=0.01)   # R is within 1 % of the weight
    down, exact_down = pitch_solution(-0.2, M, G, thrust, lift, drag, alpha, 0.0)
    up, exact_up = pitch_solution(+0.2, M, G, thrust, lift, drag, alpha, 0.0)
    assert exact_down and down < theta_star
    assert not exact_up and up == pytest.approx((M * (0.2 + G) - b) / a)
    assert up - theta_star > math.radians(10)     # 0.2 m/s^2 asked for: over 10 deg above trim


def test_at_trim_R_exceeds_m_g_by_the_elevator_lift_the_design_leaves_out():
    # In steady level flight the thrust and aerodynamic forces balance the weight, so the
    # force 6.11 rotates has size R = m g exactly when L and D are the true forces; the
    # design's L leaves out the elevator term (C_L_de de q S, eq. 3.9), so its R exceeds
    # m g by -C_L_de de q S, which makes trim the edge of 6.12 (docs/design.md).
    from hil.dynamics.params import AEROSONDE as p
    from hil.dynamics.trim import trim
    from hil.model.aero import DesignAirframe
    t = trim(27.88)
    alpha, de = DEG(t.alpha_deg), DEG(t.elevator_deg)
    lift, drag = DesignAirframe().lift_drag_n(27.88, alpha)
    elevator_lift = p.half_rho_s * 27.88 ** 2 * p.c_lift_de_per_rad * de
    mg = p.mass_kg * p.gravity_m_s2
    r_design = math.hypot(*pitch_coefficients(t.thrust_n, lift, drag, alpha, 0.0))
    r_true = math.hypot(*pitch_coefficients(t.thrust_n, lift + elevator_lift, drag, alpha, 0.0))
    # 0.02 N: the drag's elevator term (C_D_de de q S = 0.07 N, seen through A / R = 6 %)
    # and the trim residual.
    assert r_true == pytest.approx(mg, abs=0.02)
    assert r_design - mg == pytest.approx(-elevator_lift, abs=0.02)
    assert -elevator_lift == pytest.approx(0.71, abs=0.01)     # 0.5 1.121 27.88^2 0.55 0.13 1.31 deg
