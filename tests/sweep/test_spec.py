"""Sweep files: expansion (grid, list, random), reproducibility, and clear refusals."""
from __future__ import annotations

import json
import math

import pytest

from hil.sweep.spec import SweepError, expand, load_sweep, run_seed, validate
from tests.sweep.conftest import GRID_2X2


def test_grid_is_the_cartesian_product_last_key_fastest(write_sweep):
    spec = load_sweep(write_sweep(GRID_2X2))
    runs = expand(spec)
    assert [tuple(r.values.values()) for r in runs] == [(2.8, 0.0), (2.8, 3.0), (3.0, 0.0), (3.0, 3.0)]
    assert [r.index for r in runs] == [0, 1, 2, 3]
    # Fixed overrides first, then the swept keys, then the derived seed.
    assert runs[1].overrides == ("scenario.duration_s=6.0", "output.plots=false", "ir.roll_vmax_v=2.8",
                                 "wind.east_mps=3.0", f"scenario.seed={runs[1].seed}")


def test_linspace_gives_n_evenly_spaced_values_with_both_ends(write_sweep):
    spec = load_sweep(write_sweep("""
        [sweep]
        mode = "grid"
        [[sweep.param]]
        key = "ir.roll_vmax_v"
        linspace = [2.5, 3.1, 13]
    """))
    values = [r.values["ir.roll_vmax_v"] for r in expand(spec)]
    assert len(values) == 13 and values[0] == 2.5 and values[-1] == 3.1
    assert all(math.isclose(b - a, 0.05, abs_tol=1e-12) for a, b in zip(values, values[1:]))


def test_list_mode_pairs_the_ith_values(write_sweep):
    spec = load_sweep(write_sweep("""
        [sweep]
        mode = "list"
        [[sweep.param]]
        key = "wind.north_mps"
        values = [1.0, 2.0, 3.0]
        [[sweep.param]]
        key = "gps.talker"
        values = ["GP", "GN", "GP"]
    """))
    runs = expand(spec)
    assert [(r.values["wind.north_mps"], r.values["gps.talker"]) for r in runs] == [
        (1.0, "GP"), (2.0, "GN"), (3.0, "GP")]
    assert 'gps.talker="GN"' in runs[1].overrides


RANDOM = """
[sweep]
mode = "random"
runs = {runs}
seed = 11
[[sweep.param]]
key = "gps.pos_noise_m"
dist = "uniform"
low = 0.5
high = 3.0
[[sweep.param]]
key = "wind.east_mps"
dist = "normal"
mean = 1.0
sd = 2.0
low = -1.0
high = 4.0
[[sweep.param]]
key = "gps.num_sats"
dist = "choice"
values = [5, 8, 12]
"""


def test_random_draws_lie_in_their_distributions_and_are_reproducible(write_sweep):
    spec = load_sweep(write_sweep(RANDOM.format(runs=200)))
    runs = expand(spec)
    assert len(runs) == 200
    noise = [r.values["gps.pos_noise_m"] for r in runs]
    wind = [r.values["wind.east_mps"] for r in runs]
    assert all(0.5 <= v <= 3.0 for v in noise)
    assert all(-1.0 <= v <= 4.0 for v in wind)           # truncation holds
    assert {r.values["gps.num_sats"] for r in runs} == {5, 8, 12}
    # 200 uniform draws on [0.5, 3]: mean 1.75, sd of the mean 0.72/sqrt(200) = 0.05.
    assert abs(sum(noise) / 200 - 1.75) < 0.2
    assert expand(load_sweep(spec.path)) == runs           # same file, same runs


def test_a_runs_values_do_not_depend_on_the_sweep_size(write_sweep):
    small = expand(load_sweep(write_sweep(RANDOM.format(runs=5), name="a.toml")))
    large = expand(load_sweep(write_sweep(RANDOM.format(runs=20), name="b.toml")))
    assert [r.overrides for r in small] == [r.overrides for r in large[:5]]


def test_seeds_derive_from_sweep_seed_and_index_unless_swept(write_sweep):
    spec = load_sweep(write_sweep(GRID_2X2))
    runs = expand(spec)
    assert [r.seed for r in runs] == [run_seed(3, i) for i in range(4)]
    assert len({r.seed for r in runs}) == 4
    swept = expand(load_sweep(write_sweep("""
        [sweep]
        mode = "list"
        [[sweep.param]]
        key = "scenario.seed"
        values = [4, 5]
    """, name="s.toml")))
    assert [r.seed for r in swept] == [4, 5]
    assert all(sum(o.startswith("scenario.seed=") for o in r.overrides) == 1 for r in swept)


def test_run_ids_differ_per_parameter_set_and_commands_repeat_the_run(write_sweep):
    runs = expand(load_sweep(write_sweep(GRID_2X2)))
    assert len({r.run_id for r in runs}) == 4
    cmd = runs[2].command("bench.toml")
    assert cmd.startswith("hil run bench.toml --set scenario.duration_s=6.0")
    assert "--set ir.roll_vmax_v=3.0" in cmd and f"--set scenario.seed={runs[2].seed}" in cmd


@pytest.mark.parametrize("body, expected", [
    ('[sweep]\nmode = "grd"\n[[sweep.param]]\nkey = "wind.east_mps"\nvalues = [1]\n',
     '[sweep] mode: expected one of grid, random, list, got \'grd\' (did you mean "grid"?)'),
    ('[sweep]\n[[sweep.param]]\nkey = "wind.east_mps"\nvalue = [1]\n',
     '[[sweep.param]] #1: unknown key "value" (did you mean "values"?)'),
    ('[sweep]\n[[sweep.param]]\nkey = "wind.east_mps"\nlinspace = [0, 1]\n',
     '[[sweep.param]] #1 (key = "wind.east_mps"): linspace: expected [start, stop, n]'),
    ('[sweep]\nmode = "list"\n[[sweep.param]]\nkey = "wind.east_mps"\nvalues = [1, 2]\n'
     '[[sweep.param]]\nkey = "wind.north_mps"\nvalues = [1]\n',
     "list mode: every param needs the same number of values"),
    ('[sweep]\nmode = "random"\nruns = 3\n[[sweep.param]]\nkey = "wind.east_mps"\ndist = "normal"\nmean = 0\n',
     'dist = "normal" needs sd'),
    ('[sweep]\nmode = "random"\nruns = 3\n[[sweep.param]]\nkey = "wind.east_mps"\ndist = "normal"\n'
     'mean = 0\nsd = 1\nlow = 40\nhigh = 41\n', "of the normal's probability"),
    ('[sweep]\nmode = "random"\n[[sweep.param]]\nkey = "wind.east_mps"\ndist = "uniform"\nlow = 0\nhigh = 1\n',
     "[sweep] runs: random mode: expected a whole number"),
    ('[sweep]\n[[sweep.param]]\nkey = "east_mps"\nvalues = [1]\n', "key: expected SECTION.KEY"),
    ('[sweep]\nmode = "grid"\n', "expected at least one [[sweep.param]]"),
])
def test_a_malformed_sweep_file_is_refused_naming_the_entry(write_sweep, body, expected):
    path = write_sweep(body)
    with pytest.raises(SweepError) as err:
        load_sweep(path)
    assert str(err.value).startswith(str(path) + ": ")
    assert expected in str(err.value)


def test_a_value_the_configuration_refuses_names_the_param_and_the_value(write_sweep):
    path = write_sweep("""
        [sweep]
        [[sweep.param]]
        key = "wind.east_mps"
        values = [1.0]
        [[sweep.param]]
        key = "gps.num_sats"
        values = [8, 40]
    """)
    spec = load_sweep(path)
    with pytest.raises(SweepError) as err:
        validate(spec, expand(spec))
    msg = str(err.value)
    assert msg.startswith(f'{path}: [[sweep.param]] #2 (key = "gps.num_sats"), value 40: ')
    assert "num_sats" in msg


def test_an_unknown_config_key_is_refused_with_the_models_suggestion(write_sweep):
    path = write_sweep("""
        [sweep]
        [[sweep.param]]
        key = "wind.east_mph"
        values = [1.0]
    """)
    spec = load_sweep(path)
    with pytest.raises(SweepError) as err:
        validate(spec, expand(spec))
    assert "east_mps" in str(err.value)


def test_a_missing_base_file_is_named(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('base = "nowhere.toml"\n[sweep]\n[[sweep.param]]\nkey = "wind.east_mps"\nvalues = [1]\n')
    with pytest.raises(SweepError, match=r"s\.toml: base: .*nowhere\.toml: no such file"):
        load_sweep(path)


@pytest.mark.parametrize("name", ["x/../../../../escaped", "../up", "/abs", ".hidden", "a\\b", "tab\there", "x" * 101])
def test_a_sweep_name_is_a_name_not_a_path(write_sweep, name):
    """Before: the name, a directory under runs/, wrote outside it (issue 29, defect 6)."""
    path = write_sweep(f'[sweep]\nname = {json.dumps(name)}\n[[sweep.param]]\nkey = "wind.east_mps"\nvalues = [0.0, 1.0]\n')
    with pytest.raises(SweepError, match=r"\[sweep\] name: expected a plain name"):
        load_sweep(path)
