"""``report.html``: one self-contained page per run directory, for a CI artifact.

Everything is in the file: styles inline, the two plots as base64 PNG, the run's other
files gzip-compressed (up to :data:`EMBED_TOTAL_MAX_BYTES` in all), no network address,
so the page opens the same from a downloaded artifact, a file manager, a mail or a CI
system's artifact browser. Its one script saves a file carried in the page when its link
is clicked (the browser's ``DecompressionStream``); without it, or for a file over the
limit, the link opens the file beside the page (a relative link). The page is drawn from
the run directory alone (``summary.json``, ``properties.json``, the PNGs), so ``hil plot
RUN_DIR`` redraws it; figures come from :mod:`hil.report.format` and read as in the
terminal and the JUnit report.
"""
from __future__ import annotations

import base64
import json
import os
import zlib
from html import escape
from pathlib import Path

from hil.outfiles import open_output
from hil.report.format import (criteria_texts, fault_texts, figure_rows, headline, number, scoring_text, status,
                               timing_rows)
from hil.report.properties import change_texts, read_identity, run_properties, write_identity

REPORT_HTML = "report.html"
#: Figures shown under Timing rather than Summary.
_TIMING_LABELS = ("simulated time", "wall-clock time", "real-time factor", "board start-up")
#: Properties that say what was flown (the figures are in Summary).
_IDENTITY_KEYS = ("scenario", "scenario_file", "config", "seed", "firmware_build", "board", "uart0_tx_sha256",
                  "start_utc", "wind_ned_mps", "gps_pos_noise_m", "ir_noise_v")
#: The run's files carried in the page (gzip, then base64) take at most this much of it,
#: the smallest files first: all of a 1-hour run's fit, and a page stays mailable (under
#: 10 MB with its plots); the files past it are said to be beside the page.
EMBED_TOTAL_MAX_BYTES = 8 * 1024 * 1024
#: zlib's fastest level: a 1-hour run's 22 MB of files in 0.3 s to 4.3 MB (level 6:
#: 1.3 s, 3.7 MB), so that the page costs a long run no time worth the bytes saved.
GZIP_LEVEL = 1
#: The plots embedded, in order, with their captions.
PLOTS = (("ground_track.png", "Ground track: the path, its waypoints, the track flown and the waypoint switches"),
         ("fig7_4.png", "Course, altitude, bank, pitch and cross-track error against time (as thesis fig. 7.4)"))

_CSS = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; margin-bottom: .2em; } h2 { font-size: 1.15em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
.status { display: inline-block; padding: .1em .6em; border-radius: .3em; color: #fff; font-weight: bold; }
.PASSED, .pass { background: #2e7d32; } .FAILED, .FAIL { background: #c62828; } .ERROR { background: #6a1b9a; }
td.pass, td.FAIL { color: #fff; font-weight: bold; text-align: center; }
table { border-collapse: collapse; margin: .4em 0; } th, td { border: 1px solid #ddd; padding: .2em .6em; text-align: left; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
pre { background: #f8f8f8; border: 1px solid #ddd; padding: .6em; white-space: pre-wrap; }
.grid { display: flex; flex-wrap: wrap; gap: 0 2.5em; align-items: flex-start; }
figure { margin: 1em 0; } img { max-width: 100%; border: 1px solid #ddd; } .muted { color: #777; }
"""


def _table(head: tuple, rows: list[tuple], num_cols: tuple = (), cls: dict | None = None) -> str:
    """An HTML table; cells escaped, ``num_cols`` right-aligned, ``cls[i](row)`` a cell class."""
    out = ["<table>", "<tr>" + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr>"]
    for row in rows:
        cells = []
        for i, cell in enumerate(row):
            classes = (["num"] if i in num_cols else []) + ([cls[i](row)] if cls and i in cls else [])
            attr = f' class="{" ".join(classes)}"' if classes else ""
            cells.append(f"<td{attr}>{escape(str(cell))}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _section(ident: str, title: str, body: str) -> str:
    return f'<section id="{ident}">\n<h2>{escape(title)}</h2>\n{body}\n</section>'


def _empty(text: str) -> str:
    return f'<p class="muted">{escape(text)}</p>'


def _read_summary(run_dir: Path) -> dict:
    try:
        data = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _png_data_uri(path: Path) -> str | None:
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        return None
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _size(n: int) -> str:
    size: float = n
    for unit in ("B", "KiB", "MiB"):
        if size < 1024 or unit == "MiB":
            return f"{n} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    return f"{size:.1f} GiB"  # pragma: no cover - unreachable


def _gzip_within(path: Path, max_bytes: int) -> bytes | None:
    """The gzip (RFC 1952) of a file, or None when it comes to more than ``max_bytes``
    (reading and compressing stop there). The same file gives the same bytes: zlib's
    gzip header carries no name and no time."""
    z = zlib.compressobj(GZIP_LEVEL, zlib.DEFLATED, 16 + zlib.MAX_WBITS)
    parts, n = [], 0
    with open(path, "rb") as fh:
        while chunk := fh.read(1 << 20):
            parts.append(z.compress(chunk))
            n += len(parts[-1])
            if n > max_bytes:
                return None
    parts.append(z.flush())
    return b"".join(parts) if n + len(parts[-1]) <= max_bytes else None


def _carried(files: list[Path], shown: set[str]) -> tuple[dict[str, str], list[Path]]:
    """The files carried in the page, name -> base64 of their gzip, the smallest first
    while the total stays within :data:`EMBED_TOTAL_MAX_BYTES`; and the files left out
    (from the first that does not fit on). ``shown``: the plots the page shows already,
    whose links save the image."""
    carried: dict[str, str] = {}
    left: list[Path] = []
    room = EMBED_TOTAL_MAX_BYTES
    for path in sorted((p for p in files if p.name not in shown), key=lambda p: (p.stat().st_size, p.name)):
        gz = None
        if not left:
            try:
                gz = _gzip_within(path, room // 4 * 3)     # base64: 4 characters for 3 bytes
            except OSError:
                pass
        if gz is None:
            left.append(path)
            continue
        carried[path.name] = base64.b64encode(gz).decode("ascii")
        room -= len(carried[path.name])
    return carried, left


def _file_link(path: Path, carried: dict[str, str], shown: set[str]) -> str:
    """A Files entry: a link that saves the copy in the page (``data-gz``: the gzip's
    base64; ``data-img``: a plot's image) and, without the script, opens the file beside
    the page; or, for a file not carried, the relative link and where the file is."""
    name, size = escape(path.name), path.stat().st_size
    if path.name in carried:
        data, where = f' data-gz="{carried[path.name]}"', "in this page"
    elif path.name in shown:
        data, where = f' data-img="plot-{name}"', "in this page (the plot above)"
    else:
        data, where = "", "not in this page: beside report.html in the run directory"
    return (f'<li><a href="{name}" download="{name}"{data}>{name}</a> '
            f'<span class="muted">{_size(size)}, {where}</span></li>')


#: Saves a file carried in the page when its link is clicked: the bytes of ``data-gz``
#: (gzip, base64) or of the plot ``data-img`` names, as a download of the link's name.
#: Where DecompressionStream is missing, the link opens the file beside the page.
_SAVE_SCRIPT = """
document.addEventListener("click", async (event) => {
  const link = event.target.closest("a[data-gz], a[data-img]");
  if (!link || !("DecompressionStream" in window)) return;
  event.preventDefault();
  const gz = link.dataset.gz;
  const text = gz !== undefined ? gz : document.getElementById(link.dataset.img).src.split(",")[1];
  let blob = new Blob([Uint8Array.from(atob(text), (c) => c.charCodeAt(0))]);
  if (gz !== undefined) {
    blob = await new Response(blob.stream().pipeThrough(new DecompressionStream("gzip"))).blob();
  }
  const url = URL.createObjectURL(new Blob([blob], {type: "application/octet-stream"}));
  const save = document.createElement("a");
  save.href = url;
  save.download = link.getAttribute("download");
  document.body.append(save);
  save.click();
  save.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
});
"""


def _files_section(run_dir: Path, shown: set[str]) -> str:
    """Every file of the run directory (report.html aside), carried in the page as far
    as :data:`EMBED_TOTAL_MAX_BYTES` goes; what is not is said plainly, with its size."""
    files = sorted(p for p in run_dir.iterdir() if p.is_file() and not p.name.endswith(".tmp")
                   and p.name != REPORT_HTML) if run_dir.is_dir() else []
    if not files:
        return _empty("none")
    carried, left = _carried(files, shown)
    cap = _size(EMBED_TOTAL_MAX_BYTES)
    out = [f"<p>In {escape(str(run_dir))}. A click saves the file. The files marked <i>in this page</i> are "
           f"carried in it (gzip-compressed, up to {cap} of files, the smallest first), so they are there when "
           "report.html is kept or mailed on its own; this needs a browser with DecompressionStream (Chrome and "
           "Edge 80, Firefox 113, Safari 16.4 or later), elsewhere a link opens the file beside the page.</p>"]
    if left:
        out.append(f"<p><b>Not in this page</b> (over the {cap} it takes for files): "
                   + ", ".join(f"{escape(p.name)} ({_size(p.stat().st_size)})" for p in left)
                   + f". They are only beside report.html, in {escape(str(run_dir))}.</p>")
    out.append("<ul>\n" + "\n".join(_file_link(p, carried, shown) for p in files) + "\n</ul>")
    return "\n".join(out)


def _native_body(native: dict) -> str:
    """The native board's build, timing proxy and coverage (docs/native-board.md)."""
    out = [f"<p>Build <code>{escape(str(native.get('build')))}</code>, -{escape(str(native.get('opt')))}"
           f"{', sanitizer on' if native.get('sanitize') else ''}.</p>"]
    proxy = native.get("timing_proxy") or {}
    rows: list[tuple] = []
    for name, p in [("main (per pass)", proxy.get("main") or {})] + sorted((proxy.get("isrs") or {}).items()):
        label = name if name.startswith("main") else f"{name} ({p.get('vector', '')})"
        rows.append((label, p.get("runs", ""), p.get("median_blocks", ""), p.get("worst_blocks", ""),
                     number(p.get("mean_blocks"), 1)))
    if rows:
        out.append(_table(("code", "runs", "median blocks", "worst blocks", "mean blocks"), rows,
                          num_cols=(1, 2, 3, 4)))
        out.append(f'<p class="muted">{escape(str(native.get("timing_note", "")))}</p>')
    cov = native.get("coverage")
    if isinstance(cov, dict) and "files" in cov:
        out.append(_table(("file", "lines run", "branches taken"), [
            (name, f"{f['lines_covered']} of {f['lines']}", f"{f['branches_taken']} of {f['branches']}")
            for name, f in sorted(cov["files"].items())] + [
            ("all", f"{cov['lines_covered']} of {cov['lines']} ({number(cov['line_percent'], 1)} %)",
             f"{cov['branches_taken']} of {cov['branches']} ({number(cov['branch_percent'], 1)} %)")]))
        out.append('<p class="muted">coverage.txt lists the lines that did not run.</p>')
    elif isinstance(cov, dict):
        out.append(_empty(f"coverage: {cov.get('error', 'none')}"))
    return "\n".join(out)


def _heading(run_dir: Path, s: dict, ident: dict) -> tuple[str, list[str]]:
    """The page's title, and its first lines: the status, what was scored and, when the
    run failed or left no summary, the failure."""
    state = status(s) if s else "ERROR"
    title = f"HIL run {s.get('scenario') or ident.get('scenario') or run_dir.name}: {headline(s) if s else state}"
    parts = [f"<h1>{escape(title)}</h1>",
             f'<p><span class="status {state}">{state}</span> '
             f'<span class="muted">{escape(str(run_dir))}</span></p>']
    scored = scoring_text(s)
    if scored:
        parts.append(f"<p>Scored: {escape(scored)}.</p>")
    if s.get("error") or not s:
        parts.append(_section("error", "Board or link failure",
                              f"<pre>{escape(str(s.get('error') or 'no summary.json in this directory'))}</pre>"))
    return title, parts


def _criteria_section(s: dict) -> str:
    """Each criterion with its mark, value and limit."""
    crit = criteria_texts(s)
    return _section("criteria", "Criteria", _table(
        ("result", "criterion", "value", "", "limit"),
        [(t.mark, t.name, t.value, t.relation, t.limit) for t in crit], num_cols=(2, 4),
        cls={0: lambda row: row[0]}) if crit else _empty("no criterion was evaluated"))


def _timing(s: dict) -> list[tuple]:
    """The Timing rows: the time figures, the loop's timings and how the board ran."""
    timing = [r for r in figure_rows(s) if r[0] in _TIMING_LABELS] + timing_rows(s)
    board = s.get("board") or {}
    if board:
        timing.append(("board", f"{board.get('kind')}, {'lock-step' if board.get('lockstep') else 'real time'}, "
                                f"commands from {board.get('command_source')}"))
    return timing


def _changes_section(ident: dict) -> str:
    """What the run changed from its configuration file (``--set``, ``--board``, ...)."""
    changes = change_texts(ident)
    return _section("changes", "Configuration changes", (
        f"<p>What this run changed from {escape(str(ident.get('config') or 'its file'))} "
        "(--set, --board, ...):</p><ul>" + "".join(f"<li><code>{escape(c)}</code></li>" for c in changes) + "</ul>")
        if changes else _empty("none: the run is its configuration file as written"
                               if ident.get("config_changes") is not None else
                               "not known (the configuration file could not be read again)"))


def _overview(s: dict, ident: dict) -> list[str]:
    """The grid of small tables side by side: summary, run, changes, timing, switches."""
    flight = [r for r in figure_rows(s) if r[0] not in _TIMING_LABELS]
    identity = [r for r in run_properties(ident, s) if r[0] in _IDENTITY_KEYS]
    timing = _timing(s)
    switches = s.get("waypoint_switches") or []
    return ['<div class="grid">',
            _section("summary", "Summary", _table(("figure", "value"), flight, num_cols=(1,))
                     if flight else _empty("no epoch was flown")),
            _section("run", "Run", _table(("property", "value"), identity)),
            _changes_section(ident),
            _section("timing", "Timing", _table(("", "value"), timing, num_cols=(1,))
                     if timing else _empty("no timing")),
            _section("switches", "Waypoint switches", _table(
                ("to waypoint", "t"), [(w.get("index"), f"{number(w.get('t_s'), 0)} s") for w in switches],
                num_cols=(0, 1)) if switches else _empty("none")),
            "</div>"]


def _findings_section(s: dict) -> str:
    """The firmware's findings, with a note when all came after the last waypoint switch."""
    findings = s.get("firmware_findings") or []
    ends = (s.get("scoring_window") or {}).get("ends_at_s")
    after = ends is not None and findings and all((f.get("t_s") or 0) >= ends for f in findings)
    return _section("findings", "Firmware findings", (_table(
        ("first t", "kind", "where", "count", "last t"),
        [(f"{number(f.get('t_s'), 2)} s", f.get("kind", ""), f.get("where", ""), f.get("count", 1),
          f"{number(f.get('last_t_s', f.get('t_s')), 2)} s") for f in findings], num_cols=(0, 3, 4))
        + (_empty(f"All after the switch onto the last waypoint at {number(ends, 0)} s: the firmware has no "
                  "waypoint left to fly to (README, First run).") if after else ""))
        if findings else _empty("none"))


def _pilot_section(pilot: dict) -> str:
    """The safety pilot of thesis 7.3 (docs/pilot-override.md): a row per override window."""
    rows = []
    for w in pilot.get("windows") or []:
        bias = w.get("dac_bias_max_v") or {}
        low, high = w.get("line_low_s"), w.get("line_high_s")
        rows.append((f"{number(w.get('switch_off_s'), 2)} s", f"{number(w.get('switch_on_s'), 2)} s",
                     "never" if low is None else f"{number(low, 3)} s",
                     "" if low is None else "end of run" if high is None else f"{number(high, 3)} s",
                     f"{number(bias.get('bank'), 3)} / {number(bias.get('pitch'), 3)} V",
                     w.get("telemetry_records", ""),
                     "; ".join(f.get("text", "") for f in w.get("findings") or []) or "none"))
    return _section("pilot", "Remote pilot override", _table(
        ("switch off", "switch on", "line low", "line high", "bias bank / pitch", "records", "findings"), rows,
        num_cols=(0, 1, 2, 3, 5)) if rows else _empty(f"no override window; the line dropped "
                                                   f"{len(pilot.get('line_drops') or [])} times"))


def _plots_section(run_dir: Path) -> tuple[str, set[str]]:
    """The plots found in the run directory, embedded; and the names of those shown."""
    figures, shown = [], set()
    for name, caption in PLOTS:
        uri = _png_data_uri(run_dir / name)
        if uri:
            shown.add(name)
            figures.append(f'<figure><img id="plot-{escape(name)}" alt="{escape(name)}" src="{uri}">'
                           f"<figcaption>{escape(caption)} ({escape(name)})</figcaption></figure>")
    return _section("plots", "Plots", "\n".join(figures) if figures else
                    _empty("no plots in this directory (output.plots = false, or the run had no epoch); "
                           "hil plot RUN_DIR draws them")), shown


def render_report(run_dir: Path | str) -> str:
    """The page for a run directory, as text (see the module docstring)."""
    run_dir = Path(run_dir)
    s = _read_summary(run_dir)
    ident = read_identity(run_dir)
    title, parts = _heading(run_dir, s, ident)
    parts.append(_criteria_section(s))
    parts.extend(_overview(s, ident))
    parts.append(_findings_section(s))
    native = s.get("native")
    if isinstance(native, dict):
        parts.append(_section("native", "Native firmware", _native_body(native)))
    pilot = s.get("pilot_override")
    if isinstance(pilot, dict):
        parts.append(_pilot_section(pilot))
    faults = fault_texts(s)
    parts.append(_section("faults", "Faults injected (shaded in the plots)",
                          "<ul>" + "".join(f"<li>{escape(t)}</li>" for t in faults) + "</ul>"
                          if faults else _empty("none")))
    plots, shown = _plots_section(run_dir)
    parts.append(plots)
    parts.append(_section("files", "Files", _files_section(run_dir, shown)))
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
            + "\n".join(parts) + f"\n<script>{_SAVE_SCRIPT}</script>\n</body>\n</html>\n")


def write_report(run_dir: Path | str) -> Path:
    """Write (or redraw) ``report.html`` in ``run_dir``; returns its path."""
    run_dir = Path(run_dir)
    path = run_dir / REPORT_HTML
    tmp = path.with_name(path.name + ".tmp")
    with open_output(tmp, "w", encoding="utf-8") as fh:     # a full disk names the file
        fh.write(render_report(run_dir))
    os.replace(tmp, path)
    return path


def write_run_report(run_dir: Path | str, cfg) -> Path | None:
    """At the end of a run: ``properties.json`` from the configuration, then ``report.html``.

    A report that cannot be written is said on stderr and the run goes on (its data
    files matter more than their page). Returns the page's path, or None.
    """
    import click

    from hil.compose import run_identity
    try:
        write_identity(Path(run_dir), run_identity(cfg))
        return write_report(run_dir)
    except OSError as exc:
        click.echo(f"hil: no report.html: {exc}", err=True)
        return None
