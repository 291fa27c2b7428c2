"""The run directory's writer: rows and log lines gathered in memory, written per epoch."""
import csv
import datetime
import math

from hil.report.writer import EPOCH_COLUMNS, STATE_COLUMNS, STATE_FORMATS, EpochRow, RunWriter


def test_epoch_row_is_the_header_and_empty_cells_are_none(tmp_path):
    w = RunWriter(tmp_path)
    row = EpochRow(t_s=1.0, fix_sent=1, gps_lat_deg=None, gps_lon_deg=None, gps_alt_msl_m=None,
                   gps_course_deg=None, gps_speed_kmh=None, waypoint_index=0, cross_track_m=0.1,
                   path_distance_m=0.1, course_desired_deg=0.0, alt_desired_m=992, north_m=1.0 / 3.0,
                   east_m=0.0, course_deg=0.0, alt_msl_m=992.0, phi_deg=math.nan, theta_deg=0.0,
                   tlm_gps_time="183001", faults="a;b")
    w.epoch_row(row)
    w.close()
    with open(tmp_path / "epochs.csv", newline="") as fh:
        header, cells = list(csv.reader(fh))
    assert header == EPOCH_COLUMNS == list(EpochRow._fields)
    got = dict(zip(header, cells))
    assert got["gps_lat_deg"] == "" and got["tlm_records"] == "0" and got["alt_desired_m"] == "992"
    assert float(got["north_m"]) == 1.0 / 3.0 and got["phi_deg"] == "nan" and got["faults"] == "a;b"


def test_state_rows_formatted_in_bulk_as_one_by_one(tmp_path):
    w = RunWriter(tmp_path)
    rows = [tuple(math.pi * (i + 1) * (j + 1) / 7 for j in range(len(STATE_COLUMNS))) for i in range(25)]
    w.state_rows(rows[:10])
    w.state_rows(rows[10:])
    w.close()
    lines = (tmp_path / "states.csv").read_text().splitlines()
    assert lines[0].split(",") == STATE_COLUMNS
    fmt = list(STATE_FORMATS.values())
    assert lines[1:] == [",".join(f % v for f, v in zip(fmt, r)) for r in rows]


def test_io_lines_keep_their_tick_and_order(tmp_path):
    w = RunWriter(tmp_path)
    w.io_tick = 5
    w.io_line(">", [b"T 3277\n", b"S 12\n"])
    w.io_line("<", "H firmware-model 1 lockstep")       # one line, as text
    w.io_line(">", [bytearray(b"B 1\n"), "A 2\n", b"N 3\n\n"])   # mixed types, line ends stripped
    w.io_tick = 7
    w.io_line("<", [b"D 7f 00", b"E bad \xff byte"])
    w.flush()
    w.io_line(">", [b"Q\n"])
    w.close()
    assert (tmp_path / "io.log").read_text(encoding="utf-8").splitlines() == [
        "5 > T 3277", "5 > S 12", "5 < H firmware-model 1 lockstep", "5 > B 1", "5 > A 2", "5 > N 3",
        "7 < D 7f 00",
        "7 < E bad \ufffd byte", "7 > Q"]


def test_track_streams_with_the_states(tmp_path):
    w = RunWriter(tmp_path)
    w.begin_track(datetime.datetime(2009, 8, 1, 18, 30), [[33.5647, -101.878]], "run")
    row = [0.0] * len(STATE_COLUMNS)
    row[STATE_COLUMNS.index("t_s")] = 0.1
    # Values whose rounding to the GPX's decimals differs from that of their states.csv
    # text (found by search): the track must hold what the file holds.
    row[STATE_COLUMNS.index("lat_deg")] = 33.5899818496      # "33.589981850" in states.csv
    row[STATE_COLUMNS.index("lon_deg")] = -101.878
    row[STATE_COLUMNS.index("alt_msl_m")] = 994.24496        # "994.2450"
    w.state_rows([tuple(row)])
    assert not (tmp_path / "track.gpx").exists()    # in place only once complete
    w.close()
    text = (tmp_path / "track.gpx").read_text()
    # The point as states.csv holds it (latitude to 1e-9 deg), then to the GPX's 1e-7.
    assert '<trkpt lat="33.5899819" lon="-101.8780000"><ele>994.25</ele><time>2009-08-01T18:30:00.100Z</time>' in text
    assert '<wpt lat="33.5647000" lon="-101.8780000"><name>WP 0</name></wpt>' in text
