"""``hil run`` as a user runs it: a process with exit codes, signals and a run directory."""
import json
import signal
import subprocess
import sys

import pytest

from bench_helpers import REPO, config, read_csv, read_summary
from test_failures import wait_for_exit

HIL = [sys.executable, "-m", "hil"]


def hil_run(*args, **kw):
    return subprocess.run([*HIL, "run", str(REPO / "bench.toml"), *args], capture_output=True,
                          text=True, timeout=120, **kw)


def test_json_summary_and_exit_0(tmp_path):
    proc = hil_run("--out", str(tmp_path), "--json", "--set", "output.plots=false")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["passed"] and summary["epochs"] == 130
    # summary.json, and the run directory it is in
    assert summary == read_summary(tmp_path) | {"startup_seconds": summary["startup_seconds"],
                                                "run_dir": str(tmp_path)}


def test_a_failed_criterion_exits_1(tmp_path):
    proc = hil_run("--out", str(tmp_path), "--quiet", "--set", "scenario.duration_s=20",
                   "--set", "output.plots=false")
    assert proc.returncode == 1          # 20 s is too short for eight waypoint switches
    failed = [c["name"] for c in read_summary(tmp_path)["criteria"] if not c["passed"]]
    assert failed == ["min_waypoint_switches"]


def test_default_run_prints_where_the_outputs_are(tmp_path):
    proc = hil_run("--out", str(tmp_path / "run"))
    assert proc.returncode == 0, proc.stderr
    assert f"outputs: {tmp_path / 'run'}" in proc.stdout
    for png in ("ground_track.png", "fig7_4.png"):
        assert (tmp_path / "run" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert str(tmp_path / "run" / png) in proc.stdout


@pytest.mark.parametrize("override, message", [
    ("scenario.duration_s=-5", "[scenario] duration_s"),
    ("firmware.waypoints=[[0, 0]]", "[firmware] waypoints"),
    ("board.baud=9601", "[board] baud"),
    ("gps.nosie_m=2", "pos_noise_m"),
    ("ir.update_hz=\"fast\"", "[ir] update_hz"),
])
def test_bad_config_exits_2_naming_the_key(tmp_path, override, message):
    proc = hil_run("--out", str(tmp_path), "--set", override)
    assert proc.returncode == 2
    assert message in proc.stderr and "bench.toml" in proc.stderr
    assert not (tmp_path / "epochs.csv").exists()


def test_bad_toml_syntax_exits_2_with_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario]\nduration_s = = 3\n")
    proc = subprocess.run([*HIL, "run", str(bad)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "bad.toml" in proc.stderr and "line 2" in proc.stderr


def test_serial_board_without_port_exits_2(tmp_path):
    proc = hil_run("--out", str(tmp_path), "--board", "serial")
    assert proc.returncode == 2 and "uart0" in proc.stderr


def test_missing_serial_port_exits_3(tmp_path):
    proc = hil_run("--out", str(tmp_path), "--board", "serial", "--uart0", "/dev/no-such-port")
    assert proc.returncode == 3 and "/dev/no-such-port" in proc.stderr


def _start_and_wait_for_epoch(tmp_path, n):
    proc = subprocess.Popen([*HIL, "run", str(REPO / "bench.toml"), "--out", str(tmp_path),
                             "--progress", "lines", "--set", "scenario.duration_s=100000",
                             "--set", "output.plots=false", "--set", "criteria.min_waypoint_switches=false"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        # Lines are throttled (hil/report/progress.py): the first at or past epoch n.
        if line.startswith("epoch ") and int(line.split()[1].split("/")[0]) >= n:
            return proc
    raise AssertionError(f"hil run ended before epoch {n}: {proc.wait()}")


def test_ctrl_c_exits_130_and_keeps_the_outputs(tmp_path):
    proc = _start_and_wait_for_epoch(tmp_path, 3)
    board_pid = read_summary(tmp_path)["board"]["pid"]
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and str(tmp_path) in err
    assert len(read_csv(tmp_path / "epochs.csv")) >= 3
    assert read_summary(tmp_path)["complete"] is False
    assert wait_for_exit(board_pid)


def test_sigterm_is_an_interrupt_too(tmp_path):
    proc = _start_and_wait_for_epoch(tmp_path, 2)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=60)
    assert proc.returncode == 130


def test_the_board_never_outlives_a_killed_host(tmp_path):
    proc = _start_and_wait_for_epoch(tmp_path, 2)
    board_pid = read_summary(tmp_path)["board"]["pid"]
    proc.kill()
    proc.wait(timeout=30)
    assert wait_for_exit(board_pid), "the board process was orphaned"
    assert len(read_csv(tmp_path / "epochs.csv")) >= 2
    # The summary a killed run leaves says that it did not end.
    summary = read_summary(tmp_path)
    assert summary["complete"] is False and summary["error"].startswith("incomplete: written while the run")


def test_plot_redraws_a_run_directory(tmp_path):
    from click.testing import CliRunner
    from hil.cli import main
    from hil.runner import run_bench
    run_bench(config("scenario.duration_s=15"), tmp_path)
    assert not (tmp_path / "fig7_4.png").exists()      # the helper's config turns plots off
    result = CliRunner().invoke(main, ["plot", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for name in ("ground_track.png", "fig7_4.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
        assert name in result.output


_MODULES_AFTER = r"""
import json, sys
from hil.cli import main
try:
    main(sys.argv[1:], standalone_mode=False)
except SystemExit:
    pass
print(json.dumps(sorted(m for m in ("matplotlib", "scipy.optimize", "hil.pilot.session", "hil.sensors.capture")
                        if m in sys.modules)))
"""


@pytest.mark.parametrize("args", [["--help"], ["run", str(REPO / "bench.toml"), "--quiet", "--set",
                                               "output.plots=false", "--set", "scenario.duration_s=3"],
                                  ["run", str(REPO / "bench.toml"), "--quiet", "--set", "scenario.duration_s=3"]])
def test_a_run_imports_only_what_it_uses(tmp_path, args):
    """matplotlib only in the plot worker; the trim solver only for a new trim condition
    (the first run below solves it, if nothing did before); the safety pilot and the
    NMEA log player only for a run that has them."""
    if args[0] == "run":
        args = args + ["--out", str(tmp_path / "run")]
        subprocess.run([*HIL, *args[:-1], str(tmp_path / "first")], capture_output=True, timeout=120)
    proc = subprocess.run([sys.executable, "-c", _MODULES_AFTER, *args], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == [], proc.stderr
    if "output.plots=false" not in args and args[0] == "run":
        assert (tmp_path / "run" / "fig7_4.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_interrupted_run_still_gets_its_report_and_kml(tmp_path):
    """Before: an interrupted run had no report.html, properties.json or track.kml
    (issue 29, defect 9); they are made from what it flew."""
    proc = _start_and_wait_for_epoch(tmp_path, 3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    for name in ("report.html", "properties.json", "track.kml"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert "<kml" in (tmp_path / "track.kml").read_text()
