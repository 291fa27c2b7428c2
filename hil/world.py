"""The simulated world the board flies in: airframe, wind, sensors and the co-pilot.

Everything physical on the host side lives here, behind a small surface the loop uses:
the analog voltages the board's ADC sees, the truth the GPS receiver reports, and one
physics step that closes the inner loop (IR pair + DAC bias -> summing stage -> FS-8
co-pilot -> control surfaces -> 6-DOF).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hil import compose
from hil.actuation.copilot import Copilot
from hil.actuation.dac7512 import Dac7512Decoder
from hil.dynamics import jit
from hil.dynamics.eom import outputs_tuple, re2b_tuple
from hil.dynamics.kernel import pack_ir
from hil.dynamics.params import AEROSONDE
from hil.dynamics.trim import trim
from hil.sensors.ir import IrPairParams, ir_voltages
from hil.sensors.pressure import A0_REF_V, pressure_sensor_v, static_pressure_sensor_v
from hil.world_setup import WorldSetup


class World:
    """Aircraft state and the analog chain around the board.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
        The bench configuration (scenario start, wind, ir, copilot, aircraft).
    rng : numpy.random.Generator or None
        Noise on the ADC samples.
    n_steps : int or None
        Physics steps the flight will take, to choose the kernel
        (:func:`hil.dynamics.jit.kernel_for`).
    """

    def __init__(self, cfg, rng=None, n_steps: int | None = None):
        ws: WorldSetup = compose.world_setup(cfg)
        self.setup = ws
        # The compiled kernel only for a flight long enough to earn its loading back.
        self._kernels = jit.kernels_for(n_steps)        # (steps, segments)
        self.rng = rng
        self.params = AEROSONDE
        self._packed = self.params.packed
        self.trim = trim(ws.start_airspeed_mps, altitude_m=ws.start_alt_msl_m, params=self.params)
        if ws.start_trimmed:
            alpha = math.radians(self.trim.alpha_deg)
            theta = math.radians(self.trim.theta_deg)
            elevator = math.radians(self.trim.elevator_deg)
        else:
            # Level attitude, airspeed along the body x axis, surfaces at zero.
            alpha = theta = elevator = 0.0
        v = ws.start_airspeed_mps
        psi = math.radians(ws.start_heading_deg)
        # The NED origin sits on the ellipsoid at the origin's lat/lon, so D = -h, and
        # h (ellipsoid) = MSL altitude + geoid separation.
        h_m = ws.start_alt_msl_m + self.geoid_sep_m
        self.wind_ned_mps = compose.wind_ned_mps(cfg)
        # The start airspeed is relative to the air: the body velocity over ground adds
        # the wind (a tail wind as fast as the aircraft would leave it no airspeed).
        u, w = v * math.cos(alpha), v * math.sin(alpha)
        v_side = 0.0
        if any(self.wind_ned_mps):
            r = re2b_tuple(0.0, theta, psi)
            wn, we, wd = self.wind_ned_mps
            u += r[0] * wn + r[1] * we + r[2] * wd
            v_side += r[3] * wn + r[4] * we + r[5] * wd
            w += r[6] * wn + r[7] * we + r[8] * wd
        # Plain floats throughout: the compiled kernel takes no ints.
        self.state = tuple(map(float, (
            ws.start_north_m, ws.start_east_m, -h_m, 0.0, theta, psi, u, v_side, w, 0.0, 0.0, 0.0)))
        thrust = self.trim.thrust_n if ws.thrust_n is None else ws.thrust_n
        self.controls = (0.0, elevator, 0.0, float(thrust))
        self.ir = IrChain(compose.ir_pairs(cfg), ws.ir_noise_v)
        self.copilot = Copilot(compose.copilot_params(cfg, elevator_trim_rad=math.radians(self.trim.elevator_deg)))
        self._cp_packed = self.copilot.params.packed
        self.dac = Dac7512Decoder()
        #: Where commands come from when the board gives no DAC frames (telemetry mode).
        self.dac_override_v: tuple[float, float, float, float] | None = None
        # outputs() with the state and wind they were computed for.
        self._outputs: tuple[Any, Any, Any] = (None, None, None)
        # Zero steps: loads (or compiles) the kernel now, not inside the timed loop.
        self.step(0.01, 0)

    # -- what the board sees -------------------------------------------------------------
    @property
    def geoid_sep_m(self) -> float:
        """Geoid height above the ellipsoid (m)."""
        return self.setup.geoid_sep_m

    def ir_pair_voltages(self) -> tuple[float, float, float]:
        """Roll, pitch and vertical IR pair outputs (V) at the current attitude."""
        return self.ir.voltages(self.state[3], self.state[4])

    def set_ir_faults(self, bias_v=(0.0, 0.0, 0.0), vmax_by_pair=None, noise_v=None) -> None:
        """Fault injection on the IR pairs (:meth:`IrChain.set_faults`)."""
        self.ir.set_faults(bias_v, vmax_by_pair, noise_v)

    def pressure_v(self) -> float:
        """A0 (V): the pressure sensor chosen in ``[pressure]`` (airspeed or static), within
        the 2.5 V reference the ADC converts A0 against."""
        ws = self.setup
        if ws.pressure_sensor is None:
            return 0.0
        if ws.pressure_sensor == "airspeed":
            v = pressure_sensor_v(self.outputs().dynamic_pressure_pa)
        else:
            v = static_pressure_sensor_v(self.alt_msl_m())
        if ws.pressure_noise_v and self.rng is not None:
            v += float(self.rng.normal(0.0, ws.pressure_noise_v))
        return min(max(v, 0.0), A0_REF_V)

    def adc_voltages(self) -> tuple[float, float, float, float]:
        """A0..A3 pin voltages (V): pressure sensor, roll, pitch, vertical IR pairs."""
        roll_v, pitch_v, vert_v = self.ir_pair_voltages()
        sigma = self.ir.noise_v
        if any(sigma) and self.rng is not None:
            # Noise reaches the ADC samples (and so the telemetry) only: the FS-8 filters
            # its own inputs, and the inner loop stays deterministic without it.
            n = self.rng.normal(0.0, 1.0, 3)
            roll_v += sigma[0] * n[0]
            pitch_v += sigma[1] * n[1]
            vert_v += sigma[2] * n[2]
        return self.pressure_v(), roll_v, pitch_v, vert_v

    # -- the inner loop and the airframe ---------------------------------------------------
    def dac_outputs_v(self) -> tuple[float, float, float, float]:
        """pitch+, bank+, pitch-, bank- DAC outputs (V)."""
        if self.dac_override_v is not None:
            return self.dac_override_v
        v = self.dac.volts   # indexed by SYNC line P5.4..P5.7: pitch+, bank+, pitch-, bank-
        return v[0], v[1], v[2], v[3]

    def set_stick_demand(self, roll_rad: float, pitch_rad: float) -> None:
        """The safety pilot's sticks through the FS-8's receiver: the bank and pitch (rad)
        the FS-8 holds from the next step on (0, 0: sticks centred)."""
        p = dataclasses.replace(self.copilot.params, roll_demand_rad=float(roll_rad),
                                pitch_demand_rad=float(pitch_rad))
        self._cp_packed = p.packed

    def step(self, dt_s: float, n_steps: int = 1) -> None:
        """``n_steps`` physics steps of ``dt_s`` with the DAC outputs held: summing stage,
        co-pilot, then RK4 with forces in every stage.

        The whole chain runs in one compiled kernel (the C kernel, or numba's where there is
        no C compiler), bit-identical to the plain-Python classes; see docs/dynamics.md.
        """
        cop = self.copilot
        self.state, self.controls, cop.loop_state = self._kernels[0](
            self.state, self.controls, self.wind_ned_mps, self._packed, self.ir.packed,
            self.dac_outputs_v(), self._cp_packed, cop.loop_state, dt_s, n_steps)

    def step_stretches(self, dt_s: float, counts) -> list:
        """:meth:`step` over stretches of ``counts[i]`` steps each, in one kernel call:
        the same bits as one :meth:`step` per stretch. Returns the (state, controls) at
        the end of each stretch; the world is left at the end of the last."""
        cop = self.copilot
        self.state, self.controls, cop.loop_state, ends = self._kernels[1](
            self.state, self.controls, self.wind_ned_mps, self._packed, self.ir.packed,
            self.dac_outputs_v(), self._cp_packed, cop.loop_state, dt_s,
            np.asarray(counts, dtype=np.int64))
        return ends

    # -- truth for the GPS receiver and the logs -----------------------------------------
    def alt_msl_m(self) -> float:
        return -self.state[2] - self.geoid_sep_m

    def outputs(self):
        """Airspeed, angles of attack and sideslip, ground velocity... of the current state
        (:func:`hil.dynamics.eom.outputs`), computed once per state and wind."""
        of, wind, out = self._outputs
        if of is not self.state or wind is not self.wind_ned_mps:
            out = outputs_tuple(self.state, self.wind_ned_mps, self.params.rho_kg_m3)
            self._outputs = (self.state, self.wind_ned_mps, out)
        return out

    def commanded_angles_deg(self, vmax_v: float, voffset_v: float) -> tuple[float, float]:
        """Pitch and bank commands (deg) the DAC outputs stand for, by inverting eq. 4.4
        with the firmware's Vmax and Voffset."""
        pitch_p, bank_p, pitch_m, bank_m = self.dac_outputs_v()
        span = vmax_v - voffset_v

        def angle(v):
            x = v / span
            return math.degrees(math.asin(max(-1.0, min(1.0, x))))
        return angle(pitch_p - pitch_m), angle(bank_p - bank_m)


class IrChain:
    """The three IR pairs (thesis eq. 4.1) as the world drives them: their nominal
    parameters, the faults in force (a bias added to each output, another Vmax for some
    pairs, the noise on what the ADC samples) and the kernel's packed roll and pitch pairs.

    Parameters
    ----------
    nominal : tuple of IrPairParams
        Roll, pitch and vertical pairs of ``[ir]``.
    noise_v : float
        ``[ir] noise_v`` (V, standard deviation) on each pair.
    """

    def __init__(self, nominal: tuple, noise_v: float):
        self.nominal = nominal
        self.set_faults(noise_v=[noise_v] * 3)

    def set_faults(self, bias_v=(0.0, 0.0, 0.0), vmax_by_pair=None, noise_v=None) -> None:
        """A bias (V) added to the roll, pitch and vertical pairs, another Vmax for the
        pairs named (the others back to nominal), the noise (standard deviation, V) on
        what the ADC samples (None: as it was)."""
        pairs = dict(zip(("roll", "pitch", "vertical"), self.nominal))
        for name, vmax_v in (vmax_by_pair or {}).items():
            pairs[name] = IrPairParams(vmax_v=vmax_v, voffset_v=pairs[name].voffset_v)
        self.roll, self.pitch, self.vertical = pairs["roll"], pairs["pitch"], pairs["vertical"]
        self.bias_v = [float(b) for b in bias_v]
        if noise_v is not None:
            self.noise_v = list(noise_v)
        self.packed = pack_ir(self.roll, self.pitch, self.bias_v[0], self.bias_v[1])

    def voltages(self, phi_rad: float, theta_rad: float) -> tuple[float, float, float]:
        """Roll, pitch and vertical pair outputs (V) at bank ``phi_rad`` and pitch ``theta_rad``."""
        r, p, v = ir_voltages(phi_rad, theta_rad, roll=self.roll, pitch=self.pitch, vertical=self.vertical)
        b = self.bias_v
        return r + b[0], p + b[1], v + b[2]
