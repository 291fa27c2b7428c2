"""The one TOML writer, hil.config.toml_value: every key's values read back as they were.

The reader is the standard library's tomllib (TOML 1.0.0), independent of the writer:
``tomllib.loads(f"v = {toml_value(x)}")["v"] == x`` exactly (no tolerance: the same
float, the same string), for values of the type of every key of the model.
"""
import datetime
import math
import tomllib

import pytest
from hypothesis import given, settings, strategies as st

from hil import config
from hil.config import ConfigError, loads_config, toml_value, value_layer


def read_back(text: str):
    return tomllib.loads(f"v = {text}")["v"]


def values_of(k: config.Key) -> st.SearchStrategy:
    """Values of the key's type as TOML reads them (lists, not tuples), in range or not."""
    if k.choices:
        return st.sampled_from(k.choices)
    base = k.base
    if base is float:
        number = st.floats(allow_nan=False)          # nan != nan: checked on its own below
        return st.one_of(number, st.just(k.alternative)) if k.alternative else number
    if base is int:
        return st.integers(-2 ** 63, 2 ** 63 - 1)   # TOML's integers are 64-bit
    if base is bool:
        return st.booleans()
    if base is str:
        return st.text()                             # any code point but surrogates, as TOML
    if base is datetime.date:
        return st.dates()
    if base is datetime.time:
        return st.times()
    if base == "points":
        return st.lists(st.lists(st.floats(allow_nan=False), min_size=2, max_size=2), max_size=4)
    assert base == "windows", base
    entry = st.fixed_dictionaries({name: values_of(wk) for name, wk in config.keys_of(k.window).items()})
    return st.lists(entry, max_size=3)


ALL_KEYS = [(section, k) for section, cls in config.SECTIONS.items() for k in config.keys_of(cls).values()]


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(ALL_KEYS).flatmap(lambda sk: st.tuples(st.just(sk), values_of(sk[1]))))
def test_every_keys_values_read_back_as_they_were(case):
    (section, k), value = case
    assert read_back(toml_value(value)) == value, f"[{section}] {k.name}"


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, -0.0, 5e-324, 1.7976931348623157e308])
def test_floats_at_the_ends_read_back(value):
    back = read_back(toml_value(value))
    assert back == value or (math.isnan(value) and math.isnan(back))
    assert math.copysign(1, back) == math.copysign(1, value)


@pytest.mark.parametrize("text", ["\x7f", "\x00", "tab\there", "\U0001f6e9 plane", "quote \" and \\", "é"])
def test_strings_toml_must_escape_read_back(text):
    # TOML 1.0.0, "String": U+0000-U+0008, U+000A-U+001F and U+007F must be escaped, and
    # \uXXXX / \UXXXXXXXX name Unicode scalar values (no surrogate pairs).
    assert read_back(toml_value(text)) == text


def test_the_models_forms_are_written_as_the_file_holds_them():
    # None: a disabled limit is false in the file (docs/configuration.md, [criteria]).
    assert toml_value(None) == "false"
    window = config.GpsDropout(start_s=1.0, end_s=2.0)
    assert read_back(toml_value(window)) == {"start_s": 1.0, "end_s": 2.0, "mode": window.mode}
    assert read_back(toml_value(((1.0, 2.0), (3.0, 4.0)))) == [[1.0, 2.0], [3.0, 4.0]]
    assert read_back(toml_value({"a b": 1, "c": [True]})) == {"a b": 1, "c": [True]}


def test_every_default_reads_back():
    for section, k in ALL_KEYS:
        if k.default is not None:        # None: a default that follows another key
            back = read_back(toml_value(k.default))
            plain = [list(p) for p in k.default] if k.base == "points" else (
                list(k.default) if isinstance(k.default, tuple) else k.default)
            assert back == plain, f"[{section}] {k.name}"


def test_no_toml_form_is_a_type_error():
    for value in (object(), b"bytes", "\ud800"):
        with pytest.raises(TypeError):
            toml_value(value)


@settings(max_examples=150, deadline=None)
@given(st.sampled_from([(s, k) for s, k in ALL_KEYS if k.base != "windows"]).flatmap(
    lambda sk: st.tuples(st.just(sk), values_of(sk[1]))))
def test_a_value_and_its_set_text_configure_alike(case):
    """A value given as a value (a sweep's, a test's) and as the --set text that repeats it
    give the same configuration, or the same refusal but for how the layer is named."""
    (section, k), value = case
    dotted = f"{section}.{k.name}"
    outcomes = []
    for layer in (value_layer("call", "V", dotted, value), f"{dotted}={toml_value(value)}"):
        try:
            outcomes.append(loads_config("", "b.toml", [layer]))
        except ConfigError as exc:
            outcomes.append(str(exc).replace(f"--set {dotted}={toml_value(value)}", "V"))
    assert outcomes[0] == outcomes[1]
