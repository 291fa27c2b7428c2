"""The native code of the compiled kernel (hil/dynamics/native.py): built here into a
cache of the test's own, loaded without numba, and bit for bit the Python kernel.

Every comparison is exact (==), as in test_kernel.py: the object is numba's machine code
for the same IEEE double operations in the same order.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hil.dynamics import jit, kernel, native
from tests.dynamics.test_kernel import COUNTS, SATURATED, TURN_CLIMB

pytest.importorskip("numba")
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module", params=["shared", "object"])
def cache(request, tmp_path_factory):
    """A cache directory holding an entry built for these kernels, in either form: with
    the shared library a C toolchain links (loaded with dlopen), or the object alone
    (mapped with llvmlite). The process loads it anew (not an entry ``make`` built)."""
    form = request.param
    if form == "shared" and native._linker() is None:
        pytest.skip("no C compiler to link the shared library with")
    root = tmp_path_factory.mktemp(f"xdg-{form}")
    user = root / "uav-hil-bench"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(native, "cache_dirs", lambda: [user])
        mp.setattr(native, "_loaded", None)
        if form == "object":
            mp.setattr(native, "_linker", lambda: None)
        path = native.build()
        if form == "shared" and not path.with_suffix(".so").is_file():
            pytest.skip("the C compiler here could not link a shared library")
        yield root, path, form


def loaded_form() -> str:
    """What the process runs the kernel from: "shared" (dlopen) or "object" (llvmlite)."""
    import ctypes
    return "shared" if isinstance(native._loaded[0], ctypes.CDLL) else "object"


@pytest.fixture()
def kernels(cache):
    loaded = native.load()
    assert loaded is not None
    assert loaded_form() == cache[2]
    return loaded


def test_the_entry_is_written_where_asked_and_named_after_its_key(cache):
    root, path, form = cache
    assert path.parent == root / "uav-hil-bench"
    assert path.name == f"kernel-{native._key()}.o"
    assert native.entry_path() == path
    assert path.read_bytes().startswith(native._MAGIC)
    assert path.with_suffix(".so").is_file() == (form == "shared")


@pytest.mark.parametrize("case, n", [(TURN_CLIMB, 6000), (SATURATED, 150), (TURN_CLIMB, 0)])
def test_native_steps_equal_python(kernels, case, n):
    steps, _ = kernels
    assert steps is not kernel.inner_steps
    assert steps(*case.kernel_args(n)) == kernel.inner_steps(*case.kernel_args(n))


@pytest.mark.parametrize("case", [TURN_CLIMB, SATURATED])
@pytest.mark.parametrize("counts", [COUNTS, [], [0, 5, 0]])
def test_native_segments_equal_python(kernels, case, counts):
    _, segments = kernels
    args = case.kernel_args(0)[:-1]
    steps = np.array(counts, dtype=np.int64)     # as World passes them
    assert segments(*args, steps) == kernel.inner_segments(*args, steps)


def test_zero_airspeed_raises_what_the_python_kernel_raises(kernels):
    # The object divides by zero the IEEE way; the call is then flown by the Python
    # kernel, which raises as every other kernel does.
    steps, _ = kernels
    args = list(TURN_CLIMB.kernel_args(3))
    args[0], args[2] = (0.0,) * 12, (0.0, 0.0, 0.0)    # at rest in still air
    with pytest.raises(ZeroDivisionError):
        kernel.inner_steps(*args)
    with pytest.raises(ZeroDivisionError):
        steps(*args)


def test_an_entry_for_other_kernels_is_not_used(cache, monkeypatch):
    # Editing any kernel changes the digest of their sources, so the name looked for.
    monkeypatch.setattr(jit, "_sources_digest", lambda functions: "an edited kernel")
    assert native.entry_path() is None
    assert native.load() is None


@pytest.mark.parametrize("damage", ["magic", "sizes", "format", "truncated", "header-list", "no-symbol",
                                    "shared-not-a-table"])
def test_a_damaged_or_foreign_entry_is_refused(cache, tmp_path, monkeypatch, damage):
    _, good, _ = cache
    raw = good.read_bytes()
    head, _, obj = raw[len(native._MAGIC):].partition(b"\n")
    header = json.loads(head)
    if damage == "magic":
        raw = b"something else\n" + raw[len(native._MAGIC):]
    elif damage == "truncated":
        raw = raw[:len(native._MAGIC) + len(head) + 1 + len(obj) // 3]
    elif damage == "header-list":
        raw = native._MAGIC + b"[1, 2]\n" + obj
    elif damage == "no-symbol":
        del header["symbol"]
        raw = native._MAGIC + json.dumps(header).encode() + b"\n" + obj
    elif damage == "shared-not-a-table":
        # and the object damaged too, so that nothing is left to load
        header["shared"], header["sha256"] = "kernel.so", "0" * 64
        raw = native._MAGIC + json.dumps(header).encode() + b"\n" + obj
    else:
        header["sizes" if damage == "sizes" else "format"] = [1] if damage == "sizes" else 99
        raw = native._MAGIC + json.dumps(header).encode() + b"\n" + obj
    (tmp_path / good.name).write_bytes(raw)
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path])
    monkeypatch.setattr(native, "_loaded", None)
    assert native.load() is None


def test_a_damaged_shared_library_falls_back_to_the_object(cache, tmp_path, monkeypatch):
    # dlopen of a damaged library could crash the process: its checksum is checked
    # first, and the object beside it is mapped instead, with the same bits.
    _, good, form = cache
    header = json.loads(good.read_bytes()[len(native._MAGIC):].partition(b"\n")[0])
    if form != "shared":
        assert "shared" not in header     # nothing to damage: the entry names no library
        return
    (tmp_path / good.name).write_bytes(good.read_bytes())
    library = good.with_suffix(".so").read_bytes()
    (tmp_path / good.with_suffix(".so").name).write_bytes(library[:-100] + b"\0" * 100)
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path])
    monkeypatch.setattr(native, "_loaded", None)
    steps, _ = native.load()
    assert loaded_form() == "object"
    assert steps(*TURN_CLIMB.kernel_args(300)) == kernel.inner_steps(*TURN_CLIMB.kernel_args(300))


def test_no_entry_leaves_numba_or_python(monkeypatch, tmp_path):
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path / "none"])
    assert native.entry_path() is None
    assert native.load() is None


def test_a_fresh_process_loads_it_without_numba(cache):
    # What a run gets: the entry loaded without numba (and, as a shared library, without
    # llvmlite's LLVM), and the kernel a flight of 5,000 steps picks is that one.
    root, _, form = cache
    code = f"""
import json, sys
from pathlib import Path
from hil.dynamics import jit, kernel, native
native.cache_dirs = lambda: [Path({str(root / "uav-hil-bench")!r})]   # not the one make built
from tests.dynamics.test_kernel import TURN_CLIMB
steps = jit.kernel_for({jit.NATIVE_MIN_STEPS})
same = steps(*TURN_CLIMB.kernel_args(2000)) == kernel.inner_steps(*TURN_CLIMB.kernel_args(2000))
print(json.dumps([jit.ACTIVE, "numba" in sys.modules, "llvmlite.binding" in sys.modules, same]))
"""
    env = dict(os.environ)
    env.pop("HIL_NO_JIT", None)
    env.pop("HIL_JIT", None)
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True,
                         text=True, timeout=120, check=True).stdout
    assert json.loads(out) == ["native", False, form == "object", True]


def test_the_command_builds_once_then_reports_the_entry(cache, monkeypatch, capsys):
    _, path, _ = cache
    assert native.main([]) == 0
    assert f"{path} (up to date)" in capsys.readouterr().out
    monkeypatch.setattr(native, "build", lambda: (_ for _ in ()).throw(OSError("read-only")))
    assert native.main(["--force"]) == 1
    assert "no compiled kernel built (read-only)" in capsys.readouterr().err


def test_the_build_refuses_code_that_calls_more_than_the_math_library():
    # The object is loaded with nothing but the process's C library to resolve against:
    # a call to anything else (numba's runtime, say) must stop the build, not the run.
    pytest.importorskip("llvmlite")
    ir = """
define i32 @kernel(double %x) {
  %a = call double @sin(double %x)
  %b = call double @CALLEE(double %a)
  ret i32 0
}
define i32 @wrapper() {
  %s = call i32 @kernel(double 1.0)
  ret i32 %s
}
declare double @sin(double)
declare double @CALLEE(double)
"""
    obj = native._object_code(ir.replace("CALLEE", "cos"), "wrapper", "kernel")
    assert obj[:4] == b"\x7fELF" or not sys.platform.startswith("linux")
    with pytest.raises(RuntimeError, match=r"more than the C math library: \['NRT_Free'\]"):
        native._object_code(ir.replace("CALLEE", "NRT_Free"), "wrapper", "kernel")


def test_a_failing_linker_leaves_the_object_alone(tmp_path, monkeypatch):
    # A toolchain that is there but cannot link: the entry is written without a
    # library, and llvmlite maps the object.
    monkeypatch.setattr(native, "cache_dirs", lambda: [tmp_path])
    monkeypatch.setattr(native, "_linker", lambda: ["false"])
    monkeypatch.setattr(native, "_loaded", None)
    path = native.build()
    assert not path.with_suffix(".so").exists()
    assert "shared" not in json.loads(path.read_bytes()[len(native._MAGIC):].partition(b"\n")[0])
    steps, _ = native.load()
    assert loaded_form() == "object"
    assert steps(*SATURATED.kernel_args(50)) == kernel.inner_steps(*SATURATED.kernel_args(50))


def test_the_command_refuses_what_it_does_not_know(capsys):
    with pytest.raises(SystemExit) as stop:
        native.main(["--bogus"])
    assert stop.value.code == 2
    assert "unrecognized arguments: --bogus" in capsys.readouterr().err
