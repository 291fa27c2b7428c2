"""Reading the bench's input files with a stated limit (docs/robustness.md).

Every file the bench reads whole (bench files, scenarios, sweep files, captures,
results.csv and tracks.jsonl on ``--resume``) goes through :func:`read_bytes`: at most a
stated size, else one line says which file and why. A ``/dev/zero`` given as a bench
file is refused after 4 MiB instead of filling the memory.
"""
from __future__ import annotations

import os
import stat
import tomllib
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
    """The bytes of file ``path``, refused past ``max_bytes``.

    A pipe or a device (``<(...)``, ``/dev/stdin``) is read too, up to the limit: a
    ``/dev/zero`` is refused after ``max_bytes`` instead of filling the memory.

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
        A directory, or more than ``max_bytes``: the message says which and what was
        expected (an OSError, so that a caller's ``except OSError`` reports it as it
        reports a missing file).
    """
    path = Path(path)
    if path.is_dir():
        raise InputRefused(0, "is a directory, expected a file", str(path))
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size if stat.S_ISREG(os.fstat(fh.fileno()).st_mode) else 0
        if size > max_bytes:
            raise InputRefused(0, f"is {_mib(size)}: larger than the {_mib(max_bytes)} the bench "
                                  "reads", str(path))
        # One byte past the limit: a pipe, a device, or a file that grew, is refused too.
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise InputRefused(0, f"holds more than the {_mib(max_bytes)} the bench reads", str(path))
    return data


def input_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` cannot be an input file, in a few words, or None if it may be one
    (:func:`read_bytes` still bounds its size)."""
    path = Path(path)
    if path.is_dir():
        return "a directory, not a file"
    if not path.exists():
        return "no such file"
    if not os.access(path, os.R_OK):
        return "not readable"
    return None


#: Levels of arrays and tables a bench or sweep file may nest (the deepest real use is 4:
#: the document, [scenario], waypoints, a waypoint); deeper would only make the readers
#: after the parser recurse.
MAX_TOML_DEPTH = 32


def _depth(value) -> int:
    """How deeply arrays and tables nest in ``value`` (iterative: no recursion to run out of)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            v = list(v.values())
        if isinstance(v, list):
            deepest = max(deepest, d + 1)
            stack.extend((x, d + 1) for x in v)
    return deepest


def loads_toml(text: str) -> dict:
    """``tomllib.loads``, refusing arrays or tables nested deeper than
    :data:`MAX_TOML_DEPTH` as a TOML error like any other (instead of a RecursionError
    in the parser or in whatever reads the value).

    Raises
    ------
    tomllib.TOMLDecodeError
    """
    try:
        data = tomllib.loads(text)
    except RecursionError:
        data = None
    if data is None or _depth(data) > MAX_TOML_DEPTH:
        raise tomllib.TOMLDecodeError(f"arrays or tables nested too deeply (expected at most "
                                      f"{MAX_TOML_DEPTH} levels)")
    return data
