"""A full disk names the file and ends with its own exit status, 5 (issue 29, defect 12).

The disk is "full" by the file size limit (RLIMIT_FSIZE, with SIGXFSZ ignored, so that a
write past it fails with EFBIG): exact and the same on every machine, with no file
system to mount."""
from __future__ import annotations

import errno
import json
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from hil.outfiles import full_disk, open_output

REPO = Path(__file__).resolve().parents[1]
LIMIT_BYTES = 20_000          # states.csv passes this within a few simulated seconds


def _small_disk() -> None:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT_BYTES, LIMIT_BYTES))


def test_hil_run_on_a_full_disk_names_the_file_and_exits_5(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "hil", "run", "bench.toml", "--out", str(out),
                           "--set", "scenario.duration_s=30", "--set", "output.plots=false", "--quiet"],
                          capture_output=True, text=True, timeout=300, cwd=REPO, preexec_fn=_small_disk)
    assert proc.returncode == 5, proc.stderr                 # before: 2, "bad config"
    assert proc.stderr.strip() == (f"hil: {out}/states.csv: File too large: an output did not fit "
                                   "(what was written before stays)")
    # What was written before the failure is there, and says it is not a whole run.
    assert json.loads((out / "summary.json").read_text())["complete"] is False


def test_a_named_output_names_its_file_in_a_write_error(tmp_path):
    with open_output("/dev/full", "w") as fh:
        fh.write("x" * 10)
        with pytest.raises(OSError) as caught:
            fh.flush()
        assert caught.value.errno == errno.ENOSPC and caught.value.filename == "/dev/full"
        assert full_disk(caught.value)
        with pytest.raises(OSError):
            fh.close()          # the buffered bytes still cannot go: named too


def test_a_missing_file_is_not_a_full_disk():
    assert not full_disk(FileNotFoundError(errno.ENOENT, "No such file or directory", "x"))
    assert not full_disk(ValueError("x"))


_SMALL_OUTPUTS = r"""
import json, resource, signal, sys
from pathlib import Path
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
from hil.report.properties import write_identity
from hil.report.writer import write_json_atomic
run = Path(sys.argv[1])
big = {"x": "y" * 5000}
def png():
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from hil.report.plots import _save
    fig = Figure(figsize=(8, 8))
    fig.add_subplot().plot(range(1000), [k % 7 for k in range(1000)])
    _save(fig, run / "plot.png")
for write in (lambda: write_json_atomic(run / "summary.json", big), lambda: write_identity(run, big), png):
    try:
        write()
    except OSError as exc:
        print(exc.filename)
"""


def test_a_full_disk_names_the_small_outputs_too(tmp_path):
    proc = subprocess.run([sys.executable, "-c", _SMALL_OUTPUTS, str(tmp_path)], capture_output=True, text=True,
                          timeout=120, cwd=REPO)
    names = proc.stdout.split()
    assert names == [str(tmp_path / f) for f in ("summary.json.tmp", "properties.json.tmp", "plot.png.tmp")], \
        proc.stderr
