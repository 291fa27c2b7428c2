"""Flying through the analog updates, states rows and the uart0 runs that do not complete a
fix in one kernel call changes nothing:
the run gives the same files as one kernel call per stretch (docs/bench.md, loop step 4)."""
from __future__ import annotations

import base64
import gzip
import re
import shutil

import pytest

from hil.config import load_config
from hil.loop.schedule import Schedule
from hil.runner import run_bench
from hil.world import World

from bench_helpers import REPO

# What differs between two runs of the same flight: the wall clock and the board's pid.
WALL = re.compile(rb'"(pid|wall_seconds|real_time_factor|startup_seconds|wall_s|created|started_at'
                  rb'|timing[^"]*|lateness[^"]*)": [^,\n}]*')
HTML_WALL = re.compile(rb'<tr><td>(wall-clock time|real-time factor|board start-up)</td>'
                       rb'<td class="num">[^<]*</td></tr>')
# report.html carries the files (summary.json among them) gzip-compressed, and their sizes.
DATA_GZ = re.compile(rb'data-gz="([^"]*)"')
FILE_SIZE = re.compile(rb'<span class="muted">[^<]*, (in this page|beside it)</span>')


def _no_wall(data: bytes) -> bytes:
    data = DATA_GZ.sub(lambda m: b'data-gz="' + _no_wall(gzip.decompress(base64.b64decode(m.group(1)))) + b'"', data)
    return FILE_SIZE.sub(b"", HTML_WALL.sub(b"", WALL.sub(lambda m: b'"' + m.group(1) + b'": X', data)))


def stretch_by_stretch(self, k):
    """The loop's step 4 as one kernel call per stretch: every source active, so the
    loop stops at the next analog update, states row or anything else due."""
    steps = [when.next_step(k) for when in self.whens]
    return min([self.total_steps, *(step for step in steps if step is not None)]), []


def files(run_dir):
    out = {}
    for path in sorted(run_dir.rglob("*")):
        if path.is_file() and path.suffix != ".png":
            data = path.read_bytes()
            if path.name in ("summary.json", "properties.json", "report.html"):
                data = _no_wall(data)
            out[str(path.relative_to(run_dir))] = data
    return out


def flown(tmp_path, sets):
    """The run's files (each run in the same directory: the reports name it)."""
    cfg = load_config(REPO / "bench.toml", ["output.plots=false", *sets])
    run_dir = tmp_path / "run"
    run_bench(cfg, run_dir, progress="none")
    got = files(run_dir)
    shutil.rmtree(run_dir)
    return got


@pytest.mark.parametrize("sets", [
    # Into the ground (docs/sweeps.md): the impact falls inside a stretch.
    ["ir.roll_vmax_v=2.7", "scenario.duration_s=60"],
    # Analog updates and rows at other rates than each other.
    ["scenario.duration_s=12", "output.states_rate_hz=50", "ir.update_hz=5"],
])
def test_one_call_through_the_periodic_boundaries_gives_the_same_files(tmp_path, monkeypatch, sets):
    calls = []
    real = World.step_stretches
    monkeypatch.setattr(World, "step_stretches", lambda w, dt_s, counts: calls.append(len(counts)) or real(w, dt_s, counts))
    merged = flown(tmp_path, sets)
    assert calls and max(calls) >= 3        # several boundaries in one call
    monkeypatch.setattr(Schedule, "stretch", stretch_by_stretch)
    split = flown(tmp_path, sets)
    assert merged.keys() == split.keys() and "states.csv" in merged and "io.log" in merged
    for name in merged:
        assert merged[name] == split[name], name
    if sets[0].startswith("ir.roll"):
        assert b'"crashed_at_s": null' not in merged["summary.json"]


def test_a_new_passive_source_plugs_in_by_registering_and_changes_no_file(tmp_path, monkeypatch):
    # A source due every 0.25 s (25 steps of the default 10 ms) that only reads the state:
    # registered in Bench.sources, it is fired at each of its boundaries (stops inside
    # the stretches) and, reading only, leaves every output as it was.
    from hil.bench import Bench
    from hil.loop.schedule import EverySource

    class Probe(EverySource):
        active = False

        def __init__(self, world):
            super().__init__(25)
            self.world, self.seen = world, []

        def fire(self, stop):
            self.seen.append((stop.k, stop.t_s, self.world.state[2]))

    sets = ["scenario.duration_s=3"]
    plain = flown(tmp_path, sets)
    probes = []
    real = Bench.sources

    def with_probe(bench, pacing):
        probes.append(Probe(bench.world))
        return [*real(bench, pacing), probes[-1]]
    monkeypatch.setattr(Bench, "sources", with_probe)
    probed = flown(tmp_path, sets)
    assert probed == plain
    seen = probes[0].seen
    # Boundaries 0, 25, ..., 275 of the 300 (the last boundary ends the flight).
    assert [k for k, _, _ in seen] == list(range(0, 300, 25))
    assert [t for _, t, _ in seen] == [k / 100 for k in range(0, 300, 25)]
    assert len({d for _, _, d in seen}) > 1        # the state it read moved on
