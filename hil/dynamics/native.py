"""The compiled kernel as C: hil/dynamics/kernel.c built with the C compiler, loaded with ctypes.

kernel.c is :func:`hil.dynamics.kernel.inner_segments` and the kernels it calls (IR
pairs, summing stage, co-pilot, RK4 of the 6-DOF) written by hand with the same IEEE
double operations in the same order and the same C math library calls, so its results
are the Python kernel's bit for bit (tests/dynamics/test_native.py). :func:`build`
compiles it into a shared library with the C compiler (``$CC``, else ``cc``) and
:data:`CFLAGS`, which forbid fused multiply-adds and reordering; :func:`load` opens it
with ``ctypes`` (about a millisecond) and returns ``(inner_steps, inner_segments)`` with
the Python kernels' signatures and results. Nothing here needs numba.

Choices (docs/dynamics.md, "Without numba's internals"):

* **Key.** A library is named after a digest of kernel.c, :data:`CFLAGS`, the
  compiler (its resolved path, size and modification time: a new compiler version is
  another file or a rewritten one; asking it ``--version`` would cost every run a
  process, some 10 ms) and the machine. Editing kernel.c or changing the compiler means
  no library under the name looked for, never a stale one: ``make`` or the first run
  that wants the compiled kernel builds it (:func:`jit._load`). No C compiler: no key,
  and the numba or the Python kernel flies.
* **Layout checked.** The library reports the lengths of the tuples it was written
  for; one that disagrees with the Python side's is not used.
* **Division by zero and domain errors.** Python raises where C gives an infinity or a
  NaN. kernel.c reports a zero divisor; a call that does, or whose results are not all
  finite, is flown again by the Python kernel, which raises or gives those same values.
"""
from __future__ import annotations

import ctypes
import hashlib
import json
import math
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
from array import array
from pathlib import Path

from hil.dynamics import kernel

#: The C source of the kernel, shipped with the package.
SOURCE = Path(__file__).resolve().with_name("kernel.c")
#: Compiler flags: IEEE arithmetic as written (no fast-math, no contraction into fused
#: multiply-adds), so that the library computes what the Python kernel computes.
CFLAGS = ("-O2", "-fno-fast-math", "-ffp-contract=off", "-std=c11", "-fPIC", "-shared")
#: Doubles per stretch in the output buffer: the state (12) and the controls (4).
_PER_STRETCH = 16

_loaded: tuple | None = None      # (library, function, path) once loaded: the library owns the code


def compiler() -> list[str] | None:
    """The C compiler driver (``$CC`` split as a shell would, else ``cc``), or None if
    there is none on the PATH."""
    cc = shlex.split(os.environ.get("CC", "")) or ["cc"]
    return cc if shutil.which(cc[0]) else None


def _key(cc: list[str]) -> str:
    """Digest naming the library built by ``cc`` (see the module docstring)."""
    exe = Path(shutil.which(cc[0]) or cc[0]).resolve()
    st = exe.stat()
    parts = {"source": hashlib.sha256(SOURCE.read_bytes()).hexdigest(), "cflags": CFLAGS,
             "compiler": [str(exe), st.st_size, st.st_mtime_ns, cc[1:]],
             "machine": f"{sys.platform}-{platform.machine()}"}
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:32]


def _name() -> str | None:
    """File name of the library for this source and compiler; None without a compiler."""
    cc = compiler()
    if cc is None:
        return None
    try:
        return f"kernel-{_key(cc)}.so"
    except OSError:
        return None               # the compiler vanished, or the source is not there


def cache_dirs() -> list[Path]:
    """Where libraries are looked for, in order: beside the kernels (as Python's byte
    code), then the user's cache directory (for a read-only install)."""
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uav-hil-bench"
    return [Path(kernel.__file__).resolve().parent / "__pycache__", user]


def entry_path() -> Path | None:
    """The library built for this source and compiler, or None if there is none."""
    name = _name()
    if name is None:
        return None
    for d in cache_dirs():
        if (d / name).is_file():
            return d / name
    return None


def build() -> Path:
    """Compile kernel.c into a shared library in the first writable cache directory
    (about a second). Returns the library's path.

    Raises
    ------
    RuntimeError
        No C compiler, or it failed (its message included).
    OSError
        No cache directory is writable.
    """
    cc = compiler()
    name = _name()
    if cc is None or name is None:
        raise RuntimeError("no C compiler ($CC or cc) to build the kernel with")
    with tempfile.TemporaryDirectory() as tmp:
        lib = Path(tmp) / name
        try:
            done = subprocess.run([*cc, *CFLAGS, "-o", str(lib), str(SOURCE), "-lm"],
                                  capture_output=True, text=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise RuntimeError(f"{shlex.join(cc)} could not be run: {exc}") from None
        if done.returncode != 0 or not lib.is_file():
            first = (done.stderr.strip().splitlines() or ["no message"])[0]
            raise RuntimeError(f"{shlex.join(cc)} failed on {SOURCE.name} "
                               f"(exit {done.returncode}): {first}")
        data = lib.read_bytes()
    errors = []
    for d in cache_dirs():
        try:
            d.mkdir(parents=True, exist_ok=True)
            _write_atomic(d / name, data)
            return d / name
        except OSError as exc:
            errors.append(f"{d}: {exc.strerror or exc}")
    raise OSError("no writable cache directory for the compiled kernel: " + "; ".join(errors))


def _write_atomic(path: Path, data: bytes) -> None:
    """``data`` into ``path``, written aside and renamed: a process loading it never
    sees half a file (another process may be building the same library)."""
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def layout() -> list[int]:
    """Lengths of the kernel's arguments s, c, w, k, ir, dac, cp, loop, dt, as a run passes them."""
    return [len(a) if isinstance(a, tuple) else 1 for a in kernel.zero_step_args()[:9]]


def _open(path: Path):
    """The C function ``hil_inner_segments`` of the library at ``path``; None if the
    library was written for other tuples."""
    library = ctypes.CDLL(str(path))
    sizes = (ctypes.c_int64 * 16)()
    count = library.hil_kernel_layout(sizes, len(sizes))
    if list(sizes[:count]) != layout():
        return None
    function = library.hil_inner_segments
    function.restype = ctypes.c_int
    function.argtypes = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int64, ctypes.c_void_p)
    return library, function


def load() -> tuple | None:
    """``(inner_steps, inner_segments)`` running the built library, or None when there
    is no usable one (none built, another source or compiler, no compiler)."""
    global _loaded
    path = entry_path()
    if path is None:
        return None
    if _loaded is None or _loaded[2] != path:
        try:
            opened = _open(path)
        except (OSError, AttributeError):
            return None           # not a library, or not this one: the other kernels serve
        if opened is None:
            return None
        _loaded = (*opened, path)
    return _wrap(_loaded[1])


def call(function, s, c, w, k, ir, dac, cp, loop, dt, counts) -> tuple[int, list[float]]:
    """The C function's status and output buffer (see kernel.c) for these arguments."""
    n = len(counts)
    # Buffers as arrays (a ctypes array built from 91 floats costs four times as much).
    data = array("d", (*s, *c, *w, *k, *ir, *dac, *cp, *loop, dt))
    steps = array("q", counts)
    out = array("d", bytes(8 * (n * _PER_STRETCH + len(loop))))
    status = function(data.buffer_info()[0], steps.buffer_info()[0], n, out.buffer_info()[0])
    return status, out.tolist()


def _wrap(function) -> tuple:
    """The Python kernels' signatures around the C function."""
    def inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts):
        status, values = call(function, s, c, w, k, ir, dac, cp, loop, dt, counts)
        if status or not math.isfinite(sum(values)):
            # A zero divisor, or not a number somewhere (zero airspeed, say): the Python
            # kernel says what.
            return kernel.inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts)
        n = len(counts) * _PER_STRETCH
        ends = [(tuple(values[i:i + 12]), tuple(values[i + 12:i + _PER_STRETCH]))
                for i in range(0, n, _PER_STRETCH)]
        if not ends:
            return s, c, loop, ends
        return (*ends[-1], tuple(values[n:]), ends)

    def inner_steps(s, c, w, k, ir, dac, cp, loop, dt, n):
        s, c, loop, _ = inner_segments(s, c, w, k, ir, dac, cp, loop, dt, (n,))
        return s, c, loop

    inner_segments.__doc__ = kernel.inner_segments.__doc__
    inner_steps.__doc__ = kernel.inner_steps.__doc__
    return inner_steps, inner_segments


def main(argv: list[str] | None = None) -> int:
    """``python -m hil.dynamics.native [--force]``: build the library for this source and
    compiler unless it is there already (``make`` runs this); 1 if it cannot be built."""
    import argparse
    parser = argparse.ArgumentParser(
        prog="python -m hil.dynamics.native",
        description="Build the airframe kernel's C library for this checkout (make runs this); "
                    "nothing to do when the library for this source and compiler is there already.")
    parser.add_argument("--force", action="store_true", help="build it again even if it is there")
    args = parser.parse_args(argv)
    path = None if args.force else entry_path()
    if path is not None:
        print(f"compiled kernel: {path} (up to date)")
        return 0
    try:
        path = build()
    except (OSError, RuntimeError) as exc:
        print(f"hil.dynamics.native: no compiled kernel built ({exc}); runs use numba's "
              "or the Python kernel, with the same results", file=sys.stderr)
        return 1
    print(f"compiled kernel: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
