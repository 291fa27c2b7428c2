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
