"""``hil run --junit-xml``: valid against the Jenkins JUnit structure, a testcase per
criterion and one for the board, properties that identify the run."""
import hashlib
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from lxml import etree

from hil.report.junit import JunitRun, junit_tree, write_junit

REPO = Path(__file__).resolve().parents[2]
SCHEMA = etree.XMLSchema(etree.parse(str(Path(__file__).with_name("junit-jenkins.xsd"))))
HIL = [sys.executable, "-m", "hil"]


def hil_run(tmp_path, *args, env=None):
    junit = tmp_path / "junit.xml"
    proc = subprocess.run([*HIL, "run", str(REPO / "bench.toml"), "--out", str(tmp_path / "run"), "--quiet",
                           "--junit-xml", str(junit), "--set", "output.plots=false", *args],
                          capture_output=True, text=True, timeout=120, env=env)
    return proc, junit


def parse_valid(path):
    doc = etree.parse(str(path))
    SCHEMA.assertValid(doc)
    return doc


def cases(doc):
    return {c.get("name"): c for c in doc.iter("testcase")}


def props(doc):
    return {p.get("name"): p.get("value") for p in doc.iter("property")}


def test_the_schema_refuses_what_jenkins_would():
    # The XSD is ours: check that it does reject broken reports, or validity means nothing.
    bad = [b'<testsuites><testsuite tests="1"><testcase name="a" classname="c"/></testsuite></testsuites>',
           b'<testsuites><testsuite name="s" tests="x"/></testsuites>',
           b'<testsuites><testsuite name="s" tests="1"><testcase classname="c"/></testsuite></testsuites>',
           b'<testsuites><testsuite name="s" tests="1"><testcase name="a" classname="c">'
           b'<failure/><error/></testcase></testsuite></testsuites>',
           b'<testsuites><testsuite name="s" tests="1"><properties><property name="a"/></properties>'
           b'</testsuite></testsuites>']
    for xml in bad:
        assert not SCHEMA.validate(etree.fromstring(xml)), xml


def test_a_failed_criterion(tmp_path):
    # 20 s is too short for eight switches (one, at 12 s: 0.8 x 400 m at 27.88 m/s).
    proc, junit = hil_run(tmp_path, "--set", "scenario.duration_s=20")
    assert proc.returncode == 1, proc.stderr
    doc = parse_valid(junit)
    (suite,) = doc.iter("testsuite")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    names = ["board"] + [c["name"] for c in summary["criteria"]]
    assert list(cases(doc)) == names
    assert suite.get("tests") == str(len(names)) and suite.get("failures") == "1" and suite.get("errors") == "0"
    failure = cases(doc)["min_waypoint_switches"].find("failure")
    assert failure.get("message") == "min_waypoint_switches: 1 (limit >= 8)"
    rms = next(c for c in summary["criteria"] if c["name"] == "cross_track_rms_max_m")
    assert cases(doc)["cross_track_rms_max_m"].find("failure") is None and rms["passed"]
    assert doc.getroot().get("failures") == "1"
    assert str(tmp_path / "run") in suite.find("system-out").text


def test_properties_identify_the_run(tmp_path):
    env = dict(os.environ, HIL_FIRMWARE_BUILD="fw-1.2.3+abc")
    proc, junit = hil_run(tmp_path, "--set", "scenario.duration_s=20", "--set", "scenario.seed=5", env=env)
    p = props(parse_valid(junit))
    tx = (tmp_path / "run" / "uart0-tx.bin").read_bytes()
    assert p["uart0_tx_sha256"] == hashlib.sha256(tx).hexdigest()
    assert p["seed"] == "5" and p["scenario"] == "thesis-hil-square" and p["board"] == "emulated"
    assert p["firmware_build"] == "fw-1.2.3+abc"
    assert p["waypoint_switches"] == "1" and p["waypoint_switch_times"] == "12 s"
    assert p["cross_track_rms_m"].endswith(" m") and len(p["cross_track_rms_m"].split(".")[1]) == 4  # "NN.NN m"
    assert p["firmware_findings"] == "0"
    assert p["run_dir"] == str(tmp_path / "run")


def test_a_board_that_does_not_start_is_an_error_case(tmp_path):
    proc, junit = hil_run(tmp_path, "--board", "serial", "--uart0", "/dev/no-such-port")
    assert proc.returncode == 3
    doc = parse_valid(junit)
    assert list(cases(doc)) == ["board"]
    error = cases(doc)["board"].find("error")
    assert "/dev/no-such-port" in error.get("message") and error.get("type") == "BoardFailure"
    assert doc.getroot().get("errors") == "1"
    assert props(doc)["firmware_build"] == "unknown"   # a real board does not say


def test_a_bad_configuration_is_an_error_case(tmp_path):
    proc, junit = hil_run(tmp_path, "--set", "wind.nort_mps=3")
    assert proc.returncode == 2 and "north_mps" in proc.stderr
    doc = parse_valid(junit)
    error = cases(doc)["configuration"].find("error")
    assert "[wind] nort_mps" in error.get("message") and error.get("type") == "ConfigError"


def test_an_incomplete_run_skips_its_criteria(tmp_path):
    summary = {"scenario": "s", "complete": False, "passed": False, "error": "t = 3.00 s: link closed\nmore",
               "wall_seconds": 1.5, "startup_seconds": 0.5,
               "criteria": [{"name": "cross_track_max_m", "limit": 50.0, "value": 3.0, "passed": True}]}
    path = write_junit(tmp_path / "sub" / "j.xml", [JunitRun(summary, [("seed", "1")], tmp_path)])
    doc = parse_valid(path)
    board, crit = doc.iter("testcase")
    assert board.find("error").get("message") == "t = 3.00 s: link closed"
    assert board.find("error").text == "t = 3.00 s: link closed\nmore"
    assert board.get("time") == "2.000"
    assert "did not complete" in crit.find("skipped").get("message")
    assert crit.find("failure") is None


def test_one_testsuite_per_run():
    runs = [JunitRun({"scenario": f"s{i}", "complete": True, "passed": i == 0, "criteria": [
        {"name": "cross_track_max_m", "limit": 50.0, "value": 40.0 + 20 * i, "passed": i == 0}]}, [])
        for i in range(3)]
    root = etree.fromstring(ET.tostring(junit_tree(runs).getroot()))
    SCHEMA.assertValid(root)
    assert [s.get("name") for s in root.iter("testsuite")] == ["hil.s0", "hil.s1", "hil.s2"]
    assert root.get("tests") == "6" and root.get("failures") == "2"
    messages = [f.get("message") for f in root.iter("failure")]
    assert messages == ["cross_track_max_m: 60.00 m (limit <= 50.00 m)", "cross_track_max_m: 80.00 m (limit <= 50.00 m)"]


@pytest.mark.parametrize("bad", ["\x01", "\ud800"])
def test_text_xml_cannot_hold_is_not_written_raw(tmp_path, bad):
    # A board error message may carry any byte it printed; the file must still parse.
    summary = {"scenario": "s", "complete": False, "error": f"stderr: {bad}"}
    try:
        path = write_junit(tmp_path / "j.xml", [JunitRun(summary, [])])
    except ValueError:
        pytest.fail("an unprintable character in a message made the JUnit writer fail")
    parse_valid(path)


def test_an_interrupted_run_still_writes_its_junit(tmp_path):
    junit = tmp_path / "junit.xml"
    proc = subprocess.Popen([*HIL, "run", str(REPO / "bench.toml"), "--out", str(tmp_path / "run"),
                             "--progress", "lines", "--junit-xml", str(junit), "--set", "output.plots=false",
                             "--set", "scenario.duration_s=100000"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        # Lines are throttled (hil/report/progress.py): the first at or past epoch 2.
        if line.startswith("epoch ") and int(line.split()[1].split("/")[0]) >= 2:
            break
    proc.terminate()                  # as a CI system's timeout does
    proc.communicate(timeout=60)
    assert proc.returncode == 130
    doc = parse_valid(junit)
    error = cases(doc)["board"].find("error")
    assert error.get("message") == "interrupted"
    assert all(c.find("skipped") is not None for name, c in cases(doc).items() if name != "board")


def test_no_figures_for_a_run_that_did_not_fly(tmp_path):
    from hil.report.properties import run_properties
    props = dict(run_properties({"seed": 1, "board": "serial"}, {"scenario": "s", "complete": False}))
    assert props == {"scenario": "s", "seed": "1", "board": "serial"}
