"""Where matplotlib keeps its configuration and font cache when the home directory
cannot hold them (issue 29).

Without a writable ``~/.config/matplotlib`` (and ``~/.cache/matplotlib``) matplotlib makes
a fresh ``matplotlib-*`` directory in the temporary directory at every import and removes
it at exit, which the bench's plot worker (it leaves with ``os._exit``) and a sweep's
workers (multiprocessing children) never reach: one directory was left per run, and a
warning printed. :func:`matplotlib_env` names one directory per user for all of them
instead, through matplotlib's documented ``MPLCONFIGDIR``.
"""
from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)


def matplotlib_env(environ=None) -> dict:
    """``{}`` when matplotlib's own directories will do, else ``{"MPLCONFIGDIR": DIR}``
    with DIR a directory of this user's in the temporary directory, made if need be.

    Parameters
    ----------
    environ : mapping or None
        The environment the plotting process gets (default: this one's).
    """
    environ = os.environ if environ is None else environ
    if environ.get("MPLCONFIGDIR"):
        return {}
    home = Path(environ.get("HOME") or "~").expanduser()
    config = Path(environ.get("XDG_CONFIG_HOME") or home / ".config") / "matplotlib"
    cache = Path(environ.get("XDG_CACHE_HOME") or home / ".cache") / "matplotlib"
    if _writable(config) and _writable(cache):
        return {}
    shared = Path(tempfile.gettempdir()) / f"hil-matplotlib-{os.getuid()}"
    try:
        shared.mkdir(mode=0o700, exist_ok=True)
        info = shared.lstat()
    except OSError:
        return {}
    if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid():
        return {}       # not ours (made by someone else in a shared /tmp): matplotlib's own way
    return {"MPLCONFIGDIR": str(shared)}
