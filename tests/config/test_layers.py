"""Layers over a bench file: which one wins, and which one a bad value is blamed on.

The expected ranges are those of docs/configuration.md's key reference ([wind]
north_mps: [-25, 25] m/s, +-WIND_MAX_MPS; [board] baud: the POSIX rates), not the
loader's own output.
"""
from pathlib import Path

import pytest

from hil.config import ConfigError, Layer, load_config, loads_config, read_layer, set_layer, value_layer
from hil.options import board_layers
from hil.pytest_plugin import _marker_overrides, _Settings, load_scenario
from hil.sweep.spec import SweepError, expand, load_sweep, validate

WIND = "expected a number in [-25, 25], got 99"


@pytest.fixture
def bench(tmp_path) -> Path:
    path = tmp_path / "bench.toml"
    path.write_text("[wind]\nnorth_mps = 1.0\n[output]\nplots = false\n")
    return path


def scenario(tmp_path, body: str, name: str = "scen.toml") -> Path:
    path = tmp_path / name
    path.write_text(body)
    return path


def refusal(fn, *args) -> ConfigError:
    with pytest.raises(ConfigError) as err:
        fn(*args)
    assert "\n" not in str(err.value) and "Traceback" not in str(err.value)
    return err.value


# ------------------------------------------------------------------------ precedence


def test_each_layer_wins_over_the_ones_before_it(bench, tmp_path):
    scen = scenario(tmp_path, "[wind]\nnorth_mps = 2.0\n")
    marker = list(_marker_overrides({"wind__north_mps": 3.0})[1])
    call = [value_layer("call", "hil_run(set=...)", "wind.north_mps", 4.0)]
    hil_set = [set_layer("wind.north_mps=5.0", "--hil-set")]
    # The plugin's order (hil/pytest_plugin.py docstring): file, scenario, marker,
    # hil_run(set=...), --hil-set, board options; leave out the last and the one before wins.
    chain = [(None, []), (scen, []), (scen, marker), (scen, marker + call), (scen, marker + call + hil_set)]
    for expected, (scen_path, layers) in enumerate(chain, start=1):
        settings = _Settings(bench, [l for l in layers if l.kind == "set"], tmp_path, "failed", "main")
        cfg = settings.load(scenario=scen_path, layers=[l for l in layers if l.kind != "set"])
        assert cfg.wind.north_mps == float(expected)


def test_later_set_texts_win_and_board_options_come_last(bench):
    cfg = load_config(bench, ["board.baud=4800", "board.baud=19200",
                              *board_layers((("board.baud", "--baud", 38400), ("board.io", "--io", None)))])
    assert cfg.board.baud == 38400 and cfg.board.io == ""      # --io not given: no layer


def test_a_scenario_replaces_an_array_of_tables_whole(bench, tmp_path):
    bench.write_text("[[faults.gps_dropout]]\nstart_s = 1\nend_s = 2\n[[faults.gps_dropout]]\nstart_s = 5\nend_s = 6\n")
    scen = scenario(tmp_path, "[[faults.gps_dropout]]\nstart_s = 10\nend_s = 11\n")
    cfg = load_scenario(bench, scen)
    assert [(w.start_s, w.end_s) for w in cfg.faults.gps_dropout] == [(10.0, 11.0)]


# ------------------------------------------------------------- who a bad value is blamed on


def test_a_bad_value_in_the_file_names_the_file(tmp_path):
    path = scenario(tmp_path, "[wind]\nnorth_mps = 99\n", "bench.toml")
    exc = refusal(load_config, path)
    assert str(exc) == f"{path}: [wind] north_mps: {WIND}"
    assert exc.layer is None


@pytest.mark.parametrize("make, label", [
    (lambda: set_layer("wind.north_mps=99"), "--set wind.north_mps=99"),
    (lambda: set_layer("wind.north_mps=99", "--hil-set"), "--hil-set wind.north_mps=99"),
    (lambda: _marker_overrides({"wind__north_mps": 99})[1][0], "@pytest.mark.hil_scenario(wind__north_mps=99)"),
    (lambda: value_layer("call", "hil_run(set={'wind.north_mps': 99})", "wind.north_mps", 99),
     "hil_run(set={'wind.north_mps': 99})"),
])
def test_a_bad_value_over_the_file_names_the_file_and_the_layer(bench, make, label):
    layer = make()
    exc = refusal(load_config, bench, [layer])
    assert str(exc) == f"{bench}, {label}: [wind] north_mps: {WIND}"
    assert exc.layer is layer


def test_a_bad_board_option_is_named_as_typed(bench):
    exc = refusal(load_config, bench, board_layers((("board.baud", "--baud", 1234),)))
    assert str(exc).startswith(f"{bench}, --baud 1234: [board] baud: expected one of 300, 600, 1200, ")
    assert str(exc).endswith(", got 1234") and exc.layer.kind == "option"


def test_a_bad_value_of_a_scenario_names_the_scenario_alone(bench, tmp_path):
    scen = scenario(tmp_path, "[wind]\nnorth_mps = 99\n")
    exc = refusal(load_scenario, bench, scen)
    assert str(exc) == f"{scen}: [wind] north_mps: {WIND}"
    assert exc.layer.kind == "scenario"


def sweep_refusal(bench: Path, tmp_path, body: str) -> tuple[Path, str]:
    sweep = scenario(tmp_path, f'base = "{bench}"\n[sweep]\n{body}', "sweep.toml")
    spec = load_sweep(sweep)
    with pytest.raises(SweepError) as err:
        validate(spec, expand(spec))
    return sweep, str(err.value)


def test_a_bad_swept_value_names_the_sweep_file_and_its_param(bench, tmp_path):
    sweep, msg = sweep_refusal(bench, tmp_path, '[[sweep.param]]\nkey = "wind.north_mps"\nvalues = [2.0, 99]\n')
    assert msg == f'{sweep}: [[sweep.param]] #1 (key = "wind.north_mps"), value 99: [wind] north_mps: {WIND}'


def test_a_bad_sweep_set_names_the_sweep_file(bench, tmp_path):
    sweep, msg = sweep_refusal(bench, tmp_path, 'set = ["wind.north_mps=99"]\n[[sweep.param]]\n'
                                                'key = "wind.east_mps"\nvalues = [2.0]\n')
    assert msg == f"{sweep}: [sweep] set wind.north_mps=99: [wind] north_mps: {WIND}"


def test_a_check_across_keys_names_the_layer_of_either_key(bench, tmp_path):
    # plots = true needs logs = true (docs/configuration.md, [output]).
    bench.write_text("[output]\nplots = true\n")
    scen = scenario(tmp_path, "[output]\nlogs = false\n")
    exc = refusal(load_scenario, bench, scen)
    assert str(exc).startswith(f"{scen}: [output] plots: expected false when logs = false")
    exc = refusal(load_config, bench, ["output.logs=false"])
    assert str(exc).startswith(f"{bench}, --set output.logs=false: [output] plots: expected false")


def test_an_unknown_key_or_section_of_a_layer_names_the_layer(bench, tmp_path):
    exc = refusal(load_scenario, bench, scenario(tmp_path, "[wind]\neast_mpps = 3.0\n"))
    assert str(exc) == f'{tmp_path / "scen.toml"}: [wind] east_mpps: unknown key (did you mean "east_mps"?)'
    exc = refusal(load_config, bench, [value_layer("call", "hil_run(set=...)", "wnd.north_mps", 1.0)])
    assert str(exc) == f"{bench}, hil_run(set=...): [wnd]: unknown section (did you mean [wind]?)"


@pytest.mark.parametrize("value", [None, Path("x"), object()])
def test_a_value_with_no_toml_form_names_the_layer(value):
    exc = refusal(value_layer, "marker", "@pytest.mark.hil_scenario(wind__north_mps=...)", "wind.north_mps", value)
    assert str(exc).startswith("@pytest.mark.hil_scenario(wind__north_mps=...): [wind] north_mps: no TOML form")


def test_a_bad_set_text_names_the_option_it_came_with():
    assert str(refusal(set_layer, "nodot", "--hil-set")) == "--hil-set nodot: expected SECTION.KEY=VALUE, e.g. " \
                                                             "gps.pos_noise_m=2"


def test_a_layer_is_data_not_text(bench):
    # A string stays a string: no quoting of it, no reading back (a --set text would need "...").
    layer = Layer("call", "hil_run(set=...)", {"board": {"uart0": "loop://"}, "scenario": {"name": "a = b"}})
    cfg = loads_config("", "b.toml", [layer])
    assert (cfg.board.uart0, cfg.scenario.name) == ("loop://", "a = b")
    assert read_layer(bench).tables == {"wind": {"north_mps": 1.0}, "output": {"plots": False}}
