"""The closed inner loop as one plain-float kernel: IR pairs, summing stage, FS-8 co-pilot
and the 6-DOF, ``n`` physics steps per call.

One step does what the classes do, in the same order and with the same arithmetic, so
the results are bit-identical: roll and pitch pair voltages of the current attitude
(eq. 4.1, clipped to the rails) plus the per-pair bias, the summing stage per axis
(eq. 4.2, clipped), :func:`~hil.actuation.copilot.copilot_law` (aileron, elevator and
the integrators), then one RK4 step of :func:`~hil.dynamics.integrate.rk4_core` with the
new surfaces. Rudder and thrust pass through; DAC voltages, wind and biases are held
over the ``n`` steps.

:func:`inner_steps` calls only kernels of other modules, so it can be compiled with
them (see :mod:`hil.dynamics.jit`, which also picks the compiled or the Python one).
hil/dynamics/kernel.c is the same chain written in C, operation for operation: a change
to any of these kernels is made there too (tests/dynamics/test_native.py holds the two
equal, bit for bit).

Tuple layouts
-------------
``ir``  : (roll_vmax_v, roll_voffset_v, roll_bias_v, pitch_vmax_v, pitch_voffset_v,
          pitch_bias_v), see :func:`pack_ir`
``dac`` : (pitch+, bank+, pitch-, bank-) DAC outputs (V), as ``World.dac_outputs_v``
``cp``  : :attr:`hil.actuation.copilot.CopilotParams.packed`
``loop``: :attr:`hil.actuation.copilot.Copilot.loop_state`
"""
from __future__ import annotations

from hil.actuation.copilot import Copilot, CopilotParams, copilot_law
from hil.actuation.summing import summing_stage_v
from hil.dynamics.integrate import rk4_core
from hil.dynamics.params import AEROSONDE
from hil.sensors.ir import IrPairParams, roll_pitch_v


def pack_ir(roll, pitch, roll_bias_v: float = 0.0, pitch_bias_v: float = 0.0) -> tuple:
    """The ``ir`` tuple of :func:`inner_steps` from the roll and pitch
    :class:`~hil.sensors.ir.IrPairParams` and the biases (V) added to their outputs."""
    return (float(roll.vmax_v), float(roll.voffset_v), float(roll_bias_v),
            float(pitch.vmax_v), float(pitch.voffset_v), float(pitch_bias_v))


def zero_step_args() -> tuple:
    """Arguments of :func:`inner_steps` of the types and lengths a run passes, for zero
    steps (a compiled kernel is warmed up and checked with them)."""
    cp = Copilot(CopilotParams())
    return ((0.0,) * 12, (0.0,) * 4, (0.0,) * 3, AEROSONDE.packed,
            pack_ir(IrPairParams(), IrPairParams()), (0.0,) * 4, cp.params.packed,
            cp.loop_state, 0.01, 0)


def inner_steps(s, c, w, k, ir, dac, cp, loop, dt, n):
    """``n`` closed-loop physics steps of ``dt`` seconds.

    Parameters
    ----------
    s : 12 floats, state (order of :class:`~hil.dynamics.eom.State`)
    c : (aileron rad, elevator rad, rudder rad, thrust N); the copilot replaces the first
        two every step
    w : wind N, E, D (m/s)
    k : ``AircraftParams.packed``
    ir, dac, cp, loop : see the module docstring
    dt : step (s); n : number of steps (int >= 0)

    Returns
    -------
    (state, controls, loop) after the last step, plain tuples. No input checks.
    """
    roll_vmax, roll_voffset, roll_bias, pitch_vmax, pitch_voffset, pitch_bias = ir
    pitch_plus, bank_plus, pitch_minus, bank_minus = dac
    _da, _de, rudder, thrust = c
    for _ in range(n):
        roll_ir, pitch_ir = roll_pitch_v(s[3], s[4], roll_vmax, roll_voffset,
                                         pitch_vmax, pitch_voffset)
        v_roll = summing_stage_v(roll_ir + roll_bias, bank_plus, bank_minus)
        v_pitch = summing_stage_v(pitch_ir + pitch_bias, pitch_plus, pitch_minus)
        aileron, elevator, loop = copilot_law(cp, loop, v_roll, v_pitch, s[9], s[10], s[11],
                                              s[3], s[4], dt)
        c = (aileron, elevator, rudder, thrust)
        s = rk4_core(s, c, w, dt, 1, k)
    return s, c, loop


def inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts):
    """:func:`inner_steps` over several stretches in one call, with the state and the
    controls at the end of each: ``counts[i]`` steps in stretch ``i`` (a 1-D int64
    array). The same bits as one :func:`inner_steps` call per stretch.

    Returns
    -------
    (state, controls, loop) after the last stretch, and a list of (state, controls) at
    the end of each stretch.
    """
    ends = []
    for n in counts:
        s, c, loop = inner_steps(s, c, w, k, ir, dac, cp, loop, dt, n)
        ends.append((s, c))
    return s, c, loop, ends
