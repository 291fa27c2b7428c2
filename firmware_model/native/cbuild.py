"""Building a user's MSP430 C firmware for the native board (docs/native-board.md).

The sources are compiled as they are, with only the shim's headers and flags: the
firmware's ``#include <msp430x14x.h>`` and C library headers are the shim's
(firmware_model/native/include, and the device header written from shim.py), the
preprocessed text is retyped to the target's widths (target_types.py), and gcc adds
the calls the board runs on (a block hook and a call before each volatile access).
The result is a shared library with the runtime (firmware_model/native/runtime),
loaded by the board process (``firmware-model serve --native DIR``).

Builds are cached by a hash of the preprocessed sources (so every header counts), the
flags, the shim and the compiler's version, as the airframe kernel's object is.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from firmware_model.native import shim
from firmware_model.native.target_types import Isr, TargetTypeError, rewrite

HERE = Path(__file__).resolve().parent
INCLUDE_DIR = HERE / "include"
RUNTIME_DIR = HERE / "runtime"
RUNTIME_SOURCES = ("hil_cpu.c", "hil_periph.c", "hil_events.c", "hil_libc.c", "hil_ubsan.c")
#: Bump when the layout of a build directory or the meaning of a flag changes.
BUILD_FORMAT = 2
OPT_LEVELS = ("O0", "O1", "O2")
LIBRARY = "libfirmware.so"

#: The target compiler's numeric model on the host (docs/native-board.md, "Numeric
#: model"): unsigned char, floating constants in single precision, no contraction of
#: a*b+c, no built-in knowledge of the C library (its functions are the target's).
TARGET_FLAGS = ("-funsigned-char", "-fsingle-precision-constant", "-ffp-contract=off", "-fno-builtin",
                "-fno-common", "-fdata-sections", "-fno-strict-aliasing")
#: What the board runs on: a call at each basic block, a call before each memory access
#: (volatile ones told apart), none at function entry.
HOOK_FLAGS = ("-fsanitize-coverage=trace-pc", "-fsanitize=thread", "--param=tsan-distinguish-volatile=1",
              "--param=tsan-instrument-func-entry-exit=0")
SANITIZE_FLAGS = ("-fsanitize=undefined,float-cast-overflow,float-divide-by-zero,bounds-strict",
                  "-fsanitize-recover=all", "-fno-sanitize=vptr")
#: Columns are left out of messages: after the shim's macros they would count in the
#: expanded text, not in the line as written.
WARNING_FLAGS = ("-Wall", "-Wno-main", "-Wno-format", "-Wno-unknown-pragmas", "-Wno-builtin-declaration-mismatch",
                 "-fno-show-column")
#: Macros of the target's compiler environment, after -undef removed the host's.
TARGET_MACROS = ("__MSP430__", "__MSP430F149__", "__HIL_NATIVE__", "__SIZEOF_INT__=2", "__SIZEOF_LONG__=4",
                 "__SIZEOF_DOUBLE__=4", "__SIZEOF_FLOAT__=4", "__SIZEOF_SHORT__=2", "__CHAR_UNSIGNED__",
                 "__INT_MAX__=32767", "__LONG_MAX__=2147483647L")

_LINKER_SCRIPT = """\
/* The firmware's statics in one range the runtime can restore at power-on and compare
 * for idle detection; gcov's counters kept apart (they outlive a power-on). */
SECTIONS
{
  hil_gcov : { *(.bss.__gcov0.* .data.rel.local.__gcov_.* .data.rel..LPBX* .data.rel.local..LPBX*) }
  hil_fw : {
    HIDDEN(__hil_fw_start = .);
    *fw_*.o(.data .data.* .bss .bss.* COMMON)
    HIDDEN(__hil_fw_end = .);
  }
}
INSERT BEFORE .data;
"""


class BuildError(Exception):
    """A firmware that cannot be built; ``str()`` is the message for the user."""


@dataclass(frozen=True)
class BuildOptions:
    """What to build and how.

    Attributes
    ----------
    sources : tuple of str
        C files of the firmware.
    include_dirs, defines : tuple of str
        ``-I DIR`` and ``-D NAME[=VALUE]`` as the user gives them.
    opt : str
        ``O0`` (the default, as IAR's debug build), ``O1`` or ``O2``.
    sanitize : bool
        UndefinedBehaviorSanitizer's checks, reported as findings.
    coverage : bool
        gcov line and branch coverage.
    cflags : tuple of str
        Further compiler flags (bench.toml ``board.cflags``).
    """

    sources: tuple[str, ...]
    include_dirs: tuple[str, ...] = ()
    defines: tuple[str, ...] = ()
    opt: str = "O0"
    sanitize: bool = False
    coverage: bool = False
    cflags: tuple[str, ...] = ()


@dataclass
class NativeBuild:
    """A built firmware: its directory holds ``libfirmware.so``, ``build.json``,
    ``symbols.txt`` and, with coverage, the ``.gcno`` notes."""

    directory: Path
    key: str
    options: BuildOptions
    isrs: list[Isr] = field(default_factory=list)
    warnings: str = ""

    @property
    def library(self) -> Path:
        return self.directory / LIBRARY

    @property
    def name(self) -> str:
        """What the board's hello calls this build: ``native-<first 12 of the hash>``."""
        return f"native-{self.key[:12]}"


def default_cache_dir() -> Path:
    """``$HIL_NATIVE_CACHE``, else ``$XDG_CACHE_HOME/hil/native``, else ``~/.cache/hil/native``."""
    if os.environ.get("HIL_NATIVE_CACHE"):
        return Path(os.environ["HIL_NATIVE_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hil" / "native"


def find_compiler() -> tuple[str, str]:
    """The C compiler to use (``$CC``, else gcc) and its version line.

    Raises
    ------
    BuildError
        No gcc 11 or newer on the machine.
    """
    cc = os.environ.get("CC") or "gcc"
    path = shutil.which(cc)
    if path is None:
        raise BuildError(f"no C compiler: the native board builds the firmware with gcc 11 or newer, and {cc!r} is "
                         "not on PATH (Debian/Ubuntu: apt-get install gcc; set CC to use another gcc)")
    try:
        out = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=30).stdout
        major = int(subprocess.run([path, "-dumpversion"], capture_output=True, text=True,
                                   timeout=30).stdout.split(".")[0])
    except (OSError, ValueError, subprocess.SubprocessError) as exc:
        raise BuildError(f"{cc}: cannot run the C compiler: {exc}")
    version = out.splitlines()[0] if out else cc
    if "clang" in out.lower() or major < 11:
        raise BuildError(f"{cc} is {version!r}: the native board needs gcc 11 or newer (its -fsanitize-coverage="
                         "trace-pc and --param tsan-distinguish-volatile); apt-get install gcc, or set CC")
    return path, version


def _runtime_digest() -> str:
    h = hashlib.sha256(str(BUILD_FORMAT).encode())
    for p in sorted(RUNTIME_DIR.iterdir()) + sorted(INCLUDE_DIR.iterdir()):
        h.update(p.name.encode() + b"\0" + p.read_bytes())
    h.update(shim.device_header().encode() + shim.runtime_header().encode())
    return h.hexdigest()


def _first_errors(stderr: str, limit: int = 5) -> str:
    """The compiler's first error lines (file:line:col: error: ...), with a word on
    names the shim does not have."""
    lines = [ln for ln in stderr.splitlines() if ": error:" in ln or ": fatal error:" in ln
             or "undefined reference" in ln]
    if not lines:
        lines = [ln for ln in stderr.splitlines() if ln.strip()][:limit]
    notes = []
    for ln in lines[:limit]:
        m = re.search(r"'([A-Z][A-Z0-9_]*)' undeclared", ln)
        if m and shim.vector_number(m.group(1)) is None:
            notes.append(f"  {m.group(1)} is not a register, bit or vector of the MSP430F149 (the shim's "
                         "msp430x14x.h has the F149's names, as TI's header spells them)")
        if "undefined reference to `main'" in ln:
            notes.append("  the firmware has no main(): the board starts there")
    return "\n".join([f"  {ln.strip()}" for ln in lines[:limit]] + notes)


#: The compiler's messages in plain ASCII (quotes a pattern can find).
_C_LOCALE = {**os.environ, "LC_ALL": "C"}


def _run(cmd: list[str], what: str, cwd: Path | None = None) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=_C_LOCALE)
    if proc.returncode != 0:
        raise BuildError(f"the firmware does not build ({what}):\n{_first_errors(proc.stderr + proc.stdout)}")
    return proc.stderr


def _preprocess(cc: str, options: BuildOptions, gen: Path, source: Path) -> bytes:
    cmd = [cc, "-E", "-undef", "-nostdinc", "-I", str(gen), "-isystem", str(INCLUDE_DIR)]
    cmd += [f"-D{m}" for m in TARGET_MACROS]
    for d in options.include_dirs:
        cmd += ["-I", str(Path(d).resolve())]
    cmd += [f"-D{d}" for d in options.defines]
    cmd += [str(source)]
    proc = subprocess.run(cmd, capture_output=True, env=_C_LOCALE)
    if proc.returncode != 0:
        raise BuildError(f"the firmware does not build (preprocessing {source}):\n"
                         f"{_first_errors(proc.stderr.decode('utf-8', 'replace'))}")
    return proc.stdout


def _vector_records(isrs: list[Isr], index: int) -> bytes:
    """C appended to a translation unit: one record per ISR in section hil_vectors."""
    # The section holds pointers (8 bytes, packed as an array); gcc may pad records.
    out = [b'\n# 1 "<native board: interrupt vectors>"\n']
    for k, isr in enumerate(isrs):
        name = f"{isr.function}:{shim.vector_name(isr.vector)}".encode()
        out.append(b"static const struct { unsigned short n; void (*f)(void); const char *name; } "
                   b"__hil_vec_%d_%d = { %d, %s, \"%s\" };\n" % (index, k, isr.vector, isr.function.encode(), name))
        out.append(b"static const void *__hil_vecp_%d_%d __attribute__((used, section(\"hil_vectors\"), aligned(8))) "
                   b"= &__hil_vec_%d_%d;\n" % (index, k, index, k))
    return b"".join(out)


def _check_vectors(isrs: list[Isr]) -> None:
    seen: dict[int, Isr] = {}
    for isr in isrs:
        if isr.vector in seen:
            first = seen[isr.vector]
            raise BuildError(f"{isr.file}:{isr.line}: {shim.vector_name(isr.vector)} has two interrupt service "
                             f"routines: {first.function} ({first.file}:{first.line}) and {isr.function}")
        seen[isr.vector] = isr


def build(options: BuildOptions, cache_dir: Path | None = None) -> NativeBuild:
    """Build (or find in the cache) the firmware ``options`` describes.

    Raises
    ------
    BuildError
        No compiler, a source that does not compile or link, an ISR for a vector the
        F149 lacks, two ISRs for one vector, no ``main``.
    """
    if options.opt not in OPT_LEVELS:
        raise BuildError(f"--opt {options.opt}: expected one of {', '.join(OPT_LEVELS)}")
    if not options.sources:
        raise BuildError("no firmware sources given: expected one or more C files")
    sources = []
    for s in options.sources:
        p = Path(s).resolve()
        if p.exists() and not p.is_file():
            raise BuildError(f"{s}: not a regular file: expected a C source file of the firmware")
        if not p.is_file():
            raise BuildError(f"{s}: no such firmware source file")
        sources.append(p)
    cc, version = find_compiler()
    cache = (cache_dir or default_cache_dir())
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError:
        cache = Path(tempfile.gettempdir()) / f"hil-native-{os.getuid()}"
        cache.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="build-", dir=cache))
    try:
        return _build_in(work, cache, cc, version, options, sources)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _compile_flags(options: BuildOptions) -> list[str]:
    flags = [f"-{options.opt}", "-g", "-fPIC", *TARGET_FLAGS, *HOOK_FLAGS, *WARNING_FLAGS]
    if options.sanitize:
        flags += SANITIZE_FLAGS
    if options.coverage:
        # Atomic counter updates are one call each, with no register kept across the
        # hook as a plain "load, add, store" keeps it: main's registers stay main's own,
        # and idle detection sees the same state at the same block again.
        flags += ["--coverage", "-fprofile-update=atomic"]
    return flags + list(options.cflags)


def _generated_headers(cache: Path) -> Path:
    """The headers written from shim.py, in a directory named by their content: its path
    is in the preprocessed text's line markers, and so in the build's key."""
    device, regs = shim.device_header(), shim.runtime_header()
    gen = cache / f"gen-{hashlib.sha256((device + regs).encode()).hexdigest()[:24]}"
    if not (gen / "msp430x14x.h").is_file() or not (gen / "hil_regs.h").is_file():
        tmp = Path(tempfile.mkdtemp(prefix="gen-", dir=cache))
        (tmp / "msp430x14x.h").write_text(device)
        (tmp / "hil_regs.h").write_text(regs)
        try:
            os.replace(tmp, gen)
        except OSError:             # another build wrote it meanwhile
            shutil.rmtree(tmp, ignore_errors=True)
    return gen


def _build_in(work: Path, cache: Path, cc: str, version: str, options: BuildOptions,
              sources: list[Path]) -> NativeBuild:
    gen = _generated_headers(cache)
    flags = _compile_flags(options)
    digest = hashlib.sha256(json.dumps([BUILD_FORMAT, version, flags, _runtime_digest()]).encode())
    units, isrs = [], []
    for k, source in enumerate(sources):
        try:
            text, found = rewrite(_preprocess(cc, options, gen, source), str(source))
        except TargetTypeError as exc:
            raise BuildError(str(exc))
        isrs += found
        units.append(text + _vector_records(found, k))
        digest.update(str(source).encode() + b"\0" + units[-1])
    _check_vectors(isrs)
    key = digest.hexdigest()
    final = cache / key
    if (final / "build.json").is_file() and (final / LIBRARY).is_file():
        return NativeBuild(final, key, options, isrs)
    out = work / "out"
    out.mkdir()
    warnings = []
    objects = []
    for k, text in enumerate(units):
        unit = out / f"fw_{k}.i"
        unit.write_bytes(text)
        obj = out / f"fw_{k}.o"
        warnings.append(_run([cc, "-c", "-x", "cpp-output", *flags, str(unit), "-o", str(obj)],
                             f"compiling {sources[k]}", cwd=out))
        objects.append(obj)
    _check_main(objects, sources)
    firmware_objects = list(objects)
    objects += _runtime_objects(cc, version, gen, cache, out)
    script = out / "hil_fw.ld"
    script.write_text(_LINKER_SCRIPT)
    link = [cc, "-shared", "-o", str(out / LIBRARY), *map(str, objects), f"-Wl,-T,{script}", "-Wl,-z,defs", "-lm"]
    if options.coverage:
        link.append("--coverage")
    warnings.append(_run(link, "linking"))
    _write_symbols(out, firmware_objects)
    meta = {"format": BUILD_FORMAT, "key": key, "name": f"native-{key[:12]}", "compiler": version,
            "flags": flags, "options": asdict(options), "sources": [str(s) for s in sources],
            "isrs": [asdict(i) for i in isrs], "object_dir": str(out)}
    (out / "build.json").write_text(json.dumps(meta, indent=2) + "\n")
    for p in out.glob("*.i"):
        p.unlink()
    try:
        os.replace(out, final)          # atomic: a concurrent build of the same key wins once
    except OSError:
        if not (final / "build.json").is_file():
            raise
    return NativeBuild(final, key, options, isrs, "".join(w for w in warnings if w))


def _check_main(objects: list[Path], sources: list[Path]) -> None:
    """Refuse a firmware without ``main``: the board starts there."""
    proc = subprocess.run(["nm", "--defined-only", *map(str, objects)], capture_output=True, text=True)
    if proc.returncode == 0 and not re.search(r"^[0-9a-f]+ T main$", proc.stdout, re.M):
        names = ", ".join(s.name for s in sources)
        raise BuildError(f"the firmware has no main() ({names}): the board starts there, as the MSP430's "
                         "C start-up code does")


def _runtime_objects(cc: str, version: str, gen: Path, cache: Path, out: Path) -> list[Path]:
    """The runtime's objects, compiled once per runtime, shim and compiler (kept in the
    cache beside the builds, copied into each build's link)."""
    key = hashlib.sha256(json.dumps([version, _runtime_digest()]).encode()).hexdigest()[:24]
    kept = cache / f"runtime-{key}"
    names = [f"hilrt_{name[:-2]}.o" for name in RUNTIME_SOURCES]
    if not all((kept / n).is_file() for n in names):
        tmp = Path(tempfile.mkdtemp(prefix="runtime-", dir=cache))
        for name, obj in zip(RUNTIME_SOURCES, names):
            _run([cc, "-c", "-O2", "-fPIC", "-g", "-Wall", "-I", str(gen), str(RUNTIME_DIR / name), "-o",
                  str(tmp / obj)], f"compiling the board's runtime {name}")
        try:
            os.replace(tmp, kept)
        except OSError:             # another build made it meanwhile
            shutil.rmtree(tmp, ignore_errors=True)
    for n in names:
        shutil.copy(kept / n, out / n)
    return [out / n for n in names]


def _text_symbols(path: Path) -> list[tuple[int, str]]:
    proc = subprocess.run(["nm", "--defined-only", "-n", str(path)], capture_output=True, text=True)
    rows = []
    for line in proc.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in ("t", "T"):
            rows.append((int(parts[0], 16), parts[2]))
    return rows


def _write_symbols(out: Path, firmware_objects: list[Path]) -> None:
    """``symbols.txt``: each function of the library (static ones too) by offset, ``fw``
    for the firmware's, ``rt`` for the runtime's."""
    firmware = {name for obj in firmware_objects for _, name in _text_symbols(obj)}
    rows = [f"{offset} {name} {'fw' if name in firmware else 'rt'}" for offset, name in _text_symbols(out / LIBRARY)]
    (out / "symbols.txt").write_text("\n".join(rows) + "\n")


def load_build(directory: str | Path) -> dict:
    """``build.json`` of a build directory, checked enough to run it.

    Raises
    ------
    BuildError
        Not a build directory of this format.
    """
    d = Path(directory)
    try:
        meta = json.loads((d / "build.json").read_text())
    except (OSError, ValueError) as exc:
        raise BuildError(f"{d}: not a native firmware build (build.json: {exc})")
    if meta.get("format") != BUILD_FORMAT or not (d / LIBRARY).is_file():
        raise BuildError(f"{d}: a native build of another format or without {LIBRARY}: build it again")
    return meta
