"""Where a warm memory run's CPU goes, by component, and the floor that sets (run on demand).

The throughput issue's targets for a warm sweep worker with ``board.link = "memory"``
are a third of a pty run's CPU with the emulated board and a fifth with the native one.
This benchmark times, in one warm worker process per board kind, the parts of the
default 130 s flight (``--keep none``, as a sweep flies it) that no host loop can do
without, each by wrapping its entry point with ``time.thread_time`` (the run's thread: a native board
arms a 2 ms CPU-time timer, ITIMER_VIRTUAL, to catch a firmware spinning for ever, and
while it is armed the process's CPU clock advances in 4 ms ticks):

* the board behind the memory link (``InProcessServer._pump``: the io server and the
  firmware, emulated or native, from the host's write to its answer) and its start;
* the airframe (``World.step`` and ``World.step_stretches``: the C kernel and what it
  returns);
* the GPS receiver model and its NMEA text (``GpsReceiver.epoch``).

The rest is the host's loop and its records. A last figure sets a run that fails a
criterion, kept with every log (``--keep failed``), against the same run lean
(``--keep none``): the floor of a sweep in which every run fails, plots aside. Their sum is a floor for any host written
around this firmware model, this airframe and this receiver model: it is set against
the targets, with the pty run of the same sitting as their baseline (host and board
process together, as ``bench_sweep.py`` measures it). Best and median of
``--runs`` warm runs (after one to warm the worker); wrapping costs about a microsecond
a call, some 800 calls a run.

    .venv/bin/python benchmarks/bench_floor.py [--runs N]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_sweep import NATIVE, REPO, Tree, positive

#: One warm worker: per run, its CPU and each component's (s).
WORKER = r"""
import functools, json, os, sys, time
import hil.sweep.task as task_mod
from hil.link.inprocess import InProcessServer
from hil.sensors.gps import GpsReceiver
from hil.world import World
args = json.loads(sys.argv[1])
spent = {}

def timed(cls, name, part):
    inner = getattr(cls, name)
    @functools.wraps(inner)
    def wrapper(*a, **k):
        t0 = time.thread_time()
        try:
            return inner(*a, **k)
        finally:
            spent[part] = spent.get(part, 0.0) + time.thread_time() - t0
    setattr(cls, name, wrapper)

timed(InProcessServer, "_pump", "board")
timed(InProcessServer, "__init__", "board start")
timed(World, "step", "airframe")
timed(World, "step_stretches", "airframe")
timed(GpsReceiver, "epoch", "GPS model and NMEA")
out = []
for i in range(args["runs"] + 1):
    task = {"index": i, "run_id": f"r{i}", "base": args["base"], "overrides": args["overrides"],
            "run_dir": os.path.join(args["tmp"], f"r{i}"), "keep": args["keep"], "link": args["link"],
            "plot_failed": False}
    spent.clear()
    c0 = time.thread_time()
    record = task_mod.run_task(task)
    assert record["exit_code"] in (0, 1), record["error"]
    if i:
        out.append({"run": time.thread_time() - c0, **spent})
print(json.dumps(out))
"""

PARTS = ("board", "board start", "airframe", "GPS model and NMEA")


def worker(runs: int, overrides: list, link: str, keep: str = "none") -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        args = {"runs": runs, "base": str(REPO / "bench.toml"), "overrides": overrides, "link": link, "tmp": tmp,
                "keep": keep}
        env = dict(os.environ, HIL_NATIVE_CACHE=os.path.join(tmp, "native"))
        proc = subprocess.run([sys.executable, "-c", WORKER, json.dumps(args)], cwd=REPO, capture_output=True,
                              text=True, env=env)
        if proc.returncode != 0:
            raise SystemExit(f"warm worker failed: {proc.stderr.strip()[-800:]}")
        return json.loads(proc.stdout.splitlines()[-1])


def bm(values: list) -> str:
    return f"{min(values):.3f} / {statistics.median(values):.3f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=positive, default=8, help="warm runs per board kind (default 8)")
    args = ap.parse_args(argv)
    for label, overrides, share in (("emulated", [], 3), ("native record.c", NATIVE, 5)):
        pty = [cpu for cpu, _ in Tree(REPO).warm_worker(args.runs, overrides, "pty")]
        got = worker(args.runs, overrides, "memory")
        print(f"\n{label}: CPU-s per warm run, best / median of {args.runs}")
        print(f"  {'pty run (the baseline)':<34} {bm(pty)}")
        print(f"  {'memory run':<34} {bm([r['run'] for r in got])}")
        floor = [sum(r.get(p, 0.0) for p in PARTS) for r in got]
        for part in PARTS:
            print(f"    {part:<32} {bm([r.get(part, 0.0) for r in got])}")
        print(f"    {'the rest: host loop and records':<32} {bm([r['run'] - f for r, f in zip(got, floor)])}")
        target = statistics.median(pty) / share
        print(f"  {'floor (the parts above)':<34} {bm(floor)}")
        print(f"  {f'target: 1/{share} of the pty run':<34} {target:.3f}  "
              f"(floor / target, medians: {statistics.median(floor) / target:.2f})")
    # A sweep in which every run fails keeps every run's logs (--keep failed): against
    # --keep none that costs what a kept run costs over a lean one, plots aside.
    fails = ["criteria.min_waypoint_switches=99"]
    lean = [r["run"] for r in worker(args.runs, fails, "memory", "none")]
    kept = [r["run"] for r in worker(args.runs, fails, "memory", "failed")]
    print(f"\na run that fails a criterion, emulated, memory: CPU-s per warm run, best / median of {args.runs}")
    print(f"  {'--keep none (output.logs = false)':<34} {bm(lean)}")
    print(f"  {'--keep failed (every log, kept)':<34} {bm(kept)}")
    print(f"  {'kept / lean (medians)':<34} {statistics.median(kept) / statistics.median(lean):.2f}x  "
          "(the floor of an all-failing sweep's --keep failed / --keep none, plots aside)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
