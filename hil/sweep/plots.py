"""A sweep's pictures: the pass/fail map over the swept keys, histograms of the path and
altitude figures, and every ground track overlaid. Drawn from results.csv and
tracks.jsonl, never from a running sweep."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

from hil.outfiles import save_figure
from hil.report.format import number  # noqa: E402

PASS_COLOUR, FAIL_COLOUR = "tab:green", "tab:red"


def _num(text) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def _numeric_keys(spec, rows) -> list[str]:
    """Swept keys whose values are all numbers (the axes a map can use)."""
    return [k for k in spec.keys if rows and all(math.isfinite(_num(r[k])) for r in rows)]


def _save(fig: Figure, path: Path) -> Path:
    return save_figure(fig, path, dpi=100, format="png")


#: Bins of a swept key's values (equal counts) for :func:`key_scores`.
SCORE_BINS = 5


def key_scores(keys: list[str], rows, figure: str) -> dict[str, float]:
    """How much each swept key tells of the outcome: the correlation ratio (eta squared,
    the share of the outcome's variance between bins of equal counts of the key's values)
    of failing, or where every run passed or every run failed, of the figure. It sees a
    dependence that is not monotonic (failing at strong wind either way) as well; 0 for
    a key that does not vary."""
    import numpy as np
    failed = np.array([r["passed"] != "1" for r in rows], dtype=float)
    target = failed if 0 < failed.sum() < len(failed) else np.array([_num(r.get(figure)) for r in rows])
    ok = np.isfinite(target)
    scores = {}
    for k in keys:
        x = np.array([_num(r[k]) for r in rows])
        good = ok & np.isfinite(x)
        y = target[good]
        if good.sum() < 2 * SCORE_BINS or np.ptp(x[good]) == 0 or np.ptp(y) == 0:
            scores[k] = 0.0
            continue
        edges = np.quantile(x[good], np.linspace(0, 1, SCORE_BINS + 1)[1:-1])
        bins = np.searchsorted(edges, x[good], side="right")
        mean = y.mean()
        between = sum((bins == b).sum() * (y[bins == b].mean() - mean) ** 2 for b in np.unique(bins))
        scores[k] = float(between / ((y - mean) ** 2).sum())
    return scores


def map_axes(spec, rows, figure: str, axes: tuple[str, str] | None = None) -> list[str]:
    """The keys of the map's axes: ``axes`` when given; else for a grid its first two
    numeric keys, for random draws the two that tell most of the outcome (:func:`key_scores`)."""
    keys = _numeric_keys(spec, rows)
    if axes is not None:
        return list(axes)
    if spec.mode == "random" and len(keys) > 2:
        scores = key_scores(keys, rows, figure)
        return sorted(keys, key=lambda k: -scores[k])[:2]
    return keys[:2]


def robust_range(values) -> tuple[float, float] | None:
    """(low, high) of the finite values within Tukey's fences (1.5 interquartile ranges
    beyond the quartiles), so that a few outliers (crashed runs) do not set a colour
    scale or a histogram's bins; None without finite values."""
    import numpy as np
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if not v.size:
        return None
    q1, q3 = np.percentile(v, [25, 75])
    fence_lo, fence_hi = q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1)
    inside = v[(v >= fence_lo) & (v <= fence_hi)]
    return float(inside.min()), float(inside.max())


def _colour_scale(value):
    """vmin, vmax and the colour bar's extend for a robust scale of ``value``."""
    lim = robust_range(value)
    if lim is None:
        return None, None, "neither"
    finite = [v for v in value if math.isfinite(v)]
    below, above = min(finite) < lim[0], max(finite) > lim[1]
    extend = "both" if below and above else "min" if below else "max" if above else "neither"
    lo, hi = lim if lim[1] > lim[0] else (lim[0] - 0.5, lim[1] + 0.5)
    return lo, hi, extend


def pass_map(spec, rows, figure: str, axes: tuple[str, str] | None = None) -> Figure:
    """One swept key: the figure against it, marked pass/fail. Two or more: two keys as
    axes (:func:`map_axes`); a grid's cells coloured by the figure (mean over the other
    keys) with the pass boundary drawn where half the runs of a cell pass, random draws
    as points coloured by the figure (o passed, x failed). The colour scale leaves out
    outliers (:func:`robust_range`; the bar's arrow shows they are there)."""
    keys = _numeric_keys(spec, rows)
    fig = Figure(figsize=(7, 5.2), layout="constrained")
    ax = fig.add_subplot()
    value = [_num(r.get(figure)) for r in rows]
    ok = [r["passed"] == "1" for r in rows]
    if len(keys) >= 2:
        kx, ky = map_axes(spec, rows, figure, axes)
        n_cells = len({_num(r[kx]) for r in rows}) * len({_num(r[ky]) for r in rows})
        draw = _cells if n_cells <= 4 * len(rows) and spec.mode != "random" else _points
        drawn = draw(fig, ax, [(_num(r[kx]), _num(r[ky])) for r in rows], value, ok, figure)
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        if axes is None and spec.mode == "random" and len(keys) > 2:
            drawn.append("axes: the two keys that tell most of the outcome")
        ax.set_title(f"{spec.name}: {figure}" + (f"\n({'; '.join(drawn)})" if drawn else ""), fontsize=10)
    elif keys:
        kx = keys[0]
        x = [_num(r[kx]) for r in rows]
        for passed, colour, label in ((True, PASS_COLOUR, "passed"), (False, FAIL_COLOUR, "failed")):
            pts = [(xi, vi) for xi, vi, p in zip(x, value, ok) if p is passed]
            if pts:
                ax.plot(*zip(*pts), "o", color=colour, label=label)
        ax.set_xlabel(kx)
        ax.set_ylabel(figure)
        ax.legend()
        ax.set_title(f"{spec.name}: {figure} against {kx}")
    else:
        ax.text(0.5, 0.5, "no numeric swept key to map", ha="center", va="center", transform=ax.transAxes)
    return fig


def _cells(fig: Figure, ax, at: list[tuple[float, float]], value: list[float], ok: list[bool],
           figure: str) -> list[str]:
    """A grid's runs as cells at their (x, y) swept values ``at``: coloured by the mean of
    ``value`` over the runs of a cell, the pass boundary (half a cell's runs pass) drawn
    white, a cell where a run failed marked x. Returns what the title says was drawn."""
    import numpy as np
    vmin, vmax, extend = _colour_scale(value)
    xs = sorted({x for x, _ in at})
    ys = sorted({y for _, y in at})
    grid = np.full((len(ys), len(xs)), np.nan)
    frac = np.full((len(ys), len(xs)), np.nan)
    cells: dict = {}
    for (x, y), v, p in zip(at, value, ok):
        cells.setdefault((ys.index(y), xs.index(x)), []).append((v, p))
    for (iy, ix), vals in cells.items():
        finite = [v for v, _ in vals if math.isfinite(v)]
        grid[iy, ix] = sum(finite) / len(finite) if finite else np.nan
        frac[iy, ix] = sum(p for _, p in vals) / len(vals)
    mesh = ax.pcolormesh(xs, ys, grid, shading="nearest", cmap="viridis", vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label=figure, extend=extend)
    drawn = []
    if len(xs) > 1 and len(ys) > 1 and np.nanmin(frac) < 0.5 < np.nanmax(frac):
        ax.contour(xs, ys, frac, levels=[0.5], colors="white", linewidths=2)
        drawn.append("white: pass boundary")
    failed_cells = [(xs[ix], ys[iy]) for (iy, ix), vals in cells.items() if not all(p for _, p in vals)]
    if failed_cells:
        ax.plot(*zip(*failed_cells), "x", color=FAIL_COLOUR, ms=9, mew=2, ls="none", gid="failed")
        drawn.append("x: a run failed")
    return drawn


def _points(fig: Figure, ax, at: list[tuple[float, float]], value: list[float], ok: list[bool],
            figure: str) -> list[str]:
    """Random draws as points at their (x, y) swept values ``at``, coloured by ``value``
    (o passed, x failed). Returns what the title says was drawn."""
    vmin, vmax, extend = _colour_scale(value)
    for passed, marker in ((True, "o"), (False, "X")):
        pts3 = [(x, y, v) for (x, y), v, p in zip(at, value, ok) if p is passed]
        if pts3:
            px, py, pv = zip(*pts3)
            sc = ax.scatter(px, py, c=pv, cmap="viridis", vmin=vmin, vmax=vmax, marker=marker,
                            s=45 if passed else 70, edgecolors=PASS_COLOUR if passed else FAIL_COLOUR,
                            linewidths=1.2, label="passed" if passed else "failed",
                            gid="passed" if passed else "failed")
    fig.colorbar(sc, ax=ax, label=figure, extend=extend)
    ax.legend(loc="best", fontsize=8)
    return ["o passed, x failed"]


HIST_BINS = 20


def histograms(rows) -> Figure:
    """Cross-track and altitude RMS over the runs, passed and failed stacked. The bins
    span the values within Tukey's fences (:func:`robust_range`); runs beyond them are
    counted in the end bins and said in the panel."""
    import numpy as np
    fig = Figure(figsize=(9, 3.8), layout="constrained")
    for i, (name, label) in enumerate((("cross_track_rms_m", "cross-track RMS (m)"),
                                       ("altitude_rms_m", "altitude RMS (m)"))):
        ax = fig.add_subplot(1, 2, i + 1)
        groups = [[v for r in rows if r["passed"] == flag and math.isfinite(v := _num(r.get(name)))]
                  for flag in ("1", "0")]
        lim = robust_range(groups[0] + groups[1])
        if lim is not None:
            lo, hi = lim if lim[1] > lim[0] else (lim[0] - 0.5, lim[1] + 0.5)
            edges = np.linspace(lo, hi, HIST_BINS + 1).tolist()
            ax.hist([np.clip(g, lo, hi) for g in groups], bins=edges, stacked=True,
                    color=[PASS_COLOUR, FAIL_COLOUR], label=["passed", "failed"])
            ax.legend()
            every = groups[0] + groups[1]
            outside = [v for v in every if v < lo or v > hi]
            if outside:
                # Under the axis, where no bar is: the end bins hold these runs.
                label += (f"\n{len(outside)} runs beyond the scale, counted in the end bins "
                          f"(all runs: {number(min(every), 2)} to {number(max(every), 2)})")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
    return fig


def tracks(out: Path, waypoints=None) -> Figure:
    """Every run's ground track (east right, north up); failed runs in red."""
    fig = Figure(figsize=(6.5, 6.5), layout="constrained")
    ax = fig.add_subplot()
    path = out / "tracks.jsonl"
    lines = path.read_text().splitlines() if path.is_file() else []
    for passed in (True, False):      # failed on top
        for line in lines:
            t = json.loads(line)
            if t["passed"] is passed and t["track"]:
                n, e = zip(*t["track"])
                ax.plot(e, n, color=PASS_COLOUR if passed else FAIL_COLOUR, lw=0.8,
                        alpha=0.35 if passed else 0.7)
    if waypoints:
        wn, we = zip(*waypoints)
        ax.plot(we, wn, "k--", lw=1, label="planned path")
        ax.legend(loc="upper right")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("ground tracks (red: failed)")
    return fig


def sweep_figures(out: Path, spec, rows, map_figure: str, axes: tuple[str, str] | None,
                  path_ne_m: list) -> list[tuple[Callable[[], Figure], Path]]:
    """The sweep's figures, each as the call that makes it and the PNG it goes to:
    pass_map.png (on ``axes``, two swept keys, when given), histograms.png, and
    tracks.png (over the planned path ``path_ne_m``: north, east, m)."""
    return [(lambda: pass_map(spec, rows, map_figure, axes), out / "pass_map.png"),
            (lambda: histograms(rows), out / "histograms.png"),
            (lambda: tracks(out, path_ne_m), out / "tracks.png")]


def save(figure: tuple[Callable[[], Figure], Path]) -> Path:
    """Make one of :func:`sweep_figures` and write its PNG; returns the path."""
    make, path = figure
    return _save(make(), path)


def plot_sweep(out: Path, spec, rows, map_figure: str, axes: tuple[str, str] | None,
               path_ne_m: list) -> list[Path]:
    """Draw :func:`sweep_figures` into ``out``, one after the other; returns the paths."""
    return [save(figure) for figure in sweep_figures(out, spec, rows, map_figure, axes, path_ne_m)]
