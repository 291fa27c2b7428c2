"""Hostile input, generated: whatever a user or a broken device hands the bench, each
reader answers with its result or its own one-line error, never another exception
(issue 29). Hypothesis draws the inputs; ``derandomize`` makes every run draw the same
ones, so the suite is the same bytes each time, and no example depends on the clock
(``deadline=None``)."""
from __future__ import annotations

import csv
import io
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from hil.config import ConfigError, loads_config
from hil.link import LinkError
from hil.link import io_protocol as iop
from hil.sensors.capture import Capture, CaptureError, burst_offsets_s, read_capture
from hil.sweep import results as res
from hil.sweep.spec import SweepError, expand, load_sweep

REPO = Path(__file__).resolve().parents[1]
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

#: Every (section, key) bench.toml sets: the keys a user edits (read from the file, so
#: that the test follows the configuration as it grows or moves between modules).
_BENCH = tomllib.loads((REPO / "bench.toml").read_text())
KEYS = sorted((s, k) for s, table in _BENCH.items() if isinstance(table, dict)
              for k, v in table.items() if not isinstance(v, (dict, list)))


def one_line(message: str) -> None:
    assert message and "\n" not in message and "Traceback" not in message


# -- configuration values ----------------------------------------------------------------

toml_values = st.recursive(
    st.one_of(st.integers(min_value=-(2 ** 70), max_value=2 ** 70), st.floats(), st.booleans(),
              st.text(max_size=20), st.just("1979-05-27T07:32:00Z")),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.text("abxyz_", min_size=1, max_size=3),
                                                                          inner, max_size=3)),
    max_leaves=8)


def toml_literal(v) -> str:
    """A TOML literal of a drawn value (tomllib reads nan and inf as floats)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return v if v.endswith("Z") and v[:4].isdigit() else '"' + v.encode("unicode_escape").decode().replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(map(toml_literal, v)) + "]"
    return "{" + ", ".join(f"{k} = {toml_literal(x)}" for k, x in v.items()) + "}"


@SETTINGS
@given(st.sampled_from(KEYS), toml_values)
def test_any_value_at_any_key_is_taken_or_refused_in_one_line(key, value):
    section, name = key
    try:
        loads_config(f"[{section}]\n{name} = {toml_literal(value)}\n", "bench.toml")
    except ConfigError as exc:
        one_line(str(exc))
        assert "bench.toml" in str(exc)


@SETTINGS
@given(st.sampled_from(KEYS), st.text(max_size=40))
def test_any_set_text_is_taken_or_refused_in_one_line(key, text):
    section, name = key
    try:
        loads_config("", "bench.toml", [f"{section}.{name}={text}"])
    except ConfigError as exc:
        assert "Traceback" not in str(exc)


@SETTINGS
@given(st.binary(max_size=400))
def test_any_bytes_as_a_bench_file_are_refused_in_one_line_or_taken(data):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return                          # load_config refuses it with its byte (tests/test_config.py)
    try:
        loads_config(text, "bench.toml")
    except ConfigError as exc:
        one_line(str(exc))


@pytest.mark.parametrize("opening, closing", [("[", "]"), ("{a = ", "}")])
@pytest.mark.parametrize("depth", [10, 400, 5000])
def test_deep_nesting_is_a_toml_error_not_a_recursion_error(opening, closing, depth):
    """Before: RecursionError, an internal error (exit 4). Expected: exit 2, one line."""
    text = "[scenario]\nname = " + opening * depth + "1" + closing * depth + "\n"
    with pytest.raises(ConfigError) as caught:
        loads_config(text, "deep.toml")
    one_line(str(caught.value))
    if depth == 5000:
        assert "nested too deeply" in str(caught.value)


def test_more_toml_after_a_set_value_is_refused():
    """Before: ``scenario.seed=1\\nx=2`` set the seed and dropped the rest without a word."""
    with pytest.raises(ConfigError, match=r"expected one value after '=', got more TOML after it"):
        loads_config("", "bench.toml", ["scenario.seed=1\nscenario.dt_s = 0.5"])


# -- io lines from the board ---------------------------------------------------------------

@SETTINGS
@given(st.text(max_size=60))
def test_any_board_line_is_a_message_or_a_link_error(line):
    try:
        msg = iop.parse_board_line(line)
    except LinkError as exc:
        one_line(str(exc).replace("\\n", ""))
        return
    assert type(msg).__name__ in {"Hello", "PortChange", "SpiByte", "BoardFinding", "SyncAck", "BoardError"}


@SETTINGS
@given(st.lists(st.binary(max_size=3000), max_size=8))
def test_the_line_buffer_gives_the_bytes_back_as_lines_or_refuses_an_endless_line(chunks):
    buf = iop.LineBuffer(max_line_bytes=4096)
    got: list[bytes] = []
    try:
        for chunk in chunks:
            got.extend(buf.feed_lines(chunk))
    except LinkError as exc:
        assert "exceeds 4096 bytes" in str(exc)
        return
    stream = b"".join(chunks)
    whole = stream[:stream.rfind(b"\n") + 1]
    assert got == [ln.rstrip(b"\r") for ln in whole.split(b"\n")[:-1] if ln.rstrip(b"\r")]


# -- capture bytes -----------------------------------------------------------------------------

sentence_like = st.one_of(
    st.binary(max_size=80),
    st.builds(lambda body, cs: b"$" + body + b"*" + cs, st.binary(max_size=60), st.binary(max_size=3)),
    st.sampled_from([b"$GPGGA,183000,3333.8820,N,10152.6800,W,1,08,1.0,990.0,M,-22.0,M,,*75",
                     b"$GPRMC,9999999,A,99,N,,W,,,999999,,*00", b"$GPGGA,,,,,,,,,,,,,,*56"]))


@SETTINGS
@given(st.lists(sentence_like, max_size=30))
def test_any_capture_bytes_are_a_capture_or_a_capture_error(tmp_path, lines):
    path = tmp_path / "log.nmea"
    path.write_bytes(b"\n".join(lines))
    try:
        cap = read_capture(path)
    except CaptureError as exc:
        one_line(str(exc))
        return
    assert isinstance(cap, Capture) and cap.bursts
    offsets = burst_offsets_s(cap)
    assert offsets == sorted(offsets) and offsets[0] == 0


# -- sweep files and sweep tables ----------------------------------------------------------------

@SETTINGS
@given(st.dictionaries(st.sampled_from(["name", "mode", "seed", "runs", "set", "param", "extra"]), toml_values,
                       max_size=5),
       st.lists(st.dictionaries(st.sampled_from(["key", "values", "low", "high", "dist", "choices"]), toml_values,
                                max_size=4), max_size=3))
def test_any_sweep_file_is_a_sweep_or_a_sweep_error(tmp_path, sweep, params):
    path = tmp_path / "sweep.toml"
    body = "".join(f"{k} = {toml_literal(v)}\n" for k, v in sweep.items() if k != "param")
    body += "".join("[[sweep.param]]\n" + "".join(f"{k} = {toml_literal(v)}\n" for k, v in p.items())
                    for p in params)
    path.write_text(f'base = "{(REPO / "bench.toml").as_posix()}"\n[sweep]\n' + body)
    try:
        spec = load_sweep(path)
    except SweepError as exc:
        one_line(str(exc))
        assert str(path) in str(exc)
        return
    assert len(expand(spec)) >= 1


@SETTINGS
@given(st.binary(max_size=600), st.booleans())
def test_any_results_csv_bytes_resume_or_are_refused_in_one_line(tmp_path, data, with_header):
    """Whatever results.csv holds (a disk error, another program's file), --resume keeps
    rows of this sweep's runs only, or refuses the file naming it."""
    from tests.sweep.conftest import GRID_2X2
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'base = "{(REPO / "bench.toml").as_posix()}"\n' + GRID_2X2.replace("@DURATION@", "6"))
    runs = expand(load_sweep(sweep))
    header = res.columns(["ir.roll_vmax_v", "wind.east_mps"], ["min_waypoint_switches"])
    path = tmp_path / "results.csv"
    text = io.StringIO()
    if with_header:
        csv.writer(text).writerow(header)
    path.write_bytes(text.getvalue().encode() + data)
    try:
        found = res.resume_rows(path, header, runs)
    except SweepError as exc:
        one_line(str(exc))
        assert str(path) in str(exc)
        return
    ids = {r.run_id for r in runs}
    assert all(r["run_id"] in ids for r in found.rows)
    assert len({r["run_id"] for r in found.rows}) == len(found.rows)


# -- command-line values --------------------------------------------------------------------------

@pytest.mark.parametrize("pace", ["nan", "inf", "-1", "0"])
def test_a_pace_that_is_not_a_finite_positive_number_is_a_usage_error(pace):
    """Before: --pace nan passed click's range check and ended in an internal error (exit 4)."""
    from click.testing import CliRunner
    from hil.cli import main
    result = CliRunner().invoke(main, ["run", "bench.toml", "--pace", pace])
    assert result.exit_code == 2, result.output
    assert "Invalid value for '--pace'" in result.output


def test_garbage_epochs_csv_in_compare_is_refused_in_one_line(tmp_path):
    """Before: NUL or CR bytes in epochs.csv stopped the csv module: an internal error."""
    import json
    import subprocess
    import sys
    d = tmp_path / "b"
    d.mkdir()
    (d / "summary.json").write_text(json.dumps({"epochs": 1}))
    (d / "epochs.csv").write_bytes(b"t_s,\x00north\rm\n\x00\r\x00,\r\n")
    proc = subprocess.run([sys.executable, "-m", "hil", "compare", str(d), str(d)],
                          capture_output=True, text=True, timeout=120, cwd=REPO)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"hil compare: {tmp_path / 'b'}: epochs.csv")


@pytest.mark.parametrize("command", [["run", "bench.toml"], ["sweep", "sweeps/monte-carlo.toml"]])
def test_an_empty_out_is_a_usage_error(command):
    """Before: ``--out ""`` silently meant the default directory (or the current one)."""
    from click.testing import CliRunner
    from hil.cli import main
    result = CliRunner().invoke(main, [*command, "--out", ""])
    assert result.exit_code == 2, result.output
    assert "Invalid value for '--out': expected a directory, got an empty string" in result.output


def test_hil_run_json_prints_a_refused_configuration_on_stdout():
    """Before: nothing on stdout, so a script reading the JSON got an empty document."""
    import json
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, "-m", "hil", "run", "bench.toml", "--json", "--set", "wind.east_mpps=3"],
                          capture_output=True, text=True, timeout=120, cwd=REPO)
    assert proc.returncode == 2
    data = json.loads(proc.stdout)
    assert data["complete"] is False and data["exit_code"] == 2
    assert data["error"] == proc.stderr.strip().removeprefix("hil: ")


def test_a_kml_that_cannot_be_written_is_refused_before_any_csv():
    """Before: the whole CSV went to stdout, then the KML failed."""
    import subprocess
    import sys
    capture = REPO / "tests" / "golden" / "telemetry" / "straight-north-20s.tx0.bin"
    proc = subprocess.run([sys.executable, "-m", "hil", "telemetry", "decode", str(capture), "--kml", "/proc/x/t.kml"],
                          capture_output=True, text=True, timeout=120, cwd=REPO)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip() == "error: cannot write /proc/x/t.kml: /proc/x is not a writable directory"


def test_sweep_json_counts_the_runs_of_a_grid(tmp_path):
    """Before: ``"runs": 0`` for grid and list sweeps (the random-mode key)."""
    from tests.sweep.conftest import GRID_2X2
    path = tmp_path / "sweep.toml"
    path.write_text(f'base = "{(REPO / "bench.toml").as_posix()}"\n' + GRID_2X2.replace("@DURATION@", "6"))
    spec = load_sweep(path)
    assert spec.to_json()["runs"] == 4 == len(expand(spec))
