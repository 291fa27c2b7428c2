"""The `firmware-model replay` tool: golden vector byte for byte, errors, findings."""
import io
import subprocess
import sys
from pathlib import Path

import pytest

from firmware_model import cli
from firmware_model.replay import EventScriptError, parse_events, replay

GOLDEN = Path(__file__).resolve().parents[1] / "golden"


def run_cli(argv, stdin_text=None, capsys=None):
    if stdin_text is not None:
        sys.stdin = io.StringIO(stdin_text)
    try:
        code = cli.main(argv)
    finally:
        sys.stdin = sys.__stdin__
    out, err = capsys.readouterr()
    return code, out, err


def test_golden_straight_north_byte_for_byte(capsys):
    code, out, err = run_cli([ "replay", str(GOLDEN / "straight-north-20s.events")], capsys=capsys)
    assert code == 0
    assert out.encode() == (GOLDEN / "straight-north-20s.out").read_bytes()
    assert err == ""


def test_console_entry_point_as_a_module():
    result = subprocess.run([sys.executable, "-m", "firmware_model", "replay", "-"],
                            input=(GOLDEN / "straight-north-20s.events").read_bytes(),
                            capture_output=True, check=False)
    assert result.returncode == 0
    assert result.stdout == (GOLDEN / "straight-north-20s.out").read_bytes()


def test_stdin_and_findings_on_stderr(capsys):
    script = "INIT\n" + "ADC 0 0 0 7\n" * 4 + "RX 24 47 50 56 54 47 2c 2a  # VTG before any GGA\nMAIN\n"
    code, out, err = run_cli(["replay", "-"], stdin_text=script, capsys=capsys)
    assert code == 0
    assert out.splitlines()[0] == "P5 f0"
    assert "TX0 43" in out            # 'C' of the calibration packet
    lines = err.splitlines()
    assert lines and all(line.startswith("finding: ") for line in lines)
    assert lines[-1].startswith("finding: endless-loop in parseGPS: ")


@pytest.mark.parametrize("line, fragment", [
    ("RX 24 4g", "RX byte '4g'"),
    ("RX", "RX without bytes"),
    ("ADC 1 2 3", "expected 4"),
    ("ADC 1 2 3 65536", "ADC12MEM3 value '65536'"),
    ("ADC 1 -2 3 4", "ADC12MEM1"),
    ("MAIN 3", "MAIN takes no arguments"),
    ("JUMP", "unknown event 'JUMP'"),
])
def test_malformed_line_names_file_and_line(tmp_path, capsys, line, fragment):
    path = tmp_path / "bad.events"
    path.write_text("# a comment\nINIT\n\n" + line + "\nMAIN\n")
    code, out, err = run_cli(["replay", str(path)], capsys=capsys)
    assert code == 2
    assert out == ""                  # nothing runs before the script is known to be good
    assert err.startswith(f"{path}:4: ") and fragment in err


def test_missing_file(capsys, tmp_path):
    code, _, err = run_cli(["replay", str(tmp_path / "none.events")], capsys=capsys)
    assert code == 2 and "cannot read" in err


def test_parse_accepts_hex_adc_codes_and_inline_comments():
    events = parse_events(["ADC 0x0fff 12 0XA 0  # codes", "rx 0a FF"])
    assert events[0].args == (4095, 12, 10, 0)
    assert events[1].args == (b"\n\xff",)
    with pytest.raises(EventScriptError, match=r"^x:1: "):
        parse_events(["ADC 1 2 3 0x"], source="x")


def test_dump_lines_go_to_stdout_marked():
    out, err = io.StringIO(), io.StringIO()
    replay(parse_events(["INIT", "DUMP"]), out, err)
    dump = [line for line in out.getvalue().splitlines() if line.startswith("DUMP ")]
    assert any("currWpt=0" in line for line in dump)


def test_framing_option(capsys):
    code, out, _ = run_cli(["replay", "--framing", "table-7.1", str(GOLDEN / "straight-north-20s.events")],
                           capsys=capsys)
    assert code == 0
    tx = [int(line[4:], 16) for line in out.splitlines() if line.startswith("TX0")]
    record = bytes(tx[10:108])
    assert record[:2] == b"J," and record[-3:] == b"*\r\n"


def test_serve_unavailable_message(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "firmware_model.serve", None)   # import fails
    code, _, err = run_cli(["serve"], capsys=capsys)
    assert code == 2 and "serve is not available" in err


def test_a_huge_bad_token_is_quoted_by_its_start_and_length():
    token = "Z" * 5_000_000
    with pytest.raises(EventScriptError) as err:
        parse_events([f"RX {token}"], "big.events")
    text = str(err.value)
    assert len(text) < 300 and "(5000000 characters)" in text and "big.events" in text
