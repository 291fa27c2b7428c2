"""Every file the bench reads is read within a stated size, and a file that cannot be an
input is named with what it is (issue 29, defects 2 and 14)."""
from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from hil.bounded import MAX_DATA_BYTES, MAX_TEXT_BYTES, InputRefused, read_bytes
from hil.config import ConfigError, loads_config
from hil.sensors.capture import CaptureError, read_capture
from hil.sweep.spec import SweepError, load_sweep

REPO = Path(__file__).resolve().parents[1]


def _cap_memory() -> None:
    """In the child: at most 3 GiB of address space, so that an unbounded read fails
    there (MemoryError) instead of waking the OOM killer on the test machine."""
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))


def test_hil_run_of_dev_zero_is_refused_past_the_limit():
    proc = subprocess.run([sys.executable, "-m", "hil", "run", "/dev/zero", "--quiet"], capture_output=True,
                          text=True, timeout=120, cwd=REPO, preexec_fn=_cap_memory)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip() == "hil: /dev/zero: cannot read: holds more than the 4 MiB the bench reads"


def test_a_file_over_the_limit_is_refused_by_its_size_without_reading_it(tmp_path):
    big = tmp_path / "big.nmea"
    with open(big, "wb") as fh:
        fh.truncate(MAX_DATA_BYTES + 1)            # sparse: no disk used
    with pytest.raises(InputRefused, match=r"is 256 MiB: larger than the 256 MiB the bench reads"):
        read_bytes(big, MAX_DATA_BYTES)
    with pytest.raises(CaptureError, match=rf"{big}: cannot read the NMEA log: is 256 MiB"):
        read_capture(big)


def test_a_pipe_is_read_up_to_the_limit(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    # A pipe whose writer gives more than the limit: refused after the limit.
    feeder = subprocess.Popen(["sh", "-c", f"head -c {MAX_TEXT_BYTES + 10} /dev/zero > {fifo}"])
    try:
        with pytest.raises(InputRefused, match="holds more than the 4 MiB"):
            read_bytes(fifo)
    finally:
        feeder.kill()
        feeder.wait()


def test_a_sweep_file_that_is_dev_zero_is_refused():
    with pytest.raises(SweepError, match=r"/dev/zero: cannot read: holds more than the 4 MiB"):
        load_sweep("/dev/zero")


@pytest.mark.parametrize("base, problem", [
    ("@TMP@", "a directory, not a file"),
    ("@TMP@/missing.toml", "no such file"),
    ("@SELF@", "is this sweep file: expected the bench file the runs start from"),
])
def test_a_sweep_base_that_cannot_be_a_bench_file_says_what_it_is(tmp_path, base, problem):
    path = tmp_path / "sweep.toml"
    base = base.replace("@TMP@", str(tmp_path)).replace("@SELF@", str(path))
    path.write_text(f'base = "{base}"\n[sweep]\n[[sweep.param]]\nkey = "wind.east_mps"\nvalues = [0.0, 1.0]\n')
    with pytest.raises(SweepError, match=problem):
        load_sweep(path)


def test_a_capture_that_is_a_directory_says_so(tmp_path):
    with pytest.raises(ConfigError, match=r"\(a directory, not a file\)"):
        loads_config(f'[gps]\ncapture = "{tmp_path}"\n', "bench.toml")


def test_nmea_lines_without_a_checksum_are_named(tmp_path):
    path = tmp_path / "log.nmea"
    path.write_text("# no checksums\n$GPGGA,183000,3333.8820,N,10152.6800,W,1,08,1.0,990.0,M,-22.0,M,,\n")
    with pytest.raises(CaptureError, match=r"log.nmea: line 2: no '\*hh' checksum: expected NMEA sentences"):
        read_capture(path)
