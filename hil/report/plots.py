"""PNG plots of a run directory: the ground track and a figure like thesis fig. 7.4.

Everything is read back from the files the loop writes (:mod:`hil.report.rundata`), so
``hil plot RUN_DIR`` can redraw a finished run or one that was killed half-way (a
truncated last line, no summary yet). Figures are drawn on
:class:`matplotlib.figure.Figure` with the Agg canvas: no display and no global pyplot
state. Only this module imports matplotlib, and only a run that draws plots imports it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hil.outfiles import save_figure
from hil.report.rundata import PlotError, RunData, load_run  # noqa: F401 (part of this API)

GROUND_TRACK_PNG = "ground_track.png"
FIG7_4_PNG = "fig7_4.png"
PNG_DPI = 110
#: Rows of a CSV a figure reads at most: every k-th beyond (a 24-hour run's 864,000
#: states rows would hold some 400 points per pixel column of fig. 7.4).
PLOT_MAX_ROWS = 40_000
#: zlib level of the PNGs: 1 writes them about twice as fast as the default 6, a tenth
#: larger.
PNG_COMPRESS_LEVEL = 1


def _fixed_margins(fig: Figure, left_in: float, bottom_in: float, right_in: float = 0.15,
                   top_in: float = 0.36, hspace: float = 0.2) -> None:
    """Subplot margins in inches, as ``tight_layout`` finds them for these figures'
    labels: laid out once, with no measuring draw before the real one."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left_in / w, bottom=bottom_in / h, right=1.0 - right_in / w,
                        top=1.0 - top_in / h, hspace=hspace)


def _unique_waypoints(waypoints: list[tuple[float, float]]) -> list[tuple[tuple[float, float], list[int]]]:
    """Waypoint positions with the indices that share each (the square repeats its corners)."""
    groups: dict[tuple[float, float], list[int]] = {}
    for i, p in enumerate(waypoints):
        groups.setdefault(p, []).append(i)
    return list(groups.items())


def unwrap_deg(deg: np.ndarray) -> np.ndarray:
    """Angles (deg) made continuous across 0/360 (each step taken as the shorter way
    round); NaNs stay where they are and do not break the unwrapping."""
    out = np.asarray(deg, dtype=float).copy()
    ok = np.isfinite(out)
    out[ok] = np.unwrap(out[ok], period=360.0)
    return out


def _after_window(run: RunData) -> float | None:
    """Where the scoring window ends (s; the switch onto the last waypoint), if it does."""
    w = run.scoring_window
    return None if w is None else w[1]


#: A ground track or fig. 7.4 is cut to the scored pattern when the flight after the
#: scoring window is longer than this many times the window (a one-hour run of the
#: square would otherwise draw the pattern as a dot in its first 3 %).
LONG_TAIL_RATIO = 1.0


def _waypoints_drawn(ax, wps: list[tuple[float, float]]) -> None:
    """The planned path (dotted), and each waypoint position once, labelled with the
    indices that share it."""
    if len(wps) >= 2:
        n, e = zip(*wps)
        ax.plot(e, n, ls=":", color="0.5", lw=1, label="path", gid="path")
    if wps:
        positions = _unique_waypoints(wps)
        ax.scatter([p[1] for p, _ in positions], [p[0] for p, _ in positions], marker="s", s=40,
                   facecolor="none", edgecolor="k", zorder=3, label="waypoints", gid="waypoints")
        for (pn, pe), idx in positions:
            ax.annotate(",".join(map(str, idx)), (pe, pn), xytext=(6, 6), textcoords="offset points",
                        fontsize=9, gid="waypoint-label")


def _override_track(ax, run: RunData, t: np.ndarray, north: np.ndarray, east: np.ndarray) -> None:
    """The track while the safety pilot flew, thick over the flown one."""
    for i, (off, on) in enumerate(run.override_windows):
        inside = (t >= off) & (t < on)
        if inside.any():
            ax.plot(np.where(inside, east, np.nan), np.where(inside, north, np.nan), color="C4", lw=2.5,
                    alpha=0.6, label="safety pilot" if i == 0 else None, gid="override-track")


def _switch_marks(ax, run: RunData, t: np.ndarray, north: np.ndarray, east: np.ndarray) -> None:
    """A cross where the track was at each waypoint switch (interpolated in time)."""
    ok = np.isfinite(t) & np.isfinite(north) & np.isfinite(east)
    ts = [s for _, s in run.switches if ok.any() and t[ok][0] <= s <= t[ok][-1]]
    if ts:
        ax.plot(np.interp(ts, t[ok], east[ok]), np.interp(ts, t[ok], north[ok]), "x", color="C3",
                ms=9, mew=2, ls="none", label="waypoint switch", gid="switches")


def _flown_track(ax, run: RunData, t, north: np.ndarray, east: np.ndarray) -> str:
    """The track flown: scored, after the scoring window, the start, the safety pilot's
    part and the switches; returns what the title adds when the view is cut."""
    ends = _after_window(run)
    after = (t > ends) if t is not None and ends is not None else np.zeros(north.shape, bool)
    scored = ~after
    if after.any():
        # One point of overlap, so the two lines join.
        joined = after | np.roll(after, -1)
        ax.plot(np.where(joined, east, np.nan), np.where(joined, north, np.nan), color="0.55", ls="--", lw=1,
                label=f"after t = {ends:g} s (not scored)", gid="track-after")
    ax.plot(np.where(scored, east, np.nan), np.where(scored, north, np.nan), color="C0", lw=1.2,
            label="flown", gid="track")
    first = np.flatnonzero(np.isfinite(north) & np.isfinite(east))
    if first.size:
        ax.plot(east[first[0]], north[first[0]], "o", color="C2", label="start", gid="start")
    if t is not None:
        _override_track(ax, run, t, north, east)
    if t is not None and run.switches:
        _switch_marks(ax, run, t, north, east)
    view = _pattern_view(run.waypoints, north[scored], east[scored], north, east)
    if view is None:
        return ""
    (e_lo, e_hi), (n_lo, n_hi) = view
    ax.set_xlim(e_lo, e_hi)
    ax.set_ylim(n_lo, n_hi)
    return f"\n(the flight after t = {ends:g} s leaves the view)"


def ground_track_figure(run: RunData) -> Figure:
    """North vs east: the flown track, the waypoints (numbered) and the switch points.

    The flight after the scoring window (past the last waypoint switch) is drawn apart,
    grey and dashed; when it strays far from the pattern the view keeps to the pattern
    and the scored track, and the title says the rest is off the view.

    Artists carry gids for checking: ``track``, ``track-after``, ``waypoints``,
    ``waypoint-label``, ``switches``, ``start``, ``override-track`` (the track while the
    safety pilot flew).
    """
    fig = Figure(figsize=(7, 7))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    _waypoints_drawn(ax, run.waypoints)
    t, north, east = (run.column("states", k) for k in ("t_s", "north_m", "east_m"))
    title = f"Ground track: {run.title}"
    if north is not None and east is not None:
        title += _flown_track(ax, run, t, north, east)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(title, fontsize=11)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    _fixed_margins(fig, left_in=0.84, bottom_in=0.585, top_in=0.6)
    return fig


def _pattern_view(wps, north_in, east_in, north, east):
    """Axis limits ((east), (north)) around the waypoints and the scored track, 20 %
    beyond them, when the whole track would need more than twice that span; else None
    (everything is shown)."""
    n_all = np.concatenate([np.asarray([p[0] for p in wps], float), north_in[np.isfinite(north_in)]])
    e_all = np.concatenate([np.asarray([p[1] for p in wps], float), east_in[np.isfinite(east_in)]])
    if not n_all.size:
        return None
    span = max(np.ptp(n_all), np.ptp(e_all), 1.0)
    pad = 0.2 * span
    lim = ((e_all.min() - pad, e_all.max() + pad), (n_all.min() - pad, n_all.max() + pad))
    ok = np.isfinite(north) & np.isfinite(east)
    full = max(np.ptp(north[ok]), np.ptp(east[ok])) if ok.any() else 0.0
    return lim if full > 2.0 * (span + 2 * pad) else None


def _first(run: RunData, candidates: list[tuple[str, str]]) -> tuple[np.ndarray, np.ndarray, str] | None:
    """The first available (time, values, column) among (table, column) candidates."""
    for table, name in candidates:
        y, t = run.column(table, name), run.column(table, "t_s")
        if y is not None and t is not None:
            return t, y, name
    return None


def _course_panel(ax, run: RunData) -> None:
    """Course flown and desired, unwrapped (no jump at 0/360; ticks every 90 deg, read
    modulo 360). The desired course is the bench's vector field: shown only where the
    firmware's record has finite commands (after its last waypoint they are NaN and it
    is steering nowhere)."""
    from matplotlib.ticker import FuncFormatter, MultipleLocator
    actual = _first(run, [("states", "course_deg"), ("epochs", "course_deg")])
    if actual is not None:
        t, y, _ = actual
        y = unwrap_deg(y)
        ax.plot(t, y, "C0-", lw=1.2, label="actual", gid="course-actual")
    desired = _first(run, [("epochs", "course_desired_deg")])
    if desired is not None:
        td, yd, _ = desired
        yd = yd.copy()
        label = "desired (bench's vector field)"
        roll_cmd = run.epochs.get("roll_cmd_tlm_deg")
        if roll_cmd is not None and len(roll_cmd) == len(yd) and np.isfinite(roll_cmd).any():
            yd[~np.isfinite(roll_cmd)] = np.nan
            label += ", while the firmware commands"
        if actual is not None:
            ok = np.isfinite(y)
            ref = np.interp(td, t[ok], y[ok]) if ok.any() else yd
            yd = yd + 360.0 * np.round((ref - yd) / 360.0)     # the turn the actual course is on
        ax.step(td, yd, "C1--", where="post", lw=1, label=label, gid="course-desired")
    ax.yaxis.set_major_locator(MultipleLocator(90))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v % 360:g}"))
    ax.set_ylabel("course (deg)")


def _cross_track_panel(ax, run: RunData, t_max: float) -> None:
    """The scored distance from the planned path (>= 0, docs/bench.md) and, thin and
    grey, the signed distance to the active leg's line (positive right of it; it jumps
    at each switch and is not scored). Scaled to the scoring window; what lies off the
    scale is marked at the edge with its largest value."""
    leg = _first(run, [("epochs", "cross_track_m")])
    path = _first(run, [("epochs", "path_distance_m")])
    if leg is not None:
        ax.plot(leg[0], leg[1], ".-", color="0.6", lw=0.8, ms=2.5, label="to the active leg, + right (not scored)",
                gid="cross-track")
    if path is not None:
        ax.plot(path[0], path[1], "C2-", lw=1.6, label="from the path (scored)", gid="path-distance")
    window = run.scoring_window
    shown = [f for f in (path, leg) if f is not None]
    if not shown:
        return
    # The epochs scored: from the settling time up to, not including, the closing switch
    # (a run directory from before summary.json said so: up to the last switch).
    switch_times = [s for _, s in run.switches]
    t_lo, t_hi = (window[0], window[1] if window[1] is not None else np.inf) if window else \
        (0.0, max(switch_times) if switch_times else np.inf)
    inside = [f[1][(f[0] >= t_lo) & (f[0] < t_hi) & (f[0] <= t_max) & np.isfinite(f[1])] for f in shown]
    inside = [v for v in inside if v.size] or [f[1][np.isfinite(f[1])] for f in shown]
    lo = min(min(float(v.min(initial=0.0)) for v in inside), 0.0)
    hi = max(float(v.max(initial=0.0)) for v in inside)
    pad = 0.1 * (hi - lo or 1.0)
    lo, hi = lo - pad, hi + pad
    ax.set_ylim(lo, hi)
    for f, colour in ((path, "C2"), (leg, "0.45")):
        if f is None:
            continue
        t, y, _ = f
        visible = t <= t_max
        over, under = visible & (y > hi), visible & (y < lo)
        for mask, edge, marker in ((over, hi, "^"), (under, lo, "v")):
            if mask.any():
                ax.plot(t[mask], np.full(mask.sum(), edge), marker, color=colour, ms=4, clip_on=False,
                        gid="clipped", label="off the scale" if colour == "C2" or not (path is not None) else None)
                k = np.flatnonzero(mask)[np.argmax(np.abs(y[mask]))]
                ax.annotate(f"{y[k]:.0f} m", (t[k], edge), xytext=(-4, -10 if edge == hi else 4),
                            textcoords="offset points", ha="right", fontsize=7, color=colour, gid="clipped-label")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_ylabel("cross-track (m)")


def _fit_y(ax, t_max: float) -> None:
    """The y limits of a panel from its lines' points at t <= t_max (5 % margin): a cut
    time axis is not scaled by what it does not show."""
    values = []
    for artist in ax.get_lines():
        x, y = (np.asarray(v, dtype=float) for v in artist.get_data())
        if x.shape == y.shape and x.size > 1:
            values.append(y[(x <= t_max) & np.isfinite(y)])
    values = [v for v in values if v.size]
    if values:
        lo, hi = min(float(v.min()) for v in values), max(float(v.max()) for v in values)
        pad = 0.05 * (hi - lo or 1.0)
        ax.set_ylim(lo - pad, hi + pad)


def _time_span(run: RunData) -> tuple[float, float, str]:
    """The run's last time, the time axis's end (s) and the figure's title: a run whose
    flight after the scoring window is long is cut a little after the window."""
    t_all = [c for c in (run.column("states", "t_s"), run.column("epochs", "t_s")) if c is not None]
    t_end = max((float(np.nanmax(c)) for c in t_all), default=0.0)
    ends = _after_window(run)
    t_max, title = t_end, f"HIL run: {run.title}"
    if ends is not None and t_end - ends > LONG_TAIL_RATIO * ends:
        t_max = ends + max(10.0, 0.1 * ends)
        title += f"\n(t > {t_max:.0f} s not shown: the {t_end - ends:.0f} s flown after the last waypoint)"
    return t_end, t_max, title


def _line(ax, found, gid: str, label: str, style: str, step: bool = False) -> None:
    """A (time, values, column) of :func:`_first` as a line, or as steps for a value
    held between updates; nothing when the run lacks it."""
    if found is None:
        return
    t, y, _ = found
    if step:
        ax.step(t, y, style, where="post", lw=1, label=label, gid=gid)
    else:
        ax.plot(t, y, style, lw=1.2, label=label, gid=gid)


def _altitude_panel(ax, run: RunData) -> None:
    """Altitude flown and desired (per epoch, or the summary's one h_d)."""
    _line(ax, _first(run, [("states", "alt_msl_m"), ("epochs", "alt_msl_m")]), "altitude-actual", "actual", "C0-")
    desired = _first(run, [("epochs", "alt_desired_m")])
    if desired is not None:
        _line(ax, desired, "altitude-desired", "desired", "C1--", step=True)
    elif isinstance(run.summary.get("h_d_m"), (int, float)):
        ax.axhline(run.summary["h_d_m"], color="C1", ls="--", lw=1, label="desired (h_d)", gid="altitude-desired")
    ax.set_ylabel("altitude MSL (m)")


def _attitude_panel(ax, run: RunData, what: str, actual: str, cmd: str) -> None:
    """Bank or pitch flown and commanded (the states' applied command, else the DAC's,
    else the telemetry's), with the telemetry's as dots when it is not the line."""
    _line(ax, _first(run, [("states", actual), ("epochs", actual)]), f"{what}-actual", "actual", "C0-")
    _line(ax, _first(run, [("states", f"{cmd}_cmd_deg"), ("epochs", f"{cmd}_cmd_dac_deg"),
                           ("epochs", f"{cmd}_cmd_tlm_deg")]),
          f"{what}-commanded", "commanded", "C1--", step=True)
    if run.column("states", f"{cmd}_cmd_deg") is not None or run.column("epochs", f"{cmd}_cmd_dac_deg") is not None:
        tlm = _first(run, [("epochs", f"{cmd}_cmd_tlm_deg")])
        if tlm is not None:
            ax.plot(tlm[0], tlm[1], "C3.", ms=3, label="telemetry", gid=f"{what}-telemetry")
    ax.set_ylabel(f"{what} (deg)")


def _shade_panels(axes, run: RunData, t_end: float, colours: dict[str, str]) -> None:
    """On every panel: the switch times, the override windows, the faults (``colours``
    by kind), what is not scored, the grid and the panel's legend."""
    switch_times = [s for _, s in run.switches]
    window = run.scoring_window
    for ax in axes:
        if switch_times:
            # One collection per panel, not one line per switch.
            ax.vlines(switch_times, 0.0, 1.0, transform=ax.get_xaxis_transform(), colors="0.7",
                      linestyles=":", lw=0.8, gid="switch-time")
        for off, on in run.override_windows:
            ax.axvspan(off, on, color="C4", alpha=0.15, lw=0, gid="override-window")
        for kind, start, end in run.fault_windows:
            if end is not None and end == start:
                ax.axvline(start, color=colours[kind], lw=1.2, alpha=0.8, gid="fault-event")
            else:
                ax.axvspan(start, t_end if end is None else end, color=colours[kind], alpha=0.18, lw=0,
                           gid="fault-window")
        if window is not None:
            spans = [(0.0, window[0])] + ([(window[1], max(t_end, window[1]))] if window[1] is not None else [])
            for a, b in spans:
                ax.axvspan(a, b, facecolor="none", hatch="///", edgecolor="0.85", lw=0, gid="unscored")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left" if ax is axes[4] else "lower right" if ax is axes[0] else "upper right",
                      fontsize=7, framealpha=0.85, ncol=3 if ax is axes[4] else 1)


def _shading_legend(run: RunData, colours: dict[str, str]) -> list:
    """Handles saying what the shading and the dotted lines of every panel mean."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    return ([Line2D([], [], color="0.7", ls=":", lw=0.8, label="waypoint switch")] if run.switches else []) \
        + ([Patch(color="C4", alpha=0.15, label="safety pilot")] if run.override_windows else []) \
        + [Patch(color=c, alpha=0.3, label=f"fault: {k}") for k, c in colours.items()] \
        + ([Patch(facecolor="none", hatch="///", edgecolor="0.7", label="not scored")]
           if run.scoring_window is not None else [])


def fig7_4_figure(run: RunData) -> Figure:
    """Course, altitude, bank and pitch (commanded vs actual) and cross-track error vs time.

    The layout follows thesis fig. 7.4. Truth comes from ``states.csv``, desired values,
    commands and cross-track error from ``epochs.csv`` (states' applied commands first).
    Lines carry gids such as ``course-actual``, ``course-desired``, ``bank-commanded``;
    shaded: the remote-pilot override windows (``override-window``), the injected
    faults (``fault-window``; an event is a line, ``fault-event``) and what is outside
    the scoring window (``unscored``). A run whose flight after the scoring window is
    long is cut a little after the window, and the title says so.
    """
    fig = Figure(figsize=(8, 11))
    FigureCanvasAgg(fig)
    axes = fig.subplots(5, 1, sharex=True)
    t_end, t_max, title = _time_span(run)
    _course_panel(axes[0], run)
    _altitude_panel(axes[1], run)
    _attitude_panel(axes[2], run, "bank", "phi_deg", "roll")
    _attitude_panel(axes[3], run, "pitch", "theta_deg", "pitch")
    _cross_track_panel(axes[4], run, t_max)
    axes[4].set_xlabel("t (s)")
    kinds = dict.fromkeys(k for k, _, _ in run.fault_windows)
    colours = {k: f"C{5 + i % 5}" for i, k in enumerate(kinds)}
    _shade_panels(axes, run, t_end, colours)
    # What the shading and the dotted lines of every panel mean: one legend for all.
    shared = _shading_legend(run, colours)
    height_in = fig.get_size_inches()[1]
    top_in = 0.45 + 0.2 * title.count("\n") + (0.25 if shared else 0.0)
    if shared:
        fig.legend(handles=shared, loc="lower center", ncol=min(len(shared), 5), fontsize=7, frameon=False,
                   bbox_to_anchor=(0.5, 1.0 - top_in / height_in), borderaxespad=0.1)
    if t_max > 0:
        axes[-1].set_xlim(-0.02 * t_max, 1.02 * t_max if t_max == t_end else t_max)
        if t_max < t_end:
            for ax in axes[:4]:
                _fit_y(ax, t_max)
    fig.suptitle(title, fontsize=11, y=1.0 - 0.08 / height_in, va="top")
    _fixed_margins(fig, left_in=0.75, bottom_in=0.585, top_in=top_in, hspace=0.13)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    return save_figure(fig, path, dpi=PNG_DPI, format="png", pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})


def save_ground_track(run: RunData) -> Path:
    """Draw and write ``ground_track.png`` of ``run``."""
    return _save(ground_track_figure(run), run.run_dir / GROUND_TRACK_PNG)


def save_fig7_4(run: RunData) -> Path:
    """Draw and write ``fig7_4.png`` of ``run``."""
    return _save(fig7_4_figure(run), run.run_dir / FIG7_4_PNG)


def plot_run(run_dir: str | Path) -> list[Path]:
    """Redraw ``ground_track.png`` and ``fig7_4.png`` in a run directory.

    Parameters
    ----------
    run_dir
        A run directory, finished or partial.

    Returns
    -------
    list of Path
        The PNG files written.

    Raises
    ------
    PlotError
        The directory holds no data rows.
    """
    run = load_run(run_dir, max_rows=PLOT_MAX_ROWS)
    return [save_ground_track(run), save_fig7_4(run)]
