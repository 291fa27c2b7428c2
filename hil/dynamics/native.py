"""The compiled kernel as native code: made once by numba, loaded without it.

Importing numba and loading its cached code costs a process about 0.3 s; the machine code
numba makes for the kernel chain needs none of numba to run. :func:`build` compiles
:func:`hil.dynamics.kernel.inner_steps` and the kernels it calls as one C-callable function
over flat float64 buffers (``numba.cfunc``, ``fastmath=False``), has LLVM emit it as an
object file for a generic CPU of this architecture and writes it to the cache; where a C
compiler driver is there (``$CC`` or ``cc``) it also links the code into a shared library.
:func:`load` opens that library with ``dlopen`` (a few milliseconds), or else maps the
object with llvmlite's MCJIT (about 70 ms, the import included, and some 50 MB of LLVM
in the resident set), and returns ``(inner_steps, inner_segments)`` with the signatures
and results, bit for bit, of the plain-Python kernels (tests/dynamics/test_native.py).

Choices (docs/dynamics.md, "The compiled inner loop"):

* **Key.** A cache entry is named after a digest of the kernels' source files, the tuple
  sizes, llvmlite's version and the machine: editing a kernel, or another llvmlite, means
  no entry (and the numba or Python kernel until ``make`` builds it again), never a stale
  one.
* **Generic CPU.** The object uses only the architecture's base instruction set, so a
  cache shared by different machines of one architecture stays valid; it is as fast as
  one built for the host CPU here (no fused multiply-add either way: ``fastmath=False``).
* **Division by zero.** The object is compiled with numba's ``numpy`` error model (IEEE
  results, no Python exception: raising needs numba's runtime). A call whose results are
  not all finite is flown again by the Python kernel, which then raises what it raises
  (``ZeroDivisionError`` at zero airspeed) or gives the same values.
* **numba's function, not its C wrapper.** The wrapper ``cfunc`` puts around the
  function hands exceptions to Python through numba's runtime; the object keeps only
  the function (numba's calling convention: a status, a result pointer, an
  exception-details pointer), which calls nothing but the C math library, so loading
  it needs none of numba and touches no process-wide symbol table. A non-zero status
  (not produced under the ``numpy`` error model) is treated like a non-finite result.
* **Checked before loading.** The entry's header carries a SHA-256 of the object and of
  the library: LLVM and ``dlopen`` may crash on damaged code rather than fail. A damaged
  library falls back to the object.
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

#: Revision of the cache entry's layout (a header line of JSON, then the object file).
FORMAT = 1
_MAGIC = b"uav-hil-bench native kernel\n"
#: Doubles per stretch in the output buffer: the state (12) and the controls (4).
_PER_STRETCH = 16
#: The C math functions the object may call; the build refuses any other outside symbol.
_LIBM = frozenset({"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp",
                   "log", "pow", "fmod", "floor", "ceil", "hypot"})

_loaded: tuple | None = None      # (library or engine, function) once loaded: they own the code


def _sizes() -> list[int]:
    """Lengths of the kernel's arguments s, c, w, k, ir, dac, cp, loop, dt, as a run passes them."""
    from hil.dynamics import jit
    return [len(a) if isinstance(a, tuple) else 1 for a in jit._warm_up_args()[:9]]


def _key() -> str:
    """Digest naming the cache entry (see the module docstring)."""
    from hil.dynamics import jit
    import llvmlite
    parts = {"format": FORMAT, "sources": jit._sources_digest(jit._python_kernels(kernel.inner_segments)),
             "sizes": _sizes(), "llvmlite": llvmlite.__version__,
             "machine": f"{sys.platform}-{platform.machine()}"}
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:32]


def cache_dirs() -> list[Path]:
    """Where entries are looked for, in order: beside the kernels (as numba's cache), then
    the user's cache directory (for a read-only install)."""
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uav-hil-bench"
    return [Path(kernel.__file__).resolve().parent / "__pycache__", user]


def entry_path() -> Path | None:
    """The cache entry for this build of the kernels, or None if there is none."""
    try:
        name = f"kernel-{_key()}.o"
    except ImportError:
        return None               # no llvmlite: no compiled kernel at all
    for d in cache_dirs():
        if (d / name).is_file():
            return d / name
    return None


def build() -> Path:
    """Compile the kernel chain with numba, emit it as an object file and write it to the
    first writable cache directory (a few seconds). Returns the entry's path.

    Raises
    ------
    ImportError
        numba is not installed.
    RuntimeError
        The compiled code would need more than the C math library.
    OSError
        No cache directory is writable.
    """
    import numba
    from numba import carray, cfunc, types

    from hil.dynamics import jit

    sizes = _sizes()
    chain = jit._compile_chain(kernel.inner_steps, numba.njit(fastmath=False, error_model="numpy"))
    scope = {"carray": carray, "chain": chain}
    exec(compile(_wrapper_source(sizes), "<hil.dynamics.native wrapper>", "exec"), scope)
    f64p, i64p = types.CPointer(types.float64), types.CPointer(types.int64)
    compiled = cfunc(types.void(f64p, i64p, types.int64, f64p), fastmath=False,
                     error_model="numpy")(scope["segments"])
    symbol = compiled.native_name.removeprefix("cfunc.")
    ir = compiled.inspect_llvm()
    obj = _object_code(ir, compiled.native_name, symbol)
    header = {"format": FORMAT, "symbol": symbol, "sizes": sizes,
              "sha256": hashlib.sha256(obj).hexdigest()}
    name = f"kernel-{_key()}"
    library = _link_shared(_object_code(ir, compiled.native_name, symbol, pic=True))
    if library is not None:
        header["shared"] = {"file": f"{name}.so", "sha256": hashlib.sha256(library).hexdigest()}
    errors = []
    for d in cache_dirs():
        try:
            d.mkdir(parents=True, exist_ok=True)
            if library is not None:
                _write_atomic(d / f"{name}.so", library)
            # The entry last: it names the library only once the library is in place.
            _write_atomic(d / f"{name}.o", _MAGIC + json.dumps(header).encode() + b"\n" + obj)
            return d / f"{name}.o"
        except OSError as exc:
            errors.append(f"{d}: {exc.strerror or exc}")
    raise OSError("no writable cache directory for the compiled kernel: " + "; ".join(errors))


def _write_atomic(path: Path, data: bytes) -> None:
    """``data`` into ``path``, written aside and renamed: a reader never sees half a file."""
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _linker() -> list[str] | None:
    """The C compiler driver that links shared libraries here (``$CC``, else ``cc``), or None."""
    cc = shlex.split(os.environ.get("CC", "")) or ["cc"]
    return cc if shutil.which(cc[0]) else None


def _link_shared(pic_object: bytes) -> bytes | None:
    """The position-independent object linked into a shared library, which a process
    loads with ``dlopen`` in about a millisecond, without llvmlite; None where there is
    no C toolchain or it fails (the object itself is then mapped with llvmlite)."""
    cc = _linker()
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        obj, lib = Path(tmp) / "kernel.o", Path(tmp) / "kernel.so"
        obj.write_bytes(pic_object)
        try:
            done = subprocess.run([*cc, "-shared", "-o", str(lib), str(obj), "-lm"],
                                  capture_output=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired):
            return None
        return lib.read_bytes() if done.returncode == 0 and lib.is_file() else None


def _wrapper_source(sizes: list[int]) -> str:
    """Python source of ``segments(buf_p, counts_p, n_counts, out_p)``: the kernel's
    tuples read from one float64 buffer, ``inner_steps`` run per stretch, the state and
    controls after each and the loop state at the end written to another. numba builds
    a tuple of fixed length only from a literal, so it is written out for these sizes."""
    n_in, n_loop = sum(sizes), sizes[7]
    lines = ["def segments(buf_p, counts_p, n_counts, out_p):",
             f"    buf = carray(buf_p, ({n_in},))",
             "    counts = carray(counts_p, (n_counts,))",
             f"    out = carray(out_p, (n_counts * {_PER_STRETCH} + {n_loop},))"]
    at = 0
    for name, size in zip(["s", "c", "w", "k", "ir", "dac", "cp", "loop"], sizes):
        lines.append(f"    {name} = ({', '.join(f'buf[{at + i}]' for i in range(size))},)")
        at += size
    lines += [f"    dt = buf[{at}]",
              "    for i in range(n_counts):",
              "        s, c, loop = chain(s, c, w, k, ir, dac, cp, loop, dt, counts[i])",
              *(f"        out[i * {_PER_STRETCH} + {j}] = s[{j}]" for j in range(12)),
              *(f"        out[i * {_PER_STRETCH} + {12 + j}] = c[{j}]" for j in range(4)),
              *(f"    out[n_counts * {_PER_STRETCH} + {j}] = loop[{j}]" for j in range(n_loop))]
    return "\n".join(lines)


def _object_code(ir: str, wrapper: str, symbol: str, pic: bool = False) -> bytes:
    """The object file of numba's function ``symbol`` from the LLVM IR of its ``cfunc``,
    for the architecture's base instruction set: for MCJIT, or (``pic``) for a shared
    library."""
    import llvmlite.binding as llvm
    module = llvm.parse_assembly(ir)
    # Keep numba's function itself, not the C wrapper around it: the wrapper's error path
    # (never taken) needs numba's runtime. Without the wrapper, dead-code elimination
    # leaves a module that calls nothing but the C math library.
    module.get_function(wrapper).linkage = "internal"
    machine = _target_machine(cpu="", features="", opt=3, reloc="pic" if pic else "default",
                              codemodel="default" if pic else "jitdefault")
    passes = llvm.create_new_module_pass_manager()
    passes.add_global_dead_code_eliminate_pass()
    passes.add_strip_dead_prototype_pass()
    passes.run(module, llvm.create_pass_builder(machine, llvm.create_pipeline_tuning_options()))
    functions = {f.name for f in module.functions if f.is_declaration and not f.name.startswith("llvm.")}
    outside = sorted((functions - _LIBM) | {g.name for g in module.global_variables if g.is_declaration})
    if outside or module.get_function(symbol).is_declaration:
        raise RuntimeError(f"the compiled kernel needs more than the C math library: {outside}")
    return machine.emit_object(module)


def _target_machine(**options):
    """llvmlite's target machine for this process's architecture, LLVM set up for it."""
    import llvmlite.binding as llvm
    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    return llvm.Target.from_default_triple().create_target_machine(**options)


def _map(path: Path):
    """The kernel's C function from the entry at ``path``; None if the entry is unusable."""
    global _loaded
    raw = path.read_bytes()
    if not raw.startswith(_MAGIC):
        return None
    head, _, obj = raw[len(_MAGIC):].partition(b"\n")
    header = json.loads(head)
    if (not isinstance(header, dict) or header.get("format") != FORMAT
            or header.get("sizes") != _sizes() or not isinstance(header.get("symbol"), str)):
        return None               # not an entry this code wrote
    # numba's own calling convention: a status (0: returned), then a pointer for the
    # result (None here) and one for exception details (unused: see the module docstring).
    ptr = ctypes.c_void_p
    signature = ctypes.CFUNCTYPE(ctypes.c_int32, ptr, ptr, ptr, ptr, ctypes.c_int64, ptr)
    shared = header.get("shared")
    if isinstance(shared, dict) and isinstance(shared.get("file"), str):
        library_path = path.with_name(shared["file"])
        try:
            ok = hashlib.sha256(library_path.read_bytes()).hexdigest() == shared.get("sha256")
        except OSError:
            ok = False
        if ok:                    # checked first: a damaged library could crash dlopen
            library = ctypes.CDLL(str(library_path))
            function = signature((header["symbol"], library))
            _loaded = (library, function)
            return function
    if header.get("sha256") != hashlib.sha256(obj).hexdigest():
        return None               # LLVM would crash on a damaged object: checked first
    import llvmlite.binding as llvm
    engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), _target_machine(codemodel="jitdefault"))
    engine.add_object_file(llvm.ObjectFileRef.from_data(obj))
    engine.finalize_object()
    address = engine.get_function_address(header["symbol"])
    if not address:
        return None
    function = signature(address)
    _loaded = (engine, function)
    return function


def load() -> tuple | None:
    """``(inner_steps, inner_segments)`` running the cached object, or None when there is
    no usable entry (none built, another kernel source, no llvmlite)."""
    path = entry_path()
    if path is None:
        return None
    try:
        function = _loaded[1] if _loaded is not None else _map(path)
    except (OSError, ValueError, RuntimeError):
        return None               # unreadable or unloadable: the other kernels serve
    if function is None:
        return None
    n_loop = _sizes()[7]
    zero = array("d", [0.0])
    scratch = array("d", [0.0, 0.0])      # the result and exception-details slots

    def inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts):
        # Buffers as arrays (a ctypes array built from 91 floats costs four times as much).
        n = len(counts)
        data = array("d", (*s, *c, *w, *k, *ir, *dac, *cp, *loop, dt))
        steps = array("q", counts)
        out = zero * (n * _PER_STRETCH + n_loop)
        slots = scratch.buffer_info()[0]   # (the closure keeps the array alive)
        status = function(slots, slots + 8, data.buffer_info()[0], steps.buffer_info()[0],
                          n, out.buffer_info()[0])
        values = out.tolist()
        if status or not math.isfinite(sum(values)):
            # Not a number somewhere (zero airspeed, say): the Python kernel says what.
            return kernel.inner_segments(s, c, w, k, ir, dac, cp, loop, dt, counts)
        ends = [(tuple(values[i:i + 12]), tuple(values[i + 12:i + _PER_STRETCH]))
                for i in range(0, n * _PER_STRETCH, _PER_STRETCH)]
        if not ends:
            return s, c, loop, ends
        return (*ends[-1], tuple(values[n * _PER_STRETCH:]), ends)

    def inner_steps(s, c, w, k, ir, dac, cp, loop, dt, n):
        s, c, loop, _ = inner_segments(s, c, w, k, ir, dac, cp, loop, dt, (n,))
        return s, c, loop

    inner_segments.__doc__ = kernel.inner_segments.__doc__
    inner_steps.__doc__ = kernel.inner_steps.__doc__
    return inner_steps, inner_segments


def main(argv: list[str] | None = None) -> int:
    """``python -m hil.dynamics.native [--force]``: build the cache entry for these kernels
    unless it is there already (``make`` runs this); 1 if it cannot be built."""
    import argparse
    parser = argparse.ArgumentParser(
        prog="python -m hil.dynamics.native",
        description="Build the airframe kernel's native code for this checkout (make runs this); "
                    "nothing to do when the entry for these kernels is there already.")
    parser.add_argument("--force", action="store_true", help="build it again even if it is there")
    args = parser.parse_args(argv)
    path = None if args.force else entry_path()
    if path is not None:
        print(f"compiled kernel: {path} (up to date)")
        return 0
    try:
        path = build()
    except (ImportError, OSError, RuntimeError, AttributeError) as exc:
        # (AttributeError: an llvmlite older than the pass manager this build uses.)
        print(f"hil.dynamics.native: no compiled kernel built ({exc}); runs use numba's "
              "or the Python kernel, with the same results", file=sys.stderr)
        return 1
    print(f"compiled kernel: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
