"""Command-line values: the checks click's own types let through (issue 29), and the
board options as configuration layers (:func:`board_layers`, for `hil run` and the pytest
plugin alike)."""
from __future__ import annotations

import math

import click


def finite(ctx, param, value):
    """Refuse nan and inf, which click's FloatRange lets through (a nan compares false)."""
    if value is not None and not math.isfinite(value):
        raise click.BadParameter(f"expected a finite number, got {value}")
    return value


def not_empty(ctx, param, value):
    """Refuse an empty path (``--out ""``), which would otherwise mean the default or the
    current directory without a word."""
    if value is not None and not str(value).strip():
        raise click.BadParameter("expected a directory, got an empty string")
    return value


def board_layers(options) -> list:
    """The board options of a command line as configuration layers, named as typed.

    Parameters
    ----------
    options : iterable of (str, str, object)
        ``(section.key, option, value)``: ``("board.kind", "--board", "native")``; a
        value of None (the option not given) adds nothing.

    Returns
    -------
    list of hil.config.Layer
        One layer per option given, in order: a bad value is reported as
        ``bench.toml, --board native: [board] firmware: expected ...``.
    """
    from hil.config import value_layer
    return [value_layer("option", f"{option} {value}", key, value) for key, option, value in options
            if value is not None]
