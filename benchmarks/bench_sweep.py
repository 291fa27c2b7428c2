"""A sweep against the same runs as separate ``hil run`` commands (run on demand).

Sixteen runs of the default bench (a 4 x 4 grid over roll-pair Vmax and east wind) flown
by ``hil sweep --workers 2`` and by sixteen sequential ``hil run`` commands, both whole
commands timed from outside. Also the per-run overhead of the sweep over the loop's
own time: per run, the worker's wall time for the task minus the loop's ``wall_seconds``
(summary.json), over the loop's. Targets: ratio >= 4x on 2 cores; overhead <= 25 %.

    .venv/bin/python benchmarks/bench_sweep.py [--repeat N] [--duration S]
"""
from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
HIL = [str(Path(sys.executable).with_name("hil"))]

SWEEP = """base = "{base}"
[sweep]
name = "bench"
mode = "grid"
seed = 1
set = ["scenario.duration_s={duration}", "output.plots=false"]
[[sweep.param]]
key = "ir.roll_vmax_v"
values = [2.85, 2.9, 2.95, 3.0]
[[sweep.param]]
key = "wind.east_mps"
values = [0.0, 1.0, 2.0, 3.0]
"""


def timed(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=130.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--keep", choices=("none", "failed", "all"), default="none",
                    help="the sweep's --keep (none: runs write only their record; failed, the "
                         "command's default: every file of every run)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sweep_file = tmp / "sweep.toml"
        sweep_file.write_text(SWEEP.format(base=(REPO / "bench.toml").as_posix(), duration=args.duration))
        sys.path.insert(0, str(REPO))
        from hil.sweep.spec import expand, load_sweep
        runs = expand(load_sweep(sweep_file))
        sweep_s, seq_s, overhead = [], [], []
        for rep in range(args.repeat):
            out = tmp / f"sweep{rep}"
            sweep_s.append(timed(HIL + ["sweep", str(sweep_file), "--out", str(out), "--workers",
                                        str(args.workers), "--keep", args.keep, "--no-plots"]))
            with open(out / "results.csv", newline="") as fh:
                for row in csv.DictReader(fh):
                    loop = float(row["wall_seconds"])
                    overhead.append((float(row["wall_s"]) - loop) / loop)
            t = 0.0
            for run in runs:
                t += timed(HIL + ["run", str(REPO / "bench.toml"), "--quiet", "--out", str(tmp / f"r{rep}-{run.index}"),
                                  *[a for o in run.overrides for a in ("--set", o)]])
            seq_s.append(t)
        ratio = [s / w for s, w in zip(seq_s, sweep_s)]
        print(f"{len(runs)} runs of {args.duration:g} s, {args.workers} workers, --keep {args.keep}, "
              f"{args.repeat} repeats")
        print(f"  hil sweep          best {min(sweep_s):7.2f} s  median {statistics.median(sweep_s):7.2f} s")
        print(f"  {len(runs)} x hil run      best {min(seq_s):7.2f} s  median {statistics.median(seq_s):7.2f} s")
        print(f"  ratio              best {max(ratio):7.2f} x  median {statistics.median(ratio):7.2f} x   (target >= 4)")
        print(f"  per-run overhead   best {min(overhead):7.1%}    median {statistics.median(overhead):7.1%}"
              "    (worker task wall over the loop's wall_seconds; target <= 25 %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
