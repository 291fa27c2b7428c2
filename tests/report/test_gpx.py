"""track.gpx: valid GPX 1.1, read back with xml.etree."""
import datetime
import math
import xml.etree.ElementTree as ET

import pytest
from synthetic_run import LAT0_DEG, LON0_DEG, M_PER_DEG, write_run

from hil.report.gpx import GPX_NS, GpxTrack, UtcClock, utc_iso, write_gpx, write_run_gpx

NS = {"g": GPX_NS}


def parse(path):
    root = ET.parse(path).getroot()
    assert root.tag == f"{{{GPX_NS}}}gpx"
    assert root.get("version") == "1.1" and root.get("creator")
    return root


def test_write_gpx_round_trip(tmp_path):
    points = [("2009-08-01T18:30:00Z", 33.5647, -101.878, 992.0),
              ("2009-08-01T18:30:01Z", math.nan, -101.878, 992.0),     # no position: skipped
              ("2009-08-01T18:30:02Z", 33.56471234, -101.87801234, math.nan)]
    n = write_gpx(tmp_path / "t.gpx", points, [(33.5647, -101.878, "WP <0>&")], name="run 1")
    assert n == 2
    root = parse(tmp_path / "t.gpx")
    # GPX 1.1 schema order: wpt before trk
    assert [c.tag.split("}")[1] for c in root] == ["wpt", "trk"]
    assert root.find("g:wpt/g:name", NS).text == "WP <0>&"
    assert root.find("g:trk/g:name", NS).text == "run 1"
    pts = root.findall("g:trk/g:trkseg/g:trkpt", NS)
    assert len(pts) == 2
    # 7 decimals written: read back within half a unit of the last place
    assert float(pts[1].get("lat")) == pytest.approx(33.56471234, abs=5e-8)
    assert float(pts[1].get("lon")) == pytest.approx(-101.87801234, abs=5e-8)
    assert pts[0].find("g:ele", NS).text == "992.00" and pts[1].find("g:ele", NS) is None
    assert [p.find("g:time", NS).text for p in pts] == ["2009-08-01T18:30:00Z", "2009-08-01T18:30:02Z"]
    # ele precedes time inside trkpt (schema order)
    assert [c.tag.split("}")[1] for c in pts[0]] == ["ele", "time"]


@pytest.mark.parametrize("lat, lon, what", [(91.0, 0.0, "latitude"), (0.0, -180.5, "longitude")])
def test_out_of_range_coordinates(tmp_path, lat, lon, what):
    with pytest.raises(ValueError, match=f"track point 0 .*{what}"):
        write_gpx(tmp_path / "t.gpx", [("2009-08-01T18:30:00Z", lat, lon, 0.0)])
    assert not (tmp_path / "t.gpx").exists()


def test_utc_iso():
    start = datetime.datetime(2009, 8, 1, 18, 30, 0)
    assert utc_iso(start, 0.0) == "2009-08-01T18:30:00Z"
    assert utc_iso(start, 0.1) == "2009-08-01T18:30:00.100Z"
    assert utc_iso(start, 5429.9996) == "2009-08-01T20:00:30Z"   # rounded to the millisecond
    assert utc_iso(start, 20000.0) == "2009-08-02T00:03:20Z"      # past midnight: next day


def test_write_run_gpx(tmp_path):
    d = write_run(tmp_path / "r", seconds=20)
    root = parse(write_run_gpx(d))
    pts = root.findall("g:trk/g:trkseg/g:trkpt", NS)
    assert len(pts) == 201
    assert pts[10].find("g:time", NS).text == "2009-08-01T18:30:01Z"
    assert pts[11].find("g:time", NS).text == "2009-08-01T18:30:01.100Z"
    # at t = 10 s the square has flown 200 m north (see synthetic_run)
    assert float(pts[100].get("lat")) == pytest.approx(LAT0_DEG + 200 / M_PER_DEG, abs=1e-6)
    assert float(pts[100].get("lon")) == pytest.approx(LON0_DEG, abs=1e-6)
    names = sorted(w.find("g:name", NS).text for w in root.findall("g:wpt", NS))
    assert names == ["WP 0,4,8", "WP 1,5", "WP 2,6", "WP 3,7"]


def test_gpx_from_partial_run_and_explicit_start(tmp_path):
    d = write_run(tmp_path / "r", seconds=5)
    text = (d / "states.csv").read_text()
    (d / "states.csv").write_text(text[:-5])
    (d / "summary.json").unlink()
    root = parse(write_run_gpx(d, start_utc_iso="2010-01-02T03:04:05Z"))
    pts = root.findall("g:trk/g:trkseg/g:trkpt", NS)
    assert len(pts) == 50   # 51 rows, the cut one dropped
    assert pts[0].find("g:time", NS).text == "2010-01-02T03:04:05Z"
    assert root.findall("g:wpt", NS) == []


def test_gpx_of_a_run_without_rows(tmp_path):
    (tmp_path / "states.csv").write_text("t_s,lat_deg,lon_deg,alt_msl_m\n")
    root = parse(write_run_gpx(tmp_path))
    assert root.findall("g:trk/g:trkseg/g:trkpt", NS) == []
    assert root.find("g:trk/g:trkseg", NS) is not None


def elementtree_gpx(points, waypoints, name):
    """The same document built as a tree and serialised by xml.etree (the reference)."""
    import io
    ET.register_namespace("", GPX_NS)
    q = lambda tag: f"{{{GPX_NS}}}{tag}"  # noqa: E731
    xsi = "http://www.w3.org/2001/XMLSchema-instance"
    ET.register_namespace("xsi", xsi)
    root = ET.Element(q("gpx"), {"version": "1.1", "creator": "uav-hil-bench",
                                 f"{{{xsi}}}schemaLocation": f"{GPX_NS} http://www.topografix.com/GPX/1/1/gpx.xsd"})
    for lat, lon, wname in waypoints:
        wpt = ET.SubElement(root, q("wpt"), lat=f"{lat:.7f}", lon=f"{lon:.7f}")
        ET.SubElement(wpt, q("name")).text = wname
    trk = ET.SubElement(root, q("trk"))
    if name:
        ET.SubElement(trk, q("name")).text = name
    seg = ET.SubElement(trk, q("trkseg"))
    for t, lat, lon, alt in points:
        if not (math.isfinite(lat) and math.isfinite(lon)):
            continue
        pt = ET.SubElement(seg, q("trkpt"), lat=f"{lat:.7f}", lon=f"{lon:.7f}")
        if math.isfinite(alt):
            ET.SubElement(pt, q("ele")).text = f"{alt:.2f}"
        ET.SubElement(pt, q("time")).text = t
    out = io.BytesIO()
    ET.ElementTree(root).write(out, encoding="UTF-8", xml_declaration=True)
    return out.getvalue()


@pytest.mark.parametrize("n_points, name", [(0, "run"), (1, ""), (25, 'a&b <c> "d" é'), (3, "x")])
def test_streamed_track_is_what_elementtree_writes(tmp_path, n_points, name):
    import random
    rng = random.Random(n_points)
    points = [(f"2009-08-01T18:30:{i:02d}Z", rng.uniform(-90, 90), rng.uniform(-180, 180),
               rng.choice([rng.uniform(-500, 9000), math.nan])) for i in range(n_points)]
    if n_points > 2:
        points[1] = (points[1][0], math.nan, 0.0, 0.0)
    waypoints = [(33.5647, -101.878, "WP 0,4,8"), (-1.0, 2.0, "")][: n_points % 3]
    # Written a few points at a time, as a run streams them.
    track = GpxTrack(tmp_path / "t.gpx", waypoints, name)
    for i in range(0, n_points, 4):
        track.add(points[i:i + 4])
    track.close()
    assert (tmp_path / "t.gpx").read_bytes() == elementtree_gpx(points, waypoints, name)
    assert track.count == sum(math.isfinite(lat) and math.isfinite(lon) for _, lat, lon, _ in points)


def test_a_refused_track_point_is_named_by_its_place_in_the_whole_track(tmp_path):
    track = GpxTrack(tmp_path / "t.gpx")
    track.add([("a", math.nan, 0.0, 0.0), ("b", 1.0, 2.0, 3.0)])       # the first point is skipped
    track.add(iter([("c", 1.0, 2.0, 3.0)]))
    with pytest.raises(ValueError, match=r"track point 4 \(e\): latitude 91.0"):
        track.add([("d", 1.0, 2.0, math.nan), ("e", 91.0, 2.0, 3.0)])
    track.abort()
    assert track.count == 3 and list(tmp_path.iterdir()) == []


def test_utc_clock_is_utc_iso():
    for start in (datetime.datetime(2009, 8, 1, 23, 59, 58), datetime.datetime(2010, 1, 2, 3, 4, 5, 250000)):
        clock = UtcClock(start)
        for k in range(0, 40000, 7):
            t_s = k * 0.1 + (0.0004 if k % 3 else 0.0)
            assert clock(t_s) == utc_iso(start, t_s)
