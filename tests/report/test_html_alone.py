"""report.html kept on its own: opened in headless Chromium from an empty directory, the
link of every file carried in the page saves that file's exact bytes.

Needs a Chromium (Debian's ``chromium``; ``$HIL_CHROMIUM`` names another); skipped
without one. The browser runs over a pipe (chromium_pipe.py), with every host name left
unresolved and a proxy on a closed loopback port: nothing leaves the machine.
"""
import shutil
from html.parser import HTMLParser
from pathlib import Path

import pytest

from chromium_pipe import Chromium, find_chromium
from hil.config import loads_config
from hil.report.html import REPORT_HTML
from hil.runner import run_bench

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = find_chromium()
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no working Chromium installed ($HIL_CHROMIUM)")


class Links(HTMLParser):
    """The attributes of every <a> of a page."""

    def __init__(self, text):
        super().__init__()
        self.links = []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "a":
            self.links.append(dict(attrs))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A 6 s run with its plots: text, binary captures and the PNGs to carry."""
    run_dir = tmp_path_factory.mktemp("run")
    cfg = loads_config((REPO / "bench.toml").read_text(), "bench.toml", ["scenario.duration_s=6"])
    assert run_bench(cfg, run_dir).error is None
    return run_dir


def test_every_link_of_the_page_alone_saves_the_file_as_it_is(run_dir, tmp_path):
    alone, downloads = tmp_path / "alone", tmp_path / "downloads"
    alone.mkdir()
    downloads.mkdir()
    shutil.copy(run_dir / REPORT_HTML, alone)
    links = Links((alone / REPORT_HTML).read_text(encoding="utf-8")).links
    carried = [a["download"] for a in links if "data-gz" in a or "data-img" in a]
    # A short run is far under the page's limit: every file is carried, the plots as images.
    assert sorted(carried) == sorted(p.name for p in run_dir.iterdir() if p.is_file() and p.name != REPORT_HTML)
    assert {"uart0-tx.bin", "states.csv", "summary.json", "fig7_4.png", "ground_track.png"} <= set(carried)
    with Chromium(CHROMIUM, downloads) as browser:
        for name in carried:
            browser.open((alone / REPORT_HTML).as_uri())    # the page afresh: a page gets ten downloads
            saved = browser.download_by_click(f'a[download="{name}"]')
            assert saved.read_bytes() == (run_dir / name).read_bytes(), name
    assert sorted(p.name for p in alone.iterdir()) == [REPORT_HTML]
