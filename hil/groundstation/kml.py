"""KML of a flight (``track.kml``) for Google Earth, with ``gx:Track`` so its time slider replays it.

Four parts: the flown truth (``states.csv``), the telemetry track (the records' positions
at their GPS times), the waypoints and the planned path through them. Tracks are at their
altitude MSL (``absolute``); the waypoints and the path sit at the altitude set point when
it is known, else on the ground.

Written as ``xml.etree`` writes it, streamed as ``track.gpx`` is: the writer is short, where
simplekml (1.3.6, last released 2021) or fastkml (1.x, with pygeoif) would add a runtime
dependency and their own object model for no feature used here. fastkml reads the result
back in the tests, as an independent parser.
"""
from __future__ import annotations

import csv
import datetime
import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, Sequence

from hil.outfiles import open_output
from hil.report.gpx import UtcClock, UtcText, utc_text
from hil.telemetry import Record, SECONDS_PER_DAY, TelemetryDecoder, position_of

KML_NS = "http://www.opengis.net/kml/2.2"
GX_NS = "http://www.google.com/kml/ext/2.2"
TRACK_KML = "track.kml"
CREATOR = "uav-hil-bench"

# KML colours are aabbggrr.
STYLES = {"truth": ("ff2020e0", 3), "telemetry": ("ffe08020", 2), "plan": ("ff20c0ff", 1)}


@dataclass(frozen=True)
class TrackPoint:
    """A point of a track: UTC time, geodetic latitude and longitude (deg), altitude MSL (m)."""

    when: datetime.datetime
    lat_deg: float
    lon_deg: float
    alt_msl_m: float


#: xsd:dateTime of a point in UTC (``2009-08-01T18:30:00.100Z``): the text GPX uses too.
kml_time = utc_text


def _check(lat: float, lon: float, where: str) -> None:
    if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
        raise ValueError(f"{where}: latitude {lat!r} / longitude {lon!r} outside the globe")


def _escape(text: str) -> str:
    """Character data as XML text (what ElementTree escapes in element text)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _element(tag: str, text: str) -> str:
    return f"<{tag}>{_escape(text)}</{tag}>" if text else f"<{tag} />"


#: A track's points as ``(time text, lat_deg, lon_deg, alt_msl_m)``, the time formatted.
_TimedRow = tuple[str, float, float, float]


def write_kml(path: str | Path, *, name: str, tracks: Iterable[tuple[str, str, Iterable[TrackPoint]]] = (),
              waypoints: Iterable[tuple[float, float, str]] = (),
              planned_path: Sequence[tuple[float, float]] = (), plan_alt_m: float | None = None) -> None:
    """Write a KML 2.2 document.

    The text is what ``xml.etree.ElementTree`` writes for the same tree, written as the
    points come (a track's ``<gx:coord>`` go to a scratch file while its ``<when>`` are
    written, since ``gx:Track`` lists all of the one before the other), so that memory
    does not grow with the length of the flight.

    Parameters
    ----------
    path
        Output file; written aside and renamed into place.
    tracks
        ``(name, style, points)``: one Placemark with a ``gx:Track`` each; style is a key
        of :data:`STYLES`. Points with non-finite coordinates are left out.
    waypoints
        ``(lat_deg, lon_deg, name)``.
    planned_path
        ``(lat_deg, lon_deg)`` in flying order, drawn as one line.
    plan_alt_m
        Altitude MSL of waypoints and path (None: on the ground).

    Raises
    ------
    ValueError
        A coordinate outside [-90, 90] / [-180, 180] deg (no file is left).
    """
    _write_document(Path(path), name, [(n, style, _timed_rows(points)) for n, style, points in tracks],
                    waypoints, planned_path, plan_alt_m)


def _write_document(path: Path, name: str, tracks: list[tuple[str, str, Iterable[_TimedRow]]],
                    waypoints: Iterable[tuple[float, float, str]], planned_path: Sequence[tuple[float, float]],
                    plan_alt_m: float | None) -> None:
    """:func:`write_kml` with each track's times formatted already."""
    tmp = path.with_name(path.name + ".tmp")
    ns = f' xmlns="{KML_NS}"' + (f' xmlns:gx="{GX_NS}"' if tracks else "")
    try:
        with open_output(tmp, "w", encoding="utf-8", newline="") as out:   # a full disk names the file
            out.write(f"<?xml version='1.0' encoding='UTF-8'?>\n<kml{ns}><Document>{_element('name', name)}"
                      f"{_element('description', f'written by {CREATOR}')}")
            for style_id, (color, width) in STYLES.items():   # children in the schema's order
                out.write(f'<Style id="{style_id}"><IconStyle><color>{color}</color></IconStyle>'
                          f"<LineStyle><color>{color}</color><width>{width}</width></LineStyle></Style>")
            alt_mode = "absolute" if plan_alt_m is not None else "clampToGround"
            plan_alt = f"{plan_alt_m:.2f}" if plan_alt_m is not None else "0"
            for track_name, style_id, points in tracks:
                out.write(f"<Placemark>{_element('name', track_name)}{_element('styleUrl', '#' + style_id)}"
                          f"<gx:Track><altitudeMode>absolute</altitudeMode>")
                _write_track(out, track_name, points, path.parent)
                out.write("</gx:Track></Placemark>")
            marks = []
            for i, (lat, lon, wname) in enumerate(waypoints):
                _check(lat, lon, f"waypoint {i}")
                marks.append(f"<Placemark>{_element('name', wname)}<styleUrl>#plan</styleUrl><Point>"
                             f"<altitudeMode>{alt_mode}</altitudeMode>"
                             f"<coordinates>{lon:.9f},{lat:.9f},{plan_alt}</coordinates></Point></Placemark>")
            out.write(f"<Folder><name>waypoints</name>{''.join(marks)}</Folder>")
            if planned_path:
                for i, (lat, lon) in enumerate(planned_path):
                    _check(lat, lon, f"planned path point {i}")
                coords = " ".join(f"{lon:.9f},{lat:.9f},{plan_alt}" for lat, lon in planned_path)
                out.write(f"<Placemark><name>planned path</name><styleUrl>#plan</styleUrl><LineString>"
                          f"<tessellate>1</tessellate><altitudeMode>{alt_mode}</altitudeMode>"
                          f"{_element('coordinates', coords)}</LineString></Placemark>")
            out.write("</Document></kml>")
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def _timed_rows(points: Iterable[TrackPoint]) -> Iterator[_TimedRow]:
    when_text = UtcText()
    for p in points:
        yield when_text(p.when), p.lat_deg, p.lon_deg, p.alt_msl_m


def _write_track(out, track_name: str, rows: Iterable[_TimedRow], scratch_dir: Path) -> None:
    """A gx:Track's ``<when>`` elements, then its ``<gx:coord>`` ("lon lat alt") ones."""
    isfinite = math.isfinite
    with tempfile.TemporaryFile("w+", encoding="utf-8", dir=scratch_dir) as coords:
        whens, lines, i = [], [], 0
        for when, lat, lon, alt in rows:
            if not (isfinite(lat) and isfinite(lon)):
                continue
            if not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
                _check(lat, lon, f"{track_name} point {i}")
            i += 1
            if not isfinite(alt):
                alt = 0.0
            whens.append(when)
            lines.append("%.9f %.9f %.4f" % (lon, lat, alt))
            if len(whens) >= 1000:
                _write_chunk(out, coords, whens, lines)
                whens, lines = [], []
        _write_chunk(out, coords, whens, lines)
        coords.seek(0)
        shutil.copyfileobj(coords, out)


def _write_chunk(out, coords, whens: list, lines: list) -> None:
    if whens:
        out.write("<when>" + "</when><when>".join(whens) + "</when>")
        coords.write("<gx:coord>" + "</gx:coord><gx:coord>".join(lines) + "</gx:coord>")


def telemetry_points(records: Iterable[Record], date: datetime.date) -> list[TrackPoint]:
    """The records' positions at their GPS time of day on ``date`` (the next day after
    the time of day wraps past midnight). Records without position or time, or with one
    off the globe (a damaged digit: the record has no checksum), are left out."""
    return list(_telemetry_points(map(position_of, records), date))


def _telemetry_points(positions: Iterable[tuple[float, float, float, float]],
                      date: datetime.date) -> Iterator[TrackPoint]:
    """:func:`telemetry_points` of :func:`hil.telemetry.position_of` tuples."""
    midnight = datetime.datetime.combine(date, datetime.time(), datetime.timezone.utc)
    day, last_tod = 0, None
    for tod, lat, lon, alt in positions:
        # NaN (no value) fails these comparisons as a value off the globe does.
        if not (abs(lat) <= 90.0 and abs(lon) <= 180.0 and math.isfinite(tod)):
            continue
        if last_tod is not None and tod < last_tod - SECONDS_PER_DAY // 2:
            day += 1
        last_tod = tod
        yield TrackPoint(midnight + datetime.timedelta(days=day, seconds=tod), lat, lon, alt)


def truth_points(states_csv: str | Path, start_utc: datetime.datetime) -> list[TrackPoint]:
    """``states.csv`` rows (t_s, lat_deg, lon_deg, alt_msl_m) at ``start_utc + t_s``;
    an incomplete last line (a killed run) and unreadable rows are left out."""
    return list(_truth_points(states_csv, start_utc))


def _truth_points(states_csv: str | Path, start_utc: datetime.datetime) -> Iterator[TrackPoint]:
    for t_s, lat, lon, alt in _truth_rows(states_csv):
        yield TrackPoint(start_utc + datetime.timedelta(milliseconds=round(t_s * 1000.0)), lat, lon, alt)


def _truth_rows(states_csv: str | Path) -> Iterator[tuple[float, float, float, float]]:
    """``(t_s, lat_deg, lon_deg, alt_msl_m)`` of each usable row (finite ``t_s``)."""
    try:
        fh = open(states_csv, newline="", errors="replace")
    except OSError:
        return
    with fh:
        lines = (line for line in fh if line.endswith("\n"))     # a cut last line is left out
        # Read as csv.DictReader would (blank lines skipped, the last of repeated column
        # names counts, a short row lacks its last columns), by column index. The loop
        # writes no quotes: a line without one is split as it is, faster than csv parses it.
        header = next(csv.reader(lines), None)
        if header is None:
            return
        index = {name: i for i, name in enumerate(header)}
        if not {"t_s", "lat_deg", "lon_deg"} <= index.keys():
            return
        i_t, i_lat, i_lon, i_alt = index["t_s"], index["lat_deg"], index["lon_deg"], index.get("alt_msl_m")
        need = max(i_t, i_lat, i_lon) + 1
        isfinite, nan = math.isfinite, math.nan
        for line in lines:
            if '"' in line:
                row = next(csv.reader([line]), [])
            else:
                row = line.rstrip("\r\n").split(",")
            if len(row) < need:
                continue
            try:
                t, lat, lon = float(row[i_t]), float(row[i_lat]), float(row[i_lon])
                alt = float(row[i_alt] or "nan") if i_alt is not None and i_alt < len(row) else nan
            except ValueError:
                continue
            if isfinite(t):
                yield t, lat, lon, alt


def _truth_track(states_csv: str | Path, start_utc: datetime.datetime) -> Iterator[_TimedRow]:
    """The truth track of ``states.csv`` as timed rows, without a datetime per point: the
    time text of ``start_utc`` plus each row's whole milliseconds, as :func:`utc_text`
    writes it."""
    if start_utc.tzinfo is not None:
        start_utc = start_utc.astimezone(datetime.timezone.utc).replace(tzinfo=None)
    clock = UtcClock(start_utc)
    return ((clock(t_s), lat, lon, alt) for t_s, lat, lon, alt in _truth_rows(states_csv))


def _grouped_waypoints(points: list[tuple[float, float]]) -> list[tuple[float, float, str]]:
    """Repeated positions become one waypoint named by all their indices (``WP 0,4,8``)."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, p in enumerate(points):
        groups.setdefault(p, []).append(i)
    return [(lat, lon, "WP " + ",".join(map(str, idx))) for (lat, lon), idx in groups.items()]


def write_flight_kml(path: str | Path, records: Iterable[Record], date: datetime.date, context=None,
                     run_dir: str | Path | None = None, name: str = "flight") -> None:
    """KML of decoded ``records`` and, from a run directory, its truth, waypoints and path.

    ``context`` is a :class:`hil.groundstation.context.RunContext` (or None); the truth
    comes from ``run_dir/states.csv`` when ``context`` has a start time.
    """
    _write_flight(Path(path), map(position_of, records), date, context, run_dir, name)


def _write_flight(path: Path, positions: Iterable[tuple[float, float, float, float]], date: datetime.date,
                  context, run_dir: str | Path | None, name: str) -> None:
    """:func:`write_flight_kml` of the records' :func:`hil.telemetry.position_of` tuples."""
    tracks: list[tuple[str, str, Iterable[_TimedRow]]] = []
    if context is not None and context.start_utc is not None and run_dir is not None:
        tracks.append(("truth (flown)", "truth", _truth_track(Path(run_dir) / "states.csv", context.start_utc)))
    tracks.append(("telemetry", "telemetry", _timed_rows(_telemetry_points(positions, date))))
    wps = list(context.waypoints_lat_lon) if context is not None else []
    _write_document(path, name, tracks, _grouped_waypoints(wps), wps,
                    context.h_d_m if context is not None else None)


def decode_capture(path: str | Path, hemispheres: tuple[str, str] = ("N", "W")) -> list[Record]:
    """The records of a uart0 TX capture (none when it is missing)."""
    return list(iter_capture(path, hemispheres))


def iter_capture(path: str | Path, hemispheres: tuple[str, str] = ("N", "W"),
                 chunk_bytes: int = 1 << 16) -> Iterator[Record]:
    """The records of a uart0 TX capture as the file is read (none when it is missing)."""
    dec = TelemetryDecoder("auto", *hemispheres)
    try:
        fh = open(path, "rb")
    except OSError:
        return
    with fh:
        while chunk := fh.read(chunk_bytes):
            yield from (i for i in dec.feed(chunk) if isinstance(i, Record))
    yield from (i for i in dec.flush() if isinstance(i, Record))


def write_run_kml(run_dir: str | Path, positions: Iterable[tuple[float, float, float, float]] | None = None) -> Path:
    """Write ``track.kml`` of a run directory from ``summary.json``, ``states.csv`` and the
    telemetry; a run without them gets a valid KML with what there is.

    ``positions`` are the run's records as its loop decoded them (a
    :class:`hil.telemetry.PositionLog`); None: decoded from ``uart0-tx.bin`` (a run
    directory on disk, e.g. one whose run was interrupted).
    """
    from hil.groundstation.context import RunContext
    run_dir = Path(run_dir)
    ctx = RunContext.from_run_dir(run_dir) or RunContext()
    start = ctx.start_utc or datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc)
    if positions is None:
        positions = map(position_of, iter_capture(run_dir / "uart0-tx.bin", ctx.hemispheres))
    out = run_dir / TRACK_KML
    _write_flight(out, positions, start.date(), ctx, run_dir, name=ctx.name or run_dir.name)
    return out
