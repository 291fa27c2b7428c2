"""The one writer of values as TOML text: messages, the key reference, ``--set`` lines
that repeat a run, and the effective configuration (:func:`to_toml`).

``tomllib.loads(f"v = {toml_value(x)}")["v"] == x`` for every value TOML can hold
(tests/config/test_tomltext.py); the model's own forms are written as the file would hold
them: a struct as an inline table, a tuple as an array, None (a disabled limit) as false.
"""

import datetime
import re
from typing import Any

import msgspec

from hil.config.sections import SECTIONS

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_SHORT_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    """A TOML basic string: ASCII only, as ``json.dumps`` writes it where TOML allows that
    (TOML has no surrogate pairs: a character beyond U+FFFF is written ``\\UXXXXXXXX``)."""
    out = []
    for ch in s:
        code = ord(ch)
        if ch in _SHORT_ESCAPES:
            out.append(_SHORT_ESCAPES[ch])
        elif 0x20 <= code < 0x7F:
            out.append(ch)
        elif 0xD800 <= code <= 0xDFFF:
            raise TypeError(f"no TOML form for a string with a lone surrogate: {s!r}")
        elif code <= 0xFFFF:
            out.append(f"\\u{code:04x}")
        else:
            out.append(f"\\U{code:08x}")
    return '"' + "".join(out) + '"'


def toml_value(v: Any) -> str:
    """``v`` as an inline TOML value.

    Raises
    ------
    TypeError
        ``v`` (or an item of it) has no TOML form.
    """
    if v is None:
        return "false"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)      # nan, inf and -inf are TOML as Python writes them
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (datetime.date, datetime.time)):   # a datetime is a date
        return v.isoformat()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, msgspec.Struct):
        v = {name: getattr(v, name) for name in v.__struct_fields__}
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML form for {type(v).__name__} {v!r}")


def _key(k: Any) -> str:
    k = str(k)
    return k if _BARE_KEY.fullmatch(k) else _string(k)


def shown(v: Any, limit: int = 80) -> str:
    """A found value for a message: :func:`toml_value`, cut to ``limit`` characters."""
    s = toml_value(v)
    return s if len(s) <= limit else s[: limit - 3] + "..."


def toml_data(v: Any) -> Any:
    """``v`` as TOML would read it back: tuples as lists, dict keys as strings.

    Raises
    ------
    TypeError
        ``v`` (or an item of it) has no TOML form (None, a path, an object).
    """
    if isinstance(v, (list, tuple)):
        return [toml_data(x) for x in v]
    if isinstance(v, dict):
        return {str(k): toml_data(x) for k, x in v.items()}
    if v is None or not isinstance(v, (bool, int, float, str, datetime.date, datetime.time)):
        raise TypeError(f"no TOML form for {type(v).__name__} {v!r}")
    if isinstance(v, str):
        _string(v)          # refuses what TOML cannot hold
    return v


def to_toml(cfg: Any) -> str:
    """The full effective configuration as TOML (every key, derived values resolved).

    ``loads_config(to_toml(cfg)) == cfg``.
    """
    out = []
    for name in SECTIONS:
        section = getattr(cfg, name)
        out += [f"[{name}]"] + [f"{k} = {toml_value(getattr(section, k))}" for k in section.__struct_fields__] + [""]
    return "\n".join(out)

