"""What identifies a run beyond its summary: config file, seed, firmware build, board.

The identity is composed from the configuration by :func:`hil.compose.run_identity`;
this module writes, reads and shows it.

``summary.json`` says what happened; ``properties.json`` (written beside it at the end of
a run) says what was flown, so that ``report.html`` can be redrawn from the run directory
alone and the JUnit reports of ``hil run`` and of the pytest plugin carry the same
properties under the same names.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from hil.outfiles import open_output
from hil.report.format import figure_text, switch_times

PROPERTIES_JSON = "properties.json"


def write_identity(run_dir: Path, identity: dict) -> None:
    path = Path(run_dir) / PROPERTIES_JSON
    tmp = path.with_name(path.name + ".tmp")
    with open_output(tmp, "w") as fh:      # a full disk names the file
        fh.write(json.dumps(identity, indent=2) + "\n")
    os.replace(tmp, path)


def read_identity(run_dir: Path) -> dict:
    """``properties.json`` of a run directory; {} when missing or unreadable."""
    try:
        data = json.loads((Path(run_dir) / PROPERTIES_JSON).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _finding_kinds(findings: list) -> str:
    counts: dict[str, int] = {}
    for f in findings:
        counts[f.get("kind", "?")] = counts.get(f.get("kind", "?"), 0) + int(f.get("count", 1))
    return "; ".join(f"{kind} x{n}" for kind, n in counts.items())


def change_texts(identity: dict) -> list[str]:
    """``firmware.override_isr = true (file: false)``: one per difference from the file."""
    import json
    return [f"{key} = {json.dumps(c.get('run'))} (file: {json.dumps(c.get('file'))})"
            for key, c in (identity.get("config_changes") or {}).items()]


def run_properties(identity: dict, summary: dict, run_dir: Path | str | None = None) -> list[tuple[str, str]]:
    """(name, value) pairs for a JUnit report: what was flown and its key figures.

    Figures are written as the terminal shows them (unit included), so a CI page and the
    job log agree; hashes and seeds in full.
    """
    props = [
        ("scenario", summary.get("scenario") or identity.get("scenario")),
        ("scenario_file", identity.get("scenario_file")),
        ("config", identity.get("config")),
        ("seed", identity.get("seed")),
        ("firmware_build", identity.get("firmware_build")),
        ("board", identity.get("board")),
        ("uart0_tx_sha256", summary.get("uart0_tx_sha256")),
        ("start_utc", identity.get("start_utc")),
        ("wind_ned_mps", " ".join(f"{v:g}" for v in identity.get("wind_ned_mps") or []) or None),
        ("gps_pos_noise_m", identity.get("gps_pos_noise_m")),
        ("ir_noise_v", identity.get("ir_noise_v")),
        ("config_changes", "; ".join(change_texts(identity))),
    ]
    if "epochs" in summary:   # figures only of a run that flew
        props += [
            ("waypoint_switches", figure_text("waypoint_switches", summary)),
            ("waypoint_switch_times", switch_times(summary)),
            ("cross_track_rms_m", figure_text("cross_track_rms_m", summary)),
            ("cross_track_max_m", figure_text("cross_track_max_m", summary)),
            ("firmware_findings", figure_text("firmware_findings", summary)),
            ("firmware_finding_kinds", _finding_kinds(summary.get("firmware_findings") or [])),
        ]
    props += [("faults_injected", " ".join(f.get("kind", "?") for f in summary.get("faults_injected") or [])),
              ("run_dir", str(run_dir) if run_dir is not None else None)]
    return [(k, str(v)) for k, v in props if v is not None and v != ""]
