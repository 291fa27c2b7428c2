"""pytest plugin: the bench as fixtures, scenario files as a marker, figures in JUnit.

Installed with the package (entry point ``pytest11``: ``hil``), so a firmware
repository's tests use it with no conftest::

    @pytest.mark.hil_scenario("scenarios/*.toml")
    def test_flies_the_square(hil_result):
        assert hil_result.summary["waypoint_switches"]

Options (``pytest --help``, group ``hil``): ``--hil-config FILE``, ``--hil-board``, ``--hil-firmware``,
``--hil-uart0``, ``--hil-io``, ``--hil-baud``, ``--hil-set SECTION.KEY=VALUE``,
``--hil-out DIR``, ``--hil-keep failed|all|none``.

Fixtures: ``hil_config`` (the validated configuration), ``hil_run`` (a callable that
flies one scenario and returns a :class:`HilResult`), ``hil_result`` (the marked
scenario, flown once for the test), ``hil_scenario`` (the marked scenario file and its
overrides), ``hil_board`` (a session-scoped board for tests that talk to it directly).

How settings stack, last wins: the bench file (``--hil-config`` or ``config=``), the
scenario file, the marker's keywords, ``hil_run(set=...)``, ``--hil-set``, then the
board options. docs/ci.md has the whole story.
"""
from __future__ import annotations

import csv
import functools
import glob
import hashlib
import os
import re
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterable

import pytest

if TYPE_CHECKING:
    # hil is imported where used: loading the plugin into every pytest session stays cheap
    from hil.config import BenchConfig, Layer

KEEP_CHOICES = ("failed", "all", "none")
BOARD_CHOICES = ("emulated", "serial", "model", "native")
MARKER = "hil_scenario"
#: Longest run directory name; longer test ids are cut and given a hash of the whole.
MAX_DIR_NAME = 120

_SETTINGS = pytest.StashKey["_Settings"]()
_RUNS = pytest.StashKey[list]()
_FAILED = pytest.StashKey[bool]()


# ----------------------------------------------------------------------------- options


def pytest_addoption(parser):
    g = parser.getgroup("hil", "UAV HIL bench (hil.pytest_plugin, docs/ci.md)")
    g.addoption("--hil-config", metavar="FILE", default="bench.toml",
                help="Bench file the runs start from (default: bench.toml).")
    g.addoption("--hil-board", choices=BOARD_CHOICES, help="Override board.kind.")
    g.addoption("--hil-firmware", metavar="SRC.c", action="append", default=[],
                help="native: a C file of your firmware (repeatable); sets board.firmware (docs/native-board.md).")
    g.addoption("--hil-uart0", metavar="PORT", help="uart0 port or pyserial URL of a real board.")
    g.addoption("--hil-io", metavar="PORT", help="io port of a real board's bridge.")
    g.addoption("--hil-baud", metavar="N", type=int, help="uart0 baud rate.")
    g.addoption("--hil-set", metavar="SECTION.KEY=VALUE", action="append", default=[],
                help="Override one configuration value in every run (repeatable).")
    g.addoption("--hil-out", metavar="DIR", help="Where run directories go (default: runs/pytest).")
    g.addoption("--hil-keep", choices=KEEP_CHOICES, default="failed",
                help="Keep the run directories of failed tests (default), of all tests, or none.")


@dataclass
class _Settings:
    config_path: Path
    options: list          # the layers of --hil-set, then of the board options (hil.config.Layer)
    out_dir: Path
    keep: str
    worker: str
    problem: str = ""      # why the command line's layers could not be made, if so

    def load(self, base: Path | None = None, scenario: Path | None = None,
             layers: Iterable[Layer] = ()) -> BenchConfig:
        """The validated configuration; raises ``ConfigError`` naming the layer and key."""
        if self.problem:
            from hil.config import ConfigError
            raise ConfigError(self.problem)
        return load_scenario(base or self.config_path, scenario, [*layers, *self.options])

    @staticmethod
    def message(exc) -> str:
        """A configuration error as the plugin reports it; the layer (``--hil-set``, a
        board option, the marker, ``hil_run(set=...)``) names itself."""
        return f"hil: {exc}"


def _option_layers(o, invocation: Path) -> list[Layer]:
    """``--hil-set`` as typed, then the board options as values over it."""
    from hil.config import set_layer
    from hil.options import board_layers
    # Firmware paths as the user typed them, relative to where pytest was started.
    firmware = " ".join(shlex.quote(str(invocation / f)) for f in o.hil_firmware) or None
    return [set_layer(text, "--hil-set") for text in o.hil_set] + board_layers((
        ("board.kind", "--hil-board", o.hil_board), ("board.firmware", "--hil-firmware", firmware),
        ("board.uart0", "--hil-uart0", o.hil_uart0), ("board.io", "--hil-io", o.hil_io),
        ("board.baud", "--hil-baud", o.hil_baud)))


def _explicit(config) -> bool:
    o = config.option
    return bool(o.hil_set or o.hil_board or o.hil_firmware or o.hil_uart0 or o.hil_io or o.hil_baud
                or o.hil_config != "bench.toml")


def pytest_configure(config):
    config.addinivalue_line(
        "markers", f"{MARKER}(*files, check=True, **overrides): fly the test once per scenario file "
        "(globs allowed; overlaid on --hil-config); keyword overrides as section__key=value; a failed "
        "criterion fails the test unless check=False.")
    from hil.config import ConfigError
    o = config.option
    invocation = Path(config.invocation_params.dir)
    try:
        options, problem = _option_layers(o, invocation), ""
    except ConfigError as exc:      # a --hil-set that is not SECTION.KEY=VALUE
        options, problem = [], str(exc)
    worker = getattr(config, "workerinput", {}).get("workerid", "main")
    settings = _Settings(config_path=invocation / o.hil_config, options=options,
                         out_dir=invocation / (o.hil_out or os.path.join("runs", "pytest")),
                         keep=o.hil_keep, worker=worker, problem=problem)
    config.stash[_SETTINGS] = settings
    if o.hil_out:
        # An --hil-out that cannot hold run directories (a file, /proc/x) is a usage
        # error now, not a traceback in the first fixture that writes there.
        from hil.rundir import RunDirError, make_writable_dir
        try:
            make_writable_dir(settings.out_dir, "the --hil-out directory")
        except RunDirError as exc:
            raise pytest.UsageError(f"--hil-out {o.hil_out}: {exc}") from None
    config.pluginmanager.register(_KeptReport(), "hil-kept-report")
    if _explicit(config):
        # A bad --hil-set is the user's typo: say which key, before anything is collected.
        try:
            settings.load()
        except ConfigError as exc:
            raise pytest.UsageError(settings.message(exc)) from None


# ------------------------------------------------------------------ scenario files


def load_scenario(base: Path, scenario: Path | None, overrides: Iterable[str | Layer] = ()) -> BenchConfig:
    """``base`` with ``scenario`` laid over it, then ``overrides``; validated.

    A scenario file has the form of bench.toml and holds only what it changes.

    Raises
    ------
    hil.config.ConfigError
        Naming the layer (the scenario file, an option ...) and the key at fault.
    """
    from hil.config import load_config, read_layer
    layers = [read_layer(scenario, "scenario")] if scenario is not None else []
    return load_config(base, [*layers, *overrides])


@dataclass(frozen=True)
class ScenarioParam:
    """One parametrisation of ``@pytest.mark.hil_scenario``: a file and the layers of the
    marker's keywords (:class:`hil.config.Layer`)."""

    path: Path
    overrides: tuple = ()
    check: bool = True

    @property
    def id(self) -> str:
        return self.path.stem


def _marker_overrides(kwargs: dict) -> tuple[bool, tuple]:
    """(check, layers): ``section__key=value`` or ``**{"section.key": value}``, one layer each.

    Raises
    ------
    hil.config.ConfigError
        A keyword that is not ``section__key`` or a value with no TOML form.
    """
    from hil.config import ConfigError, value_layer
    kwargs = dict(kwargs)
    check = kwargs.pop("check", True)
    out = []
    for name, value in kwargs.items():
        key = name if "." in name else name.replace("__", ".", 1)
        label = f"@pytest.mark.{MARKER}({name}={value!r})"
        if key.count(".") != 1:
            raise ConfigError(f"{label}: expected section__key=value, e.g. wind__north_mps=3")
        out.append(value_layer("marker", label, key, value))
    return bool(check), tuple(out)


def _find(pattern: str, test_dir: Path, rootdir: Path) -> list[Path]:
    """Files matching ``pattern``, relative to the test file's directory, else rootdir."""
    if os.path.isabs(pattern):
        return sorted(Path(p) for p in glob.glob(pattern))
    for base in (test_dir, rootdir):
        found = sorted(Path(p) for p in glob.glob(str(base / pattern)))
        if found:
            return found
    return []


def pytest_generate_tests(metafunc):
    marks = list(metafunc.definition.iter_markers(MARKER))
    if not marks:
        return
    from hil.config import ConfigError
    settings = metafunc.config.stash[_SETTINGS]
    test_dir = Path(metafunc.definition.path).parent
    params = []
    for mark in marks:
        try:
            check, overrides = _marker_overrides(mark.kwargs)
        except ConfigError as exc:
            pytest.fail(settings.message(exc), pytrace=False)
        if not mark.args:
            pytest.fail(f"{MARKER}: name at least one scenario file", pytrace=False)
        for pattern in mark.args:
            files = _find(str(pattern), test_dir, Path(metafunc.config.rootpath))
            if not files:
                pytest.fail(f"{MARKER}: no scenario file {pattern} (looked in {test_dir} and "
                            f"{metafunc.config.rootpath})", pytrace=False)
            for path in files:
                try:   # every scenario is checked before anything flies
                    settings.load(scenario=path, layers=overrides)
                except ConfigError as exc:
                    pytest.fail(settings.message(exc), pytrace=False)
                params.append(ScenarioParam(path, overrides, check))
    metafunc.parametrize("hil_scenario", params, ids=[p.id for p in params], indirect=True)


# ---------------------------------------------------------------------------- results


def _cell(text: str):
    """An epochs.csv cell as the loop wrote it: None, bool, int, float or text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


@dataclass
class HilResult:
    """One run as a test sees it.

    Attributes
    ----------
    summary : dict
        ``summary.json``.
    run_dir : Path
        The run directory (removed after the test unless kept, see ``--hil-keep``).
    error : str or None
        A board or link failure.
    exit_code : int
        As ``hil run``: 0 passed, 1 a criterion failed, 3 board or link failure.
    config : the validated configuration of the run.
    scenario_file : Path or None
    """

    summary: dict
    run_dir: Path
    error: str | None
    exit_code: int
    config: BenchConfig
    scenario_file: Path | None = None

    @property
    def criteria(self) -> list[dict]:
        """``{name, value, limit, passed}`` per ``[criteria]`` limit."""
        return list(self.summary.get("criteria") or [])

    @property
    def failed_criteria(self) -> list[dict]:
        return [c for c in self.criteria if not c.get("passed")]

    @property
    def findings(self) -> list[dict]:
        """Firmware findings: ``{t_s, kind, where, count, last_t_s}``."""
        return list(self.summary.get("firmware_findings") or [])

    @property
    def passed(self) -> bool:
        return self.exit_code == 0

    @functools.cached_property
    def epochs(self) -> list[dict]:
        """The rows of ``epochs.csv`` (one per GPS epoch), values typed."""
        with open(self.run_dir / "epochs.csv", newline="") as fh:
            return [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(fh)]

    @functools.cached_property
    def telemetry(self) -> list:
        """The telemetry records decoded from ``uart0-tx.bin`` (:class:`hil.telemetry.Record`)."""
        return [item for item in self._decoded if item.kind == "record"]

    @functools.cached_property
    def calibrations(self) -> list:
        """The start-up calibration packets decoded from ``uart0-tx.bin``."""
        return [item for item in self._decoded if item.kind == "calibration"]

    @functools.cached_property
    def _decoded(self) -> list:
        from hil.compose import firmware_build
        from hil.telemetry import TelemetryDecoder
        decoder = TelemetryDecoder(framing=firmware_build(self.config)["framing"])
        items = decoder.feed((self.run_dir / "uart0-tx.bin").read_bytes())
        return items + decoder.flush()

    def failure_message(self) -> str:
        """What a failed test says: the scenario, each criterion with value and limit, the
        board failure if any."""
        from hil.report.format import failed_criteria_message, status
        from hil.compose import run_settings
        name = self.summary.get("scenario") or run_settings(self.config)["scenario"]
        where = f" ({self.scenario_file})" if self.scenario_file else ""
        lines = [f"scenario {name}{where}: {status(self.summary, self.error)}"]
        if self.error:
            lines.append(f"board or link failure: {self.error}")
        criteria = failed_criteria_message(self.summary)
        if criteria:
            lines.append(criteria)
        return "\n".join(lines)

    def assert_passed(self) -> None:
        """Fail the calling test with :meth:`failure_message` unless every criterion passed."""
        if not self.passed:
            pytest.fail(self.failure_message(), pytrace=False)


# --------------------------------------------------------------------------- fixtures


def _dir_name(nodeid: str, n: int) -> str:
    name = nodeid.replace("::", "-").replace("/", "-").replace(".py-", "-")
    name = re.sub(r"[^A-Za-z0-9._=-]+", "_", name).strip("_.-") or "run"
    if len(name) > MAX_DIR_NAME:
        name = name[:MAX_DIR_NAME - 13] + "-" + hashlib.sha256(nodeid.encode()).hexdigest()[:12]
    return name if n == 1 else f"{name}-{n}"


class HilRunner:
    """The ``hil_run`` fixture: ``hil_run(set={...}, config=PATH, scenario=PATH)``."""

    def __init__(self, request):
        self._request = request
        self._settings: _Settings = request.config.stash[_SETTINGS]
        node = request.node
        self._marked = getattr(node, "callspec", None) and node.callspec.params.get("hil_scenario")

    def _path(self, path) -> Path:
        path = Path(path)
        if path.is_absolute():
            return path
        for base in (Path(self._request.node.path).parent, Path(self._request.config.invocation_params.dir),
                     Path(self._request.config.rootpath)):
            if (base / path).exists():
                return base / path
        return Path(self._request.config.invocation_params.dir) / path

    def __call__(self, set=None, config=None, scenario=None) -> HilResult:
        """Fly one scenario and return its result (a failed criterion does not raise).

        Parameters
        ----------
        set : dict or list of str, optional
            ``{"wind.north_mps": 3}`` or ``["wind.north_mps=3"]``.
        config : path, optional
            The bench file (default ``--hil-config``).
        scenario : path, optional
            A scenario file laid over it (default: the marked scenario, if any).
        """
        from hil.config import ConfigError, set_layer, value_layer
        from hil.runner import run_bench
        marked = self._marked
        if scenario is None and marked:
            scenario_path, overrides = marked.path, list(marked.overrides)
        else:
            scenario_path, overrides = (self._path(scenario) if scenario else None), []
        base = self._path(config) if config else None
        try:
            if isinstance(set, dict):
                overrides += [value_layer("call", f"hil_run(set={{{k!r}: {v!r}}})", k, v) for k, v in set.items()]
            elif set:
                overrides += [set_layer(text, "hil_run(set=...)", "call") for text in set]
            cfg = self._settings.load(base, scenario_path, overrides)
        except ConfigError as exc:
            pytest.fail(self._settings.message(exc), pytrace=False)
        item = self._request.node
        runs = item.stash.setdefault(_RUNS, [])
        run_dir = self._settings.out_dir / _dir_name(item.nodeid, len(runs) + 1)
        if run_dir.exists():   # left by an earlier session: not this run's
            shutil.rmtree(run_dir)
        run = run_bench(cfg, run_dir, progress="none")
        result = HilResult(run.summary, run_dir, run.error, run.exit_code, cfg, scenario_path)
        runs.append(result)
        if scenario_path is not None:
            _note_scenario(run_dir, scenario_path)
        from hil.report.properties import read_identity, run_properties
        prefix = "" if len(runs) == 1 else f"run{len(runs)}."
        for key, value in run_properties(read_identity(run_dir), result.summary):
            item.user_properties.append((prefix + key, value))
        return result


def _note_scenario(run_dir: Path, scenario: Path) -> None:
    """Name the scenario file in properties.json and report.html."""
    from hil.report.html import write_report
    from hil.report.properties import read_identity, write_identity
    identity = read_identity(run_dir)
    if identity:
        write_identity(run_dir, identity | {"scenario_file": str(scenario)})
        write_report(run_dir)


@pytest.fixture(scope="session")
def hil_config(request):
    """The validated configuration: ``--hil-config`` with ``--hil-set`` and the board options."""
    from hil.config import ConfigError
    settings = request.config.stash[_SETTINGS]
    try:
        return settings.load()
    except ConfigError as exc:
        pytest.fail(settings.message(exc), pytrace=False)


@pytest.fixture
def hil_run(request):
    """A callable flying one scenario: ``hil_run(set={...}, config=PATH, scenario=PATH)``
    returns a :class:`HilResult`; each run's figures go to the JUnit report."""
    return HilRunner(request)


@pytest.fixture
def hil_scenario(request):
    """The marked scenario of this test (:class:`ScenarioParam`), or None."""
    return getattr(request, "param", None)


@pytest.fixture
def hil_result(hil_run):
    """The marked scenario (or ``--hil-config`` without a marker), flown once."""
    return hil_run()


@pytest.fixture(autouse=True)
def _hil_marked_run(request, hil_scenario):
    # A marked test flies its scenario even when it asks for no hil fixture.
    if hil_scenario is not None:
        request.getfixturevalue("hil_result")


@pytest.fixture(scope="session")
def hil_board(hil_config, request):
    """The board of ``hil_config``, started (emulated) or opened (serial) once per
    session and per xdist worker, for tests that talk to it directly: ``send_uart0``,
    ``send_io_lines``, ``collect`` (:class:`hil.boards.BoardHandle`). Its io lines go to
    ``<hil-out>/board-<worker>/io.log``."""
    from hil.boards import BoardFailure
    from hil.link import LinkError
    from hil.runner import start_board
    settings = request.config.stash[_SETTINGS]
    board_dir = settings.out_dir / f"board-{settings.worker}"
    board_dir.mkdir(parents=True, exist_ok=True)
    with open(board_dir / "io.log", "w") as log:
        def io_log(direction, lines):
            for text in lines if isinstance(lines, list) else [lines]:
                if isinstance(text, bytes):
                    text = text.decode("ascii", "replace").rstrip("\n")
                log.write(f"{direction} {text}\n")
        try:
            board = start_board(hil_config, board_dir, io_log)
        except (BoardFailure, LinkError) as exc:
            pytest.fail(f"hil: the board did not start: {exc}", pytrace=False)
        try:
            yield board
        finally:
            board.close()


# ------------------------------------------------------------------------------ hooks


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    result = yield
    param = getattr(item, "callspec", None) and item.callspec.params.get("hil_scenario")
    if param and param.check:
        for run in item.stash.get(_RUNS, []):
            if run.scenario_file == param.path and not run.passed:
                settings = item.config.stash[_SETTINGS]
                kept = "" if settings.keep == "none" else f"\nrun directory: {run.run_dir}"
                pytest.fail(run.failure_message() + kept, pytrace=False)
    return result


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    runs = item.stash.get(_RUNS, None)
    if not runs:
        return report
    settings = item.config.stash[_SETTINGS]
    if report.failed:
        item.stash[_FAILED] = True
    keep = settings.keep == "all" or (settings.keep == "failed" and item.stash.get(_FAILED, False))
    if report.when == "call" and report.failed and keep:
        report.sections.append(("hil run directories", "\n".join(str(r.run_dir) for r in runs)))
    if report.when == "teardown":
        for n, run in enumerate(runs, 1):
            if keep:
                report.user_properties.append(("run_dir" if n == 1 else f"run{n}.run_dir", str(run.run_dir)))
            else:
                shutil.rmtree(run.run_dir, ignore_errors=True)
    return report


class _KeptReport:
    """Collects the kept run directories from the reports (on the controller too, under
    xdist) and lists them at the end of the session."""

    def __init__(self):
        self.kept: list[tuple[str, str]] = []

    def pytest_runtest_logreport(self, report):
        if report.when == "teardown":
            self.kept += [(report.nodeid, str(v)) for k, v in report.user_properties
                          if k == "run_dir" or k.endswith(".run_dir")]

    def pytest_terminal_summary(self, terminalreporter):
        if self.kept:
            terminalreporter.section("hil run directories kept")
            for nodeid, run_dir in self.kept:
                terminalreporter.line(f"{nodeid}: {run_dir}")
