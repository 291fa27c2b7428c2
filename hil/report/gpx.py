"""GPX 1.1 track of a run (``track.gpx``), for map tools and ground-station software.

The file is written by :class:`GpxTrack` a few points at a time, so that a run streams
its track as it streams ``states.csv`` (constant memory however long the flight), and
renamed into place when it is closed. The text is what ``xml.etree.ElementTree`` writes
for the same tree (no whitespace between elements, ``<x />`` for an empty one), built
here by hand because the points arrive one epoch at a time.
"""
from __future__ import annotations

import datetime
import math
import os
from pathlib import Path
from typing import Iterable

GPX_NS = "http://www.topografix.com/GPX/1/1"
XSI_NS = "http://www.w3.org/2001/XMLSchema-instance"
GPX_SCHEMA = f"{GPX_NS} http://www.topografix.com/GPX/1/1/gpx.xsd"
CREATOR = "uav-hil-bench"
TRACK_GPX = "track.gpx"

_PROLOGUE = (f"<?xml version='1.0' encoding='UTF-8'?>\n"
             f'<gpx xmlns="{GPX_NS}" xmlns:xsi="{XSI_NS}" version="1.1" creator="{CREATOR}" '
             f'xsi:schemaLocation="{GPX_SCHEMA}">')


def _escape(text: str) -> str:
    """Character data as XML text (what ElementTree escapes in element text)."""
    if "&" in text:
        text = text.replace("&", "&amp;")
    if "<" in text:
        text = text.replace("<", "&lt;")
    if ">" in text:
        text = text.replace(">", "&gt;")
    return text


def _element(tag: str, text: str) -> str:
    return f"<{tag}>{_escape(text)}</{tag}>" if text else f"<{tag} />"


def _coord(value: float, limit: float, what: str, where: str) -> str:
    if not -limit <= value <= limit:
        raise ValueError(f"{where}: {what} {value!r} outside [-{limit:g}, {limit:g}] deg")
    return f"{value:.7f}"  # 1e-7 deg is about 1 cm


class GpxTrack:
    """A GPX 1.1 file with waypoints and one track, written as its points come.

    Parameters
    ----------
    path
        Output file; written aside (``path.tmp``) and renamed into place by :meth:`close`.
    waypoints
        ``(lat_deg, lon_deg, name)``.
    name
        Track name (none when empty).
    """

    def __init__(self, path: str | Path, waypoints: Iterable[tuple[float, float, str]] = (), name: str = ""):
        self.path = Path(path)
        self._tmp = self.path.with_name(self.path.name + ".tmp")
        head = [_PROLOGUE]
        for i, (lat, lon, wname) in enumerate(waypoints):
            where = f"waypoint {i}"
            head.append(f'<wpt lat="{_coord(lat, 90, "latitude", where)}" '
                        f'lon="{_coord(lon, 180, "longitude", where)}">{_element("name", str(wname))}</wpt>')
        head.append("<trk>")
        if name:
            head.append(_element("name", name))
        self._fh = open(self._tmp, "w", encoding="utf-8", newline="")
        self._fh.write("".join(head))
        self.count = 0       # track points written
        self._seen = 0       # points offered (for the error messages)

    def add(self, points: Iterable[tuple[str, float, float, float]]) -> None:
        """Append track points ``(t_utc_iso, lat_deg, lon_deg, alt_m)``. Points with a
        non-finite latitude or longitude are skipped; a non-finite altitude leaves out
        ``<ele>``.

        Raises
        ------
        ValueError
            A latitude outside [-90, 90] or longitude outside [-180, 180] deg.
        """
        out: list[str] = []
        isfinite = math.isfinite
        i = self._seen - 1
        for i, (t, lat, lon, alt) in enumerate(points, self._seen):
            if not (isfinite(lat) and isfinite(lon)):
                continue
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
                # the counts as they were when each point counted itself
                self._seen, self.count = i + 1, self.count + len(out)
                where = f"track point {i} ({t})"
                _coord(lat, 90, "latitude", where), _coord(lon, 180, "longitude", where)
            if isfinite(alt):
                out.append(f'<trkpt lat="{lat:.7f}" lon="{lon:.7f}"><ele>{alt:.2f}</ele><time>{t}</time></trkpt>')
            else:
                out.append(f'<trkpt lat="{lat:.7f}" lon="{lon:.7f}"><time>{t}</time></trkpt>')
        self._seen = i + 1
        if out:
            if not self.count:
                self._fh.write("<trkseg>")
            self.count += len(out)
            self._fh.write("".join(out))

    def close(self) -> Path:
        """End the document and move it into place; returns the path."""
        if not self._fh.closed:
            self._fh.write(("</trkseg>" if self.count else "<trkseg />") + "</trk></gpx>")
            self._fh.close()
            os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the half-written file."""
        if not self._fh.closed:
            self._fh.close()
            os.unlink(self._tmp)


def write_gpx(path: str | Path, points: Iterable[tuple[str, float, float, float]],
              waypoints: Iterable[tuple[float, float, str]] = (), name: str = "") -> int:
    """Write a GPX 1.1 file with one track and optional waypoints.

    Parameters
    ----------
    path
        Output file; written aside and renamed into place.
    points
        ``(t_utc_iso, lat_deg, lon_deg, alt_m)`` track points (time as an ISO 8601 UTC
        string, e.g. ``"2009-08-01T18:30:00Z"``). Points with a non-finite latitude or
        longitude are skipped; a non-finite altitude leaves out ``<ele>``.
    waypoints
        ``(lat_deg, lon_deg, name)``.
    name
        Track name.

    Returns
    -------
    int
        Number of track points written.

    Raises
    ------
    ValueError
        A latitude outside [-90, 90] or longitude outside [-180, 180] deg (no file is left).
    """
    track = GpxTrack(path, waypoints, name)
    try:
        track.add(points)
    except BaseException:
        track.abort()
        raise
    track.close()
    return track.count


#: The whole seconds of a time text; the milliseconds, if any, and the "Z" follow.
_WHOLE_SECONDS = "%Y-%m-%dT%H:%M:%S"
#: The end of a time text after its whole seconds, by milliseconds: "Z", ".001Z" ...
_MS_SUFFIX = ("Z",) + tuple(f".{ms:03d}Z" for ms in range(1, 1000))


class UtcText:
    """:func:`utc_text` of a track's times, in order: the date and time of day formatted
    once per second (a track has ten points or more a second; strftime is most of the cost)."""

    def __init__(self):
        self._second: tuple | None = None
        self._text = ""

    def __call__(self, t: datetime.datetime) -> str:
        if t.tzinfo is not None and t.tzinfo is not datetime.timezone.utc:
            t = t.astimezone(datetime.timezone.utc)
        second = (t.second, t.minute, t.hour, t.day, t.month, t.year)
        if second != self._second:
            self._second = second
            self._text = t.strftime(_WHOLE_SECONDS)
        ms = t.microsecond
        return self._text + (f".{ms // 1000:03d}Z" if ms else "Z")


def utc_text(t: datetime.datetime) -> str:
    """``t`` as ISO 8601 UTC text (xsd:dateTime, as GPX and KML take it), with the
    milliseconds when there are any: ``2009-08-01T18:30:00.100Z``. An aware ``t`` is
    converted to UTC, a naive one is taken as UTC."""
    return UtcText()(t)


def utc_iso(start: datetime.datetime, t_s: float) -> str:
    """``start + t_s`` as :func:`utc_text`, rounded to the millisecond."""
    return utc_text(start + datetime.timedelta(milliseconds=round(t_s * 1000.0)))


class UtcClock:
    """:func:`utc_iso` of ``start`` and a track's offsets in seconds, in order, formatted
    as :class:`UtcText` does, without a datetime per point."""

    def __init__(self, start: datetime.datetime):
        self.start = start
        self._whole = start.microsecond == 0
        self._second: int | None = None
        self._text = ""

    def __call__(self, t_s: float) -> str:
        if not self._whole:
            return utc_iso(self.start, t_s)
        second, frac_ms = divmod(round(t_s * 1000.0), 1000)
        if second != self._second:
            self._second = second
            self._text = (self.start + datetime.timedelta(seconds=second)).strftime(_WHOLE_SECONDS)
        return self._text + _MS_SUFFIX[frac_ms]


def start_time(start_utc_iso: str | None) -> datetime.datetime:
    """The naive UTC datetime of an ISO 8601 text (the default scenario's start if None)."""
    if start_utc_iso is None:
        from hil.compose import start_utc_iso as configured_start
        from hil.config import default_config
        start_utc_iso = configured_start(default_config())
    t = datetime.datetime.fromisoformat(str(start_utc_iso))
    if t.tzinfo is not None:  # naive times are taken as UTC
        t = t.astimezone(datetime.timezone.utc).replace(tzinfo=None)
    return t


def named_waypoints(waypoints_lat_lon) -> list[tuple[float, float, str]]:
    """``[[lat_deg, lon_deg], ...]`` as GPX waypoints; repeated positions become one
    waypoint named by all their indices (``WP 0,4,8``)."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, p in enumerate(waypoints_lat_lon or []):
        groups.setdefault((float(p[0]), float(p[1])), []).append(i)
    return [(lat, lon, "WP " + ",".join(map(str, idx))) for (lat, lon), idx in groups.items()]


def write_run_gpx(run_dir: str | Path, start_utc_iso: str | None = None) -> Path:
    """Write ``track.gpx`` of a run directory from its ``states.csv`` (lat_deg, lon_deg, alt_msl_m).

    A run without rows (the board failed at once) gets a valid GPX with an empty track.

    The start time is ``start_utc_iso``, else ``summary.json``'s ``start_utc_iso``, else
    the default scenario's start. Waypoints come from ``summary.json``'s
    ``waypoints_lat_lon`` (``[[lat_deg, lon_deg], ...]``) when present.
    """
    from hil.report.rundata import load_run
    run = load_run(run_dir, require_rows=False)
    clock = UtcClock(start_time(start_utc_iso or run.summary.get("start_utc_iso")))
    t_col, lat_col, lon_col, alt_col = (run.states.get(k) for k in ("t_s", "lat_deg", "lon_deg", "alt_msl_m"))
    points = []
    if t_col is not None and lat_col is not None and lon_col is not None:
        alt = alt_col.tolist() if alt_col is not None else [math.nan] * len(t_col)
        points = [(clock(t), lat, lon, h) for t, lat, lon, h in
                  zip(t_col.tolist(), lat_col.tolist(), lon_col.tolist(), alt) if math.isfinite(t)]
    out = run.run_dir / TRACK_GPX
    write_gpx(out, points, named_waypoints(run.summary.get("waypoints_lat_lon")), name=run.title)
    return out
