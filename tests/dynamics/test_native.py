"""The C kernel (hil/dynamics/kernel.c, built and loaded by hil/dynamics/native.py):
built here into a cache of the test's own, loaded without numba, and bit for bit the
Python kernel.

Every comparison is exact (==, or equal bit patterns where a value may be a NaN, any NaN
equal to any other), as in
test_kernel.py: kernel.c performs the same IEEE double operations in the same order with
the same C math library, compiled without contraction or reordering, so any difference at
all is a bug in kernel.c (or a compiler or flag that changed the arithmetic).
"""
import ast
import json
import math
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from hil.dynamics import jit, kernel, native
from tests.dynamics.test_kernel import COUNTS, SATURATED, TURN_CLIMB

REPO = Path(__file__).resolve().parents[2]

if native.compiler() is None:
    pytest.skip("no C compiler ($CC or cc) to build the kernel with", allow_module_level=True)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A cache directory holding a library built here for this source and compiler,
    loaded anew by the process (not the one ``make`` built)."""
    root = tmp_path_factory.mktemp("xdg")
    user = root / "uav-hil-bench"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(native, "cache_dirs", lambda: [user])
        mp.setattr(native, "_loaded", None)
        path = native.build()
        yield root, path


@pytest.fixture()
def kernels(cache):
    loaded = native.load()
    assert loaded is not None
    return loaded


def c_function():
    """The loaded library's C function, for calls that bypass the Python fallback."""
    assert native._loaded is not None
    return native._loaded[1]


def test_the_library_is_written_where_asked_and_named_after_its_key(cache):
    root, path = cache
    assert path.parent == root / "uav-hil-bench"
    assert path.name == f"kernel-{native._key(native.compiler())}.so"
    assert native.entry_path() == path
    assert path.read_bytes()[:4] == b"\x7fELF" or not sys.platform.startswith("linux")


@pytest.mark.parametrize("case, n", [(TURN_CLIMB, 6000), (SATURATED, 150), (TURN_CLIMB, 0)])
def test_c_steps_equal_python(kernels, case, n):
    steps, _ = kernels
    assert steps is not kernel.inner_steps
    # The C function itself, not the Python fallback, gave them: status 0, all finite.
    status, values = native.call(c_function(), *case.kernel_args(n)[:-1], (n,))
    assert status == 0 and all(map(math.isfinite, values))
    assert steps(*case.kernel_args(n)) == kernel.inner_steps(*case.kernel_args(n))


@pytest.mark.parametrize("case", [TURN_CLIMB, SATURATED])
@pytest.mark.parametrize("counts", [COUNTS, [], [0, 5, 0]])
def test_c_segments_equal_python(kernels, case, counts):
    _, segments = kernels
    args = case.kernel_args(0)[:-1]
    steps = np.array(counts, dtype=np.int64)     # as World passes them
    assert segments(*args, steps) == kernel.inner_segments(*args, steps)


def test_zero_airspeed_raises_what_the_python_kernel_raises(kernels):
    # kernel.c reports the zero divisor (status 1); the call is then flown by the Python
    # kernel, which raises as every other kernel does.
    steps, _ = kernels
    args = list(TURN_CLIMB.kernel_args(3))
    args[0], args[2] = (0.0,) * 12, (0.0, 0.0, 0.0)    # at rest in still air
    with pytest.raises(ZeroDivisionError):
        kernel.inner_steps(*args)
    assert native.call(c_function(), *args[:-1], (3,))[0] == 1
    with pytest.raises(ZeroDivisionError):
        steps(*args)


def _bits(result) -> list:
    """The doubles of a kernel result as bit patterns, every NaN as "nan": the sign and
    payload of a NaN are not even CPython's own to keep (its specialised float
    operations may take their operands the other way round)."""
    s, c, loop = result
    return [_bit(x) for x in (*s, *c, *loop)]


def _bit(x: float):
    return "nan" if math.isnan(x) else struct.pack("<d", x)


def _outcome(fn, args):
    try:
        return _bits(fn(*args))
    except (ZeroDivisionError, ValueError) as exc:
        return type(exc)


# Values of every kind a state, a control or a wind may take: near a flight's, far from
# it, zero, and a few non-finite ones.
_any = st.one_of(st.floats(-50.0, 50.0), st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf]),
                 st.floats(allow_nan=True, allow_infinity=True))
_near = st.floats(-0.5, 0.5)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(ds=st.lists(_near, min_size=12, max_size=12), odd=st.lists(st.tuples(st.integers(0, 20), _any), max_size=3),
       controls=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-0.5, 0.5), st.floats(0.0, 60.0)),
       wind=st.tuples(st.floats(-15.0, 15.0), st.floats(-15.0, 15.0), st.floats(-5.0, 5.0)),
       dac=st.tuples(*[st.floats(0.0, 3.3)] * 4), loop=st.tuples(*[st.floats(-1.0, 1.0)] * 4),
       n=st.integers(0, 40))
def test_random_flights_equal_python_bit_for_bit(kernels, ds, odd, controls, wind, dac, loop, n):
    # States about a trim, perturbed in every state; then up to three of the 19 state,
    # control and wind values replaced by anything (huge, zero, NaN, infinite). The C
    # kernel must give the Python kernel's bits, or raise what it raises.
    steps, _ = kernels
    base = TURN_CLIMB.kernel_args(n)
    s = [a + 20.0 * d if i < 3 else a + d * (10.0 if 6 <= i < 9 else 1.0) for i, (a, d) in enumerate(zip(base[0], ds))]
    values = [*s, *controls, *wind]
    for at, x in odd:
        if at < len(values):
            values[at] = x
    args = (tuple(values[:12]), tuple(values[12:16]), tuple(values[16:19]), base[3], base[4], dac,
            base[6], loop, base[8], n)
    want = _outcome(kernel.inner_steps, args)
    assert _outcome(steps, args) == want
    status, raw = native.call(c_function(), *args[:-1], (n,))
    kept = isinstance(want, list) and all(map(math.isfinite, raw))
    event("flown by C" if kept else "Python raised" if not isinstance(want, list) else "non-finite")
    if kept:
        # Where the C function's own output is kept (finite), it is the Python bits.
        assert status == 0
        assert [_bit(x) for x in raw] == want
    elif not isinstance(want, list):
        # Python raised: the C function reported it, or its output says so (non-finite).
        assert status == 1 or not all(map(math.isfinite, raw))


def test_random_finite_flights_are_flown_by_c(kernels):
    # The property above would hold trivially if every call fell back to Python. Here
    # 200 seeded flights about the trim, every state, control and wind perturbed: each
    # is flown by the C function itself (status 0, finite) and gives the Python bits.
    rng = np.random.default_rng(25)
    base = TURN_CLIMB.kernel_args(30)
    for _ in range(200):
        s = tuple(float(x) for x in np.asarray(base[0]) + rng.normal(0.0, 0.2, 12) * [20, 20, 20, 1, 1, 1, 5, 5, 5, 1, 1, 1])
        c = tuple(float(x) for x in np.asarray(base[1]) + rng.normal(0.0, 0.1, 4))
        w = tuple(float(x) for x in rng.normal(0.0, 5.0, 3))
        args = (s, c, w, *base[3:])
        status, raw = native.call(c_function(), *args[:-1], (30,))
        assert status == 0 and all(map(math.isfinite, raw))
        assert [_bit(x) for x in raw] == _bits(kernel.inner_steps(*args))


def test_an_edited_source_or_other_compiler_is_another_library(cache, tmp_path, monkeypatch):
    # The name looked for changes with kernel.c, the compiler (and its arguments) and
    # the flags: a library built for other ones is never used.
    edited = tmp_path / "kernel.c"
    edited.write_text(native.SOURCE.read_text() + "/* edited */\n")
    name = native._name()
    monkeypatch.setattr(native, "SOURCE", edited)
    assert native._name() != name and native.entry_path() is None and native.load() is None
    monkeypatch.undo()
    monkeypatch.setattr(native, "cache_dirs", lambda: [cache[0] / "uav-hil-bench"])
    monkeypatch.setenv("CC", f"{native.compiler()[0]} -g")
    assert native._name() != name and native.entry_path() is None
    monkeypatch.delenv("CC")
    monkeypatch.setattr(native, "CFLAGS", (*native.CFLAGS, "-ffast-math"))
    assert native._name() != name


def test_a_library_for_other_tuples_is_refused(tmp_path, monkeypatch):
    # A kernel.c written for another number of airframe parameters reports its layout;
    # the loader refuses it rather than read the wrong doubles.
    other = tmp_path / "kernel.c"
    other.write_text(native.SOURCE.read_text().replace("N_K = 43", "N_K = 44"))
    monkeypatch.setattr(native, "SOURCE", other)
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path / "cache"])
    monkeypatch.setattr(native, "_loaded", None)
    assert native.build().is_file()
    assert native.load() is None


def test_a_damaged_library_is_refused(cache, tmp_path, monkeypatch):
    _, good = cache
    (tmp_path / good.name).write_bytes(good.read_bytes()[:200])
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path])
    monkeypatch.setattr(native, "_loaded", None)
    assert native.entry_path() == tmp_path / good.name
    assert native.load() is None


def test_no_compiler_no_library_and_numba_or_python_flies(monkeypatch, tmp_path):
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.delenv("HIL_NO_JIT", raising=False)
    monkeypatch.delenv("HIL_JIT", raising=False)
    monkeypatch.setattr(jit, "_loaded", None)
    assert native.compiler() is None and native.entry_path() is None and native.load() is None
    with pytest.raises(RuntimeError, match=r"no C compiler \(\$CC or cc\)"):
        native.build()
    assert not jit.wants_compiled(jit.MIN_STEPS - 1) and jit.wants_compiled(jit.MIN_STEPS)
    active, steps, _ = jit._load()
    assert active in ("numba", "python")
    assert steps(*SATURATED.kernel_args(20)) == kernel.inner_steps(*SATURATED.kernel_args(20))


def test_a_failing_compiler_is_named_and_leaves_numba_or_python(monkeypatch, tmp_path):
    failing = tmp_path / "cc"
    failing.write_text("#!/bin/sh\necho 'cc1: fatal error: out of memory' >&2\nexit 4\n")
    failing.chmod(0o755)
    monkeypatch.setenv("CC", str(failing))
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path / "cache"])
    monkeypatch.delenv("HIL_NO_JIT", raising=False)
    with pytest.raises(RuntimeError, match=r"cc failed on kernel.c \(exit 4\): cc1: fatal error: out of memory"):
        native.build()
    assert jit._load()[0] in ("numba", "python")


def test_the_first_flight_that_wants_it_builds_it(monkeypatch, tmp_path):
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path / "cache"])
    monkeypatch.setattr(native, "_loaded", None)
    monkeypatch.delenv("HIL_NO_JIT", raising=False)
    assert native.entry_path() is None
    active, steps, _ = jit._load()
    assert active == "native" and native.entry_path() is not None
    assert steps(*TURN_CLIMB.kernel_args(500)) == kernel.inner_steps(*TURN_CLIMB.kernel_args(500))


def test_no_writable_cache_is_an_error_naming_the_directories(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("")
    monkeypatch.setattr(native, "cache_dirs", lambda: [blocked / "cache"])
    with pytest.raises(OSError, match=r"no writable cache directory for the compiled kernel: .*file/cache"):
        native.build()


def test_a_fresh_process_loads_it_without_numba(cache):
    # What a run gets: the library loaded without numba, and the kernel a flight of
    # NATIVE_MIN_STEPS steps picks is that one.
    root, _ = cache
    code = f"""
import json, sys
from pathlib import Path
from hil.dynamics import jit, kernel, native
native.cache_dirs = lambda: [Path({str(root / "uav-hil-bench")!r})]   # not the one make built
from tests.dynamics.test_kernel import TURN_CLIMB
steps = jit.kernel_for({jit.NATIVE_MIN_STEPS})
same = steps(*TURN_CLIMB.kernel_args(2000)) == kernel.inner_steps(*TURN_CLIMB.kernel_args(2000))
print(json.dumps([jit.ACTIVE, "numba" in sys.modules, "llvmlite" in sys.modules, same]))
"""
    env = dict(os.environ)
    env.pop("HIL_NO_JIT", None)
    env.pop("HIL_JIT", None)
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True,
                         text=True, timeout=120, check=True).stdout
    assert json.loads(out) == ["native", False, False, True]


def test_the_command_builds_once_then_reports_the_library(cache, monkeypatch, capsys):
    _, path = cache
    monkeypatch.setattr(native, "cache_dirs", lambda: [path.parent])
    assert native.main([]) == 0
    assert f"{path} (up to date)" in capsys.readouterr().out
    monkeypatch.setattr(native, "build", lambda: (_ for _ in ()).throw(OSError("read-only")))
    assert native.main(["--force"]) == 1
    assert "no compiled kernel built (read-only)" in capsys.readouterr().err


def test_the_command_refuses_what_it_does_not_know(capsys):
    with pytest.raises(SystemExit) as stop:
        native.main(["--bogus"])
    assert stop.value.code == 2
    assert "unrecognized arguments: --bogus" in capsys.readouterr().err


def test_no_import_cycle_between_the_loaders():
    # native (the C kernel) knows nothing of jit (which picks a kernel), at no level.
    tree = ast.parse(Path(native.__file__).read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {f"{n.module}.{a.name}" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
                 for a in n.names}
    assert not any("jit" in name or "numba" in name or "llvmlite" in name for name in imported)


def test_the_source_ships_with_the_package():
    # A non-editable install carries kernel.c (pyproject's package-data).
    import tomllib
    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "kernel.c" in data["hil.dynamics"]
    assert native.SOURCE.is_file()
