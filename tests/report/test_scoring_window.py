"""The scoring window of summary.json: which epochs the figures of merit are taken over.

Reference: the rule as docs/bench.md states it, written out here: from SETTLE_S (2 s,
the loop closed) up to, not including, the epoch of the switch onto the last leg's end.
"""
from types import SimpleNamespace

from hil.report.summary import PatternStats


def row(t_s, path_m=1.0):
    return SimpleNamespace(t_s=t_s, path_distance_m=path_m, alt_msl_m=992.0, alt_desired_m=992.0,
                           dac_minus_tlm_pitch_deg=None, dac_minus_tlm_roll_deg=None)


def test_the_window_runs_from_the_settling_time_to_the_last_switch():
    stats = PatternStats(n_legs=2)
    switches = []
    for t in range(12):
        if t == 4:
            switches.append({"index": 1, "t_s": 4.0})
        if t == 8:
            switches.append({"index": 2, "t_s": 8.0})     # onto the last leg's end: closes the window
        stats.add(row(float(t), path_m=3.0 if t < 8 else 100.0), switches)
    assert stats.window() == {"from_s": 2.0, "to_s": 7.0, "epochs": 6, "settle_s": 2.0, "ends_at_s": 8.0}
    assert stats.figures()["cross_track_max_m"] == 3.0      # the 100 m after the window are not taken


def test_a_run_that_ends_first_keeps_its_window_open():
    stats = PatternStats(n_legs=8)
    for t in range(5):
        stats.add(row(float(t)), [])
    assert stats.window() == {"from_s": 2.0, "to_s": 4.0, "epochs": 3, "settle_s": 2.0, "ends_at_s": None}
