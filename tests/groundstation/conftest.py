"""Shared pieces of the ground-station tests: a simulated clock and a MAVLink receiver.

The receiver is pymavlink bound on 127.0.0.1 (an ephemeral port): loopback only. It is
drained without blocking, which is enough on loopback (a datagram is queued at the
receiver when ``sendto`` returns) and bounds every test in count and time. While a
replay or a run is paced, the simulated clock's ``sleep`` lets the receiver act as a
ground station (answer heartbeats, ask for parameters and the mission).
"""
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
# The hand-built telemetry records of the decoder tests (telemetry_streams.py).
sys.path.insert(0, str(HERE.parent / "telemetry"))

from gcs_helpers import FakeClock, Receiver  # noqa: E402


@pytest.fixture
def receiver():
    rx = Receiver()
    yield rx
    rx.close()


@pytest.fixture
def clock():
    return FakeClock()


@pytest.fixture(autouse=True)
def _in_tmp_path(tmp_path, monkeypatch):
    """Every test from its own directory: ``decode --mavlink`` writes its tlog into the
    current one, which must never be the repository's."""
    monkeypatch.chdir(tmp_path)
