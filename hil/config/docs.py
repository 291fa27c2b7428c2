"""The key reference of ``docs/configuration.md``, generated from the model.

Regenerate it after changing the model::

    python -m hil.config --write-doc docs/configuration.md
"""

import datetime

from hil.config.keys import Key, keys_of, range_text
from hil.config.sections import SECTIONS
from hil.config.tomltext import toml_value


def _md(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _default_text(k: Key) -> str:
    if k.x("derived"):
        section, name = k.x("derived").split(".")
        return f"[{section}] {name}"
    if k.base == "windows":
        return "none"
    if k.name == "end_s":
        return "end of run"
    if k.required:
        return "required"
    return "`" + toml_value(k.default).replace("|", "\\|") + "`"


def _type_text(k: Key, section: str = "faults") -> str:
    b = k.base
    if b == "windows":
        return f"array of `[[{section}.{k.name}]]` tables"
    if b is int and k.choices:
        return "integer"
    if b in (float, int):
        s = "number" if b is float else "integer"
        if k.alternative:
            s = f'"{k.alternative}" or {s}'
        return s + (" or false" if k.x("limit") else "")
    if b is str and k.choices:
        return " or ".join(toml_value(c) for c in k.choices)
    return {bool: "true or false", str: "string", datetime.date: "date", datetime.time: "time (HH:MM:SS)",
            "points": "array of [north_m, east_m]"}[b]


def _table(cls: type, section: str = "faults") -> list[str]:
    rows = ["| key | type | range | default | unit | meaning |", "|---|---|---|---|---|---|"]
    for k in keys_of(cls).values():
        doc = k.doc
        for target, _ in k.targets:
            if target.startswith("build."):
                doc += f" Build constant `{target[len('build.'):]}`."
        rows.append(f"| `{k.name}` | {_md(_type_text(k, section))} | {_md(range_text(k))} | {_default_text(k)} | "
                    f"{_md(k.unit)} | {_md(doc)} |")
    return rows


def _windows_of(cls: type) -> list[Key]:
    return [k for k in keys_of(cls).values() if k.base == "windows"]


def _ranges() -> list[str]:
    """Every range and why it was chosen, one row per key with a range."""
    rows = ["| key | range | unit | why |", "|---|---|---|---|"]
    for name, cls in SECTIONS.items():
        tables = [(f"[{name}]", cls)] + [(f"[[{name}.{k.name}]]", k.window) for k in _windows_of(cls)]
        for where, c in tables:
            for k in keys_of(c).values():
                rng = range_text(k)
                if rng:
                    rows.append(f"| `{where} {k.name}` | {_md(rng)} | {_md(k.unit)} | {_md(k.x('why', ''))} |")
    return rows


def reference_markdown() -> str:
    """The key reference of docs/configuration.md, generated from the model."""
    out = []
    for name, cls in SECTIONS.items():
        out += [f"### [{name}]", "", _md(cls.__doc__ or ""), ""] + _table(cls, name) + [""]
        for k in _windows_of(cls):
            out += [f"#### [[{name}.{k.name}]]", "", _md(k.window.__doc__ or ""), ""] + _table(k.window, name) + [""]
    out += ["### Ranges", "", "Every range, checked when the file is loaded, and why it is what it is "
            "(a key without a reason has the range its meaning gives it).", ""] + _ranges() + [""]
    return "\n".join(out).rstrip() + "\n"


DOC_BEGIN = "<!-- BEGIN KEY REFERENCE (generated: python -m hil.config --write-doc) -->"
DOC_END = "<!-- END KEY REFERENCE -->"


def doc_with_reference(doc: str) -> str:
    head, sep, rest = doc.partition(DOC_BEGIN)
    _, sep2, tail = rest.partition(DOC_END)
    if not sep or not sep2:
        raise ValueError(f"markers {DOC_BEGIN!r} and {DOC_END!r} not found")
    return f"{head}{DOC_BEGIN}\n\n{reference_markdown()}\n{DOC_END}{tail}"
