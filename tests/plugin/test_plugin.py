"""The pytest plugin run as a firmware repository runs it: example test files in a
fresh directory with bench.toml and scenario files, through pytest's ``pytester``.

Every scenario is 20 s or less: enough for the first waypoint switch (0.8 x 400 m of the
first leg at 27.88 m/s = 11.5 s, so at the 12 s fix), too short for the second.
"""
import hashlib
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

# pytester runs the example files in this process and forgets the modules they import
# afterwards; numpy cannot be imported twice in one process, so the bench is imported here.
import hil.report.html  # noqa: F401
import hil.report.plots  # noqa: F401
import hil.runner  # noqa: F401
import hil.telemetry  # noqa: F401

REPO = Path(__file__).resolve().parents[2]

CALM = """
[scenario]
name = "calm"
duration_s = 20.0
[criteria]
min_waypoint_switches = 1
[output]
plots = false
"""

# After the switch at 12 s the aircraft turns 90 deg at 27.88 m/s and at most 45 deg of
# bank: a radius of v^2 / (g tan 45 deg) = 79 m, so it cannot stay within 1 m RMS of the
# path.
STRICT = """
[scenario]
name = "strict"
duration_s = 20.0
[criteria]
min_waypoint_switches = 1
cross_track_rms_max_m = 1.0
[output]
plots = false
"""

MARKED = """
import pytest

@pytest.mark.hil_scenario("scenarios/*.toml")
def test_square(hil_result):
    assert hil_result.summary["epochs"] == 20
"""


@pytest.fixture
def repo(pytester):
    """A firmware repository: bench.toml, two scenario files."""
    pytester.path.joinpath("bench.toml").write_text((REPO / "bench.toml").read_text())
    scenarios = pytester.mkdir("scenarios")
    scenarios.joinpath("calm.toml").write_text(CALM)
    scenarios.joinpath("strict.toml").write_text(STRICT)
    return pytester


def run_dirs(pytester):
    out = pytester.path / "runs" / "pytest"
    return sorted(p.name for p in out.iterdir()) if out.is_dir() else []


def junit_cases(path):
    return {c.get("name"): c for c in ET.parse(path).iter("testcase")}


def properties(case):
    return {p.get("name"): p.get("value") for p in case.iter("property")}


def test_marker_parametrises_and_a_failed_criterion_fails_the_test(repo):
    repo.makepyfile(test_fw=MARKED)
    result = repo.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines([
        "*test_square?strict?*",
        "scenario strict (*strict.toml): FAILED",
        "?FAIL? cross_track_rms_max_m: *.?? m (limit <= 1.00 m)",
        "?pass? min_waypoint_switches: 1 (limit >= 1)",
        "run directory: *runs/pytest/test_fw-test_square_strict",
    ])
    # The failed test's run directory is kept (and listed at the end); the passed one is not.
    assert run_dirs(repo) == ["test_fw-test_square_strict"]
    kept = repo.path / "runs" / "pytest" / "test_fw-test_square_strict"
    assert json.loads((kept / "summary.json").read_text())["scenario"] == "strict"
    assert json.loads((kept / "properties.json").read_text())["scenario_file"].endswith("strict.toml")
    result.stdout.fnmatch_lines(["*hil run directories kept*", f"test_fw.py::test_square[[]strict[]]: {kept}"])


def test_a_marked_test_flies_even_without_a_fixture(repo):
    repo.makepyfile(test_fw="""
        import pytest

        @pytest.mark.hil_scenario("scenarios/strict.toml")
        def test_nothing_asked():
            pass

        @pytest.mark.hil_scenario("scenarios/strict.toml", check=False)
        def test_unchecked(hil_result):
            assert not hil_result.passed
            assert [c["name"] for c in hil_result.failed_criteria] == ["cross_track_rms_max_m"]
    """)
    result = repo.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*test_nothing_asked*", "?FAIL? cross_track_rms_max_m: *"])


def test_marker_keyword_overrides(repo):
    repo.makepyfile(test_fw="""
        import pytest

        @pytest.mark.hil_scenario("scenarios/calm.toml", scenario__duration_s=5,
                                  **{"criteria.min_waypoint_switches": False, "scenario.seed": 3})
        def test_short(hil_result, hil_scenario):
            assert hil_result.summary["epochs"] == 5
            assert hil_result.config.scenario.seed == 3
            assert hil_scenario.path.name == "calm.toml"
    """)
    repo.runpytest("-p", "no:cacheprovider").assert_outcomes(passed=1)


def test_properties_in_the_junit_xml(repo):
    repo.makepyfile(test_fw=MARKED)
    result = repo.runpytest("-p", "no:cacheprovider", "--junit-xml=junit.xml", "--hil-keep=all",
                            "--hil-set", "scenario.seed=4")
    result.assert_outcomes(passed=1, failed=1)
    cases = junit_cases(repo.path / "junit.xml")
    calm, strict = properties(cases["test_square[calm]"]), properties(cases["test_square[strict]"])
    run_dir = repo.path / "runs" / "pytest" / "test_fw-test_square_calm"
    assert calm["run_dir"] == str(run_dir)
    assert calm["uart0_tx_sha256"] == hashlib.sha256((run_dir / "uart0-tx.bin").read_bytes()).hexdigest()
    assert calm["scenario"] == "calm" and calm["scenario_file"].endswith("calm.toml")
    assert calm["seed"] == "4"          # --hil-set reaches every run
    assert calm["firmware_build"].startswith("emulated-")
    assert calm["waypoint_switches"] == "1" and calm["waypoint_switch_times"] == "12 s"
    assert calm["cross_track_rms_m"].endswith(" m") and calm["firmware_findings"] == "0"
    assert strict["cross_track_rms_m"] == calm["cross_track_rms_m"]   # the same flight, judged differently
    message = cases["test_square[strict]"].find("failure").get("message")
    assert "cross_track_rms_max_m: " + strict["cross_track_rms_m"] + " (limit <= 1.00 m)" in message


@pytest.mark.parametrize("keep, kept", [("none", []), ("all", ["test_fw-test_square_calm",
                                                               "test_fw-test_square_strict"])])
def test_keep(repo, keep, kept):
    repo.makepyfile(test_fw=MARKED)
    repo.runpytest("-p", "no:cacheprovider", f"--hil-keep={keep}").assert_outcomes(passed=1, failed=1)
    assert run_dirs(repo) == kept


def test_hil_run_returns_rows_records_and_findings(repo):
    repo.makepyfile(test_fw="""
        def test_two_runs(hil_run):
            a = hil_run(set={"scenario.duration_s": 6, "criteria.min_waypoint_switches": False})
            b = hil_run(set=["scenario.duration_s=4", "criteria.min_waypoint_switches=false"],
                        scenario="scenarios/calm.toml")
            assert a.passed and b.passed, a.failure_message()
            assert [r["t_s"] for r in a.epochs] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
            assert a.epochs[0]["fix_sent"] == 1 and isinstance(a.epochs[0]["gps_lat_deg"], float)
            # One record per fix (the firmware answers each VTG), the first with a position.
            assert len(a.telemetry) == a.summary["telemetry_records"] == 6
            assert abs(a.telemetry[-1].lat_deg - 33.5647) < 0.01
            assert len(a.calibrations) == 1 and a.findings == []
            assert {c["name"] for c in a.criteria} >= {"cross_track_rms_max_m"}
            assert b.summary["scenario"] == "calm" and b.summary["epochs"] == 4
            assert a.run_dir != b.run_dir and a.run_dir.is_dir()
    """)
    result = repo.runpytest("-p", "no:cacheprovider", "--junit-xml=junit.xml")
    result.assert_outcomes(passed=1)
    props = properties(junit_cases(repo.path / "junit.xml")["test_two_runs"])
    assert props["scenario"] == "thesis-hil-square" and props["run2.scenario"] == "calm"
    assert run_dirs(repo) == []          # passed: not kept


def test_hil_config_and_board_options(repo):
    repo.makepyfile(test_fw="""
        def test_config(hil_config):
            assert hil_config.scenario.seed == 9
            assert hil_config.board.kind == "serial" and hil_config.board.uart0 == "loop://"
            assert hil_config.board.baud == 4800
    """)
    repo.runpytest("-p", "no:cacheprovider", "--hil-set", "scenario.seed=9", "--hil-board", "serial",
                   "--hil-uart0", "loop://", "--hil-baud", "4800").assert_outcomes(passed=1)


def test_hil_board_model_is_passed_through(repo):
    repo.makepyfile(test_fw="def test_kind(hil_config):\n    assert hil_config.board.kind == 'model'\n")
    result = repo.runpytest("-p", "no:cacheprovider", "--hil-board", "model")
    # Accepted where the configuration knows the model board; otherwise the configuration's
    # own refusal, naming the key, shows it did reach board.kind.
    if result.ret == pytest.ExitCode.USAGE_ERROR:
        result.stderr.fnmatch_lines(["ERROR: hil: *bench.toml, --hil-board model: [[]board[]] kind: *"])
    else:
        result.assert_outcomes(passed=1)


def test_session_board(repo):
    repo.makepyfile(test_fw="""
        seen = []

        def test_first(hil_board):
            seen.append(hil_board)
            assert hil_board.lockstep and hil_board.hello.lockstep

        def test_second(hil_board):
            assert seen == [hil_board]       # one board for the session
    """)
    repo.runpytest("-p", "no:cacheprovider").assert_outcomes(passed=2)
    assert (repo.path / "runs" / "pytest" / "board-main" / "io.log").read_text().startswith("< H ")


# What the message says after the key is the configuration's business; here, that the
# option as typed and the key are named.
@pytest.mark.parametrize("option, key", [
    ("wind.nort_mps=3", "--hil-set wind.nort_mps=3: [wind] nort_mps: unknown key"),
    ("scenario.duration_s=-1", "--hil-set scenario.duration_s=-1: [scenario] duration_s: expected"),
    ("nodot", "--hil-set nodot: expected SECTION.KEY=VALUE"),
])
def test_a_bad_hil_set_is_a_usage_error(repo, option, key):
    repo.makepyfile(test_fw=MARKED)
    result = repo.runpytest("-p", "no:cacheprovider", "--hil-set", option)
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    assert key in result.stderr.str()
    assert "Traceback" not in result.stderr.str() + result.stdout.str()
    assert run_dirs(repo) == []


def test_a_bad_scenario_file_is_named_at_collection(repo):
    repo.path.joinpath("scenarios", "typo.toml").write_text("[wind]\neast_mpps = 3.0\n")
    repo.makepyfile(test_fw=MARKED)
    result = repo.runpytest("-p", "no:cacheprovider")
    assert result.ret == pytest.ExitCode.INTERRUPTED    # a collection error stops the session
    result.stdout.fnmatch_lines(["*typo.toml: [[]wind[]] east_mpps: unknown key (did you mean \"east_mps\"?)*"])
    assert "Traceback" not in result.stdout.str()
    assert run_dirs(repo) == []          # nothing flew


def test_a_missing_scenario_file_is_named(repo):
    repo.makepyfile(test_fw="""
        import pytest

        @pytest.mark.hil_scenario("scenarios/nope.toml")
        def test_x():
            pass
    """)
    result = repo.runpytest("-p", "no:cacheprovider")
    result.stdout.fnmatch_lines(["*hil_scenario: no scenario file scenarios/nope.toml*"])


def test_xdist_workers_have_their_own_runs_and_boards(repo, monkeypatch):
    pytest.importorskip("xdist")
    # Each worker is a new interpreter: the plain-Python airframe spares it the compile.
    monkeypatch.setenv("HIL_NO_JIT", "1")
    repo.makepyfile(test_fw=MARKED + """

def test_direct(hil_run):
    assert hil_run(scenario="scenarios/calm.toml").passed
""")
    result = repo.runpytest("-p", "no:cacheprovider", "-n", "2", "--hil-keep=all", "--junit-xml=junit.xml")
    result.assert_outcomes(passed=2, failed=1)
    dirs = run_dirs(repo)
    assert dirs == ["test_fw-test_direct", "test_fw-test_square_calm", "test_fw-test_square_strict"]
    pids = {json.loads((repo.path / "runs" / "pytest" / d / "summary.json").read_text())["board"]["pid"]
            for d in dirs}
    assert len(pids) == 3                # one emulated board process per run
    # Properties travel from the workers into the one JUnit file.
    cases = junit_cases(repo.path / "junit.xml")
    assert properties(cases["test_square[strict]"])["scenario"] == "strict"


@pytest.mark.parametrize("out, problem", [("@FILE@", "is a file, not a directory"),
                                          ("@FILE@/runs", "cannot be made: @FILE@ is a file"),
                                          ("/proc/x", "cannot create the --hil-out directory")])
def test_an_hil_out_that_cannot_hold_runs_is_a_usage_error(repo, out, problem):
    """Before: tracebacks inside the fixtures, once per test (issue 29, defect 11)."""
    taken = repo.path / "taken"
    taken.write_text("not a directory")
    out, problem = out.replace("@FILE@", str(taken)), problem.replace("@FILE@", str(taken))
    repo.makepyfile(test_fw=MARKED)
    result = repo.runpytest("-p", "no:cacheprovider", f"--hil-out={out}")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    assert f"--hil-out {out}: {out}: {problem}" in result.stderr.str()
    assert "Traceback" not in result.stderr.str() + result.stdout.str()
