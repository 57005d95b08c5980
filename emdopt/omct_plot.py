"""Bode plot of OMCT responses, with user-supplied fidelity boundaries (matplotlib only here)."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .omct import TESTS, UNITS, OmctBoundaries, OmctResponse

__all__ = ["plot_omct"]


def plot_omct(responses: OmctResponse | Sequence[OmctResponse], boundaries: OmctBoundaries | None = None,
              ax: np.ndarray | Sequence[Axes] | None = None) -> Figure:
    """Draw gain and phase of OMCT responses against frequency, one column per test.

    Parameters
    ----------
    responses : OmctResponse or sequence of them
        Drawn together in every panel (one colour per washout set; a time-domain response is drawn
        with markers, a linear one with lines).
    boundaries : OmctBoundaries, optional
        Fidelity boundaries to draw (grey dashed lower, grey dotted upper).
    ax : 2 x 5 array of Axes, optional
        Gain row and phase row; a new figure when omitted.

    Returns
    -------
    Figure
        Gain (log-log, in the unit of each test) and phase [deg] (log frequency) against frequency
        [rad/s]. Gains that are exactly 0 (channel absent) are not drawn.
    """
    if isinstance(responses, OmctResponse):
        responses = [responses]
    responses = list(responses)
    if ax is None:
        fig = Figure(figsize=(3.2 * len(TESTS), 6.4), layout="constrained")
        axes = np.asarray(fig.subplots(2, len(TESTS)))
    else:
        axes = np.asarray(ax).reshape(2, len(TESTS))
        fig = axes[0, 0].figure
    names = list(dict.fromkeys(r.washout for r in responses))
    cmap = colormaps["tab10"]
    colour = {n: cmap(k % 10) for k, n in enumerate(names)}
    for j, test in enumerate(TESTS):
        a_g, a_p = axes[0, j], axes[1, j]
        for r in responses:
            g = np.where(r.gain[test.name] > 0, r.gain[test.name], np.nan)
            style = dict(marker="o", linestyle="none", markersize=4, markerfacecolor="none") \
                if r.method != "linear" else dict(marker=".", linestyle="-")
            label = r.washout if r.method == "linear" else f"{r.washout} ({r.method})"
            if np.any(np.isfinite(g)):
                a_g.plot(r.frequencies, g, color=colour[r.washout], label=label, **style)
                a_p.plot(r.frequencies, r.phase_deg[test.name], color=colour[r.washout], label=label, **style)
        if boundaries is not None:
            for qty, a in (("gain", a_g), ("phase_deg", a_p)):
                for side, ls in (("lower", "--"), ("upper", ":")):
                    c = boundaries.curve(test.name, qty, side)
                    if c is not None:
                        a.plot(c.frequencies, c.values, color="0.35", linestyle=ls, linewidth=1.5,
                               label=f"{side} boundary")
        lo = min(float(np.min(r.frequencies)) for r in responses) if responses else 0.1
        hi = max(float(np.max(r.frequencies)) for r in responses) if responses else 10.0
        for a in (a_g, a_p):
            a.set_xscale("log")
            a.set_xlim(lo / 1.3, hi * 1.3)
        if any(np.any(r.gain[test.name] > 0) for r in responses):
            a_g.set_yscale("log")
        a_g.set_title(f"{test.number}: {test.label}", fontsize=10)
        a_g.set_ylabel(f"gain [{UNITS[test.name]}]")
        a_p.set_ylabel("phase [deg]")
        a_p.set_xlabel("frequency [rad/s]")
        for a in (a_g, a_p):
            a.grid(True, which="major", alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    for a in axes.ravel():
        h, lab = a.get_legend_handles_labels()
        for hh, ll in zip(h, lab):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    if handles:
        axes[0, -1].legend(handles, labels, fontsize=8, loc="best")
    if ax is None:
        fig.suptitle("OMCT of the washout (objective motion cueing test, longitudinal)")
    return fig
