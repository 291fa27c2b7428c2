"""Append-only files of a sweep (results.csv, tracks.jsonl) that a kill or a full disk
cannot tear for good (docs/robustness.md).

Each record is one line handed to the kernel in one ``write`` on an ``O_APPEND``
descriptor and synced before the next run is counted as done. A write that fails (a
full disk) is undone by truncating the file back to where it was, so the file holds
whole lines only. Whatever still tears it (power lost during a write) leaves a last line
without its newline: :func:`whole_lines` finds it and ``--resume`` drops it, and that
run is flown again.
"""
from __future__ import annotations

import os
from pathlib import Path

from hil.bounded import MAX_DATA_BYTES, read_bytes


class AppendLog:
    """A file opened for whole-line appends.

    Parameters
    ----------
    path : Path
        Created if missing.
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def append(self, text: str) -> None:
        """Append ``text`` (whole lines, ending in a newline) and sync it to disk.

        Raises
        ------
        OSError
            The write or the sync failed (``filename`` is this file); the file is cut
            back to its size before the call, so no part of ``text`` stays in it.
        """
        data = text.encode("utf-8")
        size = os.fstat(self._fd).st_size
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view):]
            os.fsync(self._fd)
        except OSError as exc:
            try:
                os.ftruncate(self._fd, size)
            except OSError:
                pass            # the torn tail is found at the next --resume
            raise OSError(exc.errno, exc.strerror, str(self.path)) from None

    def close(self) -> None:
        os.close(self._fd)


def whole_lines(path: Path) -> tuple[bytes, bytes]:
    """(the file's whole lines, the torn tail after its last newline) of ``path``, read
    within :data:`hil.bounded.MAX_DATA_BYTES`; (b"", b"") when it does not exist."""
    if not Path(path).exists():
        return b"", b""
    data = read_bytes(path, MAX_DATA_BYTES)
    cut = data.rfind(b"\n") + 1
    return data[:cut], data[cut:]


def replace_atomically(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a synced temporary file and a rename: a reader
    (or a kill) sees the old file or the new one, never a mix."""
    tmp = Path(path).with_name(Path(path).name + ".tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
