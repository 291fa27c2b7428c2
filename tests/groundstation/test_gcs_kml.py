"""KML written outside a run: a capture alone, a killed run, a run that never started."""
import datetime
from pathlib import Path

import pytest
from click.testing import CliRunner
from fastkml import kml

from hil.groundstation.kml import telemetry_points, write_kml, write_run_kml
from hil.telemetry import Record, TelemetryDecoder
from hil.telemetry_cli import telemetry
from telemetry_streams import Fix, FirmwareStrings

GOLDEN = Path(__file__).parent.parent / "golden" / "telemetry" / "straight-north-20s.tx0.bin"
UTC = datetime.timezone.utc


def parse(path):
    doc = kml.KML.parse(str(path)).features[0]       # validates against the KML schema
    return doc, {f.name: f for f in doc.features}


def records(data):
    dec = TelemetryDecoder()
    return [i for i in dec.feed(data) + dec.flush() if isinstance(i, Record)]


def test_decode_kml_of_a_capture_alone(tmp_path):
    capture = tmp_path / "c.bin"
    capture.write_bytes(GOLDEN.read_bytes())
    out = tmp_path / "c.kml"
    res = CliRunner().invoke(telemetry, ["decode", str(capture), "--kml", str(out), "--date", "2009-08-01"])
    assert res.exit_code == 0, res.output
    doc, feats = parse(out)
    assert set(feats) == {"telemetry", "waypoints"}          # no run: no truth, no plan
    items = feats["telemetry"].kml_geometry.track_items
    # GGA times 183000..183019 of the golden capture, on the date given
    assert [i.when.dt for i in items] == [datetime.datetime(2009, 8, 1, 18, 30, k, tzinfo=UTC) for k in range(20)]
    for item, rec in zip(items, records(GOLDEN.read_bytes())):
        assert (item.coord.x, item.coord.y, item.coord.z) == pytest.approx(
            (rec.lon_deg, rec.lat_deg, rec.alt_msl_m), abs=1e-9)


def test_gps_time_wraps_to_the_next_day():
    fw = FirmwareStrings()
    data = b"".join(fw.record(Fix(33, 338820, 101, 526800, b"990.0", b"000", b"0100.8", 2051, 2039, 2597,
                                  hhmmss, 1.0, 0.0, 3011)) for hhmmss in ("235958", "235959", "000000"))
    pts = telemetry_points(records(data), datetime.date(2009, 8, 1))
    assert [p.when for p in pts] == [datetime.datetime(2009, 8, 1, 23, 59, 58, tzinfo=UTC),
                                     datetime.datetime(2009, 8, 1, 23, 59, 59, tzinfo=UTC),
                                     datetime.datetime(2009, 8, 2, 0, 0, 0, tzinfo=UTC)]


def test_a_record_off_the_globe_is_left_out():
    # lat "99" degrees: formats fine (two digits), flagged lat_range by the plausibility check
    fw = FirmwareStrings()
    data = b"".join(fw.record(Fix(deg, 338820, 101, 526800, b"990.0", b"000", b"0100.8", 2051, 2039, 2597,
                                  hhmmss, 1.0, 0.0, 3011)) for deg, hhmmss in ((33, "120000"), (99, "120001")))
    assert [p.lat_deg for p in telemetry_points(records(data), datetime.date(2009, 8, 1))] == [
        pytest.approx(33 + 33.882 / 60)]


def test_a_killed_run_keeps_its_complete_rows(tmp_path):
    (tmp_path / "summary.json").write_text('{"scenario": "x", "start_utc_iso": "2009-08-01T18:30:00Z", '
                                           '"waypoints_lat_lon": [[33.5647, -101.878], [33.568, -101.878]]}')
    (tmp_path / "states.csv").write_text("t_s,lat_deg,lon_deg,alt_msl_m\n0.0,33.5647,-101.878,992.0\n"
                                         "0.1,33.56472,-101.878,992.1\n0.2,33.5")
    (tmp_path / "uart0-tx.bin").write_bytes(GOLDEN.read_bytes()[:10 + 98 * 4 + 50])   # cut in record 5
    _, feats = parse(write_run_kml(tmp_path))
    truth = feats["truth (flown)"].kml_geometry.track_items
    assert [(i.coord.y, i.when.dt.microsecond) for i in truth] == [(33.5647, 0), (33.56472, 100000)]
    assert len(feats["telemetry"].kml_geometry.track_items) == 4
    assert feats["planned path"].kml_geometry is not None


def test_a_run_that_never_started_gets_a_valid_kml(tmp_path):
    (tmp_path / "summary.json").write_text('{"scenario": "x", "complete": false}')
    doc, feats = parse(write_run_kml(tmp_path))
    assert doc.name == "x" and "planned path" not in feats


def test_coordinates_off_the_globe_are_refused(tmp_path):
    with pytest.raises(ValueError, match="waypoint 0"):
        write_kml(tmp_path / "x.kml", name="x", waypoints=[(91.0, 0.0, "WP 0")])


def elementtree_kml(name, tracks, waypoints, planned_path, plan_alt_m):
    """The same document built as a tree and serialised by xml.etree (the reference)."""
    import io
    import math
    import xml.etree.ElementTree as ET

    from hil.groundstation.kml import GX_NS, KML_NS, STYLES, kml_time
    ET.register_namespace("", KML_NS)
    ET.register_namespace("gx", GX_NS)
    q = lambda tag: f"{{{KML_NS}}}{tag}"  # noqa: E731
    root = ET.Element(q("kml"))
    doc = ET.SubElement(root, q("Document"))
    ET.SubElement(doc, q("name")).text = name
    ET.SubElement(doc, q("description")).text = "written by uav-hil-bench"
    for style_id, (color, width) in STYLES.items():
        style = ET.SubElement(doc, q("Style"), id=style_id)
        ET.SubElement(ET.SubElement(style, q("IconStyle")), q("color")).text = color
        line = ET.SubElement(style, q("LineStyle"))
        ET.SubElement(line, q("color")).text = color
        ET.SubElement(line, q("width")).text = str(width)
    mode = "absolute" if plan_alt_m is not None else "clampToGround"
    alt_text = f"{plan_alt_m:.2f}" if plan_alt_m is not None else "0"
    for track_name, style_id, points in tracks:
        mark = ET.SubElement(doc, q("Placemark"))
        ET.SubElement(mark, q("name")).text = track_name
        ET.SubElement(mark, q("styleUrl")).text = "#" + style_id
        track = ET.SubElement(mark, f"{{{GX_NS}}}Track")
        ET.SubElement(track, q("altitudeMode")).text = "absolute"
        good = [p for p in points if math.isfinite(p.lat_deg) and math.isfinite(p.lon_deg)]
        for p in good:
            ET.SubElement(track, q("when")).text = kml_time(p.when)
        for p in good:
            alt = p.alt_msl_m if math.isfinite(p.alt_msl_m) else 0.0
            ET.SubElement(track, f"{{{GX_NS}}}coord").text = f"{p.lon_deg:.9f} {p.lat_deg:.9f} {alt:.4f}"
    folder = ET.SubElement(doc, q("Folder"))
    ET.SubElement(folder, q("name")).text = "waypoints"
    for lat, lon, wname in waypoints:
        mark = ET.SubElement(folder, q("Placemark"))
        ET.SubElement(mark, q("name")).text = wname
        ET.SubElement(mark, q("styleUrl")).text = "#plan"
        point = ET.SubElement(mark, q("Point"))
        ET.SubElement(point, q("altitudeMode")).text = mode
        ET.SubElement(point, q("coordinates")).text = f"{lon:.9f},{lat:.9f},{alt_text}"
    if planned_path:
        mark = ET.SubElement(doc, q("Placemark"))
        ET.SubElement(mark, q("name")).text = "planned path"
        ET.SubElement(mark, q("styleUrl")).text = "#plan"
        line = ET.SubElement(mark, q("LineString"))
        ET.SubElement(line, q("tessellate")).text = "1"
        ET.SubElement(line, q("altitudeMode")).text = mode
        ET.SubElement(line, q("coordinates")).text = " ".join(f"{lon:.9f},{lat:.9f},{alt_text}"
                                                              for lat, lon in planned_path)
    out = io.BytesIO()
    ET.ElementTree(root).write(out, encoding="UTF-8", xml_declaration=True)
    return out.getvalue()


@pytest.mark.parametrize("n_points, name, plan_alt_m", [(0, "run", None), (2500, "a & <b>", 992.0), (7, "", 3.5)])
def test_streamed_kml_is_what_elementtree_writes(tmp_path, n_points, name, plan_alt_m):
    import math
    import random

    from hil.groundstation.kml import TrackPoint
    rng = random.Random(n_points)
    t0 = datetime.datetime(2009, 8, 1, 18, 30, tzinfo=UTC)
    points = [TrackPoint(t0 + datetime.timedelta(milliseconds=100 * i), rng.uniform(-90, 90),
                         rng.uniform(-180, 180), rng.choice([rng.uniform(0, 9000), math.nan]))
              for i in range(n_points)]
    if points:
        points[0] = TrackPoint(t0, math.nan, 1.0, 1.0)
    tracks = [("truth (flown)", "truth", points), ("telemetry", "telemetry", points[::10])][: 1 + n_points % 2]
    waypoints = [(33.5647, -101.878, "WP 0,4,8"), (33.568, -101.878, "WP <1>")][: n_points % 3]
    path = [(lat, lon) for lat, lon, _ in waypoints]
    write_kml(tmp_path / "t.kml", name=name, tracks=[(a, b, iter(c)) for a, b, c in tracks],
              waypoints=waypoints, planned_path=path, plan_alt_m=plan_alt_m)
    assert (tmp_path / "t.kml").read_bytes() == elementtree_kml(name, tracks, waypoints, path, plan_alt_m)
    assert list(tmp_path.iterdir()) == [tmp_path / "t.kml"]     # no scratch file left


def test_a_refused_point_leaves_no_file(tmp_path):
    from hil.groundstation.kml import TrackPoint
    bad = [TrackPoint(datetime.datetime(2009, 8, 1, tzinfo=UTC), 95.0, 0.0, 0.0)]
    with pytest.raises(ValueError, match="truth point 0"):
        write_kml(tmp_path / "x.kml", name="x", tracks=[("truth", "truth", bad)])
    assert list(tmp_path.iterdir()) == []


def test_track_times_are_kml_time_of_each_point():
    # The per-second memo of the track writer against kml_time itself, point by point:
    # naive and aware times, another zone than UTC, seconds repeated, a day changed.
    from hil.groundstation.kml import kml_time
    from hil.report.gpx import UtcText
    plus2 = datetime.timezone(datetime.timedelta(hours=2))
    t0 = datetime.datetime(2009, 8, 1, 23, 59, 58, 900000)
    times = [t0 + datetime.timedelta(milliseconds=ms) for ms in (0, 50, 100, 1100, 1100, 2100, 2101, 3000)]
    times += [t.replace(tzinfo=UTC) for t in times] + [t.replace(tzinfo=plus2) for t in times]
    clock = UtcText()
    assert [clock(t) for t in times] == [kml_time(t) for t in times]
    # And kml_time against xsd:dateTime written out: UTC, milliseconds only when there are any.
    assert [kml_time(t) for t in times] == [
        (t.astimezone(UTC) if t.tzinfo else t).strftime("%Y-%m-%dT%H:%M:%S")
        + (f".{t.microsecond // 1000:03d}" if t.microsecond else "") + "Z" for t in times]


def test_truth_rows_are_read_as_dictreader_reads_them(tmp_path):
    # Blank lines, a short row, an unreadable value, an empty altitude, a column named
    # twice (the last counts): the points are those of csv.DictReader's rows.
    import csv
    import math

    from hil.groundstation.kml import truth_points
    text = ("t_s,lat_deg,x,lon_deg,alt_msl_m,lat_deg\n0.0,1.0,9,2.0,3.0,4.0\n\n0.1,1.1,9,2.1\n"
            "0.2,1.2,9,2.2,,4.2\n0.3,bad,9,2.3,3.3,4.3\n0.4,1.4,9\nnan,1,9,2,3,4\n0.5,1.5,9,2.5,3.5,4.5,extra\n"
            '"0.6",1.6,"9,9",2.6,3.6,4.6\n')
    (tmp_path / "states.csv").write_text(text)
    start = datetime.datetime(2009, 8, 1, 18, 30, tzinfo=UTC)
    expected = []
    for row in csv.DictReader(text.splitlines(keepends=True)):
        try:
            t, lat, lon = float(row["t_s"]), float(row["lat_deg"]), float(row["lon_deg"])
            alt = float(row.get("alt_msl_m") or "nan")
        except (TypeError, ValueError):
            continue
        if math.isfinite(t):
            expected.append((start + datetime.timedelta(milliseconds=round(t * 1000)), lat, lon, alt))
    got = [(p.when, p.lat_deg, p.lon_deg, p.alt_msl_m) for p in truth_points(tmp_path / "states.csv", start)]
    assert len(got) == 5 and str(got) == str(expected)      # str: nan == nan
    assert [p[1] for p in got] == [4.0, 4.2, 4.3, 4.5, 4.6]     # the last lat_deg column
    (tmp_path / "states.csv").write_text("t_s,lon_deg,alt_msl_m\n0.0,2.0,3.0\n")
    assert truth_points(tmp_path / "states.csv", start) == []


@pytest.mark.parametrize("start", [
    datetime.datetime(2009, 8, 1, 18, 30, tzinfo=UTC),
    datetime.datetime(2009, 8, 1, 23, 59, 59, 250000, tzinfo=UTC),           # not on a whole second
    datetime.datetime(2009, 8, 1, 20, 30, tzinfo=datetime.timezone(datetime.timedelta(hours=2))),
])
def test_run_truth_track_is_what_write_kml_writes_of_its_points(tmp_path, start):
    # A run's track.kml takes the truth rows with their time already formatted (no
    # datetime per point): the same text as write_kml of truth_points' TrackPoints.
    from hil.groundstation.kml import truth_points, write_flight_kml
    from hil.groundstation.context import RunContext
    rows = ["t_s,lat_deg,lon_deg,alt_msl_m"] + [f"{0.1 * i:.1f},33.{i:04d},-101.{i:04d},{992 + i * 0.01:.2f}"
                                                 for i in range(25)]
    rows[5] = '"0.4",33.5,-101.5,'                   # quoted, no altitude
    rows[7] = "0.6,nan,-101.6,990"                   # left out of the track
    (tmp_path / "states.csv").write_text("\n".join(rows) + "\n")
    ctx = RunContext(waypoints_lat_lon=[(33.0, -101.0)], h_d_m=992.0, start_utc=start, name="n")
    write_flight_kml(tmp_path / "run.kml", [], start.date(), ctx, tmp_path, name="n")
    write_kml(tmp_path / "points.kml", name="n",
              tracks=[("truth (flown)", "truth", truth_points(tmp_path / "states.csv", start)),
                      ("telemetry", "telemetry", [])],
              waypoints=[(33.0, -101.0, "WP 0")], planned_path=[(33.0, -101.0)], plan_alt_m=992.0)
    text = (tmp_path / "run.kml").read_text()
    assert text == (tmp_path / "points.kml").read_text()
    assert text.count("<gx:coord>") == 24 and "-101.500000000 33.500000000 0.0000" in text
