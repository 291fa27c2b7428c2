"""Layers of configuration values and their provenance.

A configuration is the bench file with layers laid over it, last wins: a scenario file,
``--set`` texts, a sweep's values, a pytest marker's keywords, ``hil_run(set=...)``, the
board options. Each :class:`Layer` holds its values as TOML would read them (section ->
key -> value) and the label a message names it by. Only text the user typed is parsed
(:func:`set_layer`); values given as values (:func:`value_layer`) stay values.

:class:`Provenance` remembers which layer gave each key, so that one message form names
the layer, the key, the value and what was expected (:meth:`Provenance.error`), whether
the value came from the file, the command line, a sweep or a test.
"""

import difflib
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

from hil.config.tomltext import shown, toml_data

#: Layers whose label names a file of their own: a message names them alone. Other
#: layers are named after the bench file they are laid over ("bench.toml, --set x.y=1").
FILE_KINDS = ("file", "scenario", "sweep")


class ConfigError(Exception):
    """A bench configuration that cannot be used; the message names file, key and problem.

    Attributes
    ----------
    layer : Layer or None
        The layer that gave the value at fault (None: the bench file itself, or no value).
    """

    def __init__(self, message: str, layer: "Layer | None" = None):
        super().__init__(message)
        self.layer = layer


@dataclass(frozen=True)
class Layer:
    """Values laid over a bench file, and how messages name where they came from.

    Attributes
    ----------
    kind : str
        ``file``, ``scenario`` (a scenario file), ``set`` (``--set``, ``--hil-set``),
        ``option`` (``--hil-board`` ...), ``sweep`` (a sweep file's value), ``marker``
        (``@pytest.mark.hil_scenario`` keywords) or ``call`` (``hil_run(set=...)``).
    label : str
        The layer in messages: the file, or the option as typed.
    tables : mapping
        Section -> {key: value}, TOML-shaped (as ``tomllib`` reads it).
    """

    kind: str
    label: str
    tables: Mapping[str, Any] = field(default_factory=dict)


def suggest(name: str, options: Iterable[str], form: str = '"{}"') -> str:
    """`` (did you mean "x"?)`` for the closest of ``options``, or ""."""
    close = difflib.get_close_matches(name, list(options), n=1, cutoff=0.6)
    return f" (did you mean {form.format(close[0])}?)" if close else ""


def _split_key(dotted: str, layer: "Layer", example: str) -> tuple[str, str]:
    parts = dotted.strip().split(".")
    if len(parts) != 2 or not all(parts):
        raise ConfigError(f"{layer.label}: expected {example}", layer)
    return parts[0], parts[1]


def set_layer(text: str, flag: str = "--set", kind: str = "set") -> Layer:
    """A ``SECTION.KEY=VALUE`` text as typed after ``flag``; VALUE is read as a TOML
    value, else as a bare string (``board.kind=serial``)."""
    from hil.bounded import loads_toml     # deep nesting is a TOML error, not a RecursionError
    label = f"{flag} {text}"
    empty = Layer(kind, label)       # named by a message about the text itself
    name, sep, raw = text.partition("=")
    if not sep:
        raise ConfigError(f"{label}: expected SECTION.KEY=VALUE, e.g. gps.pos_noise_m=2", empty)
    section, key = _split_key(name, empty, "SECTION.KEY=VALUE, e.g. gps.pos_noise_m=2")
    raw = raw.strip()
    try:
        parsed = loads_toml(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return Layer(kind, label, {section: {key: raw}})  # a bare word such as serial or /dev/ttyUSB0
    if list(parsed) != ["v"]:
        # "1\nx = 2": more TOML after the value, which would be dropped without a word.
        raise ConfigError(f"{flag} {text!r}: expected one value after '=', got more TOML after it", empty)
    return Layer(kind, label, {section: {key: parsed["v"]}})


def value_layer(kind: str, label: str, dotted_key: str, value: Any) -> Layer:
    """One ``section.key`` given as a value (a sweep's, a test's): no text in between.

    Raises
    ------
    ConfigError
        The key is not ``section.key`` or the value has no TOML form; names ``label``.
    """
    empty = Layer(kind, label)       # named by a message about the value itself
    section, key = _split_key(dotted_key, empty, "a SECTION.KEY name, e.g. wind.north_mps")
    try:
        return Layer(kind, label, {section: {key: toml_data(value)}})
    except TypeError as exc:
        raise ConfigError(f"{label}: [{section}] {key}: {exc}", empty) from None


def read_layer(path: str | Path, kind: str = "file") -> Layer:
    """A TOML file (a bench file, a scenario file) as a layer.

    Raises
    ------
    ConfigError
        The file cannot be read, is not UTF-8 or not TOML (with line and column).
    """
    from hil.bounded import read_bytes      # within a stated size: /dev/zero is refused
    try:
        text = read_bytes(path).decode("utf-8")
    except OSError as e:
        raise ConfigError(f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not UTF-8 text (byte {e.start})") from None
    return text_layer(text, str(path), kind)


def text_layer(text: str, source: str, kind: str = "file") -> Layer:
    """TOML text as a layer named ``source``; a syntax error names line and column."""
    from hil.bounded import loads_toml     # deep nesting is a TOML error, not a RecursionError
    try:
        return Layer(kind, source, loads_toml(text))
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        msg = re.sub(r"\s*\(at .*\)$", "", str(e))
        where = f"line {m.group(1)}, column {m.group(2)}" if m else "end of file"
        raise ConfigError(f"{source}: {where}: TOML syntax error: {msg}") from None


class Provenance:
    """Which layer gave each key of a configuration, to name it in messages."""

    def __init__(self, base: Layer):
        self.base = base
        self.by_key: dict[tuple[str, str], Layer] = {}

    def origin(self, layer: Layer) -> str:
        """How a message names ``layer``: alone when it is a file, else after the bench file."""
        return layer.label if layer.kind in FILE_KINDS else f"{self.base.label}, {layer.label}"

    def layer_of(self, *keys: tuple[str, str] | None) -> Layer:
        """The layer that gave the first of ``keys`` a layer gave, else the bench file."""
        return next((self.by_key[k] for k in keys if k in self.by_key), self.base)

    def error(self, where: str, name: str | None, problem: str, by: tuple[str, str] | None = None,
              *also: tuple[str, str]) -> ConfigError:
        """The one form of a bad value: ``LAYER: [section] key: expected ..., got ...``.

        ``by`` is the (section, key) of the value at fault, ``also`` the other keys a
        check involves; the first of them that a layer over the file gave is named.
        """
        layer = self.layer_of(by, *also)
        head = f"{where} {name}" if name else where
        return ConfigError(f"{self.origin(layer)}: {head}: {problem}", None if layer is self.base else layer)

    def merge(self, layers: Iterable[Layer], sections: Iterable[str]) -> dict:
        """The bench file's tables with ``layers`` laid over them in order, key by key."""
        known = list(sections)
        raw = {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.base.tables.items()}
        for layer in layers:
            for section, table in layer.tables.items():
                if section not in known:
                    raise ConfigError(f"{self.origin(layer)}: [{section}]: unknown section"
                                      + suggest(section, known, "[{}]"), layer)
                if not isinstance(table, dict):
                    raise ConfigError(f"{self.origin(layer)}: [{section}]: expected a table, got {shown(table)}", layer)
                target = raw.setdefault(section, {})
                if not isinstance(target, dict):
                    raise ConfigError(f"{self.base.label}: [{section}]: expected a table, got {shown(target)}")
                for key, value in table.items():
                    target[key] = value
                    self.by_key[(section, key)] = layer
        return raw
