"""What a Monte Carlo run costs, in this checkout and others side by side (run on demand).

Figures, each best and median of ``--repeat``:

* CPU-s per run in a warm sweep worker (host and board process together): the default
  130 s flight through :func:`hil.sweep.task.run_task` as a worker flies it (``--keep
  none``), after one run to warm it, with the emulated board on ptys and in memory, and
  the native board (tests/native/firmwares/record.c) on ptys and in memory;
* a 64-run local sweep on ``--workers`` workers and the same on a two-worker Dask
  LocalCluster (``--keep none --no-plots``), whole commands timed from outside, and the
  per-run overhead of the local sweep: its wall time x workers / runs over one warm
  run's wall time, and its CPU (workers included) / runs over one warm run's CPU (on a
  shared machine the wall figure pairs two moments of other load; CPU less so); the
  Dask figure is the median of each round's ratio, its two sweeps back to back;
* ``--keep failed`` with plots against ``--keep none --no-plots``, for a 16-run sweep in
  which every run fails a criterion (every run kept, with its logs) and for one in which
  every run passes (the sweep's own plots alone), each round's pair back to back;
* one ``hil run bench.toml`` with plots off (``--link memory`` where the checkout has it).

A checkout without ``board.link`` (``--compare TREE`` of an older main) flies its pty
board where this one flies memory, which is what "against main" means here.

    .venv/bin/python benchmarks/bench_sweep.py [--repeat N] [--compare ../main] [--only FIGURE]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FIRMWARES = REPO / "tests" / "native" / "firmwares"
NATIVE = ['board.kind="native"', f'board.firmware="{FIRMWARES / "record.c"} {FIRMWARES / "record_fields.c"}"',
          f'board.cflags="-I {FIRMWARES}"']

SWEEP = """base = "{base}"
[sweep]
name = "bench"
mode = "grid"
seed = 1
set = {sets}
[[sweep.param]]
key = "ir.roll_vmax_v"
values = {vmax}
[[sweep.param]]
key = "wind.east_mps"
values = {wind}
"""

#: One warm worker, in a process of the checkout's own: prints per-run CPU and wall (s).
WORKER = r"""
import json, os, resource, sys, time
from pathlib import Path
import hil.sweep.task as task_mod
args = json.loads(sys.argv[1])

def board_cpu_s():
    spares = task_mod._SPARES
    board = getattr(spares, "_spare", None) if spares is not None else None
    if board is None or board.pid is None:
        return {}
    try:
        return {board.pid: int(Path(f"/proc/{board.pid}/schedstat").read_text().split()[0]) / 1e9}
    except OSError:
        return {}

def children_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime

out = []
live = {}
for i in range(args["runs"] + 1):
    task = {"index": i, "run_id": f"r{i}", "base": args["base"], "overrides": args["overrides"],
            "run_dir": os.path.join(args["tmp"], "runs", f"r{i}"), "keep": "none"}
    if args["link"]:
        task["link"] = args["link"]
    c0, k0, w0 = time.process_time(), children_s(), time.perf_counter()
    record = task_mod.run_task(task)
    wall = time.perf_counter() - w0
    assert record["exit_code"] in (0, 1), record["error"]
    now = board_cpu_s()
    spare = sum(v - live.get(pid, 0.0) for pid, v in now.items())
    live = now
    if i:       # the first run warms the worker (and starts its board)
        out.append([time.process_time() - c0 + children_s() - k0 + spare, wall])
print(json.dumps(out))
"""


class Tree:
    """A checkout with its own .venv."""

    def __init__(self, path: Path):
        self.path = path.resolve()
        self.python = self.path / ".venv" / "bin" / "python"
        self.hil = self.path / ".venv" / "bin" / "hil"
        self.name = self.path.name
        # Whether it has board.link (an older main does not).
        # (hil/config.py, or the package hil/config/ it became)
        sources = [self.path / "hil" / "config.py", *sorted((self.path / "hil" / "config").glob("*.py"))]
        self.has_link = any("Literal[\"pty\", \"memory\"]" in p.read_text() for p in sources if p.is_file())

    def link(self, link: str) -> str | None:
        return link if self.has_link else None

    def warm_worker(self, runs: int, overrides: list, link: str | None) -> list:
        with tempfile.TemporaryDirectory() as tmp:
            args = {"runs": runs, "base": str(self.path / "bench.toml"), "overrides": overrides,
                    "link": link, "tmp": tmp}
            env = dict(os.environ, HIL_NATIVE_CACHE=os.path.join(tmp, "native"))
            proc = subprocess.run([str(self.python), "-c", WORKER, json.dumps(args)], cwd=self.path,
                                  capture_output=True, text=True, env=env)
            if proc.returncode != 0:
                raise SystemExit(f"{self.name}: warm worker failed: {proc.stderr.strip()[-500:]}")
            return json.loads(proc.stdout.splitlines()[-1])

    def timed(self, args: list) -> tuple[float, float]:
        """Wall and CPU (the command and its children) of a whole command (s)."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run([str(self.hil), *args], cwd=self.path, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode not in (0, 1):
            raise SystemExit(f"{self.name}: hil {' '.join(args[:2])} exited {proc.returncode}: "
                             f"{proc.stderr.strip()[-500:]}")
        return wall, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)

    def sweep(self, tmp: Path, n_side: int, sets: list, extra: list, link: str = "memory",
              cpu: list | None = None, wind_step: float = 1.0) -> float:
        """Wall time of one sweep (s); its CPU (the command and its workers) is appended to
        ``cpu`` if given."""
        sweep_file = tmp / f"{self.name}-sweep.toml"
        vmax = [round(2.8 + 0.02 * i, 3) for i in range(n_side)]
        wind = [wind_step * i for i in range(n_side)]
        sweep_file.write_text(SWEEP.format(base=(self.path / "bench.toml").as_posix(), sets=json.dumps(sets),
                                           vmax=vmax, wind=wind))
        out = tmp / f"{self.name}-out"
        shutil.rmtree(out, ignore_errors=True)
        link_args = ["--link", link] if self.has_link else []
        wall, used = self.timed(["sweep", str(sweep_file), "--out", str(out), "--progress", "none", *link_args, *extra])
        shutil.rmtree(out, ignore_errors=True)
        if cpu is not None:
            cpu.append(used)
        return wall


def positive(text: str) -> int:
    """argparse type: a whole number of at least 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, got {text!r}")
    return n


def checkout(text: str) -> Path:
    """argparse type: a checkout with its own .venv and bench.toml (``--compare``)."""
    path = Path(text)
    for need in (".venv/bin/python", ".venv/bin/hil", "bench.toml"):
        if not (path / need).is_file():
            raise argparse.ArgumentTypeError(f"{text}: not a checkout to compare: no {need} "
                                             "(make .venv/.installed-test there first)")
    return path


def ratio(over: list, under: list) -> str:
    """The median of the paired ratios ``over[i] / under[i]`` (each pair from one round)."""
    return f"{statistics.median(a / b for a, b in zip(over, under)):.2f}x"


def bm(values: list, fmt: str = "{:.3f}") -> str:
    return f"{fmt.format(min(values))} / {fmt.format(statistics.median(values))}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive, default=3, help="repeats of each sweep and command (default 3)")
    ap.add_argument("--worker-runs", type=positive, default=8, help="warm runs per worker figure (default 8)")
    ap.add_argument("--workers", type=positive, default=2)
    ap.add_argument("--compare", type=checkout, action="append", default=[], metavar="TREE",
                    help="another checkout with its own .venv, measured in the same sitting")
    ap.add_argument("--only", choices=("worker", "sweep", "plots", "run"), action="append",
                    help="only these figures (default all)")
    args = ap.parse_args(argv)
    trees = [Tree(REPO), *(Tree(t) for t in args.compare)]
    only = set(args.only or ("worker", "sweep", "plots", "run"))
    rows: list[tuple[str, str, str]] = []

    def put(figure: str, tree: Tree, text: str) -> None:
        rows.append((figure, tree.name, text))
        print(f"{figure:<48} {tree.name:<16} {text}", flush=True)

    warm_wall: dict[str, float] = {}
    warm_cpu: dict[str, float] = {}
    if "worker" in only:
        for label, overrides in (("emulated", []), ("native record.c", NATIVE)):
            for link in ("pty", "memory"):
                for tree in trees:
                    if link == "memory" and not tree.has_link:
                        continue
                    got = tree.warm_worker(args.worker_runs, overrides, tree.link(link))
                    cpu = [c for c, _ in got]
                    put(f"warm worker CPU-s/run, {label}, {link}", tree, bm(cpu))
                    if label == "emulated":
                        warm_wall[f"{tree.name}-{link}"] = statistics.median(w for _, w in got)
                        warm_cpu[f"{tree.name}-{link}"] = statistics.median(cpu)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        if "sweep" in only:
            # Round by round, each tree's local and Dask sweeps back to back: the ratio of
            # each round pairs two sweeps minutes (not a whole block) apart.
            base_sets = ["output.plots=false"]
            lean_args = ["--keep", "none", "--no-plots"]
            local = {t.name: [] for t in trees}
            local_cpu: dict[str, list[float]] = {t.name: [] for t in trees}
            dask = {t.name: [] for t in trees}
            for _ in range(args.repeat):
                for tree in trees:
                    local[tree.name].append(tree.sweep(tmp, 8, base_sets, ["--workers", str(args.workers), *lean_args],
                                                       cpu=local_cpu[tree.name]))
                    dask[tree.name].append(tree.sweep(tmp, 8, base_sets, ["--scheduler", "local-dask", "--workers",
                                                                          "2", *lean_args]))
            for tree in trees:
                put(f"64-run local sweep, {args.workers} workers (s)", tree, bm(local[tree.name], "{:.2f}"))
                put("64-run Dask LocalCluster sweep, 2 workers (s)", tree, bm(dask[tree.name], "{:.2f}"))
                put("Dask / local (median of the rounds' ratios)", tree, ratio(dask[tree.name], local[tree.name]))
                key = f"{tree.name}-{'memory' if tree.has_link else 'pty'}"
                if key in warm_wall:
                    overhead = statistics.median(local[tree.name]) * args.workers / 64 / warm_wall[key] - 1
                    put("per-run overhead of the local sweep (median)", tree, f"{overhead:.1%}")
                    # The same in CPU, which other work on a shared machine disturbs less:
                    # the sweep's CPU (its workers included) per run over a warm run's.
                    overhead_cpu = statistics.median(local_cpu[tree.name]) / 64 / warm_cpu[key] - 1
                    put("per-run CPU overhead of the local sweep (median)", tree, f"{overhead_cpu:.1%}")
        if "plots" in only:
            # 16 runs that all fail a criterion (at least 99 waypoint switches: every run
            # kept with its logs), and 16 that all pass (calm air, nothing kept): the
            # sweep's plots alone. Round by round, as above.
            cases = (("16 failing runs", ["output.plots=false", "criteria.min_waypoint_switches=99"], 1.0),
                     ("16 passing runs", ["output.plots=false"], 0.25))
            for label, sets, wind_step in cases:
                lean = {t.name: [] for t in trees}
                full = {t.name: [] for t in trees}
                for _ in range(args.repeat):
                    for tree in trees:
                        lean[tree.name].append(tree.sweep(tmp, 4, sets, ["--workers", str(args.workers), "--keep",
                                                                         "none", "--no-plots"], wind_step=wind_step))
                        full[tree.name].append(tree.sweep(tmp, 4, sets, ["--workers", str(args.workers), "--keep",
                                                                         "failed"], wind_step=wind_step))
                for tree in trees:
                    put(f"{label}, --keep none --no-plots (s)", tree, bm(lean[tree.name], "{:.2f}"))
                    put(f"{label}, --keep failed, plots (s)", tree, bm(full[tree.name], "{:.2f}"))
                    put(f"{label}: plots+kept / lean (median of ratios)", tree, ratio(full[tree.name], lean[tree.name]))
        if "run" in only:
            for tree in trees:
                link_args = ["--link", "memory"] if tree.has_link else []
                got = [tree.timed(["run", "bench.toml", "--quiet", "--out", str(tmp / f"{tree.name}-run"),
                                   "--set", "output.plots=false", *link_args]) for _ in range(args.repeat)]
                how = "--link memory" if tree.has_link else "pty"
                put(f"hil run bench.toml, plots off, {how}: wall (s)", tree, bm([w for w, _ in got]))
                put(f"hil run bench.toml, plots off, {how}: CPU (s)", tree, bm([c for _, c in got]))
    print("\nbest / median of", args.repeat, "(sweeps, commands) and", args.worker_runs, "(warm worker runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
