"""Each fault kind acts through the wrapper of the component it alters (hil/faults.py).
Expected values from the rules of docs/configuration.md ([faults]); exact unless said."""
import math

from hil.config import loads_config
from hil.compose import fault_plan


def plan(*sets):
    cfg = loads_config("", "<test>", ["output.plots=false", *sets])
    return fault_plan(cfg), cfg


class Receiver:
    """A stand-in receiver model: records the configuration each fix is made with."""

    def __init__(self, config):
        self.config, self.made = config, []

    def epoch(self, t_s, *truth):
        self.made.append((t_s, self.config))
        return t_s


def test_the_receiver_wrapper_sets_each_fix_s_faults_before_it_is_made():
    p, cfg = plan("faults.gps_latency=[{start_s=2, end_s=4, extra_s=0.3}]")
    from hil.compose import gps_config
    base = gps_config(cfg)
    rx = Receiver(base)
    gps = p.receiver(rx)
    for t_s in (1.0, 2.0, 3.0, 4.0):
        gps.epoch(t_s, 0, 0, 0, 0, 0, 0)
    # [gps] latency_s (0) plus the window's extra_s inside [2, 4), the base outside it.
    assert [round(c.latency_s, 12) for _, c in rx.made] == [0.0, 0.3, 0.3, 0.0]
    assert rx.made[0][1] is base


def test_no_faults_no_wrappers():
    p, _ = plan()
    rx = Receiver(None)
    assert p.receiver(rx) is rx
    assert (p.wire, p.ir, p.wind, p.resets) == (None, None, None, None)


def test_a_cut_empties_the_wire_in_its_window_and_direction_only():
    p, _ = plan("faults.uart_cut=[{start_s=5, end_s=6, direction=\"rx\"}]")
    assert p.alters_rx
    assert p.wire.to_board(5.5, b"$GPGGA*") == b"" and p.wire.to_board(6.0, b"$GP*") == b"$GP*"
    assert p.wire.from_board(5.5, b"\x01\x02") == b"\x01\x02"


def test_a_reset_is_due_once_and_then_no_more():
    p, _ = plan("faults.board_reset=[{t_s=3.0}]")
    assert p.resets.next_s() == 3.0
    assert not p.resets.due(3.0)          # scheduled before until_s: 3.0 < 3.0 is false
    assert p.resets.due(3.01) and not p.resets.due(10.0)
    assert p.resets.next_s() is None


def test_a_gust_is_one_minus_cosine_over_its_window():
    p, _ = plan("wind.north_mps=1", "faults.wind_gust=[{start_s=4, end_s=8, east_mps=6}]")
    # At the middle of the window the full amplitude; a quarter in, half of it; on top
    # of the steady [wind].
    assert p.wind.wind(6.0) == (1.0, 6.0, 0.0)
    assert math.isclose(p.wind.wind(5.0)[1], 3.0, rel_tol=1e-12)
    assert p.wind.wind(8.0) == (1.0, 0.0, 0.0)


def test_ir_faults_go_into_the_world_with_noise_in_quadrature():
    p, _ = plan("ir.noise_v=0.03", "faults.ir_noise=[{start_s=0, end_s=10, pair=\"pitch\", noise_v=0.04}]",
                "faults.ir_bias=[{start_s=0, end_s=10, pair=\"roll\", bias_v=0.2}]")
    got = {}

    class World:
        def set_ir_faults(self, bias_v, vmax_by_pair, noise_v):
            got.update(bias=bias_v, vmax=vmax_by_pair, noise=noise_v)
    p.ir.apply(1.0, World())
    # hypot(0.03, 0.04) = 0.05 V on the pitch pair; the others keep [ir] noise_v.
    assert got["bias"] == [0.2, 0.0, 0.0] and got["vmax"] == {}
    assert [round(v, 12) for v in got["noise"]] == [0.03, 0.05, 0.03]


def test_dropouts_and_glitches_are_the_receiver_wrapper_s_windows_in_force():
    from hil.sensors.gps import Dropout, Glitch
    p, cfg = plan('faults.gps_dropout=[{start_s=3, end_s=5, mode="silence"}]',
                  "faults.gps_glitch=[{start_s=4, end_s=6, north_m=40, east_m=-30, up_m=5}]")
    from hil.compose import gps_config
    base = gps_config(cfg)
    assert base.dropouts == () and base.glitches == ()      # the fault-free receiver
    rx = Receiver(base)
    gps = p.receiver(rx)
    for t_s in (2.0, 3.0, 4.0, 5.0, 6.0):
        gps.epoch(t_s, 0, 0, 0, 0, 0, 0)
    # The dropout in [3, 5), the glitch in [4, 6); up_m is up, the receiver's dd_m down.
    drop, glitch = (Dropout(3.0, 5.0, "silence"),), (Glitch(4.0, 6.0, 40.0, -30.0, -5.0),)
    assert [(c.dropouts, c.glitches) for _, c in rx.made] == [
        ((), ()), (drop, ()), (drop, glitch), ((), glitch), ((), ())]


def test_each_wrapper_names_its_own_faults_and_every_kind_has_one():
    from hil import config
    p, _ = plan("faults.uart_rx_loss_rate=0.01", "faults.board_reset=[{t_s=3.5}]",
                'faults.ir_bias=[{start_s=2, end_s=4, pair="roll", bias_v=0.1}]',
                'faults.gps_dropout=[{start_s=3, end_s=5, mode="silence"}]')
    owners = {kind: type(w).__name__ for w in p.wrappers for kind in w.KINDS}
    assert set(owners) == set(config.keys_of(config.SECTIONS["faults"]))
    assert owners["board_reset"] == "BoardResets" and owners["gps_dropout"] == "FaultyReceiver"
    # In the epoch from 3 s: the rate (from 0 s), the IR window (from 2 s), then the
    # dropout (3 s) and the reset (3.5 s, an event in its epoch), by start then kind.
    assert p.active(3.0) == ["uart_rx_loss_rate", "ir_bias", "gps_dropout", "board_reset"]
    assert p.active(4.0) == ["uart_rx_loss_rate", "gps_dropout"]
    assert p.active(5.0) == ["uart_rx_loss_rate"]
