"""``hil sweep SWEEP.toml``: the command line of :mod:`hil.sweep`.

Exit codes: 0 every run passed, 1 a run failed a criterion, 2 a bad sweep file or
option, 3 a run errored or was lost, 5 an output did not fit (disk full), 130
interrupted (finished runs are kept).
"""
from __future__ import annotations

import datetime
import json
import os
import signal
import sys
from pathlib import Path

import click

from hil.options import not_empty
from hil.sweep.task import KEEP_CHOICES


def _fail(message: str, code: int = 2):
    click.echo(f"hil sweep: {message}", err=True)
    sys.exit(code)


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
              default="auto", show_default=True, help="lines: one 'run N/M ...' line per finished run.")
@click.option("--map-figure", default="cross_track_rms_m", show_default=True,
              help="summary figure coloured in the pass/fail map.")
@click.option("--no-plots", is_flag=True, help="No PNGs: neither the sweep's plots nor those of kept failed "
              "runs (hil plot RUN_DIR draws a kept run's later).")
@click.option("--json", "as_json", is_flag=True, help="Print sweep.json on stdout.")
def sweep(sweep_file, workers, scheduler, out, resume, keep, progress_mode, map_figure, no_plots, as_json):
    """Fly every run of SWEEP_FILE (docs/sweeps.md) and tabulate the results."""
    from hil.sweep.results import SUMMARY_FIGURES
    from hil.sweep.run import prepare, run_sweep
    from hil.sweep.spec import SweepError
    from hil.sweep.executor import make_executor

    if map_figure not in SUMMARY_FIGURES:
        _fail(f"--map-figure {map_figure}: expected one of {', '.join(SUMMARY_FIGURES)}")
    try:
        spec, runs = prepare(sweep_file)
    except SweepError as exc:
        _fail(str(exc))
    if out is None:
        if resume:
            _fail("--resume needs --out DIR: the sweep directory to finish")
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = Path("runs") / f"sweep-{spec.name}-{stamp}"
    out = Path(out)
    if out.exists() and not out.is_dir():
        _fail(f"--out {out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _fail(f"--out {out}: cannot create: {exc.strerror or exc}")
    if progress_mode == "auto":
        progress_mode = "bar" if (not as_json and sys.stderr.isatty() and not os.environ.get("CI")) else "none"
    try:
        executor = make_executor(scheduler, workers or os.cpu_count() or 1)
    except RuntimeError as exc:
        _fail(str(exc))
    signal.signal(signal.SIGTERM, _on_sigterm)
    bar = None
    if progress_mode == "bar":
        bar = click.progressbar(length=len(runs), label=f"sweep {spec.name}", file=sys.stderr)
        bar.__enter__()

    def on_record(record, done, total):
        if bar is not None:
            bar.update(1)
        elif progress_mode == "lines":
            s = record.get("summary") or {}
            what = {0: "passed", 1: "FAILED", 2: "bad config", 3: "ERROR"}.get(record["exit_code"], "?")
            click.echo(f"run {done}/{total} #{record['index']} {what} "
                       f"cross-track rms {s.get('cross_track_rms_m')}", err=True)
    try:
        result = run_sweep(spec, runs, out, executor, keep=keep, resume=resume, on_record=on_record,
                           plots=not no_plots, map_figure=map_figure)
    except SweepError as exc:
        executor.close()
        _fail(str(exc))
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
    s = result.summary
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
        click.echo(f"sweep {spec.name}: {t['finished']}/{t['runs']} runs, {t['passed']} passed, "
                   f"{t['failed']} failed, {t['errors']} errors, {t['lost']} lost; {rate}; "
                   f"{s['wall_seconds']:.1f} s on {s['executor']}")
        click.echo(f"results: {out / 'results.csv'}  summary: {out / 'sweep.json'}")
    if result.interrupted:
        click.echo(f"hil sweep: interrupted; finished runs are in {out / 'results.csv'} "
                   f"(--resume --out {out} finishes the sweep)", err=True)
    sys.exit(result.exit_code)
