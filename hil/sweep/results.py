"""A sweep's tables: results.csv (a row per finished run, flushed as it lands) and
sweep.json (the expanded spec, totals, pass rate, worst runs and how to repeat them)."""
from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

from hil.sweep.journal import AppendLog, replace_atomically, whole_lines
from hil.sweep.spec import SweepError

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
    """results.csv: a header, then one whole line per run, synced as it lands
    (:class:`hil.sweep.journal.AppendLog`)."""

    def __init__(self, path: Path, header: list[str]):
        self.path = path
        self.header = header
        fresh = not path.exists() or path.stat().st_size == 0
        self._log = AppendLog(path)
        if fresh:
            self._log.append(self._line(dict(zip(header, header))))

    def _line(self, row: dict) -> str:
        text = io.StringIO()
        csv.DictWriter(text, fieldnames=self.header, extrasaction="ignore").writerow(row)
        return text.getvalue()

    def append(self, row: dict) -> None:
        """Append one run's row (raises OSError naming the file, leaving it whole)."""
        self._log.append(self._line(row))

    def close(self) -> None:
        self._log.close()


@dataclass
class Resumed:
    """What ``--resume`` found in results.csv."""
    #: Rows of runs with an outcome (passed or failed a criterion), one per run.
    rows: list
    #: Runs whose row says lost or errored: flown again.
    again: int = 0
    #: The last line had no newline (the sweep was killed, or the disk was full).
    torn: bool = False
    #: The file must be rewritten with ``rows`` only before new rows are appended.
    rewrite: bool = False


def _refuse(path: Path, where: str, problem: str) -> SweepError:
    return SweepError(f"{path}: {where}: {problem}: cannot resume into it (another --out, or "
                      "remove the line)")


def resume_rows(path: Path, header: list[str], runs) -> Resumed:
    """Read results.csv for ``--resume``: the rows to keep, and what is flown again.

    A torn last line is dropped; rows of lost or errored runs (``lost`` 1, ``exit_code``
    2 or 3) are dropped so that those runs fly again; a run with several rows keeps the
    last.

    Raises
    ------
    SweepError
        The file cannot be read, is not UTF-8 CSV, has another header, or has a row that
        is not one of ``runs``: the message names the file, the line and what is wrong.
    """
    try:
        whole, tail = whole_lines(path)
    except OSError as exc:
        raise SweepError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not whole:
        return Resumed([], torn=bool(tail), rewrite=bool(tail))
    try:
        text = whole.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _refuse(path, f"byte {exc.start}", "not UTF-8 text") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    by_id = {r.run_id: r for r in runs}
    found: dict[str, dict] = {}
    duplicates = 0
    try:
        if next(reader) != header:
            raise SweepError(f"{path}: its columns are not this sweep's (another sweep file?): "
                             "cannot resume into it")
        for fields in reader:
            if len(fields) != len(header):
                raise _refuse(path, f"line {reader.line_num}", f"{len(fields)} fields, expected {len(header)}")
            row = dict(zip(header, fields))
            run = by_id.get(row["run_id"])
            if run is None or row["index"] != str(run.index):
                raise _refuse(path, f"line {reader.line_num}",
                              f"run {row['index']!r} {row['run_id']!r} is not a run of this sweep")
            duplicates += row["run_id"] in found
            found[row["run_id"]] = row
    except csv.Error as exc:
        raise _refuse(path, f"line {reader.line_num}", f"not CSV ({exc})") from None
    kept = [r for r in found.values() if r["lost"] != "1" and r["exit_code"] in ("0", "1")]
    again = len(found) - len(kept)
    return Resumed(kept, again=again, torn=bool(tail), rewrite=bool(tail or again or duplicates))


def rewrite_results(path: Path, header: list[str], rows: list[dict]) -> None:
    """Replace results.csv by ``header`` and ``rows``, atomically."""
    text = io.StringIO()
    out = csv.DictWriter(text, fieldnames=header, extrasaction="ignore")
    out.writeheader()
    out.writerows(rows)
    replace_atomically(path, text.getvalue().encode("utf-8"))


def keep_tracks(path: Path, run_ids: set) -> None:
    """Keep in tracks.jsonl the whole, readable lines of ``run_ids`` only, atomically
    (a torn or foreign line would break the tracks plot)."""
    try:
        whole, _ = whole_lines(path)
    except OSError:
        whole = b""             # unreadable: the plot draws the runs still to come
    kept = []
    for line in whole.splitlines(keepends=True):
        try:
            if json.loads(line).get("run_id") in run_ids:
                kept.append(line)
        except (ValueError, AttributeError):
            continue
    replace_atomically(path, b"".join(kept))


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
