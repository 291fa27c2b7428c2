"""Output files whose write errors name the file (docs/robustness.md, "Disk full").

Python's file objects raise a bare ``OSError: [Errno 28] No space left on device`` from
``write`` and ``flush``, with no file name: the bench's big outputs (epochs.csv,
states.csv, the uart0 captures, io.log) are opened through :func:`open_output`, whose
errors carry the path, and :func:`full_disk` tells the command line which errors mean
"an output could not be written" (exit status 5) rather than a bad input.
"""
from __future__ import annotations

import errno
import os
from pathlib import Path

#: errno values that mean the outputs no longer fit: disk full, over quota, over the
#: file size limit.
FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG})


class NamedOutput:
    """A file object (as ``open`` returns) whose ``write``, ``flush`` and ``close``
    re-raise an OSError with ``filename`` set to its path; everything else is the file's."""

    def __init__(self, path: str | os.PathLike, fh):
        self.path = str(path)
        self._fh = fh

    def _named(self, exc: OSError) -> OSError:
        return OSError(exc.errno, exc.strerror, self.path)

    def write(self, data):
        try:
            return self._fh.write(data)
        except OSError as exc:
            raise self._named(exc) from None

    def flush(self) -> None:
        try:
            self._fh.flush()
        except OSError as exc:
            raise self._named(exc) from None

    def close(self) -> None:
        try:
            self._fh.close()
        except OSError as exc:
            raise self._named(exc) from None

    def __getattr__(self, name):
        return getattr(self._fh, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_output(path: str | Path, mode: str = "w", **kwargs) -> NamedOutput:
    """``open(path, mode, **kwargs)`` for writing, with errors that name ``path``."""
    return NamedOutput(path, open(path, mode, **kwargs))


def full_disk(exc: BaseException) -> bool:
    """Whether ``exc`` says an output did not fit (disk full, quota, file size limit)."""
    return isinstance(exc, OSError) and exc.errno in FULL_ERRNOS


def save_figure(fig, path: str | Path, **savefig_kwargs) -> Path:
    """``fig.savefig`` to ``path`` through a temporary file and a rename (a reader never
    sees half a PNG), with errors that name the file."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open_output(tmp, "wb") as fh:
        fig.savefig(fh, **savefig_kwargs)
    os.replace(tmp, path)
    return path
