"""Figures shared by the report and the lessons (matplotlib; no computation here)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..estimators import ESTIMATORS

#: One colour per method, the same in every figure: the truth's, then the registry's.
COLORS = {"vicon": "black", **{name: e.color for name, e in ESTIMATORS.items()}}
#: One label per method.
LABELS = {"vicon": "Vicon (truth)", **{name: e.label for name, e in ESTIMATORS.items()}}
ANGLES = ("roll", "pitch", "yaw")


def break_at_wraps(t, deg):
    """``(t, deg)`` with a NaN between samples that jump by more than 180° (an angle wrapping at ±180°).

    Drawn as is, a wrap from +179° to -179° is a vertical line across the whole panel; a
    stretch that hovers near ±180° becomes a solid block. With the break, it is a gap.
    ``t`` (N,) s, ``deg`` (N,) degrees; returns two arrays of the same, longer length.
    """
    t, deg = np.asarray(t, float), np.asarray(deg, float)
    jumps = np.flatnonzero(np.abs(np.diff(deg)) > 180) + 1
    return np.insert(t, jumps, np.nan), np.insert(deg, jumps, np.nan)


def plot_euler(t, series: dict, title: str = "", fig=None):
    """Roll, pitch and yaw (deg) against time (s), one panel each.

    ``series`` maps a method name (keys of :data:`COLORS`) to ``(N, 3)`` degrees. A jump of
    more than 180° from one sample to the next (a wrap at ±180°) is drawn as a gap.
    Returns the figure; its axes are ``fig.axes[0:3]``.
    """
    fig = fig or plt.figure(figsize=(11, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True) if not fig.axes else fig.axes
    for i, (ax, angle) in enumerate(zip(axes, ANGLES)):
        for name, deg in series.items():
            ax.plot(*break_at_wraps(t, deg[:, i]), color=COLORS.get(name), label=LABELS.get(name, name),
                    lw=2.2 if name == "vicon" else 1.2, alpha=0.7 if name == "vicon" else 0.9)
        ax.set_ylabel(f"{angle} (deg)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].legend(loc="upper left", ncol=4, fontsize=8, framealpha=0.9)
    if title:
        fig.suptitle(title)
    return fig


def plot_tilt_error(t, errors: dict, title: str = "", ax=None):
    """Tilt error (deg) against time (s); ``errors`` maps a method name to ``(N,)`` degrees."""
    if ax is None:
        _, ax = plt.subplots(figsize=(11, 3), layout="constrained")
    for name, err in errors.items():
        ax.plot(t, err, color=COLORS.get(name), label=f"{LABELS.get(name, name)} (mean {np.nanmean(err):.2f}°)", lw=1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tilt error (deg)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    return ax
