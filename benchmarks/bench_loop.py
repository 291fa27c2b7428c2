"""Speed of the bench as a user meets it (run on demand: not a test).

Figures, each the best and the median of N runs:

* loop real-time factor of the default run (``summary.json``; the board in its own
  process on two ptys, start-up excluded): with the kernel a plain ``hil run`` picks
  ("as run"), with the compiled kernel (the native object or numba, loaded beforehand,
  as a tool flying many runs in one process has it) and with the Python kernel; board
  process CPU per epoch beside it;
* the whole command ``hil run bench.toml`` with its two plots, and with
  ``output.plots=false`` (wall time and the largest resident set of its processes);
* ``hil --help`` (the command line's own start-up) and the import of what a run imports;
* a 1-hour simulated run (wall time, real-time factor, largest resident set);
* with ``--soak``: a 24-hour simulated run, once (minutes), for memory that must not
  grow with the flight.

``--compare TREE`` measures another checkout (its own ``.venv``) in the same sitting,
run for run interleaved with this one: the machine may be shared and noisy, so only
figures taken side by side compare. With one, the rows "gain on TREE" give each tree's
gain on the first tree compared as the median of the gains of each round (the runs of
one round meet the same noise), which a drifting machine disturbs less than a ratio of
two medians.

    .venv/bin/python benchmarks/bench_loop.py [--runs N] [--compare ../base] [--soak]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# Run in the measured tree's own interpreter: N loop runs in one process, after one to
# warm up (and, for the compiled kernel, to load it).
_LOOP = r"""
import json, os, resource, sys, tempfile
from pathlib import Path
try:
    from hil.cli import prefer_one_blas_thread     # as the hil command starts
except ImportError:
    pass
else:
    prefer_one_blas_thread(os.environ)
from hil.config import load_config
from hil.runner import run_bench
cfg = load_config("bench.toml", ["output.plots=false", *json.loads(sys.argv[2])])
out = []
for i in range(int(sys.argv[1]) + 1):
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as tmp:
        s = run_bench(cfg, Path(tmp)).summary
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    board = c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime
    if i:
        out.append([s["real_time_factor"], s["wall_seconds"], board / s["epochs"], s["uart0_tx_sha256"]])
print(json.dumps(out))
"""

_IMPORTS = r"""
import time
t0 = time.perf_counter()
import hil.cli, hil.runner, hil.bench
print(time.perf_counter() - t0)
"""


class Tree:
    """A checkout with its own ``.venv`` to measure."""

    def __init__(self, path: Path):
        self.path = path.resolve()
        self.python = self.path / ".venv" / "bin" / "python"
        self.hil = self.path / ".venv" / "bin" / "hil"
        if not self.python.exists():
            raise SystemExit(f"bench_loop: {self.path} has no .venv (make .venv/.installed-test there)")
        self.name = self.path.name

    def command(self, args: list, env: dict | None = None) -> tuple[float, float]:
        """(wall s, largest resident set MB) of one process started here."""
        t0 = time.perf_counter()
        proc = subprocess.Popen(args, cwd=self.path, env=dict(os.environ, **(env or {})),
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        err = proc.stderr.read().decode()
        proc.stderr.close()
        code = os.waitstatus_to_exitcode(status)
        if code not in (0, 1):
            raise SystemExit(f"bench_loop: {' '.join(map(str, args))} in {self.path} exited {code}:\n{err}")
        return wall, usage.ru_maxrss / 1024.0

    def run(self, sets: list, env: dict | None = None) -> tuple[float, float]:
        with tempfile.TemporaryDirectory() as tmp:
            return self.command([str(self.hil), "run", "bench.toml", "--out", f"{tmp}/run", "--quiet",
                                 *[a for s in sets for a in ("--set", s)]], env)

    def loop(self, runs: int, sets: list, env: dict) -> list:
        out = subprocess.run([str(self.python), "-c", _LOOP, str(runs), json.dumps(sets)], cwd=self.path,
                             env=dict(os.environ, **env), capture_output=True, text=True)
        if out.returncode:
            raise SystemExit(f"bench_loop: loop runs in {self.path} failed:\n{out.stderr}")
        return json.loads(out.stdout.strip().splitlines()[-1])

    def imports(self) -> float:
        out = subprocess.run([str(self.python), "-c", _IMPORTS], cwd=self.path, capture_output=True, text=True)
        return float(out.stdout.strip())


def best_median(values: list, best=min) -> str:
    return f"{best(values):.3g} / {statistics.median(values):.3g}"


def paired_gain(base: list, values: list, faster=min) -> str:
    """The median, over rounds, of one tree's gain on the base tree in the same round
    (``faster=min``: times, base / value; ``max``: rates, value / base). Rounds are
    taken side by side, so a machine that slows down for a while slows both."""
    ratios = [b / v if faster is min else v / b for b, v in zip(base, values)]
    return f"{statistics.median(ratios):.2f}x"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per figure (default 5)")
    parser.add_argument("--hour-runs", type=int, default=2, help="1-hour runs (default 2)")
    parser.add_argument("--compare", type=Path, action="append", default=[], metavar="TREE",
                        help="another checkout to measure side by side (repeatable)")
    parser.add_argument("--soak", action="store_true", help="also a 24-hour run per tree (minutes)")
    parser.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                        help="override for every run (as hil run --set)")
    args = parser.parse_args(argv)
    trees = [Tree(REPO)] + [Tree(p) for p in args.compare]
    rows: dict[str, dict[str, str]] = {}

    def put(figure, tree, text):
        rows.setdefault(figure, {})[tree.name] = text

    def put_gain(figure, by_tree: dict, faster=min):
        """A row of each tree's paired gain on the first ``--compare`` tree."""
        if len(trees) > 1:
            base = trees[1].name
            for tree in trees:
                rows.setdefault(f"{figure}: gain on {base} (paired median)", {})[tree.name] = paired_gain(
                    by_tree[base], by_tree[tree.name], faster)

    n = args.runs
    # "as run": the kernel a plain ``hil run`` of this flight picks in each tree.
    for label, env in (("as run", {}), ("compiled kernel", {"HIL_JIT": "1"}),
                       ("Python kernel", {"HIL_NO_JIT": "1"})):
        # Interleaved as the other figures are: round by round, a process per tree that
        # flies one run to warm up and then the measured one, so that each tree meets
        # the same noise.
        loops: dict[str, list] = {t.name: [] for t in trees}
        for _ in range(n):
            for tree in trees:
                loops[tree.name] += tree.loop(1, args.sets, env)
        for tree in trees:
            loop = loops[tree.name]
            put(f"loop RTF, {label} (x, best / median)", tree, best_median([r[0] for r in loop], max))
            put(f"loop wall, {label} (s)", tree, best_median([r[1] for r in loop]))
            put(f"board CPU per epoch, {label} (ms)", tree, best_median([r[2] * 1e3 for r in loop]))
            put("uart0_tx_sha256 (first 16)", tree, loop[0][3][:16])
        put_gain(f"loop RTF, {label}", {name: [r[0] for r in loop] for name, loop in loops.items()}, max)
    figures = (("whole run, plots (s)", []), ("whole run, plots off (s)", ["output.plots=false"]))
    samples = {(f, t.name): [] for f, _ in figures for t in trees}
    rss = {(f, t.name): [] for f, _ in figures for t in trees}
    helps = {t.name: [] for t in trees}
    imports = {t.name: [] for t in trees}
    for _ in range(n):                   # interleaved: each tree meets the same noise
        for tree in trees:
            for figure, sets in figures:
                wall, mb = tree.run(sets + args.sets)
                samples[figure, tree.name].append(wall)
                rss[figure, tree.name].append(mb)
            helps[tree.name].append(tree.command([str(tree.hil), "--help"])[0])
            imports[tree.name].append(tree.imports())
    for tree in trees:
        for figure, _ in figures:
            put(figure, tree, best_median(samples[figure, tree.name]))
            put(figure.replace("(s)", "max RSS (MB)"), tree, best_median(rss[figure, tree.name]))
        put("hil --help (s)", tree, best_median(helps[tree.name]))
        put("import hil.cli, runner, bench (s)", tree, best_median(imports[tree.name]))
    for figure, _ in figures:
        put_gain(figure.replace(" (s)", ""), {t.name: samples[figure, t.name] for t in trees})
    long_runs = ([("1-hour run", "3600", args.hour_runs)] if args.hour_runs > 0 else []) + (
        [("24-hour run", "86400", 1)] if args.soak else [])
    for label, seconds, count in long_runs:
        walls = {t.name: [] for t in trees}
        mbs = {t.name: [] for t in trees}
        for _ in range(count):
            for tree in trees:
                wall, mb = tree.run(["output.plots=false", f"scenario.duration_s={seconds}"] + args.sets)
                walls[tree.name].append(wall)
                mbs[tree.name].append(mb)
        for tree in trees:
            put(f"{label}, whole command (s)", tree, best_median(walls[tree.name]))
            put(f"{label}, real-time factor (x)", tree, f"{float(seconds) / min(walls[tree.name]):.0f}")
            put(f"{label}, max RSS (MB)", tree, best_median(mbs[tree.name]))
        put_gain(f"{label}, whole command", walls)
    width = max(map(len, rows))
    names = [t.name for t in trees]
    print(f"{n} runs per figure, best / median; trees: " + ", ".join(f"{t.name} = {t.path}" for t in trees))
    print(f"{'':{width}s}  " + "  ".join(f"{name:>22s}" for name in names))
    for figure, by_tree in rows.items():
        print(f"{figure:{width}s}  " + "  ".join(f"{by_tree.get(name, ''):>22s}" for name in names))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
