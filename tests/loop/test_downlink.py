"""The run's one decoding of the downlink: what each consumer is handed.

Bytes are built by hand (tests/telemetry/telemetry_streams.py): the golden flight's first
record, 33 deg 33.8820 min, 101 deg 52.6800 min, 990.0 m, 18:30:00 (66,600 s of the day).
"""
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "telemetry"))
from telemetry_streams import TEXTS, assemble, calibration_packet, texts  # noqa: E402

from hil import compose  # noqa: E402
from hil.config import loads_config  # noqa: E402
from hil.loop.recorder import Downlink  # noqa: E402
from hil.telemetry import Calibration, Record, TelemetryDecoder  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
LAT_DEG = 33 + 33.882 / 60
LON_DEG = 101 + 52.68 / 60


def test_each_epoch_hands_over_its_items_in_stream_order():
    dl = Downlink(TelemetryDecoder("listing"))
    cal, first, second = calibration_packet(2327), assemble(TEXTS), assemble(texts(time=b"183001"))
    stream = cal + b"\x55" * 5 + first + second
    # The bytes of epoch 0 end inside the first record: it belongs to epoch 1.
    assert dl.feed(0.2, stream[:60]) == []
    assert [type(i) for i in dl.end_epoch() + dl.last_epoch_items] == [Calibration]
    got = dl.feed(1.2, stream[60:])
    assert [r.gps_time for r in got] == ["183000", "183001"]
    assert dl.end_epoch() == got
    assert [(i.offset, type(i)) for i in dl.last_epoch_items] == [(15, Record), (15 + 98, Record)]
    assert dl.calibrations == [{"t_s": 0.2, "vmax_code": 2327}] and dl.records == 2
    assert dl.end_epoch() == [] and dl.last_epoch_items == []      # an epoch without bytes
    # What the KML's telemetry track is drawn from: 32 bytes a record.
    assert list(dl.positions) == [(66600.0, LAT_DEG, -LON_DEG, 990.0), (66601.0, LAT_DEG, -LON_DEG, 990.0)]


def test_a_record_before_the_first_gga_has_no_position():
    nul = {k: b"\x00" * len(TEXTS[k]) for k in ("lat_deg", "lat_min", "lon_deg", "lon_min", "time")}
    dl = Downlink(TelemetryDecoder("listing"))
    dl.feed(0.0, assemble(texts(**nul)))
    ((t, lat, lon, alt),) = list(dl.positions)
    assert math.isnan(t) and math.isnan(lat) and math.isnan(lon) and alt == 990.0


@pytest.mark.parametrize("origin, signs", [((33.5647, -101.878), (1, -1)), ((-33.5647, 101.878), (-1, 1))])
def test_the_run_decodes_with_the_hemispheres_of_its_waypoints(origin, signs):
    cfg = loads_config((REPO / "bench.toml").read_text(), "bench.toml",
                       [f"scenario.origin_lat_deg={origin[0]}", f"scenario.origin_lon_deg={origin[1]}"])
    dl = Downlink(compose.telemetry_decoder(cfg))
    (rec,) = dl.feed(0.0, assemble(TEXTS))
    assert (rec.lat_deg, rec.lon_deg) == (signs[0] * LAT_DEG, signs[1] * LON_DEG)
