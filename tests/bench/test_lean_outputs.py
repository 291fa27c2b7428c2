"""``output.logs = false``: a run that writes only its record, flying the same flight."""
import pytest

from bench_helpers import config, read_summary
from hil.config import ConfigError, loads_config
from hil.runner import run_bench

#: What differs between two flights of the same configuration: where and how fast.
WALL_CLOCK = {"wall_seconds", "real_time_factor", "startup_seconds"}


def test_logs_off_writes_the_record_only_and_flies_the_same_flight(default_run, tmp_path):
    lean = run_bench(config("output.logs=false"), tmp_path / "lean")
    names = sorted(p.name for p in lean.run_dir.iterdir())
    assert names == ["board-stderr.log", "epochs.csv", "summary.json"]
    full_dir = default_run.run_dir
    # epochs.csv is byte for byte the full run's, and so is every figure of the summary.
    assert (lean.run_dir / "epochs.csv").read_bytes() == (full_dir / "epochs.csv").read_bytes()
    full, got = read_summary(full_dir), read_summary(lean.run_dir)
    full["board"].pop("pid"), got["board"].pop("pid")
    assert got["uart0_tx_sha256"] == full["uart0_tx_sha256"]
    assert {k: v for k, v in got.items() if k not in WALL_CLOCK} == \
        {k: v for k, v in full.items() if k not in WALL_CLOCK}
    assert got["complete"] is True and lean.exit_code == default_run.exit_code


def test_logs_off_with_plots_on_is_refused_naming_both_keys():
    with pytest.raises(ConfigError) as err:
        loads_config("[output]\nlogs = false\nplots = true\n", "lean.toml", [])
    message = str(err.value)
    assert "lean.toml" in message and "[output] plots" in message and "logs = false" in message


def test_reports_false_skips_the_end_reports_of_a_run_not_kept(default_run, tmp_path):
    seen = []
    got = run_bench(config(), tmp_path / "r", reports=lambda s: seen.append(s["passed"]) or False)
    names = {p.name for p in got.run_dir.iterdir()}
    assert seen == [default_run.summary["passed"]]           # asked with the run's summary
    assert "track.kml" not in names and "report.html" not in names
    assert {"states.csv", "io.log", "track.gpx", "epochs.csv"} <= names   # the logs are there
    assert read_summary(got.run_dir)["complete"] is True
    assert (got.run_dir / "io.log").read_bytes() == (default_run.run_dir / "io.log").read_bytes()


def test_logs_off_alone_turns_the_plots_off_too():
    # The plots are drawn from states.csv: without the logs they follow them off, unless
    # asked for (refused, above).
    cfg = loads_config("[output]\nlogs = false\n", "lean.toml", [])
    assert cfg.output.logs is False and cfg.output.plots is False
    assert loads_config("", "full.toml", []).output.plots is True
