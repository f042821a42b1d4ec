"""Figures shared by the report and the lessons (matplotlib; no computation here), and their look.

Every estimator has one colour, line style and marker (the registry's, with Vicon's black);
data sets have a palette of their own (:func:`set_style`), never the estimators' colours.
Each figure function leaves a short text alternative on the figure (:func:`alt_text`), which
:func:`alohamora_lib.viz.notebook.show` and the report carry into their HTML.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_hex

from ..estimators import ESTIMATORS

#: One colour per method, the same in every figure: the truth's, then the registry's.
COLORS = {"vicon": "#000000", **{name: e.color for name, e in ESTIMATORS.items()}}
#: One line style and one marker per method: colour is never the only difference.
LINESTYLES = {"vicon": "-", **{name: e.linestyle for name, e in ESTIMATORS.items()}}
MARKERS = {"vicon": "", **{name: e.marker for name, e in ESTIMATORS.items()}}
#: One label per method.
LABELS = {"vicon": "Vicon (truth)", **{name: e.label for name, e in ESTIMATORS.items()}}
ANGLES = ("roll", "pitch", "yaw")
#: Markers along a long line: about one every 0.15 of the axes' diagonal.
MARK_EVERY = 0.15
#: Data sets: a colour-vision-friendly sequence (matplotlib's cividis, not the estimators'
#: colours) and a marker and a line style each.
SET_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "h", "<")
SET_LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1)), "-", "--", "-.", ":")


def style(name: str, markers: bool = True) -> dict:
    """``plot`` keywords of method ``name`` (a key of :data:`COLORS`): colour, line style, marker, label."""
    kw = {"color": COLORS.get(name), "linestyle": LINESTYLES.get(name, "-"), "label": LABELS.get(name, name)}
    if markers and MARKERS.get(name):
        kw.update(marker=MARKERS[name], markevery=MARK_EVERY, markersize=4)
    return kw


def set_style(number: int, count: int = 6) -> dict:
    """``plot`` keywords of data set ``number`` (1, 2, ...) among ``count``: colour, marker, line style."""
    k = (int(number) - 1) % len(SET_MARKERS)
    color = to_hex(plt.get_cmap("cividis")(0.6 * min(k / max(count - 1, 1), 1.0)))  # its yellow end is too light
    return {"color": color, "marker": SET_MARKERS[k], "linestyle": SET_LINESTYLES[k]}


def alt_text(fig, text: str | None = None) -> str | None:
    """The figure's text alternative: set it (``text``) or read it (None when it has none)."""
    if text is not None:
        fig._alohamora_alt = " ".join(str(text).split())
    return getattr(fig, "_alohamora_alt", None)


def _names(series) -> str:
    names = [LABELS.get(n, n) for n in series]
    return ", ".join(names[:-1]) + f" and {names[-1]}" if len(names) > 1 else "".join(names)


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
    Returns the figure; its axes are ``fig.axes[0:3]``; its :func:`alt_text` names the methods.
    """
    fig = fig or plt.figure(figsize=(11, 7), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True) if not fig.axes else fig.axes
    for i, (ax, angle) in enumerate(zip(axes, ANGLES)):
        for name, deg in series.items():
            ax.plot(*break_at_wraps(t, deg[:, i]), **style(name),
                    lw=2.0 if name == "vicon" else 1.2, zorder=1.9 if name == "vicon" else 2)  # opaque: as the palette
        ax.set_ylabel(f"{angle} (deg)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    axes[0].legend(loc="upper left", ncol=4, fontsize=8, framealpha=0.9)
    if title:
        fig.suptitle(title)
    alt_text(fig, f"{title + ': ' if title else ''}roll, pitch and yaw in degrees against time over "
                  f"{np.nanmax(t) - np.nanmin(t):.0f} s, three panels, of {_names(series)}.")
    return fig


def plot_tilt_error(t, errors: dict, title: str = "", ax=None):
    """Tilt error (deg) against time (s); ``errors`` maps a method name to ``(N,)`` degrees.

    Returns the axes; the figure's :func:`alt_text` gives each method's mean error.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(11, 3), layout="constrained")
    for name, err in errors.items():
        kw = style(name)
        kw["label"] = f"{kw['label']} (mean {np.nanmean(err):.2f}°)"
        if "marker" in kw:  # a dozen per line, by sample: spaced by path length, a noisy line would crowd them
            kw["markevery"] = max(1, len(t) // 12)
        ax.plot(t, err, **kw, lw=1, zorder=3 if name == "complementary" else 2)  # the filter's on top
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tilt error (deg)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=8)  # beside, never over data
    if title:
        ax.set_title(title)
    means = "; ".join(f"{LABELS.get(n, n)} {np.nanmean(e):.2f}°" for n, e in errors.items())
    alt_text(ax.figure, f"{title + ': ' if title else ''}tilt error in degrees against time; mean error {means}.")
    return ax
