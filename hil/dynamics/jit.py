"""The inner-loop kernel, compiled when it can be had and pays for itself.

:func:`kernel_for` gives :func:`hil.dynamics.kernel.inner_steps` compiled or the
pure-Python function itself; all give the same bits (tests/dynamics/test_kernel.py,
test_native.py). The compiled code comes in two forms:

* the **native code** (:mod:`hil.dynamics.native`): numba's machine code for the chain,
  written once to a cache entry (``make`` builds it) and loaded without numba, a shared
  library in a few milliseconds or an object llvmlite maps in about 70 ms: a flight uses
  it from :data:`NATIVE_MIN_STEPS` steps on;
* **numba** itself (``numba.njit(fastmath=False)``, from numba's own cache) where there is
  no native entry for these kernels: importing numba and loading its code costs a process
  about 0.3 s, earned back only over some 40,000 physics steps (:data:`MIN_STEPS`, 400 s
  of flight at 10 ms, see docs/dynamics.md).

Either is used too once the process has it loaded (a tool flying many runs calls
:func:`preload` once). :func:`preload` loads it in a background thread, so that a run can
start its board meanwhile. ``HIL_NO_JIT=1`` always runs the Python kernel, ``HIL_JIT=1``
always the compiled one. ``jit.inner_steps`` and ``jit.ACTIVE`` (``"native"``,
``"numba"`` or ``"python"``) are the compiled kernel if it can be had (loading it on
first use), for tools and tests.

How the chain is compiled: the kernels call each other through their modules' globals,
and numba needs compiled callees there. Rather than swapping the module globals (which
would leave the pure-Python functions calling compiled ones), each kernel is compiled
from a copy of the function whose globals map the kernels it calls to their compiled
copies; the modules stay untouched.

On-disk cache: only the entry point is cached (``cache=True``), the callees are compiled
in memory when it is. numba keys a cache entry on the entry point's own source file and
bytecode, not on the files of what it calls, so the entry point carries a digest of the
source files of the whole chain: editing any kernel forces a recompile instead of
loading a stale one.
"""
from __future__ import annotations

import hashlib
import inspect
import os
import threading
import types
from typing import Any

from hil.dynamics import kernel


def _callees(f):
    """Name -> plain Python function, for the globals ``f`` refers to."""
    return {name: v for name in f.__code__.co_names
            if isinstance(v := f.__globals__.get(name), types.FunctionType)}


def _python_kernels(fn):
    """``fn`` and every plain Python function it reaches through its globals."""
    seen: dict = {}
    todo = [fn]
    while todo:
        f = todo.pop()
        if f not in seen:
            seen[f] = None
            todo.extend(_callees(f).values())
    return list(seen)


def _sources_digest(functions) -> str:
    h = hashlib.sha256()
    for path in sorted({p for f in functions if (p := inspect.getsourcefile(f)) is not None}):
        with open(path, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()


def _compile_chain(fn, njit, done=None):
    """Compiled copy of ``fn`` whose globals point at compiled copies of its callees
    (``done``: function -> compiled copy, shared between chains that share callees)."""
    done = {} if done is None else done

    def build(f):
        if f not in done:
            g = dict(f.__globals__)
            g.update({name: build(v) for name, v in _callees(f).items()})
            copy = types.FunctionType(f.__code__, g, f.__name__, f.__defaults__, f.__closure__)
            copy.__qualname__ = f.__qualname__
            copy.__doc__ = f.__doc__
            done[f] = njit(copy)
        return done[f]
    return build(fn)


def _entry(digest):
    # ``digest`` is the closure's only cell, so numba's cache key includes it; the chain
    # is a module global (a cell holding it would be pickled into the key).
    def inner_steps(s, c, w, k, ir, dac, cp, loop, dt, n):
        _sources = digest  # noqa: F841
        return _chain(s, c, w, k, ir, dac, cp, loop, dt, n)
    inner_steps.__doc__ = kernel.inner_steps.__doc__
    return inner_steps


def _segments_entry(digest):
    # As _entry, for :func:`hil.dynamics.kernel.inner_segments` (its own name: numba
    # names a cache entry after the function).
    def inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts):
        _sources = digest  # noqa: F841
        return _segments_chain(s, c, w, k, ir, dac, cp, loop, dt, counts)
    inner_segments.__doc__ = kernel.inner_segments.__doc__
    return inner_segments


_chain: Any = None         # the compiled chains once built (see _entry)
_segments_chain: Any = None


#: Physics steps from which a run uses numba's compiled kernel (see the module docstring).
MIN_STEPS = 40_000
#: The same for the native code (:mod:`hil.dynamics.native`), which costs a process at
#: most about 70 ms to load instead of 0.3 s: the Python kernel's 13 us a step more pay
#: for it from some 5,000 steps (50 s of flight at 10 ms).
NATIVE_MIN_STEPS = 5_000

#: What :func:`_load` gives without a compiled kernel: (active, inner_steps, inner_segments).
_PYTHON = ("python", kernel.inner_steps, kernel.inner_segments)

_lock = threading.Lock()
_loaded: tuple | None = None          # (active, inner_steps, inner_segments) once decided
_loader: threading.Thread | None = None


def _load():
    """(active, inner_steps, inner_segments): the native code if there is one for these
    kernels, else numba's, else the Python kernels."""
    if os.environ.get("HIL_NO_JIT"):
        return _PYTHON
    from hil.dynamics import native
    kernels = native.load()
    if kernels is not None:
        return ("native", *kernels)
    return _load_numba()


def _load_numba():
    """The kernels compiled by numba (from its on-disk cache when it has them)."""
    global _chain, _segments_chain
    try:
        import numba
        import numpy as np
    except ImportError:
        return _PYTHON
    njit = numba.njit(fastmath=False)
    done: dict = {}
    _chain = _compile_chain(kernel.inner_steps, njit, done)
    _segments_chain = _compile_chain(kernel.inner_segments, njit, done)
    digest = _sources_digest(_python_kernels(kernel.inner_segments))
    no_counts = np.zeros(0, dtype=np.int64)
    for cache in (True, False):
        try:
            compiled = numba.njit(fastmath=False, cache=cache)(_entry(digest))
            segments = numba.njit(fastmath=False, cache=cache)(_segments_entry(digest))
            # Loads (or compiles) the machine code now.
            compiled(*_warm_up_args())
            segments(*_warm_up_args()[:-1], no_counts)
            break
        except RuntimeError as exc:
            # No writable cache anywhere (a read-only install and HOME): compile in
            # memory, every process anew, rather than fail the run.
            if not cache or "cannot cache" not in str(exc):
                raise
    return "numba", compiled, segments


def _warm_up_args() -> tuple:
    """Arguments of the types a run passes, for zero steps."""
    from hil.actuation.copilot import Copilot, CopilotParams
    from hil.dynamics.params import AEROSONDE
    from hil.sensors.ir import IrPairParams
    cp = Copilot(CopilotParams())
    return ((0.0,) * 12, (0.0,) * 4, (0.0,) * 3, AEROSONDE.packed,
            kernel.pack_ir(IrPairParams(), IrPairParams()), (0.0,) * 4, cp.params.packed,
            cp.loop_state, 0.01, 0)


def _compiled() -> tuple:
    """(active, inner_steps): the compiled kernel if it can be had, loaded once."""
    global _loaded
    loader = _loader
    if loader is not None and loader is not threading.current_thread():
        loader.join()
    with _lock:
        if _loaded is None:
            _loaded = _load()
        return _loaded


def wants_compiled(n_steps: int | None) -> bool:
    """Whether a flight of ``n_steps`` physics steps should run the compiled kernel."""
    if os.environ.get("HIL_NO_JIT"):
        return False
    if os.environ.get("HIL_JIT") or _loaded is not None or n_steps is None:
        return True
    if n_steps >= MIN_STEPS:
        return True
    from hil.dynamics import native
    return n_steps >= NATIVE_MIN_STEPS and native.entry_path() is not None


def preload(n_steps: int | None = None) -> None:
    """Start loading the compiled kernel in a background thread if a flight of
    ``n_steps`` will want it (no-op otherwise, or when it is loaded already)."""
    global _loader
    if wants_compiled(n_steps) and _loaded is None and _loader is None:
        _loader = threading.Thread(target=_compiled, name="hil-jit-load", daemon=True)
        _loader.start()


def kernel_for(n_steps: int | None = None):
    """The inner-loop kernel for a flight of ``n_steps`` physics steps (None: the
    compiled one if it can be had)."""
    return kernels_for(n_steps)[0]


def kernels_for(n_steps: int | None = None) -> tuple:
    """(inner_steps, inner_segments) for a flight of ``n_steps`` physics steps, both
    compiled or both Python (see :func:`kernel_for`)."""
    if wants_compiled(n_steps):
        return _compiled()[1:]
    return _PYTHON[1:]


def __getattr__(name):
    # ``ACTIVE`` and ``inner_steps`` are resolved on first use (PEP 562), so importing
    # this module costs nothing.
    if name == "ACTIVE":
        return _compiled()[0] if wants_compiled(None) else "python"
    if name == "inner_steps":
        return kernel_for(None)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
