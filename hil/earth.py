"""WGS-84 geometry in float64: geodetic <-> ECEF <-> local ENU/NED (thesis section 2.1).

Angles of the low-level functions are radians; :class:`LocalFrame` takes and
returns degrees, the unit of NMEA sentences. All functions accept numpy arrays.
:func:`ecef_to_geodetic` and the ``*_to_geodetic`` methods of :class:`LocalFrame` take
a scalar path for plain numbers (one fix of the GPS model), several times cheaper than
numpy on 0-d arrays and with the same bits (tests/test_earth.py holds them equal).

The local frame uses the *geodetic* latitude of its origin in the rotation of
eq. 2.6. (The flight firmware uses the geocentric latitude there; that is a
property of the firmware, modelled in ``firmware_model``, not of the world.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

#: Earth semimajor axis a, m (thesis Table 2.1, WGS-84).
WGS84_A_M = 6378137.0
#: Earth semiminor axis b, m (thesis Table 2.1, WGS-84).
WGS84_B_M = 6356752.3142
#: Flattening f = (a - b) / a, eq. 2.1 (3.3528107e-3).
WGS84_F = (WGS84_A_M - WGS84_B_M) / WGS84_A_M
#: First eccentricity squared e^2 = f (2 - f), eq. 2.1.
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
#: Second eccentricity squared e'^2 = e^2 / (1 - e^2).
WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)

# Iterations of the inverse: one leaves up to 6 mm at h = 1000 km, two under 1e-8 m;
# the third is margin.
_BOWRING_ITERATIONS = 3


def normal_radius_m(lat_rad):
    """Prime vertical radius of curvature N(phi), eq. 2.2, m."""
    s = np.sin(lat_rad)
    return WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * s * s)


def geodetic_to_ecef(lat_rad, lon_rad, h_m):
    """Geodetic latitude, longitude and ellipsoidal height to ECEF, eq. 2.3.

    Parameters
    ----------
    lat_rad, lon_rad : float or array
        Geodetic latitude and longitude, rad.
    h_m : float or array
        Height above the WGS-84 ellipsoid, m.

    Returns
    -------
    (x_m, y_m, z_m)
        ECEF coordinates, m.
    """
    n = normal_radius_m(lat_rad)
    cos_lat = np.cos(lat_rad)
    x = (h_m + n) * cos_lat * np.cos(lon_rad)
    y = (h_m + n) * cos_lat * np.sin(lon_rad)
    z = (h_m + (1.0 - WGS84_E2) * n) * np.sin(lat_rad)
    return x, y, z


def ecef_to_geodetic(x_m, y_m, z_m):
    """ECEF to geodetic latitude, longitude and ellipsoidal height (inverse of eq. 2.3).

    Bowring's iteration on the parametric latitude, converged to well below a
    millimetre for heights within 1000 km of the ellipsoid, poles included.

    Returns
    -------
    (lat_rad, lon_rad, h_m)
        Python floats for scalar input, arrays otherwise.
    """
    if _is_scalar(x_m, y_m, z_m):
        return _bowring(float(x_m), float(y_m), float(z_m), _SCALAR_MATH)
    x, y, z = np.asarray(x_m, float), np.asarray(y_m, float), np.asarray(z_m, float)
    lat, lon, h = _bowring(x, y, z, np)
    if lat.ndim == 0:
        return float(lat), float(lon), float(h)
    return lat, lon, h


def _bowring(x, y, z, m, height: bool = True):
    """The iteration of :func:`ecef_to_geodetic`, written once for both paths: ``m`` is
    numpy for arrays or :data:`_SCALAR_MATH` for one point in plain floats. Without
    ``height`` the third value is None (latitude and longitude are the same)."""
    p = m.hypot(x, y)
    lon = m.arctan2(y, x)
    a, b = WGS84_A_M, WGS84_B_M
    beta = m.arctan2(a * z, b * p)
    for _ in range(_BOWRING_ITERATIONS):
        sb, cb = m.sin(beta), m.cos(beta)
        lat = m.arctan2(z + WGS84_EP2 * b * sb ** 3, p - WGS84_E2 * a * cb ** 3)
        beta = m.arctan2((1.0 - WGS84_F) * m.sin(lat), m.cos(lat))
    if not height:
        return lat, lon, None
    sl, cl = m.sin(lat), m.cos(lat)
    # Valid at the poles too, unlike p / cos(lat) - N.
    h = p * cl + z * sl - a * m.sqrt(1.0 - WGS84_E2 * sl * sl)
    return lat, lon, h


# One point in plain floats, bit for bit what the numpy ufuncs give (tests/test_earth.py
# checks it): math's sin, cos and sqrt agree with numpy's, but its atan2 and hypot are
# other implementations than numpy's (SIMD loops, own hypot) and differ in the last bit
# at some points, so those two still go through numpy.
_SCALAR_MATH = SimpleNamespace(
    sin=math.sin, cos=math.cos, sqrt=math.sqrt,
    arctan2=lambda y, x: float(np.arctan2(y, x)), hypot=lambda x, y: float(np.hypot(x, y)))


def _is_float_vector(*values) -> bool:
    """True when every value is a 1-d float64 array, all of one length."""
    first = values[0]
    return all(isinstance(v, np.ndarray) and v.ndim == 1 and v.dtype == np.float64
               and v.shape == first.shape for v in values)


def _is_scalar(*values) -> bool:
    """True when every value is a plain number (Python or numpy float, Python int)."""
    return all(isinstance(v, (float, int)) for v in values)


def _enu_rotation(lat0_rad: float, lon0_rad: float) -> np.ndarray:
    """Rows e, n, u of eq. 2.6: ECEF difference -> local east, north, up."""
    sp, cp = math.sin(lat0_rad), math.cos(lat0_rad)
    sl, cl = math.sin(lon0_rad), math.cos(lon0_rad)
    return np.array([[-sl, cl, 0.0],
                     [-sp * cl, -sp * sl, cp],
                     [cp * cl, cp * sl, sp]])


def ecef_to_enu(x_m, y_m, z_m, lat0_rad, lon0_rad, h0_m=0.0):
    """ECEF point to east, north, up about a geodetic origin, eq. 2.4-2.6.

    Returns
    -------
    (e_m, n_m, u_m)
    """
    x0, y0, z0 = geodetic_to_ecef(lat0_rad, lon0_rad, h0_m)
    r = _enu_rotation(lat0_rad, lon0_rad)
    d = np.stack(np.broadcast_arrays(np.subtract(x_m, x0), np.subtract(y_m, y0), np.subtract(z_m, z0)))
    e, n, u = np.tensordot(r, d, axes=1)
    return (float(e), float(n), float(u)) if e.ndim == 0 else (e, n, u)


def enu_to_ecef(e_m, n_m, u_m, lat0_rad, lon0_rad, h0_m=0.0):
    """East, north, up about a geodetic origin to ECEF (inverse of :func:`ecef_to_enu`).

    Returns
    -------
    (x_m, y_m, z_m)
    """
    x0, y0, z0 = geodetic_to_ecef(lat0_rad, lon0_rad, h0_m)
    r = _enu_rotation(lat0_rad, lon0_rad)
    v = np.stack(np.broadcast_arrays(np.asarray(e_m, float), np.asarray(n_m, float), np.asarray(u_m, float)))
    dx, dy, dz = np.tensordot(r.T, v, axes=1)
    x, y, z = x0 + dx, y0 + dy, z0 + dz
    return (float(x), float(y), float(z)) if x.ndim == 0 else (x, y, z)


@dataclass(frozen=True)
class LocalFrame:
    """A local north-east-down frame on the tangent plane at a geodetic origin.

    Parameters
    ----------
    lat0_deg, lon0_deg : float
        Geodetic latitude and longitude of the origin, degrees (north, east positive).
    h0_m : float
        Height of the origin above the WGS-84 ellipsoid, m.

    Two mappings to geodetic coordinates are offered:

    * :meth:`ned_to_geodetic` / :meth:`geodetic_to_ned`: the exact Cartesian
      tangent plane (eq. 2.6 with D = -u). A point at constant D rises above
      the ellipsoid as it moves away from the origin, by about r**2 / (2 R)
      (31 m at 20 km).
    * :meth:`flat_earth_to_geodetic` / :meth:`geodetic_to_flat_earth`: the
      reading that suits a flat-earth vehicle model, where -D is height: the
      horizontal position is that of the tangent-plane point (N, E, 0) dropped
      along its ellipsoid normal, and the height is h0 - D.
    """

    lat0_deg: float
    lon0_deg: float
    h0_m: float = 0.0
    _rotation: np.ndarray = field(init=False, repr=False, compare=False)
    _origin_ecef: np.ndarray = field(init=False, repr=False, compare=False)
    _origin_xyz: tuple = field(init=False, repr=False, compare=False)   # the same, as floats

    def __post_init__(self):
        for name, value, limit in (("lat0_deg", self.lat0_deg, 90.0), ("lon0_deg", self.lon0_deg, 180.0)):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or abs(value) > limit:
                raise ValueError(f"LocalFrame.{name}: expected a number within +-{limit:g}, got {value!r}")
        if not isinstance(self.h0_m, (int, float)) or not math.isfinite(self.h0_m):
            raise ValueError(f"LocalFrame.h0_m: expected a finite number, got {self.h0_m!r}")
        lat0, lon0 = math.radians(self.lat0_deg), math.radians(self.lon0_deg)
        object.__setattr__(self, "_rotation", _enu_rotation(lat0, lon0))
        object.__setattr__(self, "_origin_ecef", np.array(geodetic_to_ecef(lat0, lon0, self.h0_m)))
        object.__setattr__(self, "_origin_xyz", tuple(self._origin_ecef.tolist()))

    # exact tangent plane ------------------------------------------------

    def _ned_to_ecef(self, n_m, e_m, d_m):
        v = np.stack(np.broadcast_arrays(np.asarray(e_m, float), np.asarray(n_m, float),
                                         -np.asarray(d_m, float)))
        xyz = np.tensordot(self._rotation.T, v, axes=1)
        return tuple(self._origin_ecef[i] + xyz[i] for i in range(3))

    def _ned_to_ecef_scalar(self, n_m, e_m, d_m):
        """:meth:`_ned_to_ecef` of one point, as Python floats with the same bits: the
        product is the one np.tensordot hands to np.dot there (BLAS, whose fused
        multiply-adds plain Python arithmetic would not reproduce)."""
        enu = np.array([[float(e_m)], [float(n_m)], [-float(d_m)]])
        dx, dy, dz = np.dot(self._rotation.T, enu)[:, 0].tolist()
        x0, y0, z0 = self._origin_xyz
        return x0 + dx, y0 + dy, z0 + dz

    def _ecef_to_ned(self, x, y, z):
        d = np.stack(np.broadcast_arrays(np.asarray(x) - self._origin_ecef[0],
                                         np.asarray(y) - self._origin_ecef[1],
                                         np.asarray(z) - self._origin_ecef[2]))
        e, n, u = np.tensordot(self._rotation, d, axes=1)
        return n, e, -u

    def ned_to_geodetic(self, n_m, e_m, d_m):
        """Tangent-plane NED point to geodetic coordinates.

        Returns
        -------
        (lat_deg, lon_deg, h_m)
            Geodetic latitude, longitude (degrees) and height above the ellipsoid (m).
        """
        if _is_scalar(n_m, e_m, d_m):
            lat, lon, h = ecef_to_geodetic(*self._ned_to_ecef_scalar(n_m, e_m, d_m))
            return math.degrees(lat), math.degrees(lon), h
        lat, lon, h = ecef_to_geodetic(*self._ned_to_ecef(n_m, e_m, d_m))
        return _out(np.degrees(lat), np.degrees(lon), h)

    def geodetic_to_ned(self, lat_deg, lon_deg, h_m):
        """Geodetic coordinates to the tangent-plane NED point.

        Returns
        -------
        (n_m, e_m, d_m)
        """
        xyz = geodetic_to_ecef(np.radians(lat_deg), np.radians(lon_deg), np.asarray(h_m, float))
        return _out(*self._ecef_to_ned(*xyz))

    # flat-earth reading ---------------------------------------------------

    def flat_earth_to_geodetic(self, n_m, e_m, d_m):
        """Flat-earth NED position to geodetic coordinates, with height h0 - D.

        Returns
        -------
        (lat_deg, lon_deg, h_m)
        """
        if _is_scalar(n_m, e_m, d_m):
            x, y, z = self._ned_to_ecef_scalar(n_m, e_m, 0.0)
            lat, lon, _ = _bowring(x, y, z, _SCALAR_MATH, height=False)
            return math.degrees(lat), math.degrees(lon), self.h0_m - float(d_m)
        if _is_float_vector(n_m, e_m, d_m):
            # One row of points, as the loop logs them: the same operations without the
            # broadcasting wrappers (a third of the cost at ten points).
            v = np.empty((3, n_m.size))
            v[0], v[1], v[2] = e_m, n_m, -0.0
            xyz = np.dot(self._rotation.T, v)
            xyz += self._origin_ecef[:, None]     # one add for the three rows
            lat, lon, _ = _bowring(xyz[0], xyz[1], xyz[2], np, height=False)
            return np.degrees(lat), np.degrees(lon), self.h0_m - d_m
        lat, lon, _ = ecef_to_geodetic(*self._ned_to_ecef(n_m, e_m, 0.0))
        h = self.h0_m - np.asarray(d_m, float)
        return _out(np.degrees(lat), np.degrees(lon), h)

    def geodetic_to_flat_earth(self, lat_deg, lon_deg, h_m):
        """Inverse of :meth:`flat_earth_to_geodetic`.

        Returns
        -------
        (n_m, e_m, d_m)
        """
        lat, lon = np.radians(lat_deg), np.radians(lon_deg)
        foot = np.array(geodetic_to_ecef(lat, lon, 0.0))
        normal = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
        up0 = self._rotation[2]
        # The point of the tangent plane (u = 0) on this normal: u is linear along it.
        u_foot = np.tensordot(up0, foot - self._origin_ecef.reshape((3,) + (1,) * (foot.ndim - 1)), axes=1)
        t = -u_foot / np.tensordot(up0, normal, axes=1)
        n, e, _ = self._ecef_to_ned(*(foot + t * normal))
        return _out(n, e, self.h0_m - np.asarray(h_m, float))


def _out(*values):
    """Python floats for scalar input, arrays otherwise."""
    arrays = [np.asarray(v, float) for v in values]
    if all(a.ndim == 0 for a in arrays):
        return tuple(float(a) for a in arrays)
    return tuple(arrays)
