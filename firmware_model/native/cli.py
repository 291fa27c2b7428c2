"""``firmware-model native``: build a C firmware for the native board, compare builds.

``firmware-model native build SRC.c [...]`` prints the build directory that
``firmware-model serve --native`` and ``hil run --board native`` use;
``firmware-model native check SRC.c --nmea LOG`` builds at two optimisation levels,
plays the same NMEA log into both and says where their outputs part;
``firmware-model native headers DIR`` writes the shim's headers out (for an editor).
"""
from __future__ import annotations

import argparse
import io
import json
import os
import shutil
import sys
from pathlib import Path

from firmware_model.native.cbuild import OPT_LEVELS, BuildError, BuildOptions, build


def _add_build_options(p: argparse.ArgumentParser, with_opt: bool = True) -> None:
    p.add_argument("sources", metavar="SRC.c", nargs="+", help="the firmware's C files, as they are")
    p.add_argument("-I", dest="include_dirs", metavar="DIR", action="append", default=[],
                   help="a directory of the firmware's own headers (repeatable)")
    p.add_argument("-D", dest="defines", metavar="NAME[=VAL]", action="append", default=[],
                   help="a macro, as for the compiler (repeatable)")
    if with_opt:
        p.add_argument("--opt", choices=OPT_LEVELS, default="O0",
                       help="optimisation: O0 (the default, as IAR's debug build), O1 or O2")
    p.add_argument("--sanitize", action="store_true",
                   help="UndefinedBehaviorSanitizer's checks (bounds, float-cast-overflow, float-divide-by-zero, "
                        "...): each report is a finding (an io E line) with file and line")
    p.add_argument("--coverage", action="store_true", help="gcov line and branch coverage of each run")
    p.add_argument("--cflag", dest="cflags", metavar="FLAG", action="append", default=[],
                   help="a further compiler flag (repeatable)")


def _options(args: argparse.Namespace, opt: str | None = None) -> BuildOptions:
    return BuildOptions(tuple(args.sources), tuple(args.include_dirs), tuple(args.defines),
                        opt or args.opt, args.sanitize, args.coverage, tuple(args.cflags))


def _build(args: argparse.Namespace) -> int:
    try:
        result = build(_options(args))
    except BuildError as exc:
        print(f"firmware-model native build: {exc}", file=sys.stderr)
        return 2
    directory = result.directory
    if args.out:
        out = Path(args.out)
        if out.exists() and not (out / "build.json").is_file():
            print(f"firmware-model native build: -o {out}: exists and is not a native build directory",
                  file=sys.stderr)
            return 2
        try:
            shutil.rmtree(out, ignore_errors=True)
            shutil.copytree(directory, out)
        except OSError as exc:
            print(f"firmware-model native build: -o {out}: cannot write there: {exc.strerror or exc}", file=sys.stderr)
            return 2
        directory = out
    if result.warnings and not args.json:
        print(result.warnings, file=sys.stderr, end="")
    if args.json:
        print(json.dumps({"directory": str(directory), "name": result.name, "key": result.key,
                          "isrs": [vars(i) for i in result.isrs], "warnings": result.warnings}))
    else:
        print(directory)
    return 0


def replay_build(directory: Path, nmea: bytes, source: str) -> tuple[list[str], str]:
    """Play an NMEA log into a native build: its observable lines and its findings."""
    from firmware_model.native.board import NativeBoard
    from firmware_model.replay_nmea import replay_nmea
    out, err = io.StringIO(), io.StringIO()
    replay_nmea(nmea, out, err, source=source, board=NativeBoard(directory))
    return out.getvalue().splitlines(), err.getvalue()


#: Largest NMEA log ``check`` reads (an hour at 1 Hz is some 400 kB).
MAX_LOG_BYTES = 64 << 20


def _read_log(path: str) -> bytes:
    """The log's bytes; OSError for a file that is not a regular one or is too large."""
    with open(path, "rb") as handle:
        if not os.path.isfile(path):
            raise OSError("not a regular file: expected an NMEA log")
        data = handle.read(MAX_LOG_BYTES + 1)
    if len(data) > MAX_LOG_BYTES:
        raise OSError(f"larger than {MAX_LOG_BYTES >> 20} MiB: expected an NMEA log")
    return data


def _check(args: argparse.Namespace) -> int:
    from firmware_model.replay_nmea import NmeaLogError
    try:
        nmea = _read_log(args.nmea)
    except OSError as exc:
        print(f"firmware-model native check: {args.nmea}: cannot read the NMEA log: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    runs = {}
    for opt in (args.a, args.b):
        try:
            result = build(_options(args, opt))
        except BuildError as exc:
            print(f"firmware-model native check: -{opt}: {exc}", file=sys.stderr)
            return 2
        try:
            runs[opt] = replay_build(result.directory, nmea, args.nmea)
        except NmeaLogError as exc:
            print(f"firmware-model native check: {exc}", file=sys.stderr)
            return 2
    (lines_a, err_a), (lines_b, err_b) = runs[args.a], runs[args.b]
    summary = {opt: next((ln for ln in reversed(lines) if ln.startswith("# summary")), "")
               for opt, (lines, _) in runs.items()}
    for opt in (args.a, args.b):
        print(f"-{opt}: {summary[opt][2:]}")
    if lines_a == lines_b:
        print(f"-{args.a} and -{args.b} give the same {len(lines_a)} lines of output")
        return 0
    k = next((k for k, (x, y) in enumerate(zip(lines_a, lines_b)) if x != y), min(len(lines_a), len(lines_b)))
    burst = next((ln for ln in reversed(lines_a[:k]) if ln.startswith("# burst")), "# before the first burst")
    print(f"-{args.a} and -{args.b} part at output line {k + 1} ({burst[2:]}):")
    print(f"  -{args.a}: {lines_a[k] if k < len(lines_a) else '(nothing more)'}")
    print(f"  -{args.b}: {lines_b[k] if k < len(lines_b) else '(nothing more)'}")
    print("  a firmware whose behaviour depends on the optimiser often lacks a volatile on a variable that an "
          "interrupt changes and main() reads (docs/native-board.md)")
    return 1


def _headers(args: argparse.Namespace) -> int:
    from firmware_model.native import shim
    from firmware_model.native.cbuild import INCLUDE_DIR
    out = Path(args.dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        for p in INCLUDE_DIR.iterdir():
            shutil.copy(p, out / p.name)
        (out / "msp430x14x.h").write_text(shim.device_header())
    except OSError as exc:
        print(f"firmware-model native headers: {out}: cannot write there: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(out)
    return 0


def main(argv: list[str]) -> int:
    """``firmware-model native ...``; returns the exit status."""
    parser = argparse.ArgumentParser(prog="firmware-model native",
                                     description="Build and check a C firmware for the native board "
                                                 "(docs/native-board.md).")
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="compile a firmware as it is; prints the build directory")
    _add_build_options(b)
    b.add_argument("-o", dest="out", metavar="OUT", help="copy the build directory to OUT")
    b.add_argument("--json", action="store_true", help="print the build as JSON (directory, name, ISRs, warnings)")
    c = sub.add_parser("check", help="build at two optimisation levels, play one NMEA log into both, "
                                     "report where their outputs part (exit 1)")
    _add_build_options(c, with_opt=False)
    c.add_argument("--nmea", required=True, metavar="LOG",
                   help="an NMEA log to play (a run directory's gps.nmea will do)")
    c.add_argument("-a", default="O0", choices=OPT_LEVELS, help="first build (default O0)")
    c.add_argument("-b", default="O2", choices=OPT_LEVELS, help="second build (default O2)")
    h = sub.add_parser("headers", help="write the shim's headers (msp430x14x.h, in430.h, the C library's) to DIR")
    h.add_argument("dir", metavar="DIR")
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    return {"build": _build, "check": _check, "headers": _headers}[args.command](args)
