"""Figures of the chapter 6 experiments, laid out like the thesis's (Agg canvas, no pyplot).

Where the thesis figure has an axis range (figs. 6.3 and 6.4), the panel uses it, so that
a curve beyond it shows as leaving the axis (and the claim about it fails in the
caption) instead of setting the scale. The caption lists the thesis's claims about the
figure that do not hold (:mod:`hil.model.claims`).
"""
from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hil.model.claims import caption

#: The y axes of the thesis figures (figs. 6.3 and 6.4, p. 34).
FIG6_3_GAMMA_AXIS_DEG, FIG6_3_H_AXIS_M = (-15.0, 15.0), (140.0, 220.0)
FIG6_4_CHI_AXIS_DEG, FIG6_4_H_AXIS_M = (0.0, 40.0), (195.0, 215.0)


def _off_axis_note(ax, t, y, limits, what: str) -> None:
    """Say where a curve leaves a fixed axis, and its extreme value."""
    lo, hi = limits
    out = (y < lo) | (y > hi)
    if out.any():
        i = int(np.argmax(np.abs(y - 0.5 * (lo + hi))))
        ax.annotate(f"{what} off scale: {y[i]:.1f} at t = {t[i]:.2f} s", xy=(0.02, 0.04),
                    xycoords="axes fraction", fontsize=8, color="darkred")


def _fig(rows: int, height: float = 3.0) -> tuple[Figure, list]:
    fig = Figure(figsize=(7.0, height * rows))
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("Time (s)")
    return fig, axes


def _draw_6_3(result, s, t) -> Figure:
    fig, (a1, a2) = _fig(2)
    a1.plot(t, s["gamma_deg"], "b-", label="Actual")
    a1.plot(t, s["gamma_hat_deg"], "g--", label="Estimated")
    a1.set_ylabel("Flight Path Angle (deg.)")
    a1.set_ylim(*FIG6_3_GAMMA_AXIS_DEG)
    _off_axis_note(a1, t, s["gamma_hat_deg"], FIG6_3_GAMMA_AXIS_DEG, "estimate (peaking)")
    a2.plot(t, s["h_m"], "b-", label="Actual")
    a2.plot(t, s["h_hat_m"], "g--", label="Estimated")
    a2.set_ylabel("Altitude (m)")
    a2.set_ylim(*FIG6_3_H_AXIS_M)
    return fig


def _draw_6_4(result, s, t) -> Figure:
    fig, (a1, a2) = _fig(2)
    a1.plot(t, s["chi_cmd_deg"], "k--", label="Desired")
    a1.plot(t, s["chi_deg"], "b-", label="Actual")
    a1.set_ylabel("Ground Track Heading (deg.)")
    a1.set_ylim(*FIG6_4_CHI_AXIS_DEG)
    a2.plot(t, s["h_cmd_m"], "k--", label="Desired")
    a2.plot(t, s["h_m"], "b-", label="Actual")
    a2.set_ylabel("Altitude (m)")
    a2.set_ylim(*FIG6_4_H_AXIS_M)
    return fig


def _draw_6_5(result, s, t) -> Figure:
    fig, (a1, a2) = _fig(2)
    step = result.params["step_deg"]
    a1.plot(t, t * 0 + step, "k--", label="Desired")
    a1.plot(t, s["chi_deg"], "b-", label="Actual")
    a1.set_ylabel("Ground Track (deg.)")
    a2.plot(t, s["phi_deg"], "b-", label="Bank angle")
    a2.plot(t, s["bank_cmd_deg"], "r:", label="Bank command")
    a2.set_ylabel("Bank Angle (deg.)")
    return fig


def _draw_6_6(result, s, t) -> Figure:
    fig, (a1,) = _fig(1, 4.0)
    for step in result.params["steps_deg"]:
        a1.plot(t, s[f"chi_norm_{step:g}"], label=f"{step:g} deg step")
    a1.set_ylabel("Normalised Ground Track (-)")
    return fig


def _draw_6_8(result, s, t) -> Figure:
    fig, (a1,) = _fig(1, 4.0)
    step = result.params["alt_step_m"]
    a1.plot(t, t * 0 + 200.0 + step, "k--", label="Desired")
    a1.plot(t, s["h_m_fl"], "b-", label="FL")
    a1.plot(t, s["h_m_pi"], "r-", label="PI")
    a1.set_ylabel("Altitude (m)")
    return fig


def _draw_6_9(result, s, t) -> Figure:
    fig, (a1, a2) = _fig(2)
    a1.plot(t, t * 0 + 200.0, "k--", label="Desired")
    a1.plot(t, s["h_m_fl"], "b-", label="FL")
    a1.plot(t, s["h_m_pi"], "r-", label="PI")
    a1.set_ylabel("Altitude (m)")
    a2.plot(t, s["bank_cmd_deg"], "k--", label="Prescribed (45 deg sin t)")
    a2.plot(t, s["phi_deg_fl"], "b-", label="FL run")
    a2.plot(t, s["phi_deg_pi"], "r-", label="PI run")
    a2.set_ylabel("Bank Angle (deg.)")
    return fig


#: The drawing of each experiment's panels, as the thesis figure has them.
_DRAW = {"fig6.3": _draw_6_3, "fig6.4": _draw_6_4, "fig6.5": _draw_6_5, "fig6.6": _draw_6_6,
         "fig6.7": _draw_6_6, "fig6.8": _draw_6_8, "fig6.9": _draw_6_9}


def figure_for(result) -> Figure:
    """The figure of one :class:`hil.model.experiments.ExperimentResult`."""
    s, name = result.series, result.name
    if name not in _DRAW:
        raise ValueError(f"no figure for {name!r}")
    fig = _DRAW[name](result, s, s["t_s"])
    for ax in fig.axes:
        ax.legend(loc="best", fontsize=8)
    fig.axes[0].set_title(f"{name}: {result.title}", fontsize=10)
    text = caption(result.claims)
    if text:
        lines = text.count("\n") + 1
        # Room below the axes for the caption, in inches of the figure's height.
        bottom = (0.12 + 0.16 * lines) / fig.get_figheight()
        fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0))
        fig.text(0.01, 0.01, text, fontsize=7, color="darkred", va="bottom", ha="left", wrap=True)
    else:
        fig.tight_layout()
    return fig
