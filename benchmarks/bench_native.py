"""Board CPU per epoch, native against emulated, side by side (run on demand: not a test).

Each measurement is a fresh ``hil run`` in its own process (plots off); the board's CPU
is the run's ``RUSAGE_CHILDREN`` (user + system). The steady state per epoch is the
difference between a long and a short flight, over the extra epochs, so that start-up
and the native build's (cached) command cancel out. Runs of the two boards alternate,
so both meet the same noise; best and median of N.

    .venv/bin/python benchmarks/bench_native.py [--runs N] [--firmware SRC.c ...]

Without ``--firmware`` the native board flies tests/native/firmwares/record.c, a
firmware of the project's own that speaks the listing's telemetry; give the thesis
listing's C file to compare the same firmware on both boards.
"""
from __future__ import annotations

import argparse
import json
import shlex
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FIRMWARE = [str(ROOT / "tests/native/firmwares/record.c"), str(ROOT / "tests/native/firmwares/record_fields.c")]

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_board import _RUN  # noqa: E402  (the same measuring child: RUSAGE_CHILDREN of a hil run)

def board_cpu(kind: str, duration_s: int, firmware: list[str], out: Path) -> float:
    args = [sys.executable, "-c", _RUN, "run", str(ROOT / "bench.toml"), "--quiet", "--out", str(out),
            "--set", f"scenario.duration_s={duration_s}", "--set", "output.plots=false"]
    if kind == "native":
        args += ["--board", "native", "--set", "board.firmware=" + json.dumps(" ".join(map(shlex.quote, firmware)))]
    proc = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
    line = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else ""
    try:
        return float(json.loads(line)["board_cpu_s"])
    except (ValueError, KeyError) as exc:
        raise SystemExit(f"{kind} run failed ({exc}): {proc.stderr[-500:]}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--firmware", nargs="+", default=DEFAULT_FIRMWARE)
    parser.add_argument("--short-s", type=int, default=130)
    parser.add_argument("--long-s", type=int, default=1300)
    args = parser.parse_args()
    per_epoch: dict[str, list[float]] = {"emulated": [], "native": []}
    with tempfile.TemporaryDirectory() as tmp:
        board_cpu("native", 10, args.firmware, Path(tmp) / "warm")       # the build, once, outside the figures
        for k in range(args.runs):
            for kind in ("emulated", "native"):
                short = board_cpu(kind, args.short_s, args.firmware, Path(tmp) / f"{kind}-s{k}")
                long_ = board_cpu(kind, args.long_s, args.firmware, Path(tmp) / f"{kind}-l{k}")
                per_epoch[kind].append((long_ - short) / (args.long_s - args.short_s))
    print(f"board CPU per epoch, steady state ({args.long_s} s flight less {args.short_s} s), best / median of "
          f"{args.runs}:")
    for kind, values in per_epoch.items():
        print(f"  {kind:9s} {min(values) * 1e3:7.3f} / {statistics.median(values) * 1e3:7.3f} ms")
    ratio = statistics.median(per_epoch["emulated"]) / statistics.median(per_epoch["native"])
    print(f"  emulated / native (medians): {ratio:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
