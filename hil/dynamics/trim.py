"""Trim for steady, level, wings-level flight (scipy.optimize on the equations of motion).

Unknowns: angle of attack, elevator, thrust; with no sideslip, zero rates and zero flight
path angle relative to the air mass, theta = alpha. The residuals are Udot, Wdot and Qdot
of :func:`hil.dynamics.eom.derivative_tuple` itself, so the trimmed state is an
equilibrium of exactly the model the integrator runs.

Every run starts from a trim, most of them from the same one, and importing
``scipy.optimize`` costs more than the rest of a run's start: solutions are kept, to the
bit, keyed by the exact inputs and a digest of the model and the solver (see
:class:`_SolutionCache`), and scipy is imported only to solve a new condition.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from hil.dynamics.eom import Controls, State, derivative_tuple, re2b_tuple
from hil.dynamics.params import AEROSONDE, AircraftParams

#: Altitude the firmware's controller holds (``h_d = 992`` in the listing's ``controller``).
DEFAULT_TRIM_ALTITUDE_M = 992.0


@dataclass(frozen=True)
class TrimResult:
    """A trimmed flight condition and the state / controls to start a run from."""

    airspeed_mps: float
    altitude_m: float
    alpha_deg: float
    theta_deg: float
    elevator_deg: float
    thrust_n: float
    state: State
    controls: Controls
    residual_max: float  # largest |Udot|, |Wdot| (m/s^2), |Qdot| (rad/s^2) left

    def to_json_dict(self) -> dict:
        """The figures ``hil trim`` prints: alpha_deg, theta_deg, elevator_deg, thrust_n."""
        return {"alpha_deg": self.alpha_deg, "theta_deg": self.theta_deg,
                "elevator_deg": self.elevator_deg, "thrust_n": self.thrust_n}


def _trim_state(alpha, airspeed, altitude, psi, wind):
    u_rel, w_rel = airspeed * math.cos(alpha), airspeed * math.sin(alpha)
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = re2b_tuple(0.0, alpha, psi)
    wn, we, wd = wind
    return (0.0, 0.0, -altitude, 0.0, alpha, psi,
            u_rel + r11 * wn + r12 * we + r13 * wd,
            r21 * wn + r22 * we + r23 * wd,
            w_rel + r31 * wn + r32 * we + r33 * wd,
            0.0, 0.0, 0.0)


def trim(airspeed_mps: float, altitude_m: float = DEFAULT_TRIM_ALTITUDE_M,
         params: AircraftParams = AEROSONDE, psi_rad: float = 0.0,
         wind_ned_mps=(0.0, 0.0, 0.0)) -> TrimResult:
    """Trim the aircraft for steady level flight.

    Parameters
    ----------
    airspeed_mps : airspeed V_T (m/s), > 0
    altitude_m : height above the NED origin (m); density is the constant of ``params``,
        so altitude only places the returned state
    params : airframe data
    psi_rad : heading of the returned state (rad)
    wind_ned_mps : constant wind (m/s); the flight is level relative to the air mass and
        the returned state's U, V, W include the wind

    Returns
    -------
    TrimResult. Raises ValueError if the solver cannot zero the residuals.
    """
    wind = _checked_inputs(airspeed_mps, altitude_m, psi_rad, wind_ned_mps)
    k = params.packed
    v, h, psi = float(airspeed_mps), float(altitude_m), float(psi_rad)

    def residuals(x):
        alpha, elevator, thrust = x
        d = derivative_tuple(_trim_state(alpha, v, h, psi, wind), (0.0, elevator, 0.0, thrust), wind, k)
        return (d[6], d[8], d[10])

    key = _SolutionCache.key(v, h, psi, wind, k)
    cached = _CACHE.get(key)
    solved = cached is None
    x = cached if cached is not None else _solve(residuals, params, v)
    alpha, elevator, thrust = x
    worst = max(abs(r) for r in residuals(x))
    if not (worst < 1e-9 and abs(alpha) < math.radians(30) and abs(elevator) < math.radians(60)):
        raise ValueError(f"trim: no level-flight trim at {v} m/s (alpha {math.degrees(alpha):.2f} deg, "
                         f"elevator {math.degrees(elevator):.2f} deg, residual {worst:.3g})")
    if solved:
        _CACHE.put(key, x)
    return TrimResult(
        airspeed_mps=v, altitude_m=h,
        alpha_deg=math.degrees(alpha), theta_deg=math.degrees(alpha),
        elevator_deg=math.degrees(elevator), thrust_n=thrust,
        state=State(*_trim_state(alpha, v, h, psi, wind)),
        controls=Controls(0.0, elevator, 0.0, thrust),
        residual_max=worst,
    )


def _checked_inputs(airspeed_mps, altitude_m, psi_rad, wind_ned_mps) -> tuple[float, float, float]:
    """The wind as three floats, once the inputs are known to be finite (ValueError)."""
    for name, value in (("airspeed_mps", airspeed_mps), ("altitude_m", altitude_m),
                        ("psi_rad", psi_rad)):
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ValueError(f"trim: {name} must be a finite number, got {value!r}")
    if airspeed_mps <= 0:
        raise ValueError(f"trim: airspeed_mps must be > 0, got {airspeed_mps!r}")
    wind = tuple(float(x) for x in wind_ned_mps)
    if len(wind) != 3:
        raise ValueError(f"trim: wind_ned_mps must have 3 elements, got {len(wind)}")
    return wind


def _solve(residuals, params: AircraftParams, v: float) -> tuple[float, ...]:
    """(alpha rad, elevator rad, thrust N) zeroing ``residuals``, by Levenberg-Marquardt."""
    from scipy.optimize import least_squares
    # Start from the lift balance; the coupled solve then corrects for drag and pitch.
    qbar_s = params.half_rho_s * v * v
    alpha0 = (params.mass_kg * params.gravity_m_s2 / qbar_s - params.c_lift_0) / params.c_lift_alpha_per_rad
    sol = least_squares(residuals, (alpha0, 0.0, 0.1 * params.mass_kg * params.gravity_m_s2),
                        method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return tuple(float(xi) for xi in sol.x)


class _SolutionCache:
    """Trim solutions (alpha, elevator, thrust) by exact inputs, in memory and on disk.

    A solution is kept only under the digest of this module, of the equations of motion
    and of the installed scipy's version file, so editing the model or the solver, or
    another scipy, solves again; within one digest a kept solution is the solver's own
    floats (stored as hex), so a run from the cache is the same bytes as a run that
    solved. The file lives beside numba's cache, in ``hil/dynamics/__pycache__``;
    ``HIL_NO_CACHE=1`` keeps nothing on disk, and a directory that cannot be written is
    simply not used.
    """

    def __init__(self):
        self._memory: dict[str, tuple] = {}
        self._disk: dict | None = None
        self._path: Path | None = None

    @staticmethod
    def key(*values) -> str:
        """Exact text of the inputs: floats in hex, tuples flattened."""
        flat: list = []
        for v in values:
            flat.extend(v if isinstance(v, tuple) else (v,))
        return " ".join(float(x).hex() for x in flat)

    def _file(self) -> Path | None:
        if self._path is None and not os.environ.get("HIL_NO_CACHE"):
            here = Path(__file__).resolve()
            h = hashlib.sha256()
            for path in (here, here.with_name("eom.py"), _scipy_version_file()):
                if path is not None:
                    h.update(path.read_bytes())
            self._path = here.parent / "__pycache__" / f"trim-{h.hexdigest()[:16]}.json"
        return self._path

    def _load(self) -> dict:
        if self._disk is None:
            self._disk = {}
            path = self._file()
            if path is not None:
                try:
                    data = json.loads(path.read_text())
                    self._disk = {k: tuple(float.fromhex(x) for x in v) for k, v in data.items()}
                except (OSError, ValueError, TypeError, AttributeError):
                    pass    # none yet, or unreadable: solve again
        return self._disk

    def get(self, key: str) -> tuple | None:
        hit = self._memory.get(key)
        if hit is None:
            hit = self._load().get(key)
            if hit is not None and len(hit) == 3:
                self._memory[key] = hit
            else:
                hit = None
        return hit

    def put(self, key: str, x: tuple) -> None:
        self._memory[key] = x
        disk = self._load()
        disk[key] = x
        path = self._file()
        if path is None:
            return
        try:
            path.parent.mkdir(exist_ok=True)
            tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps({k: [float(xi).hex() for xi in v] for k, v in disk.items()}))
            os.replace(tmp, path)
        except OSError:
            pass        # a read-only install: keep it in memory only


def _scipy_version_file() -> Path | None:
    """scipy's ``version.py``, found without importing scipy."""
    try:
        spec = importlib.util.find_spec("scipy")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "version.py"
    return path if path.is_file() else None


_CACHE = _SolutionCache()
