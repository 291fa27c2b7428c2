"""``hil sweep SWEEP.toml``: the command line of :mod:`hil.sweep`.

Exit codes: 0 every run passed, 1 a run failed a criterion, 2 a bad sweep file or
option, 3 a run errored or was lost, 5 an output did not fit (disk full), 130
interrupted (finished runs are kept).
"""
from __future__ import annotations

import contextlib
import datetime
import json
import os
import signal
import sys
from pathlib import Path
from typing import Callable, Iterator

import click

from hil.options import not_empty
from hil.sweep.task import KEEP_CHOICES


def _fail(message: str, code: int = 2):
    click.echo(f"hil sweep: {message}", err=True)
    sys.exit(code)


def record_line(record: dict) -> str:
    """One finished run for a progress line: ``passed, cross-track RMS 11.54 m``,
    ``FAILED min_waypoint_switches, ...``, ``ERROR: <the first line of its error>``;
    figures as the terminal shows them (hil/report/format.py)."""
    from hil.report.format import failed_names, figure_text
    s = record.get("summary") or {}
    code = record["exit_code"]
    rms = f"cross-track RMS {figure_text('cross_track_rms_m', s)}"
    if code == 0:
        return f"passed, {rms}"
    if code == 1:
        return f"FAILED {', '.join(failed_names(s)) or 'a criterion'}, {rms}"
    error = (record.get("error") or s.get("error") or "no reason recorded").splitlines()[0]
    if record.get("lost"):
        return f"LOST: {error}"
    return f"{'bad config' if code == 2 else 'ERROR'}: {error}"


def _on_sigterm(signum, frame):
    # SIGTERM stops a sweep as Ctrl-C does: finished runs kept, exit 130.
    raise KeyboardInterrupt


@click.command()
@click.argument("sweep_file", type=click.Path(dir_okay=False))
@click.option("--workers", type=click.IntRange(1, 512), default=None,
              help="Worker processes (default: one per core; for local-dask, its worker count).")
@click.option("--scheduler", metavar="ADDRESS",
              help="Run on a Dask cluster: tcp://HOST:8786, or local-dask to start a LocalCluster.")
@click.option("--out", type=click.Path(file_okay=False), callback=not_empty,
              help="Sweep directory (default: runs/sweep-<name>-<time>).")
@click.option("--resume", is_flag=True, help="Fly only the runs not yet in --out's results.csv.")
@click.option("--keep", type=click.Choice(KEEP_CHOICES), default="failed", show_default=True,
              help="Which run directories to keep under OUT/runs.")
@click.option("--progress", "progress_mode", type=click.Choice(["auto", "bar", "lines", "none"]),
              default="auto", show_default=True,
              help="auto: a bar on a terminal, else (CI, a pipe) lines; lines: one 'run N/M ...' line per "
              "finished run on stderr, with its outcome; none with --json.")
@click.option("--map-figure", default="cross_track_rms_m", show_default=True,
              help="summary figure coloured in the pass/fail map.")
@click.option("--map-axes", metavar="KEY,KEY", default=None,
              help="The two swept keys of the pass/fail map (default: a grid's first two; random draws: "
              "the two that tell most of passing or failing).")
@click.option("--no-plots", is_flag=True, help="No PNGs: not even the sweep's own plots.")
@click.option("--run-plots", is_flag=True, help="Also draw each kept failed run's plots, in its worker after the "
              "run (default: none; hil plot RUN_DIR draws a kept run's later).")
@click.option("--link", type=click.Choice(["memory", "pty"]), default="memory", show_default=True,
              help="board.link of every run: an emulated or native board in the worker's process (memory, "
              "the same bytes) or a board process on ptys (pty).")
@click.option("--json", "as_json", is_flag=True, help="Print sweep.json on stdout.")
def sweep(sweep_file, workers, scheduler, out, resume, keep, progress_mode, map_figure, map_axes, no_plots,
          run_plots, link, as_json):
    """Fly every run of SWEEP_FILE (docs/sweeps.md) and tabulate the results.

    Writes results.csv, sweep.json, tracks.jsonl and the plots into --out. Exit status:
    0 every run passed, 1 a run failed a criterion, 2 a bad sweep file or option, 3 a run
    errored or was lost, 130 interrupted (finished runs kept; --resume finishes).
    """
    from hil.sweep.backends import make_executor
    from hil.sweep.results import SUMMARY_FIGURES
    from hil.sweep.run import prepare, run_sweep
    from hil.sweep.spec import SweepError

    if map_figure not in SUMMARY_FIGURES:
        _fail(f"--map-figure {map_figure}: expected one of {', '.join(SUMMARY_FIGURES)}")
    try:
        spec, runs = prepare(sweep_file)
    except SweepError as exc:
        _fail(str(exc))
    axes = None if map_axes is None else _map_axes(map_axes, spec.keys, sweep_file)
    out = _out_dir(out, resume, spec.name)
    if progress_mode == "auto":
        progress_mode = ("none" if as_json else
                         "bar" if sys.stderr.isatty() and not os.environ.get("CI") else "lines")
    try:
        # Before --out is made: a scheduler that cannot be reached leaves nothing behind.
        executor = make_executor(scheduler, workers or os.cpu_count() or 1)
    except RuntimeError as exc:
        _fail(str(exc))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        executor.close()
        _fail(f"--out {out}: cannot create: {exc.strerror or exc}")
    signal.signal(signal.SIGTERM, _on_sigterm)
    with _progress(progress_mode, len(runs), spec.name) as on_record:
        try:
            result = run_sweep(spec, runs, out, executor, keep=keep, resume=resume, on_record=on_record,
                               plots=not no_plots, run_plots=run_plots and not no_plots, map_figure=map_figure,
                               map_axes=axes, link=link)
        except SweepError as exc:
            executor.close()
            _fail(str(exc))
    _report(result, spec.name, as_json)
    sys.exit(result.exit_code)


def _map_axes(text: str, keys: list[str], sweep_file: str) -> tuple[str, str]:
    """``--map-axes KEY,KEY``: two different swept keys (exits 2 otherwise)."""
    axes = tuple(k.strip() for k in text.split(","))
    if len(axes) != 2 or axes[0] == axes[1] or not set(axes) <= set(keys):
        _fail(f"--map-axes {text}: expected two different swept keys of {sweep_file}, KEY,KEY: "
              f"{', '.join(keys)}")
    return axes[0], axes[1]


def _out_dir(out: str | None, resume: bool, name: str) -> Path:
    """``--out``, or runs/sweep-<name>-<time> for a new sweep (exits 2 for a --resume
    without it, or an --out that is a file)."""
    if out is None:
        if resume:
            _fail("--resume needs --out DIR: the sweep directory to finish")
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = str(Path("runs") / f"sweep-{name}-{stamp}")
    path = Path(out)
    if path.exists() and not path.is_dir():
        _fail(f"--out {path}: exists and is not a directory")
    return path


@contextlib.contextmanager
def _progress(mode: str, total: int, name: str) -> Iterator[Callable[[dict, int, int], None]]:
    """The ``on_record`` of :func:`hil.sweep.run.run_sweep` for ``--progress`` ``mode``
    (``bar``, ``lines`` or ``none``), on stderr; a bar is closed on the way out."""
    if mode != "bar":
        def line(record: dict, done: int, total: int) -> None:
            if mode == "lines":
                click.echo(f"run {done}/{total} #{record['index']} {record_line(record)}", err=True)
        yield line
        return
    with click.progressbar(length=total, label=f"sweep {name}", file=sys.stderr) as bar:
        yield lambda record, done, total: bar.update(1)


def _report(result, name: str, as_json: bool) -> None:
    """What the command prints at the end: sweep.json with --json, else its totals, the
    paths of results.csv and sweep.json; a resume that flew runs again and an interrupt
    said on stderr."""
    s, out = result.summary, result.out_dir
    resumed = s.get("resumed")
    if resumed and (resumed["flown_again"] or resumed["torn_line_dropped"]):
        torn = "; a torn last line of results.csv dropped" if resumed["torn_line_dropped"] else ""
        click.echo(f"hil sweep: resumed: {resumed['kept']} runs kept, {resumed['flown_again']} lost or "
                   f"errored runs flown again{torn}", err=True)
    if as_json:
        click.echo(json.dumps(s, indent=2, default=str))
    else:
        t = s["totals"]
        ci = s["pass_rate_wilson95"]
        rate = (f"pass rate {s['pass_rate']:.1%} (95 % Wilson {ci[0]:.1%} to {ci[1]:.1%})"
                if s["pass_rate"] is not None else "no finished runs")
        click.echo(f"sweep {name}: {t['finished']}/{t['runs']} runs, {t['passed']} passed, "
                   f"{t['failed']} failed, {t['errors']} errors, {t['lost']} lost; {rate}; "
                   f"{s['wall_seconds']:.1f} s on {s['executor']}")
        click.echo(f"results: {out / 'results.csv'}  summary: {out / 'sweep.json'}")
    if result.interrupted:
        click.echo(f"hil sweep: interrupted; finished runs are in {out / 'results.csv'} "
                   f"(--resume --out {out} finishes the sweep)", err=True)
