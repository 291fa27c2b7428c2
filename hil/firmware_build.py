"""The native board's firmware, built for a run: ``firmware-model native build``.

The host never imports the board's package; it runs the board's build command, as it
runs ``firmware-model serve``, and gets back the build directory and its name. A
process that flies many runs (a sweep worker) builds each firmware once: the command's
own cache answers later builds, and this module remembers the answer while the
sources are unchanged.
"""
from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from hil.config import ConfigError


class FirmwareBuildError(ConfigError):
    """The firmware does not build (the compiler's first errors, with file:line), or no
    compiler is there: a bad input, exit status 2."""


@dataclass(frozen=True)
class FirmwareBuild:
    """A built native firmware: where it is and what the board's hello will call it."""

    directory: str
    name: str
    key: str


_BUILT: dict[tuple, FirmwareBuild] = {}


def build_command(board) -> list[str]:
    """``firmware-model native build`` for ``[board]`` (kind = "native")."""
    sources = shlex.split(board.firmware)
    cmd = [sys.executable, "-m", "firmware_model", "native", "build", *sources, "--opt", board.opt, "--json"]
    flags = shlex.split(board.cflags)
    k = 0
    while k < len(flags):
        flag = flags[k]
        if flag in ("-I", "-D") and k + 1 < len(flags):
            cmd += [flag, flags[k + 1]]
            k += 2
            continue
        if flag.startswith(("-I", "-D")):
            cmd += [flag[:2], flag[2:]]
        else:
            cmd.append(f"--cflag={flag}")
        k += 1
    if board.sanitize:
        cmd.append("--sanitize")
    if board.coverage:
        cmd.append("--coverage")
    return cmd


def _stamp(path: str) -> tuple:
    try:
        st = os.stat(path)
    except OSError:
        return (path, None)
    return (path, st.st_mtime_ns, st.st_size)


def build_firmware(board) -> FirmwareBuild:
    """Build the firmware of ``[board]``, or take the build already made.

    Raises
    ------
    FirmwareBuildError
        The build failed; the message is the build command's, naming file and line.
    """
    cmd = build_command(board)
    memo_key = (tuple(cmd), tuple(_stamp(s) for s in shlex.split(board.firmware)))
    if memo_key in _BUILT:
        return _BUILT[memo_key]
    root = Path(__file__).resolve().parent.parent
    env = dict(os.environ)
    if (root / "firmware_model" / "__main__.py").is_file():
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(root), env.get("PYTHONPATH")]))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        text = proc.stderr.strip().removeprefix("firmware-model native build: ")
        raise FirmwareBuildError(f"[board] firmware {board.firmware}: {text}")
    try:
        meta = json.loads(proc.stdout)
        built = FirmwareBuild(meta["directory"], meta["name"], meta["key"])
    except (ValueError, KeyError, TypeError) as exc:
        raise FirmwareBuildError(f"[board] firmware {board.firmware}: the build said {proc.stdout[:200]!r} "
                                 f"({exc})")
    _BUILT[memo_key] = built
    return built
