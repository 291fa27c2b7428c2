"""Checks of command-line values that click's own types let through (issue 29)."""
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
