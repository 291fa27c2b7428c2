"""Loading a configuration: the bench file, the layers over it, validated into the model.

msgspec checks types and ranges; this module adds what msgspec does not know: the names
of unknown keys with the closest known one, messages in the one form of
:meth:`~hil.config.layers.Provenance.error` (layer, key, value, what was expected), the
defaults that follow other keys and the open ends of windows. The checks that involve
more than one key are in :mod:`hil.config.checks`.
"""

import dataclasses
import datetime
import math
import re
from pathlib import Path
from typing import Any, Iterable

import msgspec

from hil.config.checks import bad_value, check_across
from hil.config.keys import keys_of, phrase
from hil.config.layers import ConfigError, Layer, Provenance, read_layer, set_layer, suggest, text_layer
from hil.config.sections import SECTIONS, BenchConfig
from hil.config.tomltext import shown

_PATH_RE = re.compile(r"\s*- at `\$(.*)`$")
_MISSING_RE = re.compile(r"missing required field `(\w+)`")


def _prepare(cls: type, table: Any, where: str, by: tuple[str, str], ctx: Provenance) -> dict:
    """Check names and shapes of one table before msgspec converts it; returns the table
    with TOML's spellings turned into the model's (false of a limit: None; 45.0 of an
    integer: 45)."""
    if not isinstance(table, dict):
        raise ctx.error(where, None, f"expected a table, got {shown(table)}", by)
    keys = keys_of(cls)
    out = {}
    for name, v in table.items():
        k = keys.get(name)
        if k is None:
            raise ctx.error(where, name, "unknown key" + suggest(name, keys), by if by[1] else (by[0], name))
        if k.x("limit") and v is False:
            v = None
        elif k.base is int and isinstance(v, float) and v.is_integer() and math.isfinite(v):
            v = int(v)
        elif k.base is datetime.date and isinstance(v, datetime.datetime):
            raise bad_value(ctx, where, k, v, by if by[1] else (by[0], name))
        elif k.base == "windows":
            label = f"[[{by[0]}.{name}]]"
            if not isinstance(v, list) or not all(isinstance(w, dict) for w in v):
                raise ctx.error(where, name, f"expected an array of tables ({label}), got {shown(v)}", (by[0], name))
            v = [_prepare(k.window, w, f"{label} #{i + 1}", (by[0], name), ctx) for i, w in enumerate(v)]
        out[name] = v
    return out


def _convert(cls: type, table: dict, where: str, section: str, ctx: Provenance) -> Any:
    """msgspec's conversion of one prepared table; its errors become ours."""
    try:
        return msgspec.convert(table, cls, strict=True)
    except msgspec.ValidationError as exc:
        text = str(exc)
        m = _PATH_RE.search(text)
        path = re.findall(r"\.(\w+)|\[(\d+)\]", m.group(1)) if m else []
        keys, at, label = keys_of(cls), where, ""
        item_table: Any = table
        k = None
        for name, index in path:
            if name and k is None:
                k = keys[name]
                item_table = table.get(name)
            elif index and k is not None and k.base == "windows":
                i = int(index)
                label, item_table = f"[[{section}.{k.name}]] #{i + 1}", item_table[i]
                keys, k, table = keys_of(k.window), None, item_table
            else:
                break   # an element of an array: the message shows the whole value
        by = (section, path[0][0]) if path else (section, "")
        if k is None:
            missing = _MISSING_RE.search(text)
            if missing:
                mk = keys[missing.group(1)]
                raise ctx.error(label or at, mk.name, f"missing, expected {phrase(mk)}", by) from None
            raise ctx.error(label or at, None, text.split(" - at ")[0], by) from None
        raise bad_value(ctx, label or at, k, table[k.name], by, table) from None


def _gt_keys(cls: type, obj: Any, table: dict, where: str, by: tuple[str, str], ctx: Provenance) -> None:
    for k in keys_of(cls).values():
        other = k.x("gt_key")
        mine, theirs = getattr(obj, k.name), getattr(obj, other, None) if other else None
        if other and None not in (mine, theirs) and not mine > theirs:
            mine_by = by if by[1] else (by[0], k.name)
            raise ctx.error(where, k.name, f"expected {phrase(k, msgspec.structs.asdict(obj))}, got "
                            f"{shown(table.get(k.name, mine))}", mine_by, by if by[1] else (by[0], other))


def _build(cls: type, table: Any, section: str, ctx: Provenance) -> Any:
    where = f"[{section}]"
    prepared = _prepare(cls, table, where, (section, ""), ctx)
    obj = _convert(cls, prepared, where, section, ctx)
    _gt_keys(cls, obj, prepared, where, (section, ""), ctx)
    for k in keys_of(cls).values():
        if k.base == "windows":
            for i, (w, raw) in enumerate(zip(getattr(obj, k.name), prepared.get(k.name, ()))):
                _gt_keys(k.window, w, raw, f"[[{section}.{k.name}]] #{i + 1}", (section, k.name), ctx)
    return obj


def _resolve(cfg: BenchConfig) -> BenchConfig:
    """Fill the derived defaults and the open window ends (end of the run)."""
    sections = {}
    for name, cls in SECTIONS.items():
        sec = getattr(cfg, name)
        changes = {}
        for k in keys_of(cls).values():
            if k.x("derived") and getattr(sec, k.name) is None:
                src_section, src_key = k.x("derived").split(".")
                value = getattr(getattr(cfg, src_section), src_key)
                changes[k.name] = float(value) if isinstance(value, int) and not isinstance(value, bool) else value
            if k.base == "windows":
                changes[k.name] = tuple(
                    msgspec.structs.replace(w, end_s=cfg.scenario.duration_s)
                    if getattr(w, "end_s", 0.0) is None else w for w in getattr(sec, k.name))
        sections[name] = msgspec.structs.replace(sec, **changes) if changes else sec
    return dataclasses.replace(cfg, **sections)


def build_config(base: Layer, layers: Iterable[Layer] = ()) -> BenchConfig:
    """The validated configuration of the bench file ``base`` with ``layers`` over it.

    Raises
    ------
    ConfigError
        Naming the layer that gave the value at fault (:meth:`Provenance.error`).
    """
    prov = Provenance(base)
    raw = prov.merge(layers, SECTIONS)
    for section in raw:
        if section not in SECTIONS:
            raise prov.error(f"[{section}]", None, "unknown section" + suggest(section, SECTIONS, "[{}]"))
    built = {name: _build(cls, raw.get(name, {}), name, prov) for name, cls in SECTIONS.items()}
    cfg = _resolve(BenchConfig(**built, source=base.label))
    check_across(cfg, prov)
    return cfg


def as_layers(overrides: Iterable[str | Layer]) -> list[Layer]:
    """``--set`` texts as layers; layers as they are."""
    return [o if isinstance(o, Layer) else set_layer(o) for o in overrides]


def loads_config(text: str, source: str = "<string>", overrides: Iterable[str | Layer] = ()) -> BenchConfig:
    """Parse and validate TOML text; ``source`` names it in messages.

    Parameters
    ----------
    text, source
        The bench file's text and its name.
    overrides
        Layers over it in order, last wins: :class:`~hil.config.layers.Layer` records or
        ``SECTION.KEY=VALUE`` texts as ``--set`` takes them.

    Raises
    ------
    ConfigError
        Syntax error (with line and column), unknown section or key, wrong type or
        a value out of its range.
    """
    return build_config(text_layer(text, source), as_layers(overrides))


def load_config(path: str | Path, overrides: Iterable[str | Layer] = ()) -> BenchConfig:
    """Read a bench file, lay ``overrides`` over it and validate.

    Parameters
    ----------
    path
        The TOML file.
    overrides
        Layers in order, last wins: :class:`~hil.config.layers.Layer` records or
        ``SECTION.KEY=VALUE`` texts; a text's VALUE is read as a TOML value, else as a
        bare string (``board.kind=serial``).

    Raises
    ------
    ConfigError
        The file cannot be read or the configuration is invalid.
    """
    base = read_layer(path)
    return build_config(base, as_layers(overrides))


def default_config() -> BenchConfig:
    """The configuration an empty bench.toml gives (the thesis HIL scenario)."""
    return build_config(Layer("file", "<defaults>", {}))
