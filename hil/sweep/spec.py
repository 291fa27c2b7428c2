"""A sweep file: what is varied, how, and the runs it expands to.

A sweep file names a base bench file and the keys to vary (exactly the ``hil run --set``
keys); :func:`load_sweep` reads and checks it, :func:`expand` turns it into
:class:`RunSpec` records, each a complete list of ``--set`` overrides on the base file.
Every expanded run is validated by the bench's own configuration model before anything
flies, so a bad value is reported with the sweep file and the ``[[sweep.param]]`` that
produced it.

Reproducibility: random draws come from a generator seeded with ``(sweep seed, run
index, parameter index)`` and each run's ``scenario.seed`` from ``(sweep seed, run
index)``, so a run's values do not depend on how many runs the sweep has, and any run is
repeated alone with the ``hil run`` command :meth:`RunSpec.command` gives.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import re
import shlex
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hil.bounded import input_problem, loads_toml, read_bytes
from hil.config.tomltext import toml_value

MODES = ("grid", "random", "list")
DISTRIBUTIONS = ("normal", "uniform", "choice")
#: A sweep larger than this is refused: it is almost always a typo in a linspace count.
MAX_RUNS = 100_000
#: Draws of a truncated normal before the truncation is called impossible.
MAX_TRUNCATION_DRAWS = 10_000

_TOP_KEYS = ("base", "sweep")
_SWEEP_KEYS = ("name", "mode", "seed", "runs", "set", "param")
#: What a sweep's name may be: it names its directory, runs/sweep-<name>-<time>.
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9._-]{0,99}")
_PARAM_KEYS = ("key", "values", "linspace", "dist", "mean", "sd", "low", "high", "integer")


class SweepError(Exception):
    """A sweep file that cannot be used; the message names the file and the entry."""


@dataclass(frozen=True)
class Param:
    """One ``[[sweep.param]]``: a ``--set`` key and how its values are chosen."""

    key: str
    values: tuple = ()
    dist: str = ""
    mean: float = 0.0
    sd: float = 0.0
    low: float = -math.inf
    high: float = math.inf
    integer: bool = False

    def draw(self, seed: int, run_index: int, param_index: int) -> Any:
        """The value of this parameter in random run ``run_index`` (deterministic)."""
        import numpy as np
        rng = np.random.default_rng([seed, run_index, param_index])
        if self.dist == "choice" or (not self.dist and self.values):
            value: Any = self.values[int(rng.integers(len(self.values)))]
        elif self.dist == "uniform":
            value = float(rng.uniform(self.low, self.high))
        else:
            for _ in range(MAX_TRUNCATION_DRAWS):
                value = float(rng.normal(self.mean, self.sd))
                if self.low <= value <= self.high:
                    break
            else:  # pragma: no cover - load_sweep refuses truncations this narrow
                raise SweepError(f"{self.key}: no draw inside [{self.low}, {self.high}]")
        if self.integer and isinstance(value, float):
            value = int(round(value))
        return value


@dataclass(frozen=True)
class SweepSpec:
    """A loaded sweep file.

    Attributes
    ----------
    path : Path
        The sweep file.
    base : Path
        The bench file every run starts from (relative paths are taken from the sweep
        file's directory).
    name, mode, seed, runs :
        ``[sweep]`` settings; ``runs`` only counts in random mode.
    fixed : tuple of str
        ``[sweep] set``: ``--set`` overrides applied to every run before the swept ones.
    params : tuple of Param
    """

    path: Path
    base: Path
    name: str
    mode: str
    seed: int
    runs: int
    fixed: tuple
    params: tuple

    @property
    def keys(self) -> list[str]:
        return [p.key for p in self.params]

    @property
    def size(self) -> int:
        """How many runs the sweep has."""
        if self.mode == "grid":
            return math.prod(len(p.values) for p in self.params)
        if self.mode == "list":
            return len(self.params[0].values)
        return self.runs

    def to_json(self) -> dict:
        """The spec as plain data, for sweep.json."""
        return {"file": str(self.path), "base": str(self.base), "name": self.name, "mode": self.mode,
                # A grid's or list's size follows from its values (``runs`` is random mode's).
                "seed": self.seed, "runs": self.runs if self.mode == "random" else self.size, "set": list(self.fixed),
                "params": [{k: v for k, v in p.__dict__.items()
                            if v not in ((), "", False) and not (isinstance(v, float) and math.isinf(v))}
                           for p in self.params]}


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its index, swept values and every override it is flown with."""

    index: int
    values: dict            # swept key -> value
    seed: int
    overrides: tuple = field(default=())

    @property
    def run_id(self) -> str:
        """A hash of the run's parameters: the key ``--resume`` matches finished runs on."""
        text = json.dumps(list(self.overrides), separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def command(self, base: Path | str) -> str:
        """The ``hil run`` command that repeats this run alone."""
        sets = " ".join(f"--set {shlex.quote(o)}" for o in self.overrides)
        return f"hil run {shlex.quote(str(base))} {sets}"


# ----------------------------------------------------------------------------- loading


class _Where:
    def __init__(self, path: Path):
        self.path = path

    def error(self, where: str, problem: str) -> SweepError:
        return SweepError(f"{self.path}: {where}: {problem}")


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _suggest(name: str, options) -> str:
    import difflib
    close = difflib.get_close_matches(name, list(options), n=1)
    return f' (did you mean "{close[0]}"?)' if close else ""


def _unknown(table: dict, allowed: tuple, where: str, w: _Where) -> None:
    for k in table:
        if k not in allowed:
            raise w.error(where, f'unknown key "{k}"' + _suggest(k, allowed)
                          + f"; expected one of {', '.join(allowed)}")


def _param(raw: Any, i: int, mode: str, w: _Where) -> Param:
    where = f"[[sweep.param]] #{i + 1}"
    if not isinstance(raw, dict):
        raise w.error(where, "expected a table")
    _unknown(raw, _PARAM_KEYS, where, w)
    key = raw.get("key")
    if not isinstance(key, str) or key.count(".") != 1:
        raise w.error(where, f"key: expected SECTION.KEY as for --set, got {key!r}")
    where = f'[[sweep.param]] #{i + 1} (key = "{key}")'
    given = [k for k in ("values", "linspace", "dist") if k in raw]
    if mode != "random" and given != ["values"] and given != ["linspace"]:
        raise w.error(where, f"{mode} mode: give exactly one of values = [...] or linspace = [start, stop, n]")
    if mode == "random" and given not in (["dist"], ["values"], ["values", "dist"]):
        raise w.error(where, 'random mode: give dist = "normal" | "uniform" | "choice" (or values = [...])')
    values: tuple = ()
    if "values" in raw:
        if not isinstance(raw["values"], list) or not raw["values"]:
            raise w.error(where, "values: expected a non-empty array")
        values = tuple(raw["values"])
    if "linspace" in raw:
        ls = raw["linspace"]
        if (not isinstance(ls, list) or len(ls) != 3 or not all(_number(x) for x in ls[:2])
                or not isinstance(ls[2], int) or isinstance(ls[2], bool) or not 1 <= ls[2] <= MAX_RUNS):
            raise w.error(where, f"linspace: expected [start, stop, n] with n a whole number 1..{MAX_RUNS}, got {ls!r}")
        start, stop, n = float(ls[0]), float(ls[1]), ls[2]
        # Twelve significant digits: 3.05, not 3.0500000000000003, in every table and --set.
        values = tuple(start if n == 1 else float(f"{start + (stop - start) * j / (n - 1):.12g}") for j in range(n))
    dist = raw.get("dist", "")
    if dist:
        if dist not in DISTRIBUTIONS:
            raise w.error(where, f"dist: expected one of {', '.join(DISTRIBUTIONS)}, got {dist!r}")
        if "values" in raw and dist != "choice":
            raise w.error(where, f'values belong to dist = "choice", not "{dist}"')
        need = {"normal": ("mean", "sd"), "uniform": ("low", "high"), "choice": ("values",)}[dist]
        for k in need:
            if k not in raw:
                raise w.error(where, f'dist = "{dist}" needs {k}')
        for k in ("mean", "sd", "low", "high"):
            if k in raw and not _number(raw[k]):
                raise w.error(where, f"{k}: expected a finite number, got {raw[k]!r}")
    elif any(k in raw for k in ("mean", "sd", "low", "high")):
        raise w.error(where, "mean, sd, low and high belong to a dist")
    low, high = float(raw.get("low", -math.inf)), float(raw.get("high", math.inf))
    if low > high or (dist == "uniform" and not low < high):
        raise w.error(where, f"expected low < high, got low = {low}, high = {high}")
    sd = float(raw.get("sd", 0.0))
    if dist == "normal":
        if sd <= 0:
            raise w.error(where, f"sd: expected > 0, got {sd}")
        mean = float(raw["mean"])
        # Refuse a truncation that leaves (almost) no probability to draw from.
        lo_z, hi_z = (low - mean) / sd, (high - mean) / sd
        mass = 0.5 * (math.erf(hi_z / math.sqrt(2)) - math.erf(lo_z / math.sqrt(2)))
        if mass < 1e-3:
            raise w.error(where, f"low/high keep {mass:.1e} of the normal's probability: widen them")
    integer = raw.get("integer", False)
    if not isinstance(integer, bool):
        raise w.error(where, f"integer: expected true or false, got {integer!r}")
    return Param(key=key, values=values, dist=dist, mean=float(raw.get("mean", 0.0)), sd=sd,
                 low=low, high=high, integer=integer)


def _settings(sw: dict, path: Path, w: _Where) -> tuple:
    """``[sweep]`` name, mode, seed, runs and set, checked."""
    name = sw.get("name", path.stem)
    if not isinstance(name, str) or not name:
        raise w.error("[sweep] name", f"expected a non-empty string, got {name!r}")
    if not _PLAIN_NAME.fullmatch(name):
        # The name becomes a directory under runs/: "x/../../escaped" would write elsewhere.
        raise w.error("[sweep] name", f"expected a plain name (letters, digits, '.', '-', '_'; not "
                      f"starting with '.'; at most 100 characters), got {name[:120]!r}")
    mode = sw.get("mode", "grid")
    if mode not in MODES:
        raise w.error("[sweep] mode", f"expected one of {', '.join(MODES)}, got {mode!r}" + _suggest(str(mode), MODES))
    seed = sw.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise w.error("[sweep] seed", f"expected a whole number >= 0, got {seed!r}")
    runs = sw.get("runs", 0)
    if mode == "random":
        if not isinstance(runs, int) or isinstance(runs, bool) or not 1 <= runs <= MAX_RUNS:
            raise w.error("[sweep] runs", f"random mode: expected a whole number 1..{MAX_RUNS}, got {runs!r}")
    elif "runs" in sw:
        raise w.error("[sweep] runs", f"only for random mode (a {mode} sweep's size follows from its values)")
    fixed = sw.get("set", [])
    if not isinstance(fixed, list) or not all(isinstance(s, str) and "=" in s for s in fixed):
        raise w.error("[sweep] set", 'expected an array of "SECTION.KEY=VALUE" strings')
    return name, mode, seed, runs, fixed


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (its structure; :func:`validate` checks the values).

    Raises
    ------
    SweepError
        The file cannot be read or parsed, or an entry is missing or malformed; the
        message names the file and the entry.
    """
    path = Path(path)
    w = _Where(path)
    try:
        raw = loads_toml(read_bytes(path).decode("utf-8"))
    except OSError as exc:
        raise SweepError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise SweepError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{path}: TOML syntax error: {exc}") from None
    _unknown(raw, _TOP_KEYS, "top level", w)
    base = raw.get("base")
    if not isinstance(base, str) or not base:
        raise w.error("base", 'expected the bench file the runs start from, e.g. base = "bench.toml"')
    base_path = Path(os.path.normpath(Path(base) if Path(base).is_absolute() else path.parent / base))
    problem = input_problem(base_path)
    if problem:
        raise w.error("base", f"{base_path}: {problem}")
    if base_path.resolve() == path.resolve():
        raise w.error("base", f"{base_path} is this sweep file: expected the bench file the runs start from")
    sw = raw.get("sweep")
    if not isinstance(sw, dict):
        raise w.error("[sweep]", "missing: expected a [sweep] table with name, mode and [[sweep.param]]")
    _unknown(sw, _SWEEP_KEYS, "[sweep]", w)
    name, mode, seed, runs, fixed = _settings(sw, path, w)
    raw_params = sw.get("param", [])
    if not isinstance(raw_params, list) or not raw_params:
        raise w.error("[[sweep.param]]", "expected at least one [[sweep.param]] table")
    params = tuple(_param(p, i, mode, w) for i, p in enumerate(raw_params))
    keys = [p.key for p in params]
    for k in keys:
        if keys.count(k) > 1:
            raise w.error(f'[[sweep.param]] key = "{k}"', "swept twice")
    if mode == "list":
        lengths = {p.key: len(p.values) for p in params}
        if len(set(lengths.values())) != 1:
            raise w.error("[[sweep.param]]", f"list mode: every param needs the same number of values, got {lengths}")
    if mode == "grid" and math.prod(len(p.values) for p in params) > MAX_RUNS:
        raise w.error("[[sweep.param]]", f"grid of {math.prod(len(p.values) for p in params)} runs: "
                      f"more than {MAX_RUNS}")
    return SweepSpec(path=path, base=base_path, name=name, mode=mode, seed=seed, runs=runs,
                     fixed=tuple(fixed), params=params)


# ---------------------------------------------------------------------------- expanding


def run_seed(sweep_seed: int, index: int) -> int:
    """``scenario.seed`` of run ``index``: 31 bits from a SeedSequence of both."""
    import numpy as np
    return int(np.random.SeedSequence([sweep_seed, index]).generate_state(1)[0]) >> 1


def expand(spec: SweepSpec) -> list[RunSpec]:
    """Every run of the sweep, in index order.

    grid: the cartesian product, the last param varying fastest; list: the i-th value of
    every param; random: ``runs`` draws.
    """
    if spec.mode == "grid":
        combos = list(itertools.product(*(p.values for p in spec.params)))
    elif spec.mode == "list":
        combos = list(zip(*(p.values for p in spec.params)))
    else:
        combos = [tuple(p.draw(spec.seed, i, j) for j, p in enumerate(spec.params)) for i in range(spec.runs)]
    seed_swept = "scenario.seed" in spec.keys
    out = []
    for i, combo in enumerate(combos):
        values = dict(zip(spec.keys, combo))
        seed = int(values["scenario.seed"]) if seed_swept else run_seed(spec.seed, i)
        # The text of the hil run command that repeats the run (and its run_id).
        overrides = list(spec.fixed) + [f"{k}={toml_value(v)}" for k, v in values.items()]
        if not seed_swept:
            overrides.append(f"scenario.seed={seed}")
        out.append(RunSpec(index=i, values=values, seed=seed, overrides=tuple(overrides)))
    return out


def validate(spec: SweepSpec, runs: list[RunSpec]) -> None:
    """Check every run's configuration with the bench's configuration model.

    Raises
    ------
    SweepError
        Naming the sweep file, the ``[[sweep.param]]`` (or ``[sweep] set``) and the value,
        with the configuration model's own message.
    """
    from hil.config import ConfigError, build_config, read_layer, set_layer
    first_of: dict[str, RunSpec] = {}
    for run in runs:
        twin = first_of.setdefault(run.run_id, run)
        if twin is not run:
            # One run_id for two runs: --resume could never tell them apart, and a sweep
            # that flew one would wait for the other forever.
            same = ", ".join(f"{k} = {v!r}" for k, v in run.values.items())
            raise SweepError(f"{spec.path}: runs {twin.index} and {run.index} are the same run ({same}): "
                             "expected every run to differ in a swept value")
    try:
        base = read_layer(spec.base)        # read once for every run
        fixed = [set_layer(text, f"{spec.path}: [sweep] set", "sweep") for text in spec.fixed]
        build_config(base, fixed)
        for run in runs:
            build_config(base, [*fixed, *_run_layers(spec, run)])
    except ConfigError as exc:
        # Every layer of a sweep names the sweep file; the base file alone names itself.
        raise SweepError(str(exc) if exc.layer is not None else f"{spec.path}: base: {exc}") from None


def _run_layers(spec: SweepSpec, run: RunSpec) -> list:
    """The swept values of ``run`` as layers, each naming its ``[[sweep.param]]``."""
    from hil.config import value_layer
    layers = [value_layer("sweep", f'{spec.path}: [[sweep.param]] #{j + 1} (key = "{k}"), value {v!r}', k, v)
              for j, (k, v) in enumerate(run.values.items())]
    if "scenario.seed" not in spec.keys:
        layers.append(value_layer("sweep", f"{spec.path}: run {run.index}: scenario.seed from [sweep] seed",
                                  "scenario.seed", run.seed))
    return layers
