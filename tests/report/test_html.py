"""report.html: written in every run directory, self-contained, redrawn by hil plot."""
import base64
import gzip
import json
from html.parser import HTMLParser

from pathlib import Path

import pytest
from click.testing import CliRunner

from hil.cli import main
from hil.config import loads_config
from hil.report.format import criteria_texts, figure_text
from hil.report.html import REPORT_HTML, render_report, write_report
from hil.runner import run_bench

REPO = Path(__file__).resolve().parents[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"   # PNG spec, section 5.2


class Page(HTMLParser):
    """Every tag with its attributes, the text of each section, the table rows."""

    def __init__(self, text):
        super().__init__(convert_charrefs=True)
        self.tags, self.sections, self.rows = [], {}, {}
        self._section, self._row, self._cell = None, None, None
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append((tag, attrs))
        if tag == "section":
            self._section = attrs["id"]
            self.sections[self._section] = ""
            self.rows[self._section] = []
        elif tag == "tr" and self._section:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = [attrs.get("class", ""), ""]

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(tuple(self._cell))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.rows[self._section].append(self._row)
            self._row = None
        elif tag == "section":
            self._section = None

    def handle_data(self, data):
        if self._section:
            self.sections[self._section] += data
        if self._cell is not None:
            self._cell[1] += data

    def table(self, section):
        """Data rows of a section's table as lists of cell texts (header row left out)."""
        return [[text for _, text in row] for row in self.rows[section][1:]]


def bench_config(*overrides):
    text = (REPO / "bench.toml").read_text()
    return loads_config(text, "bench.toml", list(overrides))


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """A 20 s run with a GPS dropout and plots: fails min_waypoint_switches (one switch
    in 20 s, at 12 s: the first leg's 0.8 x 400 m at 27.88 m/s)."""
    run_dir = tmp_path_factory.mktemp("flown")
    cfg = bench_config("scenario.duration_s=20",
                       'faults.gps_dropout=[{start_s = 5.0, end_s = 7.0, mode = "no-fix"}]')
    result = run_bench(cfg, run_dir)
    return result, Page((run_dir / REPORT_HTML).read_text(encoding="utf-8"))


def test_every_section_is_there(flown):
    _, page = flown
    assert list(page.sections) == ["criteria", "summary", "run", "changes", "timing", "switches", "findings",
                                   "faults", "plots", "files"]


def test_nothing_outside_the_file(flown):
    result, page = flown
    tags = [t for t, _ in page.tags]
    assert "link" not in tags and "iframe" not in tags
    # One script, in the page: it saves the files carried in it (test_html_alone.py runs it).
    assert [attrs for tag, attrs in page.tags if tag == "script"] == [{}]
    images = {attrs["id"]: attrs["src"] for tag, attrs in page.tags if tag == "img"}
    for tag, attrs in page.tags:
        if "src" in attrs:
            assert attrs["src"].startswith("data:image/png;base64,"), attrs["src"]
        if "href" not in attrs:
            continue
        name = attrs["href"]     # the file beside the report, for a browser without the script
        assert "/" not in name and ":" not in name and (result.run_dir / name).is_file(), name
        assert attrs["download"] == name
        if "data-gz" in attrs:      # carried in the page: gzip, base64, byte for byte
            assert gzip.decompress(base64.b64decode(attrs["data-gz"])) == (result.run_dir / name).read_bytes()
        else:                       # a plot: the image shown above
            assert base64.b64decode(images[attrs["data-img"]].split(",", 1)[1]) == (result.run_dir / name).read_bytes()


def test_files_past_the_limit_are_said_to_be_beside_the_page(flown, monkeypatch):
    """With room for a few KiB only, the smallest files are carried and every other one
    is named, with its size, as beside report.html in the run directory."""
    import hil.report.html as html
    result, _ = flown
    monkeypatch.setattr(html, "EMBED_TOTAL_MAX_BYTES", 6000)
    page = Page(render_report(result.run_dir))
    links = {attrs["href"]: attrs for tag, attrs in page.tags if tag == "a"}
    carried = {n for n, a in links.items() if "data-gz" in a}
    left = {n for n, a in links.items() if "data-gz" not in a and "data-img" not in a}
    size = {n: (result.run_dir / n).stat().st_size for n in links}
    assert carried and left and sum(len(links[n]["data-gz"]) for n in carried) <= 6000
    assert max(size[n] for n in carried) <= min(size[n] for n in left)     # the smallest first
    text = page.sections["files"]
    assert "Not in this page (over the 5.9 KiB it takes for files)" in text
    for n in left:
        assert f"{n} ({html._size(size[n])})" in text
    assert "states.csv" in left and "They are only beside report.html" in text
    assert render_report(result.run_dir) == render_report(result.run_dir)     # the same bytes again


def test_plots_embedded_byte_for_byte(flown):
    result, page = flown
    images = [attrs for tag, attrs in page.tags if tag == "img"]
    assert [i["alt"] for i in images] == ["ground_track.png", "fig7_4.png"]
    for img in images:
        data = base64.b64decode(img["src"].split(",", 1)[1])
        assert data[:8] == PNG_SIGNATURE
        assert data == (result.run_dir / img["alt"]).read_bytes()


def test_criteria_pass_fail_as_in_the_terminal(flown):
    result, page = flown
    rows = page.table("criteria")
    expected = [[t.mark, t.name, t.value, t.relation, t.limit] for t in criteria_texts(result.summary)]
    assert rows == expected
    assert ["FAIL", "min_waypoint_switches", "1", ">=", "8"] in rows
    classes = [row[0][0] for row in page.rows["criteria"][1:]]
    assert classes == [r[0] for r in rows]   # the pass/FAIL cell is coloured by its class


def test_summary_faults_and_files(flown):
    result, page = flown
    summary = dict((r[0], r[1]) for r in page.table("summary"))
    assert summary["cross-track RMS"] == figure_text("cross_track_rms_m", result.summary)
    assert summary["GPS epochs"] == "20"
    assert "gps_dropout 5.00-7.00 s (mode = no-fix)" in page.sections["faults"]
    timing = dict((r[0], r[1]) for r in page.table("timing"))
    assert timing["simulated time"] == "20.0 s"
    run = dict((r[0], r[1]) for r in page.table("run"))
    assert run["seed"] == "1" and run["scenario"] == "thesis-hil-square"
    linked = [attrs["download"] for tag, attrs in page.tags if tag == "a"]
    for name in ("summary.json", "epochs.csv", "uart0-tx.bin", "gps.nmea", "ground_track.png", "properties.json"):
        assert name in linked
    assert REPORT_HTML not in linked


def test_a_board_that_did_not_start_still_gets_a_report(tmp_path):
    result = run_bench(bench_config("board.kind=serial", "board.uart0=/dev/no-such-port"), tmp_path)
    assert result.error
    page = Page((tmp_path / REPORT_HTML).read_text(encoding="utf-8"))
    assert "/dev/no-such-port" in page.sections["error"]
    assert "no epoch was flown" in page.sections["summary"]
    assert "no plots" in page.sections["plots"]


def test_text_is_escaped(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"scenario": "<b>x</b>", "complete": False,
                                                      "error": "a < b & c"}))
    text = render_report(tmp_path)
    assert "<b>x</b>" not in text and "&lt;b&gt;x&lt;/b&gt;" in text
    assert "a &lt; b &amp; c" in text and "a < b" not in text


def test_hil_plot_redraws_the_report(flown, tmp_path):
    result, _ = flown
    copy = tmp_path / "run"
    copy.mkdir()
    for p in result.run_dir.iterdir():
        if p.name not in (REPORT_HTML, "ground_track.png", "fig7_4.png"):
            copy.joinpath(p.name).write_bytes(p.read_bytes())
    out = CliRunner().invoke(main, ["plot", str(copy)])
    assert out.exit_code == 0, out.output
    assert str(copy / REPORT_HTML) in out.output
    page = Page((copy / REPORT_HTML).read_text(encoding="utf-8"))
    assert [a["alt"] for t, a in page.tags if t == "img"] == ["ground_track.png", "fig7_4.png"]
    run = dict((r[0], r[1]) for r in page.table("run"))
    assert run["seed"] == "1"   # from properties.json: the configuration is not needed to redraw


def test_write_report_replaces_atomically(run_dir):
    path = write_report(run_dir)
    assert path.name == REPORT_HTML and not list(run_dir.glob("*.tmp"))
    assert "synthetic-square" in path.read_text(encoding="utf-8")


def test_the_headline_the_window_and_the_changes_from_the_file(flown):
    result, page = flown
    text = (result.run_dir / REPORT_HTML).read_text(encoding="utf-8")
    assert "<h1>HIL run thesis-hil-square: FAILED: min_waypoint_switches</h1>" in text
    assert "Scored: t = 2-19 s, 18 of 20 epochs, 90 %" in text
    # What the run changed from bench.toml, as properties.json holds it.
    props = json.loads((result.run_dir / "properties.json").read_text())
    assert props["config_changes"]["scenario.duration_s"] == {"file": 130.0, "run": 20.0}
    assert props["config_changes"]["faults.gps_dropout"]["file"] == []
    assert set(props["config_changes"]) == {"scenario.duration_s", "faults.gps_dropout"}
    assert "scenario.duration_s = 20.0 (file: 130.0)" in page.sections["changes"]
    run = dict((r[0], r[1]) for r in page.table("run"))
    assert run["start_utc"] == "2009-08-01T18:30:00Z" and run["wind_ned_mps"] == "0 0 0"


def test_the_pilot_table_has_the_line_high_column(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({
        "scenario": "s", "complete": True, "passed": True, "epochs": 60, "pilot_override": {"windows": [
            {"switch_off_s": 30.0, "switch_on_s": 40.0, "line_low_s": 30.123, "line_high_s": 40.125,
             "dac_bias_max_v": {"bank": 0.0, "pitch": 0.0}, "telemetry_records": 0, "findings": []}]}}))
    page = Page(render_report(tmp_path))
    assert page.rows["pilot"][0] == [("", h) for h in ("switch off", "switch on", "line low", "line high",
                                                         "bias bank / pitch", "records", "findings")]
    assert page.table("pilot") == [["30.00 s", "40.00 s", "30.123 s", "40.125 s", "0.000 / 0.000 V", "0", "none"]]


def test_findings_after_the_last_waypoint_are_said_to_be(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({
        "scenario": "s", "complete": True, "passed": True, "epochs": 130,
        "scoring_window": {"from_s": 2.0, "to_s": 116.0, "epochs": 115, "settle_s": 2.0, "ends_at_s": 117.0},
        "firmware_findings": [{"t_s": 117.11, "kind": "zero-division", "where": "vectorField", "count": 6}]}))
    page = Page(render_report(tmp_path))
    assert "All after the switch onto the last waypoint at 117 s" in page.sections["findings"]
