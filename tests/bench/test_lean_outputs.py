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


def test_logs_off_formats_nothing_nobody_reads(tmp_path, monkeypatch):
    # Counting wrappers on every step that formats or writes a log (the io.log text, the
    # states rows and their CSV text, the GPX points, a write to a discarded file) and on
    # the summaries written: with the logs on each of them runs, with them off none does
    # and no interim summary is written, and the record is the same.
    from collections import Counter

    import hil.loop.recorder as recorder_mod
    import hil.report.writer as writer_mod
    from hil.report.gpx import GpxTrack

    calls: Counter = Counter()
    summaries: list[dict] = []

    def count(owner, name):
        original = getattr(owner, name)

        def counted(*args, **kwargs):
            calls[name] += 1
            return original(*args, **kwargs)
        monkeypatch.setattr(owner, name, counted)

    for owner, name in ((writer_mod._Discard, "write"), (writer_mod.RunWriter, "_write_io"),
                        (writer_mod.RunWriter, "state_rows"), (GpxTrack, "add"), (recorder_mod, "StateRow")):
        count(owner, name)
    real_write_summary = writer_mod.RunWriter.write_summary
    monkeypatch.setattr(writer_mod.RunWriter, "write_summary",
                        lambda self, s: summaries.append(s) or real_write_summary(self, s))
    # A memory board: the same bytes as on ptys (tests/bench/test_link_memory.py), quicker.
    full = run_bench(config("board.link=memory", "scenario.duration_s=25"), tmp_path / "full")
    full_calls, full_summaries = Counter(calls), list(summaries)
    calls.clear()
    summaries.clear()
    lean = run_bench(config("board.link=memory", "scenario.duration_s=25", "output.logs=false"), tmp_path / "lean")
    # With the logs on every counted step ran but the discarded write (there is no
    # discarded file), and an interim summary was written at epoch 10 (the first one is
    # never held back by the once-a-second rule).
    assert all(full_calls[name] > 0 for name in ("_write_io", "state_rows", "add", "StateRow")), full_calls
    assert any(0 < s.get("epochs", 0) < 25 for s in full_summaries)
    # With them off: none, and summary.json only at the start and the end.
    assert sum(calls.values()) == 0, calls
    assert [s.get("epochs", 0) for s in summaries if 0 < s.get("epochs", 0) < 25] == []
    got, want = read_summary(lean.run_dir), read_summary(full.run_dir)
    got["board"].pop("pid"), want["board"].pop("pid")
    assert {k: v for k, v in got.items() if k not in WALL_CLOCK} == \
        {k: v for k, v in want.items() if k not in WALL_CLOCK}
    assert (lean.run_dir / "epochs.csv").read_bytes() == (full.run_dir / "epochs.csv").read_bytes()
