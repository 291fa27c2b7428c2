"""Inner-loop kernel: bit-identical to the step built from the classes, and compiled == Python.

Every comparison is exact (==): the kernel performs the same IEEE double operations in the
same order as the classes, so any difference at all is a bug (or, for the compiled one, a
compiler/libm that changed the arithmetic).
"""
import importlib
import math
from pathlib import Path

import pytest

from hil.actuation.copilot import Copilot, CopilotParams
from hil.actuation.summing import SUM_RAIL_HIGH_V, summing_stage_v
from hil.dynamics import jit, kernel
from hil.dynamics.eom import derivative_tuple
from hil.dynamics.integrate import rk4_core
from hil.dynamics.params import AEROSONDE
from hil.dynamics.trim import trim
from hil.sensors.ir import IrPairParams, ir_voltages

DT_S = 0.01
K = AEROSONDE.packed
TRIM = trim(27.88)
GAIN_V = 1.4  # FS-8 calibration Vmax - Voffset = 3.0 - 1.6 V


class Case:
    """Start state, pairs, biases, DAC voltages and wind of one closed-loop run."""

    def __init__(self, bank_cmd_deg, pitch_cmd_deg, dac_extra_v=(0.0, 0.0, 0.03, 0.0)):
        s = list(TRIM.state)
        s[9], s[11] = 0.03, -0.01  # rolling and yawing at the start: no zero shortcuts
        self.state = tuple(s)
        # 50 % above trim thrust so the banked, nose-up airframe climbs.
        self.controls = (0.0, TRIM.controls.elevator_rad, 0.0, 1.5 * TRIM.controls.thrust_n)
        self.wind = (3.0, -2.0, 0.5)
        # Pairs that differ from the FS-8's own calibration, and a bias on each.
        self.roll = IrPairParams(vmax_v=2.9, voffset_v=1.62)
        self.pitch = IrPairParams(vmax_v=3.05, voffset_v=1.58)
        self.vertical = IrPairParams()
        self.bias_v = (0.02, -0.015)
        bank_v = GAIN_V * math.sin(math.radians(bank_cmd_deg))
        pitch_v = GAIN_V * math.sin(math.radians(pitch_cmd_deg))
        e = dac_extra_v
        # (pitch+, bank+, pitch-, bank-)
        self.dac = (pitch_v + e[0], bank_v + e[1], e[2], e[3])
        self.cp_params = CopilotParams(elevator_trim_rad=TRIM.controls.elevator_rad,
                                       aileron_trim_rad=0.001)

    def ir(self):
        return kernel.pack_ir(self.roll, self.pitch, *self.bias_v)

    def kernel_args(self, n):
        return (self.state, self.controls, self.wind, K, self.ir(), self.dac,
                self.cp_params.packed, (0.0, 0.0, 0.0, 0.0), DT_S, n)


def classes_run(case, n):
    """``n`` steps the way ``World.step`` does them, from the classes. Also returns how
    often the summing stage clipped high and the aileron hit its limit."""
    copilot = Copilot(case.cp_params)
    s, c = case.state, case.controls
    pitch_p, bank_p, pitch_m, bank_m = case.dac
    sum_clips = aileron_limits = 0
    for _ in range(n):
        r, p, _v = ir_voltages(s[3], s[4], roll=case.roll, pitch=case.pitch,
                               vertical=case.vertical)
        v_roll = summing_stage_v(r + case.bias_v[0], bank_p, bank_m)
        v_pitch = summing_stage_v(p + case.bias_v[1], pitch_p, pitch_m)
        aileron, elevator = copilot.step(v_roll, v_pitch, s[9], s[10], s[11], s[3], s[4], DT_S)
        c = (aileron, elevator, c[2], c[3])
        s = rk4_core(s, c, case.wind, DT_S, 1, K)
        sum_clips += v_roll == SUM_RAIL_HIGH_V
        aileron_limits += abs(aileron) == case.cp_params.aileron_limit_rad
    loop = (copilot.roll_integral_rad_s, copilot.pitch_integral_rad_s,
            copilot.roll_error_rad, copilot.pitch_error_rad)
    return (s, c, loop), sum_clips, aileron_limits


TURN_CLIMB = Case(bank_cmd_deg=20.0, pitch_cmd_deg=10.0)
# Bank+ far beyond the curve: the summing stage clips and the aileron saturates.
SATURATED = Case(bank_cmd_deg=0.0, pitch_cmd_deg=2.0, dac_extra_v=(0.0, 2.0, 0.0, 0.0))


def test_python_kernel_equals_class_steps_turning_climbing():
    n = 2000
    want, _, _ = classes_run(TURN_CLIMB, n)
    assert kernel.inner_steps(*TURN_CLIMB.kernel_args(n)) == want
    s = want[0]
    # The case is what it claims to be (20 s): banked right, turned, climbed.
    assert math.degrees(s[3]) == pytest.approx(20.0, abs=5.0)  # loose: IR/FS-8 mismatch, bias
    assert s[5] - TURN_CLIMB.state[5] > math.radians(60.0)
    assert -s[2] - -TURN_CLIMB.state[2] > 5.0  # metres gained


def test_python_kernel_equals_class_steps_through_clipping():
    n = 150
    want, sum_clips, aileron_limits = classes_run(SATURATED, n)
    assert sum_clips > 0 and aileron_limits > 0  # the clipping branches are exercised
    assert kernel.inner_steps(*SATURATED.kernel_args(n)) == want


def test_calls_of_one_step_chain_like_one_call():
    args = list(TURN_CLIMB.kernel_args(1))
    for _ in range(50):
        args[0], args[1], args[7] = kernel.inner_steps(*args)
    assert (args[0], args[1], args[7]) == kernel.inner_steps(*TURN_CLIMB.kernel_args(50))


# Stretches of unequal length, an empty one among them.
COUNTS = (3, 17, 0, 50, 1, 29)


def steps_per_stretch(inner_steps, case, counts):
    """What one kernel call per stretch gives: the end and each stretch's (state, controls)."""
    args = list(case.kernel_args(0))
    ends = []
    for n in counts:
        args[-1] = n
        args[0], args[1], args[7] = inner_steps(*args)
        ends.append((args[0], args[1]))
    return (args[0], args[1], args[7]), ends


def test_segments_give_each_stretch_end_as_calls_per_stretch():
    np = pytest.importorskip("numpy")
    (s, c, loop), ends = steps_per_stretch(kernel.inner_steps, TURN_CLIMB, COUNTS)
    got = kernel.inner_segments(*TURN_CLIMB.kernel_args(0)[:-1], np.array(COUNTS, dtype=np.int64))
    assert got == (s, c, loop, ends)
    assert len({e[0] for e in ends}) == len(COUNTS) - 1      # only the empty stretch repeats


def test_zero_steps_return_inputs():
    a = TURN_CLIMB.kernel_args(0)
    assert kernel.inner_steps(*a) == (a[0], a[1], a[7])


def test_copilot_loop_state_round_trip():
    cp = Copilot()
    cp.loop_state = (0.1, -0.2, 0.3, -0.4)
    assert (cp.roll_integral_rad_s, cp.pitch_integral_rad_s, cp.roll_error_rad,
            cp.pitch_error_rad) == (0.1, -0.2, 0.3, -0.4)
    assert cp.loop_state == (0.1, -0.2, 0.3, -0.4)


def test_chain_discovery_reaches_every_kernel():
    names = {f.__name__ for f in jit._python_kernels(kernel.inner_steps)}
    assert {"inner_steps", "roll_pitch_v", "_pair_v", "summing_stage_v", "copilot_law",
            "_sensed_angle", "rk4_core", "_axpy", "_rk4_combine", "derivative_tuple",
            "re2b_tuple"} <= names


@pytest.fixture(scope="module")
def numba_kernels():
    """numba's compiled (inner_steps, inner_segments), whatever a run would pick (the
    C kernel, tests/dynamics/test_native.py, comes first where a C compiler is)."""
    active, steps, segments = jit._load_numba()
    if active != "numba":
        pytest.skip("numba not installed")
    return steps, segments


@pytest.mark.parametrize("case, n", [(TURN_CLIMB, 6000), (SATURATED, 150)])
def test_numba_kernel_equals_python(numba_kernels, case, n):
    steps, _ = numba_kernels
    assert steps(*case.kernel_args(n)) == kernel.inner_steps(*case.kernel_args(n))


@pytest.mark.parametrize("case", [TURN_CLIMB, SATURATED])
def test_numba_segments_equal_python(numba_kernels, case):
    import numpy as np
    counts = np.array(COUNTS, dtype=np.int64)
    _, segments = numba_kernels
    assert segments is not kernel.inner_segments
    args = case.kernel_args(0)[:-1]
    assert segments(*args, counts) == kernel.inner_segments(*args, counts)


def test_compiling_leaves_the_python_kernels_alone(numba_kernels):
    from hil.dynamics import integrate
    assert integrate.derivative_tuple is derivative_tuple
    assert type(derivative_tuple).__name__ == "function"
    assert numba_kernels[0] is not kernel.inner_steps


def test_hil_no_jit_selects_python(monkeypatch):
    monkeypatch.setenv("HIL_NO_JIT", "1")
    try:
        mod = importlib.reload(jit)
        assert mod.ACTIVE == "python"
        assert mod.inner_steps is kernel.inner_steps
    finally:
        monkeypatch.undo()
        importlib.reload(jit)


def test_the_compiled_kernel_only_for_flights_that_repay_its_loading(monkeypatch):
    for name in ("HIL_JIT", "HIL_NO_JIT"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(jit, "_loaded", None)
    from hil.dynamics import native
    # Without a C compiler: numba, from MIN_STEPS on.
    monkeypatch.setattr(native, "compiler", lambda: None)
    assert jit.kernel_for(jit.MIN_STEPS - 1) is kernel.inner_steps
    assert jit.wants_compiled(jit.MIN_STEPS) and jit.wants_compiled(None)
    # With one: the C kernel, from NATIVE_MIN_STEPS on, far sooner.
    monkeypatch.setattr(native, "compiler", lambda: ["cc"])
    assert jit.NATIVE_MIN_STEPS < jit.MIN_STEPS
    assert jit.kernel_for(jit.NATIVE_MIN_STEPS - 1) is kernel.inner_steps
    assert jit.wants_compiled(jit.NATIVE_MIN_STEPS)
    monkeypatch.setenv("HIL_JIT", "1")
    assert jit.wants_compiled(1)
    monkeypatch.setenv("HIL_NO_JIT", "1")
    assert not jit.wants_compiled(10 ** 9)
    monkeypatch.delenv("HIL_NO_JIT")
    monkeypatch.delenv("HIL_JIT")
    # Once loaded (a tool flying many runs), every flight uses it.
    loaded = object()
    monkeypatch.setattr(jit, "_loaded", ("numba", loaded, None))
    assert jit.kernel_for(1) is loaded


@pytest.mark.skipif(jit.ACTIVE == "python", reason="no compiled kernel: neither a C compiler nor numba, or HIL_NO_JIT")
def test_preloading_in_the_background_gives_the_same_kernel():
    jit.preload(None)
    assert jit.kernel_for(None) is jit.inner_steps
    assert jit.inner_steps(*TURN_CLIMB.kernel_args(100)) == kernel.inner_steps(*TURN_CLIMB.kernel_args(100))


def test_no_writable_cache_compiles_in_memory_instead_of_failing(monkeypatch):
    # A read-only install and HOME: numba cannot place its cache and raises; the bench
    # then compiles without one (docs/dynamics.md) and gets the same kernel.
    numba = pytest.importorskip("numba")
    import numpy as np
    from hil.dynamics import jit
    real = numba.njit

    def njit(*args, **kw):
        if kw.get("cache"):
            def deco(fn):
                raise RuntimeError(f"cannot cache function {fn.__name__!r}: no locator available")
            return deco
        return real(*args, **kw)
    monkeypatch.setattr(numba, "njit", njit)
    monkeypatch.delenv("HIL_NO_JIT", raising=False)
    active, compiled, segments = jit._load_numba()
    assert active == "numba"
    args = list(kernel.zero_step_args())
    args[0] = (0.0, 0.0, -992.0, 0.0, 0.0576, 0.0, 27.83, 0.0, 1.6, 0.0, 0.0, 0.0)   # level, 27.9 m/s
    args[1] = (0.0, -0.023, 0.0, 11.0)
    assert compiled(*args[:-1], 5) == kernel.inner_steps(*args[:-1], 5)     # bit for bit
    counts = np.array([2, 3], dtype=np.int64)
    assert segments(*args[:-1], counts) == kernel.inner_segments(*args[:-1], counts)
