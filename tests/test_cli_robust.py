"""Every ``hil`` command ends with its documented exit code and one line, never a traceback."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hil.outlock import LOCK_NAME
from hil.rundir import RUN_OUTPUTS, RunDirError, prepare_run_dir

REPO = Path(__file__).resolve().parents[1]
HIL = [sys.executable, "-m", "hil"]
CAPTURE = REPO / "tests" / "golden" / "telemetry" / "straight-north-20s.tx0.bin"
SHORT = ["--set", "scenario.duration_s=3", "--set", "output.plots=false", "--quiet"]


def hil(*args, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(HIL + [str(a) for a in args], capture_output=True, text=True, timeout=120,
                          cwd=kw.pop("cwd", REPO), **kw)


def one_line_error(proc, code: int) -> str:
    assert proc.returncode == code, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    return lines[0]


def test_out_under_a_regular_file_exits_2(tmp_path):
    (tmp_path / "f").write_text("x")
    line = one_line_error(hil("run", "bench.toml", "--out", tmp_path / "f" / "run", *SHORT), 2)
    assert line == f"hil: {tmp_path}/f/run: cannot be made: {tmp_path}/f is a file"


def test_output_dir_that_is_a_file_exits_2(tmp_path):
    (tmp_path / "runs").write_text("x")
    line = one_line_error(hil("run", "bench.toml", "--set", f'output.dir="{tmp_path}/runs"', *SHORT), 2)
    assert line.startswith(f"hil: {tmp_path}/runs/") and line.endswith(f"{tmp_path}/runs is a file")


def test_an_existing_run_directory_loses_the_last_runs_outputs_first(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    for name in ("ground_track.png", "fig7_4.png", "summary.json", "track.kml"):
        (out / name).write_text("from the last run")
    (out / "notes.txt").write_text("mine")
    proc = hil("run", "bench.toml", "--out", out, "--set", "scenario.duration_s=3", "--set", "output.plots=false")
    assert proc.returncode == 1, proc.stderr         # 3 s cannot make the switches: a failed criterion
    assert "removed the last run's 4 output files first" in proc.stderr
    assert not (out / "ground_track.png").exists() and not (out / "fig7_4.png").exists()
    assert json.loads((out / "summary.json").read_text())["sim_seconds"] == 3.0
    assert (out / "notes.txt").read_text() == "mine"   # not the bench's: left alone


def test_prepare_run_dir_refuses_an_unwritable_directory(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    with pytest.raises(RunDirError, match="not writable"):
        prepare_run_dir(tmp_path)


def test_run_outputs_name_every_file_a_run_writes(tmp_path):
    proc = hil("run", "bench.toml", "--out", tmp_path / "r", "--set", "scenario.duration_s=3", "--quiet")
    assert proc.returncode == 1, proc.stderr
    assert {p.name for p in (tmp_path / "r").iterdir()} <= set(RUN_OUTPUTS) | {LOCK_NAME}


@pytest.mark.parametrize("make", ["empty", "foreign", "missing"])
def test_plot_of_a_directory_without_a_run_exits_2(tmp_path, make):
    d = tmp_path / "d"
    if make != "missing":
        d.mkdir()
    if make == "foreign":
        (d / "epochs.csv").write_text("a,b\n")
        (d / "summary.json").write_text("[]")
    proc = hil("plot", d)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    if make != "missing":
        assert one_line_error(proc, 2) == f"hil: plot: {d}: no rows in states.csv or epochs.csv"


def test_decode_to_a_full_device_exits_2():
    with open("/dev/full", "w") as full:
        proc = subprocess.run(HIL + ["telemetry", "decode", str(CAPTURE)], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=60, cwd=REPO)
    line = one_line_error(proc, 2)
    assert line == "error: cannot write the decoded records to stdout: No space left on device"


def test_decode_into_a_closed_pipe_exits_quietly():
    proc = subprocess.Popen(HIL + ["telemetry", "decode", str(CAPTURE)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=REPO)
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and "Traceback" not in err


def test_listen_into_an_unwritable_out_exits_2(tmp_path):
    (tmp_path / "f").write_text("x")
    line = one_line_error(hil("telemetry", "listen", "--port", "loop://", "--out", tmp_path / "f" / "g"), 2)
    assert line.startswith(f"error: --out {tmp_path}/f/g: cannot write the capture there: ")


def test_sigterm_at_start_up_never_gives_a_traceback():
    # However far start-up has got when the signal lands (interpreter, imports, config),
    # the command ends without a traceback: killed by the signal before the handler is
    # there, exit 130 after.
    for _ in range(3):
        proc = subprocess.Popen(HIL + ["run", "bench.toml", *SHORT], stderr=subprocess.PIPE, cwd=REPO)
        proc.send_signal(signal.SIGTERM)
        err = proc.stderr.read().decode()
        assert proc.wait(timeout=60) in (130, -signal.SIGTERM)
        assert "Traceback" not in err


def test_a_defect_is_one_line_with_exit_4(tmp_path):
    # A defect provoked from outside: the run itself raises an error nobody expects.
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    (tmp_path / "sitecustomize.py").write_text(
        "import hil.runner as r\n"
        "def boom(*a, **k):\n    raise RuntimeError('provoked')\n"
        "r.run_bench = boom\n")
    proc = hil("run", "bench.toml", "--out", tmp_path / "r", *SHORT, env=env)
    line = one_line_error(proc, 4)
    assert line.startswith("hil: internal error: RuntimeError: provoked")


def test_sigterm_while_plotting_leaves_a_summary_that_is_not_complete(tmp_path):
    # SIGTERM arrives while the plots are being drawn (the hook sends it from there).
    (tmp_path / "sitecustomize.py").write_text(
        "import os, signal\n"
        "import hil.runner as r\n"
        "def plots(*a, **k):\n    os.kill(os.getpid(), signal.SIGTERM)\n    return []\n"
        "r._plots = plots\n")
    out = tmp_path / "run"
    proc = hil("run", "bench.toml", "--out", out, "--set", "scenario.duration_s=3", "--quiet",
               env=dict(os.environ, PYTHONPATH=str(tmp_path)))
    assert proc.returncode == 130 and "Traceback" not in proc.stderr, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["passed"] is False
    assert "plots" in summary["outputs_pending"]


def test_a_finished_run_says_complete_with_nothing_pending(tmp_path):
    out = tmp_path / "run"
    proc = hil("run", "bench.toml", "--out", out, "--set", "scenario.duration_s=3", "--quiet")
    assert proc.returncode == 1, proc.stderr       # 3 s: too short for the switches
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and "outputs_pending" not in summary
    assert (out / "ground_track.png").is_file() and (out / "fig7_4.png").is_file()


def test_junit_xml_into_an_unusable_place_exits_2_before_flying(tmp_path):
    (tmp_path / "f").write_text("x")
    line = one_line_error(hil("run", "bench.toml", "--out", tmp_path / "r", *SHORT,
                              "--junit-xml", tmp_path / "f" / "junit.xml"), 2)
    assert line.startswith(f"hil: --junit-xml {tmp_path}/f/junit.xml: cannot create {tmp_path}/f: ")
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("code, status, err", [(3, 3, ""), ("hil: a message", 1, "hil: a message")])
def test_a_process_with_numba_loaded_leaves_with_its_code_and_every_byte_out(code, status, err):
    # The quick exit skips the interpreter's teardown, never the buffered output.
    pytest.importorskip("numba")
    script = ("import sys, numba; from hil.cli import _leave; "
              f"sys.stdout.write('x' * 100000); _leave({code!r})")
    got = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert got.returncode == status
    assert got.stdout == "x" * 100000
    assert got.stderr.strip() == err


def test_a_run_leaves_without_the_teardown_and_with_every_byte_out(tmp_path):
    # Once `hil run` has closed its outputs its process skips the interpreter's teardown
    # (a tenth of a short run): an object left to the teardown is never finalised, while
    # the exit handlers, the exit code and stdout are as with sys.exit.
    out = tmp_path / "run"
    script = ("import atexit, sys\n"
              "from hil.cli import entry\n"
              "class Left:\n"
              "    def __del__(self):\n"
              "        sys.stderr.write('teardown\\n')\n"
              "left = Left()\n"
              "atexit.register(lambda: sys.stderr.write('exit handler\\n'))\n"
              f"sys.argv = ['hil', 'run', 'bench.toml', '--out', {str(out)!r}, '--json', *{SHORT!r}]\n"
              "entry()\n")
    got = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert got.returncode == 1, got.stderr          # 3 s: too short for the switches
    # summary.json and the run directory it is in (as --json prints it)
    assert json.loads(got.stdout) == {**json.loads((out / "summary.json").read_text()), "run_dir": str(out)}
    assert got.stderr.splitlines() == ["exit handler"]
    # Without the run (a usage error) the process ends as any other: with its teardown.
    script = script.replace("'--json'", "'--no-such-option'")
    got = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert got.returncode == 2 and got.stderr.splitlines()[-2:] == ["exit handler", "teardown"]
