"""How each figure of a run is written for people: label, unit, precision, in one place.

The terminal summary (``hil run``), ``report.html``, the JUnit messages and the pytest
plugin all take their text from here, so a figure reads the same wherever it is seen.
Figures are declared once (:data:`FIGURES`, :data:`CRITERIA`); the functions below walk
the declarations.

Precision is what the bench can tell apart, not what the float holds: the scored path
distance comes from a 1 Hz fix whose NMEA position resolves 0.0001 arc minute (about
0.2 m), so metres get two decimals; commanded angles get two decimals (one DAC7512 code,
3.3 V / 4096, is about 0.03 deg near level through asin(dV / (Vmax - Voffset))).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Figure:
    """One figure of ``summary.json``: its key, how it is called, its unit and decimals."""

    key: str
    label: str
    unit: str = ""
    decimals: int = 0


#: The figures of a run, in the order they are shown.
FIGURES = (
    Figure("epochs", "GPS epochs"),
    Figure("sim_seconds", "simulated time", "s", 1),
    Figure("wall_seconds", "wall-clock time", "s", 2),
    Figure("real_time_factor", "real-time factor", "x", 0),
    Figure("startup_seconds", "board start-up", "s", 2),
    Figure("waypoint_switches", "waypoint switches"),
    Figure("cross_track_rms_m", "cross-track RMS", "m", 2),
    Figure("cross_track_max_m", "cross-track max", "m", 2),
    Figure("altitude_rms_m", "altitude RMS", "m", 2),
    Figure("telemetry_records", "telemetry records"),
    Figure("telemetry_errors", "telemetry rejected spans"),
    Figure("telemetry_resyncs", "telemetry resyncs"),
    Figure("dac_vs_telemetry_max_deg", "DAC vs telemetry max", "deg", 2),
    Figure("firmware_findings", "firmware findings"),
    Figure("crashed_at_s", "ground impact at", "s", 1),
    Figure("envelope_exceedances", "envelope exceedances"),
    Figure("ground_impacts", "ground impacts"),
)
_FIGURE_BY_KEY = {f.key: f for f in FIGURES}

#: Real-time pacing figures (``summary["timing"]``, a real board only).
TIMING_FIGURES = (
    Figure("steps", "paced steps"),
    Figure("lateness_max_ms", "lateness max", "ms", 3),
    Figure("lateness_p99_ms", "lateness p99", "ms", 3),
    Figure("lateness_mean_ms", "lateness mean", "ms", 3),
)


@dataclass(frozen=True)
class Criterion:
    """How a ``[criteria]`` limit is judged: the figure it limits and the direction."""

    name: str
    figure: str
    at_least: bool = False


#: Each ``[criteria]`` key and the figure it bounds (hil/report/summary.py evaluates them).
CRITERIA = {c.name: c for c in (
    Criterion("min_waypoint_switches", "waypoint_switches", at_least=True),
    Criterion("cross_track_rms_max_m", "cross_track_rms_m"),
    Criterion("cross_track_max_m", "cross_track_max_m"),
    Criterion("altitude_rms_max_m", "altitude_rms_m"),
    Criterion("max_telemetry_errors", "telemetry_errors"),
    Criterion("dac_vs_telemetry_max_deg", "dac_vs_telemetry_max_deg"),
    Criterion("no_ground_impact", "ground_impacts"),
    Criterion("max_envelope_exceedances", "envelope_exceedances"),
)}

#: Unit and decimals of a criterion this table does not know yet, from its name's suffix.
_SUFFIX_UNITS = (("_deg", "deg", 2), ("_mps", "m/s", 2), ("_ms", "ms", 3), ("_m", "m", 2), ("_s", "s", 2))


def number(value, decimals: int) -> str:
    """``value`` with ``decimals`` decimals (an integer count as is); ``n/a`` for none.

    Parameters
    ----------
    value : int, float, bool or None
    decimals : int
    """
    if value is None or isinstance(value, bool):
        return "n/a" if value is None else str(value).lower()
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    if isinstance(value, int) and decimals == 0:
        return str(value)
    text = f"{value:.{decimals}f}"
    # -0.00 is a rounding of a tiny negative number, not a sign worth showing.
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def with_unit(text: str, unit: str) -> str:
    """``10.85 m``; ``541x`` for the real-time factor; bare for a count or ``n/a``."""
    if not unit or text == "n/a":
        return text
    return f"{text}x" if unit == "x" else f"{text} {unit}"


def figure(key: str) -> Figure:
    """The declaration of ``key`` (a generic one for a key not declared)."""
    return _FIGURE_BY_KEY.get(key) or _guess(key)


def _guess(name: str) -> Figure:
    for suffix, unit, decimals in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return Figure(name, name, unit, decimals)
    return Figure(name, name, "", 3)


def figure_value(key: str, summary: dict):
    """The value shown for ``key``: list-valued figures are shown by their count."""
    value = summary.get(key)
    if key == "firmware_findings" and isinstance(value, list):
        return sum(int(f.get("count", 1)) for f in value)
    if isinstance(value, list):
        return len(value)
    return value


def figure_text(key: str, summary: dict) -> str:
    """One figure as shown everywhere: ``10.85 m``, ``130``, ``n/a``."""
    f = figure(key)
    return with_unit(number(figure_value(key, summary), f.decimals), f.unit)


def figure_rows(summary: dict) -> list[tuple[str, str]]:
    """(label, text) of every declared figure the summary has."""
    return [(f.label, "none" if f.key == "crashed_at_s" and summary[f.key] is None else figure_text(f.key, summary))
            for f in FIGURES if f.key in summary]


def timing_rows(summary: dict) -> list[tuple[str, str]]:
    """(label, text) of the real-time pacing figures; empty for a lock-step run."""
    timing = summary.get("timing") or {}
    return [(f.label, with_unit(number(timing[f.key], f.decimals), f.unit))
            for f in TIMING_FIGURES if f.key in timing]


@dataclass(frozen=True)
class CriterionText:
    """One evaluated criterion as text: ``name``, ``value`` (with unit), ``relation``
    (``<=`` or ``>=``), ``limit`` (with unit), ``passed``."""

    name: str
    value: str
    relation: str
    limit: str
    passed: bool

    @property
    def mark(self) -> str:
        return "pass" if self.passed else "FAIL"

    def message(self) -> str:
        """``cross_track_rms_max_m: 25.31 m (limit <= 20.00 m)``: the JUnit message."""
        return f"{self.name}: {self.value} (limit {self.relation} {self.limit})"


def criterion_text(c: dict, crashed_at_s: float | None = None) -> CriterionText:
    """Text of one ``summary["criteria"]`` entry ({name, limit, value, passed});
    ``crashed_at_s``: the ground impact's time, for ``no_ground_impact``."""
    name = str(c.get("name"))
    if name == "no_ground_impact":
        # A yes/no criterion: "none" against "none", or when the impact came.
        impact = c.get("value") or 0
        value = "none" if not impact else (f"at {number(crashed_at_s, 1)} s" if crashed_at_s is not None
                                           else "an impact")
        return CriterionText(name, value, "=", "none", bool(c.get("passed")))
    known = CRITERIA.get(name)
    f = _FIGURE_BY_KEY[known.figure] if known else _guess(name)
    at_least = known.at_least if known else name.startswith("min_")
    return CriterionText(name, with_unit(number(c.get("value"), f.decimals), f.unit), ">=" if at_least else "<=",
                         with_unit(number(c.get("limit"), f.decimals), f.unit), bool(c.get("passed")))


def criteria_texts(summary: dict) -> list[CriterionText]:
    return [criterion_text(c, summary.get("crashed_at_s")) for c in summary.get("criteria") or []]


def failed_names(summary: dict) -> list[str]:
    """The names of the criteria that failed, in the order evaluated."""
    return [str(c.get("name")) for c in summary.get("criteria") or [] if not c.get("passed")]


def headline(summary: dict, error: str | None = None) -> str:
    """``FAILED: min_waypoint_switches, cross_track_rms_max_m``; ``PASSED``; ``ERROR``
    (with the run's end when it did not complete)."""
    state = status(summary, error)
    if state == "FAILED" and failed_names(summary):
        return f"FAILED: {', '.join(failed_names(summary))}"
    if state == "ERROR" and not (error or summary.get("error")) and summary:
        return "ERROR: the run did not complete"
    return state


def scoring_text(summary: dict) -> str:
    """The scoring window in words: ``t = 2-116 s, 115 of 130 epochs, 88 % (from 2 s, the
    loop closed, to the switch onto the last waypoint at 117 s); the 13 s flown after it
    are not scored``; empty when nothing was scored."""
    w = summary.get("scoring_window") or {}
    if not w.get("epochs"):
        return ""
    epochs = summary.get("epochs") or w["epochs"]
    share = "" if w["epochs"] == epochs else f", {number(100.0 * w['epochs'] / epochs, 0)} %"
    text = (f"t = {number(w['from_s'], 0)}-{number(w['to_s'], 0)} s, {w['epochs']} of {epochs} epochs{share} "
            f"(from {number(w.get('settle_s'), 0)} s, the loop closed, ")
    ends = w.get("ends_at_s")
    if ends is None:
        return text + "to the end of the run: the last waypoint was not reached)"
    text += f"to the switch onto the last waypoint at {number(ends, 0)} s)"
    after_s = (summary.get("sim_seconds") or 0.0) - ends
    if after_s >= 1.0:
        text += f"; the {number(after_s, 0)} s flown after it are not scored"
    return text


def fault_texts(summary: dict) -> list[str]:
    """``ir_bias 3.00-5.00 s (pair = pitch, bias_v = 0.05)``: one per injected fault."""
    out = []
    for f in summary.get("faults_injected") or []:
        start, end = f.get("start_s"), f.get("end_s")
        when = (f"from {number(start, 2)} s to the end" if end is None else f"at {number(start, 2)} s"
                if end == start else f"{number(start, 2)}-{number(end, 2)} s")
        params = ", ".join(f"{k} = {v}" for k, v in f.items() if k not in ("kind", "start_s", "end_s"))
        out.append(f"{f.get('kind', '?')} {when}" + (f" ({params})" if params else ""))
    return out


def pilot_texts(summary: dict) -> list[str]:
    """The safety pilot's override windows and findings, one line each (docs/pilot-override.md)."""
    pilot = summary.get("pilot_override")
    if not isinstance(pilot, dict):
        return []
    out = []
    for w in pilot.get("windows") or []:
        low, high = w.get("line_low_s"), w.get("line_high_s")
        line = ("the line never dropped" if low is None else
                f"line low {number(low, 3)}-{'end' if high is None else number(high, 3)} s")
        out.append(f"switch off {number(w.get('switch_off_s'), 2)}-{number(w.get('switch_on_s'), 2)} s: {line}")
    out += [f"finding at {number(f.get('t_s'), 2)} s: {f.get('text', f.get('kind', ''))}"
            for f in pilot.get("findings") or []]
    return out


def failed_criteria_message(summary: dict) -> str:
    """Every criterion, the failed ones first, one per line, as ``[FAIL] name: ...``."""
    texts = sorted(criteria_texts(summary), key=lambda t: t.passed)
    return "\n".join(f"[{t.mark}] {t.message()}" for t in texts)


def align(rows: list[tuple]) -> list[str]:
    """Rows of text cells as lines of left-aligned columns, two spaces apart."""
    if not rows:
        return []
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]


def _split_unit(text: str) -> tuple[str, str]:
    """``10.85 m`` -> (``10.85``, ``m``); ``422x`` -> (``422``, ``x``)."""
    head, _, unit = text.partition(" ")
    if not unit and head.endswith("x") and head[:-1].replace(".", "").isdigit():
        return head[:-1], "x"
    return head, unit


def value_column(texts: list[str]) -> list[str]:
    """Values with units as one column: numbers right-aligned on their last digit, the
    unit one space after (``  10.85 m``, ``   0.11 deg``, ``    422x``)."""
    parts = [_split_unit(t) for t in texts]
    wn = max((len(n) for n, _ in parts), default=0)
    wu = max((len(u) + (u != "x") for _, u in parts), default=0)
    return [(n.rjust(wn) + (u if u == "x" else f" {u}" if u else "")).ljust(wn + wu) for n, u in parts]


def switch_times(summary: dict) -> str:
    """``12, 27, 42 s``: the simulated times of the waypoint switches (whole seconds, the
    monitor switches once per fix)."""
    switches = summary.get("waypoint_switches") or []
    return ", ".join(number(w.get("t_s"), 0) for w in switches) + " s" if switches else ""


def status(summary: dict, error: str | None = None) -> str:
    """PASSED, FAILED (a criterion) or ERROR (the board or a link; the run incomplete)."""
    if error or summary.get("error") or not summary.get("complete", False):
        return "ERROR"
    return "PASSED" if summary.get("passed") else "FAILED"


def native_text(native: dict) -> str:
    """One line on a native board's build, busiest ISR and coverage (docs/native-board.md)."""
    parts = [f"{native.get('build')} -{native.get('opt')}" + (", sanitizer on" if native.get("sanitize") else "")]
    isrs = (native.get("timing_proxy") or {}).get("isrs") or {}
    if isrs:
        name, p = max(isrs.items(), key=lambda kv: kv[1].get("worst_blocks", 0))
        parts.append(f"longest ISR {name}: {p.get('worst_blocks')} blocks (median {p.get('median_blocks')})")
    cov = native.get("coverage")
    if isinstance(cov, dict) and "lines" in cov:
        parts.append(f"coverage {number(cov['line_percent'], 1)} % of lines, {number(cov['branch_percent'], 1)} % "
                     "of branches (coverage.txt)")
    return "; ".join(parts)


def summary_text(summary: dict, run_dir: Path | str, error: str | None = None) -> str:
    """The terminal summary of a run: figures and criteria aligned, then where the files are.

    Parameters
    ----------
    summary : dict
        The run's ``summary.json``.
    run_dir : Path or str
        The run directory (plots and report.html are listed when they exist there).
    error : str or None
        The board or link failure, if any.
    """
    s = summary
    run_dir = Path(run_dir)
    if "epochs" not in s:
        return f"FAILED before the first epoch: {error or s.get('error')}  outputs: {run_dir}"
    lines = [f"scenario {s.get('scenario')}: {headline(s, error)}"]
    notes = {"waypoint switches": "t = " + switch_times(s) if switch_times(s) else ""}
    findings = s.get("firmware_findings") or []
    if findings:
        first = findings[0]
        notes["firmware findings"] = (f"first at t = {number(first['t_s'], 0)} s: "
                                      f"{first['kind']} in {first['where']}")
        ends = (s.get("scoring_window") or {}).get("ends_at_s")
        if ends is not None and first["t_s"] >= ends:
            # The listing's waypoints are used up at the last switch (README, "First run").
            notes["firmware findings"] += " (after the last waypoint: the firmware has none left)"
    rows = figure_rows(s) + timing_rows(s)
    values = value_column([text for _, text in rows])
    lines += align([("  " + label, value, notes.get(label, "")) for (label, _), value in zip(rows, values)])
    texts = criteria_texts(s)
    if texts:
        lines.append("criteria:")
        lines += align([(f"  [{t.mark}]", t.name, v, t.relation, lim) for t, v, lim in
                        zip(texts, value_column([t.value for t in texts]), value_column([t.limit for t in texts]))])
    scored = scoring_text(s)
    if scored:
        lines.append(f"scored: {scored}")
    native = s.get("native")
    if isinstance(native, dict):
        lines.append(f"native firmware: {native_text(native)}")
    for title, items in (("faults injected", fault_texts(s)), ("pilot override", pilot_texts(s))):
        if items:
            lines.append(f"{title}:")
            lines += [f"  {t}" for t in items]
    lines.append(f"{headline(s, error)}  outputs: {run_dir}")
    for name in ("report.html", "ground_track.png", "fig7_4.png"):
        if (run_dir / name).is_file():
            lines.append(f"  {'report' if name.endswith('.html') else 'plot'}: {run_dir / name}")
    return "\n".join(lines)
