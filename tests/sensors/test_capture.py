"""Recorded NMEA logs: grouping into bursts, pacing in ticks, the first fix as origin."""
import pytest

from hil.config import ConfigError, default_config, loads_config
from hil.compose import capture_setup
from hil.sensors.capture import CaptureError, CapturePlayer, burst_offsets_s, read_capture
from nmea import frame

GGA = "GPGGA,{t},3333.8820,N,10152.6800,W,1,08,1.0,990.0,M,-22.0,M,,"
VTG = "GPVTG,000,T,,M,054.4,N,0100.8,K"


def write(tmp_path, *lines, name="log.nmea"):
    path = tmp_path / name
    path.write_bytes(b"".join(line if isinstance(line, bytes) else (line + "\n").encode() for line in lines))
    return path


def s(body):
    return frame(body, max_chars=None).rstrip("\r\n")


def test_bursts_follow_the_seconds_of_the_time_field(tmp_path):
    path = write(tmp_path, "# Name: a test log", s(GGA.format(t="183000")), s(VTG),
                 b"\xb5b\x01\x07 binary protocol bytes\n",
                 # two fixes within one second (a 2 Hz receiver) make one burst
                 s(GGA.format(t="183001.00")), s(VTG), s(GGA.format(t="183001.50")), s(VTG),
                 # 18:30:02 missing; 18:30:03
                 s(GGA.format(t="183003")), s(VTG))
    cap = read_capture(path)
    assert [len(b.sentences) for b in cap.bursts] == [2, 4, 2]
    assert [b.second for b in cap.bursts] == [66600, 66601, 66603]
    assert cap.skipped_lines == 1
    assert burst_offsets_s(cap) == [0, 1, 3]         # the missing second stays silent
    assert cap.first_fix.lat_deg == pytest.approx(33 + 33.882 / 60, abs=1e-12)
    assert cap.first_fix.lon_deg == pytest.approx(-(101 + 52.68 / 60), abs=1e-12)


def test_pacing_in_ticks_at_the_wire_rate(tmp_path):
    path = write(tmp_path, *(x for t in range(3) for x in (s(GGA.format(t=f"18300{t}")), s(VTG))))
    player = CapturePlayer(read_capture(path), baud=9600)
    burst, ticks = player.burst(1, 32768)
    n = len(burst.payload)
    # byte k has arrived (k + 1) * 10 bits / 9600 s after the second boundary, rounded up
    assert ticks == [32768 + -(-(k + 1) * 10 * 32768 // 9600) for k in range(n)]
    assert player.burst(7, 7 * 32768) == (None, [])


def test_a_burst_too_long_for_its_second_delays_the_next(tmp_path):
    path = write(tmp_path, *(x for t in range(2) for x in (s(GGA.format(t=f"18300{t}")), s(VTG))))
    player = CapturePlayer(read_capture(path), baud=600)         # 60 bytes a second
    burst, first = player.burst(0, 0)
    _, second = player.burst(1, 32768)
    assert len(burst.payload) > 60 and first[-1] > 32768      # GGA + VTG: 107 bytes, 1.8 s
    assert second[0] == first[-1] + -(-10 * 32768 // 600)
    assert player.late_bursts == 1 and player.max_lag_s == pytest.approx((first[-1] - 32768) / 32768)


def test_first_fix_origin_and_the_firmwares_view_of_other_hemispheres(tmp_path):
    # 52.2 N 21.0 E (the GPS 17N capture's place): the firmware reads 21.0 W.
    path = write(tmp_path, s("GPGGA,093802,5213.1439,N,02100.6511,E,2,10,0.9,137.2,M,36.2,M,,"), s(VTG))
    cfg = loads_config(f'[gps]\ncapture = "{path}"\n')
    flown, cap, notes = capture_setup(cfg)
    lat, lon = 52 + 13.1439 / 60, 21 + 0.6511 / 60
    assert (flown.scenario.origin_lat_deg, flown.scenario.origin_lon_deg) == pytest.approx((lat, lon))
    assert (flown.firmware.origin_lat_deg, flown.firmware.origin_lon_deg) == pytest.approx((lat, -lon))
    assert any("NE quarter" in n and "mirrored" in n for n in notes)
    kept, _, _ = capture_setup(loads_config(f'[gps]\ncapture = "{path}"\ncapture_origin = "scenario"\n'))
    assert kept.firmware == default_config().firmware


def test_bad_logs_are_refused_with_the_file_named(tmp_path):
    empty = write(tmp_path, "# nothing but comments", name="empty.log")
    with pytest.raises(CaptureError, match=r"empty\.log: no NMEA sentence"):
        read_capture(empty)
    assert issubclass(CaptureError, ConfigError)                 # exit 2, as a bad key
    with pytest.raises(ConfigError, match=r"\[gps\] capture: expected a readable NMEA log file"):
        loads_config('[gps]\ncapture = "/no/such/log.nmea"\n')
