"""``hil trim`` (``run``, ``plot`` and ``telemetry`` are tested with the bench and the decoder)."""
import json

import pytest
from click.testing import CliRunner

from hil.cli import main


def test_trim_json_has_exactly_the_four_keys():
    result = CliRunner().invoke(main, ["trim", "--airspeed", "27.88", "--altitude", "992", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert set(data) == {"alpha_deg", "theta_deg", "elevator_deg", "thrust_n"}
    # Reference trim at 27.88 m/s (independent computation): alpha 3.30 deg, elevator
    # -1.31 deg, thrust 11.1 N; within 0.1 deg and 0.5 N.
    assert data["alpha_deg"] == pytest.approx(3.30, abs=0.1)
    assert data["theta_deg"] == pytest.approx(data["alpha_deg"], abs=1e-9)   # level: gamma = 0
    assert data["elevator_deg"] == pytest.approx(-1.31, abs=0.1)
    assert data["thrust_n"] == pytest.approx(11.1, abs=0.5)


def test_trim_text_and_a_bad_airspeed():
    ok = CliRunner().invoke(main, ["trim", "--airspeed", "25"])
    assert ok.exit_code == 0 and "elevator_deg" in ok.output
    bad = CliRunner().invoke(main, ["trim", "--airspeed", "-3"])
    assert bad.exit_code == 2


def test_subcommands_listed_without_importing_them_say_what_their_help_says():
    import importlib

    from hil.cli import SUBCOMMANDS
    for name, (module, attribute, first_paragraph) in SUBCOMMANDS.items():
        cmd = getattr(importlib.import_module(module), attribute)
        assert cmd.name == name
        assert (cmd.help or "").split("\n\n")[0].strip() == first_paragraph


_BLAS_AT_START = r"""
import os, sys
from hil import cli
def report():
    # What the command's body sees: numpy not imported yet, the thread count set.
    print(os.environ.get("OPENBLAS_NUM_THREADS"), os.environ.get("MKL_NUM_THREADS"), "numpy" in sys.modules)
cli._entry = report
cli.entry()
"""


@pytest.mark.parametrize("user, expected", [(None, "1 1 False"), ("3", "3 1 False")])
def test_the_console_script_asks_for_one_blas_thread_before_numpy_loads(user, expected):
    # An idle OpenBLAS pool spins on the board's core; a user's own choice is kept.
    import os
    import subprocess
    import sys
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")}
    if user is not None:
        env["OPENBLAS_NUM_THREADS"] = user
    out = subprocess.run([sys.executable, "-c", _BLAS_AT_START], env=env, capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == expected, out.stderr


def test_the_command_list_gives_each_summary_whole():
    out = CliRunner().invoke(main, ["--help"], terminal_width=80).output
    commands = out.split("Commands:", 1)[1]
    assert "..." not in commands            # click's mark of a shortened summary
    text = " ".join(out.split())
    assert "Compare two run directories fix by fix (firmware vs design, two builds, two configurations)." in text
    assert "Fly every run of SWEEP_FILE (docs/sweeps.md) and tabulate the results." in text


def test_run_help_lists_the_exit_codes_and_an_array_of_tables():
    from hil.cli import (EXIT_BOARD, EXIT_FAILED, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_OUTPUT, EXIT_PASSED,
                         EXIT_USAGE)
    out = CliRunner().invoke(main, ["run", "--help"], terminal_width=120).output
    codes = [int(line.split()[0]) for line in out.splitlines()
             if line.strip() and line.split()[0].isdigit() and line.startswith("    ")]
    assert codes == [EXIT_PASSED, EXIT_FAILED, EXIT_USAGE, EXIT_BOARD, EXIT_INTERNAL, EXIT_OUTPUT, EXIT_INTERRUPTED]
    example = next(line.split("hil run ", 1)[1] for line in out.splitlines() if "faults.ir_bias=[{" in line)
    # The example, as a shell would split it, is a valid --set of the configuration.
    import shlex
    from pathlib import Path
    from hil.config import load_config
    args = shlex.split(example)
    assert args[0] == "--set"
    cfg = load_config(Path(__file__).resolve().parents[1] / "bench.toml", [args[1]])
    assert [(w.start_s, w.end_s, w.pair, w.bias_v) for w in cfg.faults.ir_bias] == [(30.0, 40.0, "pitch", 0.05)]


def test_design_help_says_what_each_figure_is_and_trim_says_msl():
    from hil.model.experiments import EXPERIMENTS
    out = CliRunner().invoke(main, ["design", "--help"]).output
    listed = [line.split()[0] for line in out.splitlines() if line.strip().startswith("fig6.")]
    assert listed == list(EXPERIMENTS)
    assert "m MSL" in CliRunner().invoke(main, ["trim", "--help"]).output
