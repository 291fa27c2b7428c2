"""A sweep's tables: results.csv (a row per finished run, flushed as it lands) and
sweep.json (the expanded spec, totals, pass rate, worst runs and how to repeat them)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

#: summary.json figures copied into results.csv, in this order (absent ones stay empty).
SUMMARY_FIGURES = (
    "sim_seconds", "epochs", "cross_track_rms_m", "cross_track_max_m", "altitude_rms_m",
    "telemetry_records", "telemetry_errors", "telemetry_resyncs", "dac_vs_telemetry_max_deg",
    "crashed_at_s", "real_time_factor", "wall_seconds", "startup_seconds",
)
#: Columns before the swept keys and after them.
HEAD = ("index", "run_id")
TAIL = ("seed", "exit_code", "passed", "failed_criteria", "lost")
END = ("waypoint_switches", "findings", "first_finding", "error", "uart0_tx_sha256", "wall_s")


def columns(swept_keys: list[str], criteria_names: list[str]) -> list[str]:
    """The header of results.csv: identity, swept values, outcome, criteria, figures."""
    return (list(HEAD) + list(swept_keys) + list(TAIL) + [f"criterion.{c}" for c in criteria_names]
            + list(SUMMARY_FIGURES) + list(END))


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def row(record: dict, run, criteria_names: list[str]) -> dict:
    """The results.csv row of one finished run (``run`` is its :class:`RunSpec`)."""
    s = record.get("summary") or {}
    crit = {c["name"]: c["value"] for c in s.get("criteria", [])}
    failed = [c["name"] for c in s.get("criteria", []) if not c.get("passed")]
    findings = s.get("firmware_findings") or []
    first = findings[0] if findings else None
    out = {"index": run.index, "run_id": run.run_id, **run.values, "seed": run.seed,
           "exit_code": record["exit_code"], "passed": record["exit_code"] == 0,
           "failed_criteria": ";".join(failed), "lost": bool(record.get("lost")),
           **{f"criterion.{c}": crit.get(c) for c in criteria_names},
           **{k: s.get(k) for k in SUMMARY_FIGURES},
           "waypoint_switches": len(s["waypoint_switches"]) if "waypoint_switches" in s else None,
           "findings": sum(f.get("count", 1) for f in findings) if s else None,
           "first_finding": f"t={first['t_s']:g}s {first['kind']} in {first['where']}" if first else "",
           "error": (record.get("error") or "").splitlines()[0] if record.get("error") else "",
           "uart0_tx_sha256": s.get("uart0_tx_sha256", ""), "wall_s": record.get("wall_s")}
    return {k: _cell(v) for k, v in out.items()}


class ResultsTable:
    """results.csv, appended to and flushed after every run."""

    def __init__(self, path: Path, header: list[str]):
        self.path = path
        self.header = header
        fresh = not path.exists() or path.stat().st_size == 0
        self._fh = open(path, "a", newline="")
        self._csv = csv.DictWriter(self._fh, fieldnames=header, extrasaction="ignore")
        if fresh:
            self._csv.writeheader()
            self._fh.flush()

    def append(self, row: dict) -> None:
        self._csv.writerow(row)
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def read_results(path: Path) -> tuple[list[str], list[dict]]:
    """Header and rows of an existing results.csv ([] and [] when there is none)."""
    if not path.is_file():
        return [], []
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        rows = [r for r in reader if r.get("run_id")]
        return list(reader.fieldnames or []), rows


def wilson_interval(passed: int, n: int, z: float = 1.959963984540054) -> tuple[float, float] | None:
    """Wilson score interval of a pass rate (95 % for the default ``z``); None for n = 0."""
    if n == 0:
        return None
    p = passed / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def _num(text: str) -> float | None:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def worst_runs(rows: list[dict], criteria: dict[str, bool], runs_by_id: dict, base: str,
               n: int = 3) -> dict:
    """For each criterion, the ``n`` runs that failed it furthest, with the command that
    repeats each alone (none: no run failed it). ``criteria`` maps name to True for
    at-least limits."""
    out = {}
    for name, at_least in criteria.items():
        scored = [(v, r) for r in rows if name in r.get("failed_criteria", "").split(";")
                  and (v := _num(r.get(f"criterion.{name}", ""))) is not None]
        scored.sort(key=lambda vr: vr[0], reverse=not at_least)
        out[name] = [{"index": int(r["index"]), "run_id": r["run_id"], "value": v,
                      "passed": r["passed"] == "1",
                      "command": runs_by_id[r["run_id"]].command(base) if r["run_id"] in runs_by_id else None}
                     for v, r in scored[:n]]
    return out


def criteria_limits(spec, criteria: dict[str, bool]) -> dict:
    """sweep.json's ``limits``: each criterion's limit in the sweep's base configuration
    (with its fixed values), ``at_least`` for a minimum; ``swept`` when a run sets it."""
    from hil.config import load_config
    limits = load_config(spec.base, spec.fixed).criteria
    out = {}
    for name, at_least in criteria.items():
        value = getattr(limits, name, None)
        entry: dict = {"limit": None if value is False else value, "at_least": at_least}
        if f"criteria.{name}" in spec.keys:
            entry["swept"] = True
        out[name] = entry
    return out


def sweep_summary(spec, runs, rows: list[dict], criteria: dict[str, bool], executor: str,
                  wall_s: float, interrupted: bool) -> dict:
    """Everything sweep.json holds."""
    done = [r for r in rows if r["lost"] != "1"]
    passed = sum(r["passed"] == "1" for r in rows)
    counts = {"runs": len(runs), "finished": len(rows), "passed": passed,
              "failed": sum(r["exit_code"] == "1" for r in rows),
              "errors": sum(r["exit_code"] in ("2", "3") and r["lost"] != "1" for r in rows),
              "lost": sum(r["lost"] == "1" for r in rows)}
    ci = wilson_interval(passed, len(done))
    by_id = {r.run_id: r for r in runs}
    return {"spec": spec.to_json(), "executor": executor, "complete": not interrupted and len(rows) == len(runs),
            "totals": counts,
            "pass_rate": passed / len(done) if done else None,
            "pass_rate_wilson95": list(ci) if ci else None,
            "limits": criteria_limits(spec, criteria),
            "worst": worst_runs(rows, criteria, by_id, str(spec.base)),
            "wall_seconds": round(wall_s, 3),
            "runs": [{"index": r.index, "run_id": r.run_id, "values": r.values, "seed": r.seed,
                      "command": r.command(spec.base)} for r in runs]}


def write_json(path: Path, data: dict) -> None:
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=2, allow_nan=False, default=str) + "\n")
    tmp.replace(path)
