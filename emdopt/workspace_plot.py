"""Figures of workspace use: leg lengths or excursions against limits, felt versus vehicle cues."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .motion import MotionHistory
from .platform import WorkspaceUsage


def plot_workspace(motion: MotionHistory, usage: WorkspaceUsage, platform_name: str = "",
                   title: str = "") -> Figure:
    """Leg lengths (hexapod) or axis excursions (box platform) against their limits over time, and
    the felt cues q_s, fx_s, fz_s against the vehicle's q_v, fx_v, fz_v."""
    fig = Figure(figsize=(11, 8.5), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    t = motion.t
    ax = axes[0]
    if "lengths" in usage.signals:
        L = usage.signals["lengths"]
        for i in range(L.shape[1]):
            ax.plot(t, L[:, i], lw=1, label=f"leg {i + 1}")
        lim = usage.limits
        for v, lab in ((lim["min_length"], "jack limits"), (lim["max_length"], None)):
            ax.axhline(v, color="k", lw=1.2, ls="--", label=lab)
        if lim.get("margin_m"):
            for v in (lim["min_length"] + lim["margin_m"], lim["max_length"] - lim["margin_m"]):
                ax.axhline(v, color="0.5", lw=0.8, ls=":")
        ax.set_ylabel("leg length [m]")
        ax.legend(ncol=4, fontsize=7, loc="upper right")
    else:
        sig = usage.signals
        ax.plot(t, sig["x"], label="x (surge) [m]")
        ax.plot(t, sig["z"], label="z (heave, down) [m]")
        for axis, color in (("x", "C0"), ("z", "C1")):
            lim = usage.limits[axis]
            for v in (lim.min, lim.max):
                if v is not None:
                    ax.axhline(v, color=color, lw=1, ls="--")
        ax2 = ax.twinx()
        ax2.plot(t, np.degrees(sig["theta"]), color="C2", label="theta (pitch) [deg]")
        lim = usage.limits["theta"]
        for v in (lim.min, lim.max):
            if v is not None:
                ax2.axhline(np.degrees(v), color="C2", lw=1, ls="--")
        ax2.set_ylabel("pitch [deg]")
        ax.set_ylabel("excursion [m]")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    if usage.first_violation_s is not None:
        for a in axes:
            a.axvline(usage.first_violation_s, color="r", lw=1)
        axes[0].set_title(f"first limit crossed at {usage.first_violation_s:.2f} s: {usage.first_violation}",
                          color="r", fontsize=9)
    labels = (("pitch rate [deg/s]", np.degrees), ("surge specific force [m/s^2]", None),
              ("heave specific force [m/s^2]", None))
    for k, (lab, conv) in enumerate(labels):
        f = conv or (lambda v: v)
        a = axes[k + 1]
        a.plot(t, f(motion.vehicle[:, k]), color="0.4", lw=1.2, label="vehicle")
        a.plot(t, f(motion.felt[:, k]), color="C3", lw=1.2, label="simulator (felt)")
        a.set_ylabel(lab, fontsize=8)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    axes[0].grid(alpha=0.3)
    state = "within limits" if usage.feasible else "LIMIT CROSSED"
    fig.suptitle(title or f"{motion.washout} on {platform_name}: peak stroke {100 * usage.max_stroke_fraction:.0f} %, "
                 f"{state}", fontsize=11)
    return fig
