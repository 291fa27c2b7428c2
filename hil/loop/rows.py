"""The states.csv row as a typed record: each column declared once, with its unit and
the printf format it is written in (hil.report.writer takes both from here).

The formats give a resolution well below anything the bench can tell apart (0.1 mm,
1e-6 deg, 1e-7 rad/s, 1e-9 deg of latitude = 0.1 mm), at a fifth of the cost of exact
floats.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, NamedTuple, get_type_hints


@dataclass(frozen=True)
class Column:
    """A column's unit and printf format."""
    unit: str
    fmt: str


class StateRow(NamedTuple):
    """One states.csv row: truth at ``output.states_rate_hz``. Built by keyword; the
    geodetic position is added per epoch (:meth:`at`)."""
    t_s: Annotated[float, Column("s", "%.4f")]
    north_m: Annotated[float, Column("m", "%.4f")]
    east_m: Annotated[float, Column("m", "%.4f")]
    alt_msl_m: Annotated[float, Column("m", "%.4f")]
    phi_deg: Annotated[float, Column("deg", "%.6f")]
    theta_deg: Annotated[float, Column("deg", "%.6f")]
    psi_deg: Annotated[float, Column("deg", "%.6f")]
    course_deg: Annotated[float, Column("deg", "%.6f")]
    airspeed_mps: Annotated[float, Column("m/s", "%.5f")]
    alpha_deg: Annotated[float, Column("deg", "%.6f")]
    beta_deg: Annotated[float, Column("deg", "%.6f")]
    p_rad_s: Annotated[float, Column("rad/s", "%.7f")]
    q_rad_s: Annotated[float, Column("rad/s", "%.7f")]
    r_rad_s: Annotated[float, Column("rad/s", "%.7f")]
    aileron_deg: Annotated[float, Column("deg", "%.6f")]
    elevator_deg: Annotated[float, Column("deg", "%.6f")]
    pitch_cmd_deg: Annotated[float, Column("deg", "%.6f")]
    roll_cmd_deg: Annotated[float, Column("deg", "%.6f")]
    lat_deg: Annotated[float, Column("deg", "%.9f")] = 0.0
    lon_deg: Annotated[float, Column("deg", "%.9f")] = 0.0

    def at(self, lat_deg: float, lon_deg: float) -> tuple:
        """The row's values with its geodetic position (deg, the last two columns), as
        the writer takes them: a plain tuple in column order."""
        return self[:-2] + (lat_deg, lon_deg)


#: Each column's unit and format, in the row's order.
STATE_COLUMN_SPECS: dict[str, Column] = {
    name: hint.__metadata__[0]
    for name, hint in get_type_hints(StateRow, include_extras=True).items()}
