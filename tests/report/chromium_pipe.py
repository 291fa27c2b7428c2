"""Headless Chromium driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``).

No socket and no extra package: the commands go to the browser's fd 3 and the answers
come back on fd 4, as NUL-terminated JSON (the protocol's pipe transport). Every read is
bounded by ``TIMEOUT_S``; the browser is told to resolve no host name and to send
anything it would fetch to a closed port on 127.0.0.1, so nothing leaves the machine.
"""
from __future__ import annotations

import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
from pathlib import Path

TIMEOUT_S = 60.0
"""Longest wait for any one answer or event of the browser (a page load, a download)."""


def find_chromium() -> str | None:
    """``$HIL_CHROMIUM``, else a Chromium on PATH (Debian's ``chromium``, others' names);
    None when there is none, or when the one found cannot even say its version (an
    install cut short: its test is then skipped with that reason, not failed)."""
    found = os.environ.get("HIL_CHROMIUM") or next(
        (p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)
    if found is None:
        return None
    try:
        ok = subprocess.run([found, "--version"], capture_output=True, timeout=30).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        ok = False
    return found if ok else None


class ChromiumError(AssertionError):
    """The browser answered with an error, went away or did not answer in time."""


class Chromium:
    """One headless browser with one page; downloads go to ``download_dir``."""

    def __init__(self, executable: str, download_dir: Path):
        self._profile = tempfile.TemporaryDirectory()
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def on_fds_3_and_4():
            # Copied above both first, so that neither end is overwritten by the other.
            high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_browser_r, from_browser_w)]
            os.dup2(high[0], 3)
            os.dup2(high[1], 4)
        self.proc = subprocess.Popen(
            [executable, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
             f"--user-data-dir={self._profile.name}", "--no-first-run", "--no-default-browser-check",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9", "about:blank"],
            pass_fds=(3, 4), preexec_fn=on_fds_3_and_4,     # kept open past the preexec
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buf = b""
        self._id = 0
        self.events: list[dict] = []
        try:
            self.call("Browser.setDownloadBehavior",
                      {"behavior": "allow", "downloadPath": str(download_dir), "eventsEnabled": True})
            target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            self._session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            self.call("Page.enable", session=True)
        except BaseException:
            self.close()
            raise

    def _read(self) -> dict:
        while b"\0" not in self._buf:
            ready, _, _ = select.select([self._from_browser], [], [], TIMEOUT_S)
            if not ready:
                raise ChromiumError(f"no answer from the browser in {TIMEOUT_S:g} s (last events: {self.events[-3:]})")
            chunk = os.read(self._from_browser, 1 << 16)
            if not chunk:
                raise ChromiumError("the browser closed its pipe")
            self._buf += chunk
        message, _, self._buf = self._buf.partition(b"\0")
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: bool = False) -> dict:
        """Send a command and return its result (events that come first are kept)."""
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        while True:
            answer = self._read()
            if answer.get("id") == self._id:
                if "error" in answer:
                    raise ChromiumError(f"{method}: {answer['error']}")
                return answer["result"]
            self.events.append(answer)

    def event(self, method: str, match=lambda params: True) -> dict:
        """The params of the first event ``method`` (kept or next to come) that ``match``."""
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method and match(e["params"]):
                    return self.events.pop(i)["params"]
            self.events.append(self._read())

    def open(self, url: str) -> None:
        """Load ``url`` and wait for its load event."""
        self.call("Page.navigate", {"url": url}, session=True)
        self.event("Page.loadEventFired")

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (awaited if a promise)."""
        result = self.call("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                 "returnByValue": True}, session=True)
        if "exceptionDetails" in result:
            raise ChromiumError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def click(self, selector: str) -> None:
        """A left click with the mouse in the middle of the element ``selector`` (a user's
        click: the browser lets a page start one download per click)."""
        x, y = self.evaluate(f"""(() => {{
            const e = document.querySelector({json.dumps(selector)});
            e.scrollIntoView({{block: "center"}});
            const r = e.getBoundingClientRect();
            return [r.left + r.width / 2, r.top + r.height / 2];
        }})()""")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left",
                                                   "clickCount": 1}, session=True)

    def download_by_click(self, selector: str) -> Path:
        """Click the element ``selector`` and return the file the download it starts saves.

        A page gets about ten downloads: load it again (:meth:`open`) for more."""
        self.click(selector)
        guid = self.event("Browser.downloadWillBegin")["guid"]
        done = self.event("Browser.downloadProgress",
                          lambda p: p["guid"] == guid and p["state"] in ("completed", "canceled"))
        if done["state"] != "completed":
            raise ChromiumError(f"the download of {selector} was cancelled")
        return Path(done["filePath"])

    def close(self) -> None:
        try:
            self.call("Browser.close")
        except (ChromiumError, OSError):
            pass
        try:
            self.proc.wait(TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)
        self._profile.cleanup()

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
