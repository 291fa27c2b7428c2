"""hil design: the chapter 6 experiments with the design in the 6-DOF world."""
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from hil.cli import main
from hil.model.experiments import START_AIRSPEED_MPS, eps_poles, run_experiment, step_metrics

G = 9.81


def test_step_metrics_of_a_first_order_response():
    # x = 1 - exp(-t / T): 10-90 % rise T ln 9, 2 % settling T ln 50, no overshoot.
    t = np.arange(0.0, 30.0, 0.001)
    y = 10.0 * (1.0 - np.exp(-t / 2.0))
    m = step_metrics(t, y, 0.0, 10.0)
    assert m["rise_time_s"] == pytest.approx(2.0 * math.log(9.0), abs=2e-3)
    assert m["settling_time_s"] == pytest.approx(2.0 * math.log(50.0), abs=2e-3)
    assert m["overshoot_pct"] == 0.0 and m["steady_error"] == pytest.approx(0.0, abs=1e-5)


def test_p_heading_hold_is_first_order_with_the_small_angle_time_constant():
    # chi_dot = g tan(phi) / V with phi = P e: time constant V / (g P) for small steps
    # (1.9 s at P = 1.5); the FS-8 and the roll response add a little lag or lead.
    r = run_experiment("fig6.5")
    tau = r.figures["first_order_time_constant_s"]
    assert tau == pytest.approx(START_AIRSPEED_MPS / (G * 1.5), rel=0.2)
    gt = r.figures["ground_track"]
    assert gt["overshoot_pct"] < 1.0 and abs(gt["steady_error"]) < 0.05
    assert r.figures["bank_peak_deg"] < 45.0         # a 15 deg step does not saturate


def test_small_gain_keeps_one_time_constant_for_all_step_sizes():
    # Fig. 6.7: with P = 0.25 the bank never saturates (P * 135 deg < 45 deg), so every
    # step is the same first-order response, time constant V / (g P) = 11.4 s.
    r = run_experiment("fig6.7")
    taus = [m["time_constant_s"] for m in r.figures.values()]
    assert all(m["bank_cmd_at_limit_s"] == 0.0 for m in r.figures.values())
    assert max(taus) / min(taus) < 1.1
    assert np.mean(taus) == pytest.approx(START_AIRSPEED_MPS / (G * 0.25), rel=0.1)


def test_observer_figure_converges():
    r = run_experiment("fig6.3")
    poles = r.figures["observer_poles_1_s"]
    # eq. 6.25 with a = 0: s^2 + eps_h s + eps V = 0, eps = 10, eps_h = 20.
    assert [p[0] for p in poles] == [-10.0, -10.0]
    assert abs(poles[0][1]) == pytest.approx(math.sqrt(10.0 * START_AIRSPEED_MPS - 100.0), abs=1e-3)
    assert r.figures["initial_error"] == {"gamma_deg": pytest.approx(-15.0, abs=0.01), "h_m": -5.0}
    assert r.figures["h_error_m_after_1s"]["max_abs"] < 0.1
    assert r.figures["gamma_error_deg_after_1s"]["max_abs"] < 3.0


def test_eps_poles():
    np.testing.assert_allclose(sorted(eps_poles(2.0, 40.0, 27.88).real),
                               sorted(np.roots([1, 40.0, 2.0 * 27.88]).real))


def test_cli_writes_the_figure_and_its_json(tmp_path):
    res = CliRunner().invoke(main, ["design", "fig6.5", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "fig6_5.png").stat().st_size > 1000
    data = json.loads((tmp_path / "fig6_5.json").read_text())
    assert data["experiment"] == "fig6.5" and data["params"]["kp_roll"] == 1.5
    assert set(data["figures"]["ground_track"]) == {"rise_time_s", "overshoot_pct", "settling_time_s", "steady_error"}
    bad = CliRunner().invoke(main, ["design", "fig9.9", "--out", str(tmp_path)])
    assert bad.exit_code == 2


def test_claim_holds_within_its_interval_and_the_caption_lists_only_failures():
    from hil.model.claims import Claim, caption
    from hil.model.experiments import ExperimentResult
    r = ExperimentResult("figX", "synthetic", {}, {"t_s": np.array([0.0, 1.0]), "y": np.array([-2.0, 3.0])},
                         {"rise_time_s": 3.2})
    rise = Claim("rise", "a 3 s rise", "p. 1", "s", lambda r: r.figures["rise_time_s"], 2.7, 3.3)
    axis = Claim("axis", "y within +-2", "fig. X", "-", lambda r: (float(r.series["y"].min()),
                                                                   float(r.series["y"].max())), -2.0, 2.0)
    rows = [rise.evaluate(r), axis.evaluate(r)]
    assert rows[0]["holds"] and rows[0]["measured"] == 3.2
    assert not rows[1]["holds"] and rows[1]["measured"] == [-2.0, 3.0]     # 3 > 2: off the axis
    assert caption(rows) == "Does not hold: y within +-2 (fig. X): measured -2 to 3 -"


def test_every_figure_has_claims_with_a_page_or_equation():
    from hil.model.claims import CLAIMS
    from hil.model.experiments import EXPERIMENTS
    assert set(CLAIMS) == set(EXPERIMENTS)
    for claims in CLAIMS.values():
        assert claims and all("p. " in c.source or "eq" in c.source for c in claims)
        assert len({c.key for c in claims}) == len(claims)


def test_observer_peaking_is_that_of_eq_6_25_alone():
    # The estimate's peak is not a plotting or integration artefact: the linear error
    # dynamics of eq. 6.25 (a = 0), e_gamma' = -eps e_h, e_h' = V e_gamma - eps_h e_h, from
    # Appendix B's initial errors (-15 deg, -5 m) peak at e_gamma = +77.0 deg at 0.075 s,
    # so gamma_hat = gamma - e_gamma dips to about -77 deg, far off the thesis's +-15 deg axis.
    from scipy.linalg import expm
    a = np.array([[0.0, -10.0], [START_AIRSPEED_MPS, -20.0]])
    t = np.arange(0.0, 0.5, 1e-3)
    e = np.array([expm(a * tt) @ [math.radians(-15.0), -5.0] for tt in t])
    peak_deg = math.degrees(e[:, 0].max())
    r = run_experiment("fig6.3")
    # 2 deg: the perturbation terms the observer drops and the alpha estimate (eq. 6.16).
    assert r.figures["gamma_hat_peaking_deg"] == pytest.approx(-peak_deg, abs=2.0)
    rows = {c["key"]: c for c in r.claims}
    assert not rows["gamma_hat_on_axis"]["holds"] and rows["gamma_on_axis"]["holds"]


def test_fig6_8_both_altitude_holds_are_tuned_for_the_3_s_rise_of_the_caption():
    r = run_experiment("fig6.8")
    for name in ("fl", "pi"):
        assert r.figures[name]["rise_time_s"] == pytest.approx(3.0, abs=0.05)   # the bisection's target
    rows = {c["key"]: c for c in r.claims}
    assert rows["fl_rise_3s"]["holds"] and rows["pi_rise_3s"]["holds"]


def test_fig6_9_plots_what_it_compares_and_the_json_carries_the_claims(tmp_path):
    res = CliRunner().invoke(main, ["design", "fig6.9", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    data = json.loads((tmp_path / "fig6_9.json").read_text())
    assert [c["key"] for c in data["thesis_claims"]] == ["fl_under_3ft", "pi_under_3ft"]
    for c in data["thesis_claims"]:
        # holds exactly when the measured maximum is under 3 ft (p. 38)
        ft = data["figures"][c["key"][:2]]["altitude_deviation_ft_max"]
        assert c["holds"] == (ft <= 3.0) and c["measured"] == pytest.approx(ft, abs=1e-3)
    from hil.model.experiment_plots import figure_for
    r = run_experiment("fig6.9")
    fig = figure_for(r)
    labels = [[line.get_label() for line in ax.get_lines()] for ax in fig.axes]
    assert labels == [["Desired", "FL", "PI"], ["Prescribed (45 deg sin t)", "FL run", "PI run"]]
