"""The loop's parameters, as :mod:`hil.compose` derives them from the configuration
(the loop reads no configuration key itself)."""
from __future__ import annotations

import datetime
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class LoopParams:
    """What :class:`hil.bench.Bench` takes from the configuration.

    Attributes
    ----------
    baud : int
        uart0 rate (bit/s).
    boot_s : float
        The board's start-up on the bench before the first fix (s).
    board_kind : str
        ``[board] kind``, for summary.json.
    command_source : str
        ``auto``, ``dac`` or ``telemetry``: where the loop takes the board's commands.
    silent_limit : int
        Fixes in a row without a telemetry record that end the run.
    start_utc : datetime.datetime
        The flight's start (UTC, naive).
    track_name : str
        The track's name in track.kml ("" for the run directory's).
    origin_deg : tuple[float, float]
        The local frame's origin (latitude, longitude; degrees, east positive).
    seed : int
        The scenario seed.
    dac_v : tuple[float, float]
        The firmware's actuate constants (vmax_v, voffset_v; V).
    h_d_m : float
        The firmware's desired altitude (m).
    criteria : hil.config.CriteriaConfig
        The pass/fail limits (:func:`hil.report.summary.build_summary`).
    """
    baud: int
    boot_s: float
    board_kind: str
    command_source: str
    silent_limit: int
    start_utc: datetime.datetime
    track_name: str
    origin_deg: tuple[float, float]
    seed: int
    dac_v: tuple[float, float]
    h_d_m: float
    criteria: object


@dataclass(frozen=True)
class RunOutputs:
    """What :func:`hil.runner.run_bench` and ``hil run`` take from the configuration:
    ``plots`` and ``logs`` (``[output]``), ``board_kind``, ``scenario_name`` and
    ``out_dir`` (``output.dir``: where a run without ``--out`` goes)."""
    plots: bool
    logs: bool
    board_kind: str
    scenario_name: str
    out_dir: str


@dataclass(frozen=True)
class RecorderParams:
    """What :class:`hil.loop.recorder.EpochRecorder` takes from the configuration.

    Attributes
    ----------
    decoder : hil.telemetry.TelemetryDecoder
        The run's one decoder of the downlink (:func:`hil.compose.telemetry_decoder`).
    logs : bool
        ``[output] logs``: interim summaries are written (nothing else reads them).
    scenario : str
        The scenario's name, for summary.json.
    start_utc_iso : str
        The flight's start, ``YYYY-MM-DDTHH:MM:SSZ``.
    h_d_m : float
        The firmware's desired altitude (m).
    """
    decoder: Any
    logs: bool
    scenario: str
    start_utc_iso: str
    h_d_m: float
