"""The model, read: each key's type, default, range and what it accepts, as text.

:func:`keys_of` turns a struct's annotations into :class:`Key` records; messages and the
key reference (:mod:`hil.config.docs`) write ranges with :func:`range_text` and what a
key accepts with :func:`phrase`.
"""

import datetime
import functools
import types
import typing
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import msgspec

from hil.config.schema import LOCAL_AREA_M, Points
from hil.config.tomltext import toml_value
from hil.config.windows import Window



@dataclass(frozen=True)
class Key:
    """One key of a struct as the model declares it (see :func:`key`)."""

    name: str
    base: Any              # float, int, bool, str, datetime.date, datetime.time, "points", "windows"
    default: Any
    optional: bool         # None allowed: a derived default, a limit's false, an open end
    meta: msgspec.Meta | None
    choices: tuple = ()    # a Literal's values
    item: type[Window] | None = None   # the struct of a windows entry
    alternative: str = ""  # a string a number key also takes ("trim")

    @property
    def window(self) -> type[Window]:
        """The struct of one entry of a ``windows`` key."""
        assert self.item is not None, f"{self.name} is not a windows key"
        return self.item

    def x(self, name: str, default: Any = None) -> Any:
        """An ``extra`` item of the key's metadata."""
        return ((self.meta.extra or {}) if self.meta else {}).get(name, default)

    @property
    def targets(self) -> tuple[tuple[str, str], ...]:
        """``(component.parameter, transform)`` of every parameter the key sets."""
        to = self.x("to")
        if not to:
            return ()
        if isinstance(to, str):
            return ((to, self.x("via", "")),)
        return tuple((t, "") if isinstance(t, str) else tuple(t) for t in to)

    @property
    def unit(self) -> str:
        return self.x("unit", "")

    @property
    def doc(self) -> str:
        return self.meta.description if self.meta and self.meta.description else ""

    @property
    def required(self) -> bool:
        return self.default is msgspec.NODEFAULT


def _unwrap(tp: Any) -> tuple[Any, msgspec.Meta | None]:
    if typing.get_origin(tp) is Annotated:
        args = typing.get_args(tp)
        metas = [m for m in args[1:] if isinstance(m, msgspec.Meta)]
        return args[0], metas[-1] if metas else None
    return tp, None


@functools.cache
def keys_of(cls: type) -> dict[str, Key]:
    """The keys of a section or window struct, in declaration order."""
    hints = typing.get_type_hints(cls, include_extras=True)
    out = {}
    for f in msgspec.structs.fields(cls):
        tp, meta = _unwrap(hints[f.name])
        optional = False
        alternative = ""
        choices: tuple = ()
        item = None
        if typing.get_origin(tp) in (typing.Union, types.UnionType):
            args = typing.get_args(tp)
            optional = type(None) in args
            lits = [a for a in args if typing.get_origin(a) is Literal]
            alternative = typing.get_args(lits[0])[0] if lits else ""
            rest = [a for a in args if a is not type(None) and typing.get_origin(a) is not Literal]
            tp, meta = _unwrap(rest[0])
        if typing.get_origin(tp) is Literal:
            choices = typing.get_args(tp)
            base: Any = type(choices[0])
        elif tp == Points:
            base = "points"
        elif typing.get_origin(tp) is tuple:
            base, item = "windows", typing.get_args(tp)[0]
        else:
            base = tp
        default = f.default if f.default is not msgspec.NODEFAULT else (
            f.default_factory() if f.default_factory is not msgspec.NODEFAULT else msgspec.NODEFAULT)
        out[f.name] = Key(f.name, base, default, optional, meta, choices, item, alternative or "")
    return out




def fmt(x: Any) -> str:
    """A bound or a number in prose (ranges, messages): 0 rather than 0.0, as a reader writes it."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def _bounds_of(meta: msgspec.Meta | None) -> str:
    if meta is None:
        return ""
    lo = ("[", meta.ge) if meta.ge is not None else ("(", meta.gt) if meta.gt is not None else None
    hi = ("]", meta.le) if meta.le is not None else (")", meta.lt) if meta.lt is not None else None
    if lo and hi:
        return f"{lo[0]}{fmt(lo[1])}, {fmt(hi[1])}{hi[0]}"
    if lo:
        return f"{'>=' if lo[0] == '[' else '>'} {fmt(lo[1])}"
    if hi:
        return f"{'<=' if hi[0] == ']' else '<'} {fmt(hi[1])}"
    return ""


def range_text(k: Key) -> str:
    """The key's range as the doc and the messages write it ("" when none)."""
    if k.base == "points":
        assert k.meta is not None  # a points key declares its lengths (see key())
        n = f"{k.meta.min_length} to {k.meta.max_length}"
        return f"{n} pairs, each coordinate in [{fmt(-LOCAL_AREA_M)}, {fmt(LOCAL_AREA_M)}]"
    if k.base is datetime.date:
        return f"{k.x('ge_date')} to {k.x('le_date')}"
    if k.choices and k.base is int:
        return ", ".join(map(str, k.choices))
    s = _bounds_of(k.meta)
    if k.x("gt_key"):
        s = (s + ", " if s else "") + f"> {k.x('gt_key')}"
    return s


def phrase(k: Key, table: dict | None = None) -> str:
    """What a key accepts, as a phrase for messages and the reference table."""
    b = k.base
    rng = range_text(k)
    if b in (float, int):
        noun = "a number" if b is float else "an integer"
        if k.choices:
            return "one of " + rng
        bounds = _bounds_of(k.meta)
        s = noun + (f" in {bounds}" if bounds.startswith(("[", "(")) else f" {bounds}" if bounds else "")
        if k.x("gt_key"):
            other = (table or {}).get(k.x("gt_key"))
            s += f" > {k.x('gt_key')}" + (f" ({fmt(other)})" if other is not None else "")
        if k.alternative:
            s = f'"{k.alternative}" or {s}'
        if k.x("limit"):
            s += " or false"
        return s
    if b is bool:
        return "true or false"
    if b is str and k.choices:
        return ("one of " if len(k.choices) > 1 else "") + ", ".join(toml_value(c) for c in k.choices)
    if b is str:
        return "a string"
    if b is datetime.time:
        return 'a time "HH:MM:SS"'
    if b is datetime.date:
        return f'a date "YYYY-MM-DD" from {rng}'
    if b == "points":
        assert k.meta is not None  # a points key declares its lengths (see key())
        return (f"an array of {k.meta.min_length} to {k.meta.max_length} [north_m, east_m] number pairs, "
                f"each in [{fmt(-LOCAL_AREA_M)}, {fmt(LOCAL_AREA_M)}]")
    if b == "windows":
        return "an array of tables"
    raise ValueError(f"unknown key type {b!r}")
