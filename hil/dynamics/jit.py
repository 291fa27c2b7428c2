"""The inner-loop kernel, compiled when it can be had and pays for itself.

:func:`kernel_for` gives :func:`hil.dynamics.kernel.inner_steps` compiled or the
pure-Python function itself; all give the same bits (tests/dynamics/test_kernel.py,
test_native.py). The compiled kernel comes in two forms, both through public APIs only:

* the **C kernel** (:mod:`hil.dynamics.native`): hil/dynamics/kernel.c built by the C
  compiler into a shared library (``make`` builds it, else the first flight that wants
  it, in about half a second) and opened with ``ctypes`` in about a millisecond: a
  flight uses it from :data:`NATIVE_MIN_STEPS` steps on wherever a C compiler is;
* **numba** (``numba.njit(fastmath=False, cache=True)``, the optional ``jit`` extra)
  where there is no C compiler: importing numba and loading its cached code costs a
  process about 0.3-1 s, earned back only over some 40,000 physics steps
  (:data:`MIN_STEPS`, 400 s of flight at 10 ms, see docs/dynamics.md).

Either is used too once the process has it loaded (a tool flying many runs calls
:func:`preload` once). :func:`preload` loads it in a background thread, so that a run can
start its board meanwhile. ``HIL_NO_JIT=1`` always runs the Python kernel, ``HIL_JIT=1``
always the compiled one. ``jit.inner_steps`` and ``jit.ACTIVE`` (``"native"``,
``"numba"`` or ``"python"``) are the compiled kernel if it can be had (loading it on
first use), for tools and tests.

How numba compiles the chain: the kernels call each other through their modules' globals,
and numba needs compiled callees there. Rather than swapping the module globals (which
would leave the pure-Python functions calling compiled ones), each kernel is compiled
from a copy of the function whose globals map the kernels it calls to their compiled
copies; the modules stay untouched.

numba's on-disk cache: only the entry point is cached (``cache=True``), the callees are
compiled in memory when it is. numba keys a cache entry on the entry point's own source
file and bytecode, not on the files of what it calls, so the entry point carries a digest
of the source files of the whole chain: editing any kernel forces a recompile instead of
loading a stale one.
"""
from __future__ import annotations

import hashlib
import inspect
import os
import threading
import types
from typing import Any

from hil.dynamics import kernel, native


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
#: The same for the C kernel (:mod:`hil.dynamics.native`), which costs a process about
#: a millisecond to load: the Python kernel's 13 us a step more pay for it from some 100
#: steps; from 1,000 (10 s of flight at 10 ms), so that a flight too short to notice
#: does not build it the first time.
NATIVE_MIN_STEPS = 1_000

#: What :func:`_load` gives without a compiled kernel: (active, inner_steps, inner_segments).
_PYTHON = ("python", kernel.inner_steps, kernel.inner_segments)

_lock = threading.Lock()
_loaded: tuple | None = None          # (active, inner_steps, inner_segments) once decided
_loader: threading.Thread | None = None


def _load():
    """(active, inner_steps, inner_segments): the C kernel where a C compiler is (built
    first if it is not yet), else numba's, else the Python kernels."""
    if os.environ.get("HIL_NO_JIT"):
        return _PYTHON
    kernels = native.load()
    if kernels is None and native.compiler() is not None:
        try:
            native.build()
        except (OSError, RuntimeError):
            pass                  # a compiler that fails, a read-only cache: the others serve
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
            compiled(*kernel.zero_step_args())
            segments(*kernel.zero_step_args()[:-1], no_counts)
            break
        except RuntimeError as exc:
            # No writable cache anywhere (a read-only install and HOME): compile in
            # memory, every process anew, rather than fail the run.
            if not cache or "cannot cache" not in str(exc):
                raise
    return "numba", compiled, segments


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
    return n_steps >= NATIVE_MIN_STEPS and native.compiler() is not None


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
