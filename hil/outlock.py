"""One writer per output directory: an advisory lock that names its holder.

``hil run --out D`` and ``hil sweep --out D`` take an exclusive ``flock`` on ``D/.hil.lock``
before they touch anything in ``D``, and write into it who holds it. A second command on
the same directory is refused at once with that line, instead of both writing the same
files. The kernel drops the lock when its holder dies, however it dies (SIGKILL
included), so a stale lock file never blocks anyone: it is only read for the message.
"""
from __future__ import annotations

import datetime
import errno
import fcntl
import os
import sys
from pathlib import Path

#: The lock file's name in the directory it guards (left there: unlinking a lock file
#: races with the next holder).
LOCK_NAME = ".hil.lock"
_HOLDER_MAX_BYTES = 4096


class DirLocked(Exception):
    """The directory is held by another command; the message names it."""


class DirLock:
    """An exclusive advisory lock on directory ``path``, taken at once or refused.

    Parameters
    ----------
    path : Path
        An existing directory.

    Raises
    ------
    DirLocked
        Another process (or another lock in this one) holds it; the message says which
        and since when.
    OSError
        The lock file cannot be opened (a read-only directory, say).
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        lock_path = self.path / LOCK_NAME
        self._fd: int | None = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.read(self._fd, _HOLDER_MAX_BYTES).decode("utf-8", "replace").strip()
            os.close(self._fd)
            self._fd = None
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise DirLocked(f"{self.path}: in use by {holder or 'another process'}; wait for it "
                                "to end or choose another directory") from None
            if exc.errno in (errno.ENOLCK, errno.EOPNOTSUPP):
                return          # a file system without locks: nothing to hold, nothing refused
            raise
        stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
        command = " ".join(["hil", *sys.argv[1:]])[:200]
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, f"pid {os.getpid()} ({command}) since {stamp}\n".encode(), 0)

    def release(self) -> None:
        """Let the next command have the directory (closing the file drops the lock)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "DirLock":
        return self

    def __exit__(self, *exc) -> None:
        self.release()
