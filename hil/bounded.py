"""Reading the bench's input files with a stated limit (docs/robustness.md).

Every file the bench reads whole (bench files, scenarios, sweep files, captures, event
scripts, results.csv on ``--resume``) goes through :func:`read_bytes`: it must be a
regular file and at most a stated size, else one line says which file and why. A
``/dev/zero`` given as a bench file is refused at once instead of filling the memory.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

#: Bench files, scenarios and sweep files: text written by hand, far below this.
MAX_TEXT_BYTES = 4 << 20
#: Captures (NMEA logs, uart0 byte captures), event scripts, results.csv, tracks.jsonl.
MAX_DATA_BYTES = 256 << 20


class InputRefused(OSError):
    """Not a regular file, or larger than the limit; ``str()`` is the whole one-line message."""

    def __str__(self) -> str:
        return self.strerror or ""


def _mib(n: int) -> str:
    return f"{n / (1 << 20):g} MiB"


def read_bytes(path: str | os.PathLike, max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, refused past ``max_bytes``.

    Parameters
    ----------
    path : path-like
    max_bytes : int
        The largest file accepted (bytes).

    Raises
    ------
    FileNotFoundError, PermissionError, ...
        As ``open`` raises them (with ``strerror`` and ``filename``).
    InputRefused
        A directory, a device, a fifo, or a file over ``max_bytes``: the message says
        which and what was expected (an OSError, so that a caller's ``except OSError``
        reports it as it reports a missing file).
    """
    path = Path(path)
    try:
        info = path.stat()
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(path)) from None
    if stat.S_ISDIR(info.st_mode):
        raise InputRefused(0, "is a directory, not a file", str(path))
    if not stat.S_ISREG(info.st_mode):
        raise InputRefused(0, "is not a regular file (a device or a pipe?)", str(path))
    if info.st_size > max_bytes:
        raise InputRefused(0, f"is {_mib(info.st_size)}: larger than the {_mib(max_bytes)} "
                               "the bench reads", str(path))
    with open(path, "rb") as fh:
        # Read one byte past the limit: a file that grew since stat() is refused too.
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise InputRefused(0, f"grew past the {_mib(max_bytes)} the bench reads", str(path))
    return data


def describe(exc: OSError) -> str:
    """``exc`` as the bench words it: ``is a directory, not a file`` or the C library's text."""
    return exc.strerror or str(exc)
