"""The recorder's rows: states rows written by name land in their named columns with
their declared format, and the firmware's findings are grouped per run of fixes."""
import csv

from hil.loop.recorder import Findings
from hil.loop.rows import STATE_COLUMN_SPECS, StateRow
from hil.report.writer import RunWriter


def test_a_state_row_built_by_name_is_written_in_its_named_columns(tmp_path):
    names = list(StateRow._fields)
    # Each column gets a value of its own (its index + 0.123456789), so a column written
    # under another one's name would show.
    values = {name: i + 0.123456789 for i, name in enumerate(names)}
    row = StateRow(**{n: v for n, v in values.items() if n not in ("lat_deg", "lon_deg")})
    row = row.at(values["lat_deg"], values["lon_deg"])
    w = RunWriter(tmp_path)
    w.state_rows([row])
    w.close()
    with open(tmp_path / "states.csv", newline="") as fh:
        (got,) = list(csv.DictReader(fh))
    assert list(got) == names
    # The text is the declared format of the value (printf rounding: exact string match).
    assert got == {n: STATE_COLUMN_SPECS[n].fmt % values[n] for n in names}
    # Units as the column names say (the suffix convention of the project's names).
    for name, col in STATE_COLUMN_SPECS.items():
        suffix = {"_s": "s", "_m": "m", "_deg": "deg", "_mps": "m/s", "_rad_s": "rad/s"}
        assert any(name.endswith(k) and col.unit == u for k, u in suffix.items()), name


def test_findings_one_entry_per_run_of_fixes_with_count_and_last_time():
    f = Findings()
    for t_s in (10.0, 11.0, 12.4):           # 1 s apart, then 1.4 s: one run (<= 1.5 s)
        f.add(t_s, "nan-compare in controller")
    f.add(14.0, "nan-compare in controller")   # 1.6 s after the last: a new run
    f.add(14.0, "div-zero in actuate")
    assert [(e["kind"], e["where"], e["t_s"], e["count"], e["last_t_s"]) for e in f.entries] == [
        ("nan-compare", "controller", 10.0, 3, 12.4),
        ("nan-compare", "controller", 14.0, 1, 14.0),
        ("div-zero", "actuate", 14.0, 1, 14.0)]
    assert f.in_epoch == 5
