"""The world's starting point and sensor settings, as :func:`hil.compose.world_setup`
derives them from the configuration (the world reads no configuration key itself)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WorldSetup:
    """What :class:`hil.world.World` takes from ``[scenario]``, ``[gps]``, ``[aircraft]``,
    ``[ir]`` and ``[pressure]``.

    Attributes
    ----------
    start_airspeed_mps, start_alt_msl_m, start_heading_deg : float
        The start: airspeed relative to the air (m/s), MSL altitude (m), heading (deg).
    start_north_m, start_east_m : float
        The start position in the local frame (m).
    start_trimmed : bool
        Start at the trim solution's attitude and elevator (else level, surfaces at zero).
    geoid_sep_m : float
        Geoid height above the ellipsoid (m).
    thrust_n : float or None
        Fixed thrust (N); None: the trim solution's.
    ir_noise_v : float
        The IR pairs' noise (V, standard deviation).
    pressure_sensor : str or None
        ``airspeed`` or ``static`` on A0; None: no pressure sensor.
    pressure_noise_v : float
        Its noise (V, standard deviation).
    """
    start_airspeed_mps: float
    start_alt_msl_m: float
    start_heading_deg: float
    start_north_m: float
    start_east_m: float
    start_trimmed: bool
    geoid_sep_m: float
    thrust_n: float | None
    ir_noise_v: float
    pressure_sensor: str | None
    pressure_noise_v: float
