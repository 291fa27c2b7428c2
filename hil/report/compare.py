"""Back-to-back comparison of two run directories (``hil compare``).

Firmware against the design (``board.kind = "model"``), two firmware builds, or two
configurations: the report reads only the files the runs wrote (``summary.json``,
``epochs.csv``, ``states.csv``), never a loop. Per fix it compares the pitch and bank
commands (the DAC-decoded ones when the run has them, else the telemetry fields), the
altitude and the position; from the summaries the waypoint-switch times and the
findings. The distance between the flown tracks is geometric: from each logged point
of one track to the nearest segment of the other, both ways (so a run that flies the
same path a moment later is not called far off; the same-time separation is given too).

A difference counts against the verdict when it exceeds its tolerance:

==============  =======  ====================================================
name            default  compared with
==============  =======  ====================================================
command_deg     0.5      per-fix |pitch_A - pitch_B| and |bank_A - bank_B|;
                         NaN in one run and a number in the other exceeds it
switch_s        1.0      |t_A - t_B| of each waypoint switch; a switch in one
                         run only exceeds it
track_m         5.0      largest distance between the two tracks
alt_m           2.0      per-fix |alt_A - alt_B|
==============  =======  ====================================================

plus any finding (kind and place) that one run reports and the other does not.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hil.report.format import number, with_unit
from hil.report.rundata import read_csv_columns

DEFAULT_TOLERANCES = {"command_deg": 0.5, "switch_s": 1.0, "track_m": 5.0, "alt_m": 2.0}
COMPARE_PNG = "compare.png"
COMPARE_JSON = "compare.json"
_REQUIRED_EPOCH_COLUMNS = ("t_s", "north_m", "east_m", "alt_msl_m")


class CompareError(Exception):
    """Input ``hil compare`` cannot use; the message is one line naming what and why."""


@dataclass
class Run:
    """One run directory as the comparison reads it."""

    path: Path
    summary: dict
    epochs: dict
    states: dict
    pitch_deg: np.ndarray
    bank_deg: np.ndarray
    command_source: str

    @property
    def t_s(self) -> np.ndarray:
        return self.epochs["t_s"]

    def track(self, end_s: float = math.inf) -> np.ndarray:
        """(n, 2) north, east (m) before ``end_s``: states.csv when it has rows, else epochs.csv."""
        src = self.states if len(self.states.get("north_m", ())) > 1 else self.epochs
        pts = np.column_stack([src["t_s"], src["north_m"], src["east_m"]])
        return pts[np.isfinite(pts).all(axis=1) & (pts[:, 0] < end_s), 1:]

    def end_of_pattern_s(self) -> float:
        """Time of the switch off the last leg (the end of the waypoint pattern), inf if none."""
        switches = self.summary.get("waypoint_switches") or []
        n_legs = len(self.summary.get("waypoints") or []) - 1
        return float(switches[n_legs - 1]["t_s"]) if n_legs > 0 and len(switches) >= n_legs else math.inf


def load_compare_run(path: str | Path) -> Run:
    """Read a run directory; :class:`CompareError` when it is not one."""
    path = Path(path)
    if not path.is_dir():
        raise CompareError(f"{path}: not a run directory (no such directory)")
    try:
        summary = json.loads((path / "summary.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CompareError(f"{path}: not a run directory (no summary.json)") from None
    except (OSError, ValueError) as exc:
        raise CompareError(f"{path}: summary.json is not readable JSON ({exc})") from None
    if not isinstance(summary, dict):
        raise CompareError(f"{path}: summary.json is not a JSON object")
    if not (path / "epochs.csv").is_file():
        raise CompareError(f"{path}: not a run directory (no epochs.csv)")
    epochs, _ = read_csv_columns(path / "epochs.csv")
    missing = [c for c in _REQUIRED_EPOCH_COLUMNS if c not in epochs]
    if missing:
        raise CompareError(f"{path}: epochs.csv has no column {missing[0]} (expected the columns a run writes)")
    if len(epochs["t_s"]) == 0:
        raise CompareError(f"{path}: epochs.csv has no rows")
    states, _ = read_csv_columns(path / "states.csv")
    pitch, bank, source = _commands(epochs)
    return Run(path, summary, epochs, states, pitch, bank, source)


def _commands(epochs: dict):
    """Pitch and bank commands per fix: DAC-decoded when the run has them, else telemetry."""
    for source, names in (("dac", ("pitch_cmd_dac_deg", "roll_cmd_dac_deg")),
                          ("telemetry", ("pitch_cmd_tlm_deg", "roll_cmd_tlm_deg"))):
        cols = [epochs.get(n) for n in names]
        if all(c is not None and np.isfinite(c).any() for c in cols):
            return cols[0], cols[1], source
    n = len(epochs["t_s"])
    return np.full(n, np.nan), np.full(n, np.nan), "none"


def parse_tolerances(items) -> dict:
    """``NAME=VALUE`` strings over the defaults; :class:`CompareError` on a bad one."""
    tol = dict(DEFAULT_TOLERANCES)
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in tol:
            raise CompareError(f"--tolerance {item}: expected NAME=VALUE with NAME one of {', '.join(tol)}")
        try:
            x = float(value)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and x >= 0):
            raise CompareError(f"--tolerance {item}: expected a number >= 0, got {value.strip()!r}")
        tol[name] = x
    return tol


def _per_fix(t: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float) -> dict:
    """Max, RMS and first fix beyond ``tol`` of a - b; NaN in both counts as equal, NaN
    in one as beyond the tolerance (and outside max / RMS)."""
    both = np.isfinite(a) & np.isfinite(b)
    one = np.isfinite(a) ^ np.isfinite(b)
    d = np.where(both, a - b, 0.0)
    beyond = (np.abs(d) > tol) | one
    first = int(np.flatnonzero(beyond)[0]) if beyond.any() else None
    return {
        "max_abs": float(np.max(np.abs(d[both]))) if both.any() else None,
        "rms": float(np.sqrt(np.mean(d[both] ** 2))) if both.any() else None,
        "fixes_compared": int(both.sum()),
        "fixes_nan_in_one": int(one.sum()),
        "fixes_beyond": int(beyond.sum()),
        "first_beyond": None if first is None else {"t_s": float(t[first]), "a": _num(a[first]),
                                                    "b": _num(b[first])},
    }


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def track_distance_m(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (m) from each point of ``a`` to the polyline ``b`` (both (n, 2))."""
    if len(b) == 1:
        return np.hypot(*(a - b[0]).T)
    p0, p1 = b[:-1], b[1:]
    seg = p1 - p0
    len2 = np.einsum("ij,ij->i", seg, seg)
    out = np.empty(len(a))
    for start in range(0, len(a), 256):       # blocks keep the (points x segments) array small
        pts = a[start:start + 256, None, :]
        rel = pts - p0[None]
        u = np.where(len2 > 0, np.einsum("pij,ij->pi", rel, seg) / np.where(len2 > 0, len2, 1.0), 0.0)
        u = np.clip(u, 0.0, 1.0)
        near = p0[None] + u[..., None] * seg[None]
        out[start:start + 256] = np.min(np.hypot(*(pts - near).transpose(2, 0, 1)), axis=1)
    return out


def _finding_keys(run: Run, end_s: float) -> dict:
    """(kind, place) -> first t_s of each finding before ``end_s``; the place is the
    ``where`` text up to its value (``vectorField: sprime``)."""
    out = {}
    for f in run.summary.get("firmware_findings") or []:
        try:
            t = float(f["t_s"])
            key = (str(f["kind"]), str(f.get("where", "")).split(" = ")[0])
        except (KeyError, TypeError, ValueError):
            continue
        if t < end_s and key not in out:
            out[key] = t
    return out


def _same_fixes(a: Run, b: Run) -> None:
    """:class:`CompareError` unless both runs have the same fix times (to 1 us)."""
    ta, tb = a.t_s, b.t_s
    if len(ta) != len(tb) or not np.allclose(ta, tb, atol=1e-6):
        raise CompareError(f"the runs differ in length: {a.path} has {len(ta)} fixes "
                           f"({ta[0]:g}-{ta[-1]:g} s), {b.path} has {len(tb)} fixes ({tb[0]:g}-{tb[-1]:g} s)")


def _track_apart(a: Run, b: Run, keep: np.ndarray, end_s: float) -> dict:
    """How far apart the tracks are (m): geometric distance both ways, and the
    same-time separation of the fixes kept."""
    track_a, track_b = a.track(end_s), b.track(end_s)
    dists = np.concatenate([track_distance_m(track_a, track_b), track_distance_m(track_b, track_a)])
    sep = np.hypot(a.epochs["north_m"][keep] - b.epochs["north_m"][keep],
                   a.epochs["east_m"][keep] - b.epochs["east_m"][keep])
    sep = sep[np.isfinite(sep)]
    return {"max_m": float(np.max(dists)) if len(dists) else None,
            "rms_m": float(np.sqrt(np.mean(dists ** 2))) if len(dists) else None,
            "same_time_separation_max_m": float(np.max(sep)) if len(sep) else None,
            "same_time_separation_rms_m": float(np.sqrt(np.mean(sep ** 2))) if len(sep) else None}


def _switches_compared(a: Run, b: Run, end_s: float) -> dict:
    """The waypoint switches before ``end_s``: paired by waypoint index with their time
    difference (s), and those in one run only."""
    def switches(run):
        return {int(s["index"]): float(s["t_s"]) for s in run.summary.get("waypoint_switches") or []
                if float(s["t_s"]) < end_s}
    sa, sb = switches(a), switches(b)
    pairs = [{"index": i, "a_t_s": sa[i], "b_t_s": sb[i], "dt_s": sb[i] - sa[i]} for i in sorted(set(sa) & set(sb))]
    return {"pairs": pairs, "max_abs_dt_s": max((abs(p["dt_s"]) for p in pairs), default=0.0),
            "only_in_a": sorted(set(sa) - set(sb)), "only_in_b": sorted(set(sb) - set(sa))}


def _findings_in_one(a: Run, b: Run, end_s: float) -> dict:
    """The findings (kind, place) before ``end_s`` that one run reports and the other not."""
    fa, fb = _finding_keys(a, end_s), _finding_keys(b, end_s)

    def finding_list(mine, other):
        return [{"kind": k, "where": w, "first_t_s": mine[(k, w)]} for (k, w) in sorted(set(mine) - set(other))]
    return {"only_in_a": finding_list(fa, fb), "only_in_b": finding_list(fb, fa)}


def _exceeded(rep: dict, tol: dict) -> list[str]:
    """One line per difference of the report ``rep`` that exceeds its tolerance."""
    exceeded = []
    for name, d in (("pitch command", rep["pitch_cmd_deg"]), ("bank command", rep["bank_cmd_deg"]),
                    ("altitude", rep["alt_m"])):
        if d["fixes_beyond"]:
            first = d["first_beyond"]
            exceeded.append(f"{name}: {d['fixes_beyond']} fixes beyond the tolerance, first at t = {first['t_s']:g} s")
    sw, track, findings = rep["waypoint_switches"], rep["track"], rep["findings"]
    if sw["max_abs_dt_s"] > tol["switch_s"]:
        exceeded.append(f"waypoint switches: up to {sw['max_abs_dt_s']:g} s apart")
    if sw["only_in_a"] or sw["only_in_b"]:
        exceeded.append(f"waypoint switches in one run only: A {sw['only_in_a']}, B {sw['only_in_b']}")
    if track["max_m"] is not None and track["max_m"] > tol["track_m"]:
        exceeded.append(f"tracks: up to {track['max_m']:.2f} m apart")
    if findings["only_in_a"] or findings["only_in_b"]:
        exceeded.append(f"findings in one run only: {len(findings['only_in_a'])} in A, "
                        f"{len(findings['only_in_b'])} in B")
    return exceeded


def compare_runs(a: Run, b: Run, tolerances: dict | None = None, span: str = "all") -> dict:
    """The back-to-back report of two runs (JSON-ready).

    Parameters
    ----------
    a, b : Run
    tolerances : dict
        :data:`DEFAULT_TOLERANCES` keys.
    span : {"all", "pattern"}
        Every fix, or only those before the earlier of the two ends of the waypoint
        pattern (after the last waypoint the listing's commands are NaN).

    Raises
    ------
    CompareError
        The runs have different lengths or fix times.
    """
    tol = dict(DEFAULT_TOLERANCES if tolerances is None else tolerances)
    _same_fixes(a, b)
    end_s = min(a.end_of_pattern_s(), b.end_of_pattern_s()) if span == "pattern" else math.inf
    keep = a.t_s < end_s
    t = a.t_s[keep]
    rep = {
        "run_a": str(a.path), "run_b": str(b.path),
        "board_a": (a.summary.get("board") or {}).get("kind"), "board_b": (b.summary.get("board") or {}).get("kind"),
        "command_source": {"a": a.command_source, "b": b.command_source},
        "span": span, "fixes": int(keep.sum()), "end_s": None if math.isinf(end_s) else end_s,
        "tolerances": tol,
        "pitch_cmd_deg": _per_fix(t, a.pitch_deg[keep], b.pitch_deg[keep], tol["command_deg"]),
        "bank_cmd_deg": _per_fix(t, a.bank_deg[keep], b.bank_deg[keep], tol["command_deg"]),
        "alt_m": _per_fix(t, a.epochs["alt_msl_m"][keep], b.epochs["alt_msl_m"][keep], tol["alt_m"]),
        "waypoint_switches": _switches_compared(a, b, end_s),
        "track": _track_apart(a, b, keep, end_s),
        "findings": _findings_in_one(a, b, end_s),
    }
    rep["exceeded"] = _exceeded(rep, tol)
    rep["within_tolerances"] = not rep["exceeded"]
    return rep


def report_text(rep: dict) -> str:
    """A short human report of :func:`compare_runs`."""
    tol = rep["tolerances"]

    def f(x, unit):
        # The declared precision of angles and metres (hil/report/format.py): 2 decimals.
        return with_unit(number(x, 2), unit)
    lines = [f"A: {rep['run_a']} ({rep['board_a']}, {rep['command_source']['a']} commands)",
             f"B: {rep['run_b']} ({rep['board_b']}, {rep['command_source']['b']} commands)",
             f"{rep['fixes']} fixes compared ({rep['span']}); tolerances: command {tol['command_deg']:g} deg, "
             f"switch {tol['switch_s']:g} s, track {tol['track_m']:g} m, altitude {tol['alt_m']:g} m"]
    for name, key, unit in (("pitch command", "pitch_cmd_deg", "deg"), ("bank command", "bank_cmd_deg", "deg"),
                            ("altitude", "alt_m", "m")):
        d = rep[key]
        first = d["first_beyond"]
        where = "none" if first is None else \
            f"t = {first['t_s']:g} s (A {f(first['a'], unit)}, B {f(first['b'], unit)})"
        lines.append(f"{name}: max {f(d['max_abs'], unit)}, rms {f(d['rms'], unit)}; first beyond tolerance: {where}")
    sw = rep["waypoint_switches"]
    lines.append(f"waypoint switches: {len(sw['pairs'])} in both, max |dt| {sw['max_abs_dt_s']:g} s"
                 + (f"; only in A {sw['only_in_a']}" if sw["only_in_a"] else "")
                 + (f"; only in B {sw['only_in_b']}" if sw["only_in_b"] else ""))
    tr = rep["track"]
    lines.append(f"tracks: max {f(tr['max_m'], 'm')}, rms {f(tr['rms_m'], 'm')} apart "
                 f"(same-time separation max {f(tr['same_time_separation_max_m'], 'm')})")
    for side in ("a", "b"):
        for item in rep["findings"][f"only_in_{side}"]:
            lines.append(f"finding only in {side.upper()}: {item['kind']} in {item['where']} "
                         f"(first t = {item['first_t_s']:g} s)")
    lines.append("WITHIN TOLERANCES" if rep["within_tolerances"] else "DIFFERENT: " + "; ".join(rep["exceeded"]))
    return "\n".join(lines)


def compare_figure(a: Run, b: Run):
    """Overlay of both runs: ground tracks, pitch and bank commands, altitude."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(11.0, 8.0))
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 2)
    ax_track = fig.add_subplot(grid[:, 0])
    axes = [fig.add_subplot(grid[i, 1]) for i in range(3)]
    for run, label, style in ((a, "A", "b-"), (b, "B", "r--")):
        pts = run.track()
        ax_track.plot(pts[:, 1], pts[:, 0], style, lw=1.0, label=f"{label}: {run.path.name}")
        axes[0].plot(run.t_s, run.pitch_deg, style, lw=1.0, label=label, drawstyle="steps-post")
        axes[1].plot(run.t_s, run.bank_deg, style, lw=1.0, label=label, drawstyle="steps-post")
        axes[2].plot(run.t_s, run.epochs["alt_msl_m"], style, lw=1.0, label=label)
    wp = np.array(a.summary.get("waypoints") or [], float).reshape(-1, 2)
    if len(wp):
        ax_track.plot(wp[:, 1], wp[:, 0], "ks", ms=4, label="waypoints")
    ax_track.set_xlabel("East (m)")
    ax_track.set_ylabel("North (m)")
    ax_track.set_aspect("equal", adjustable="datalim")
    ax_track.set_title("Ground tracks")
    for ax, label in zip(axes, ("Pitch command (deg)", "Bank command (deg)", "Altitude MSL (m)")):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("Time (s)")
    for ax in (ax_track, *axes):
        ax.legend(loc="best", fontsize=7)
    ax_track.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def write_compare(rep: dict, a: Run, b: Run, out_dir: Path) -> list[Path]:
    """``compare.json`` and ``compare.png`` in ``out_dir``."""
    from hil.report.plots import PNG_DPI
    from hil.outfiles import save_figure
    from hil.report.writer import write_json_atomic
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out_dir / COMPARE_JSON, rep)
    save_figure(compare_figure(a, b), out_dir / COMPARE_PNG, dpi=PNG_DPI, format="png")
    return [out_dir / COMPARE_JSON, out_dir / COMPARE_PNG]
