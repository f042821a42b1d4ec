"""The complementary-filter explorer: tune alpha, scrub time, watch Euler angles, tilt error and the rig.

In a notebook::

    %matplotlib widget
    from alohamora_lib.viz.widgets import Explorer
    Explorer().widget

The controls are a set selector, a time-constant slider (log-spaced, seconds, with the
alpha it means shown beside it) and a time scrubber with Play. Moving alpha recomputes
the filter from the cached gyro integration (a few ms) and updates the artists of the
figures in place; moving time turns the four boxes (gyro, accelerometer, complementary,
Vicon) and moves a cursor across the plots.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import ipywidgets as w
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

from .. import metrics
from ..constants import COURSE_DT
from ..data import Prepared, find_datasets, load_dataset
from ..errors import DataRepairWarning
from ..estimators import DEFAULT_ALPHA, alpha_for, complementary_from_gyro, time_constant
from ..pipeline import euler_degrees, run_estimators
from ..preparation import prepare
from .plotting import ANGLES, COLORS, LABELS
from .rotplot import rotplot, update_box

#: Time constants (s) of the error-vs-alpha curves.
CURVE_TAUS = np.geomspace(0.02, 5.0, 24)
#: The course's sample period (s), at which the handout's alpha is meant.
DT = COURSE_DT
PANELS = ("gyro", "accel", "complementary", "vicon")


@dataclass
class _SetCache:
    prep: Prepared
    estimates: dict          # gyro, accel (Rotations); complementary recomputed per alpha
    euler: dict              # name -> (N, 3) deg
    tilt: dict               # name -> (N,) deg, NaN in Vicon gaps
    curve: np.ndarray        # mean tilt error per CURVE_TAUS


def _tilt_series(est, prep):
    err = metrics.tilt_error(est, prep.truth)
    err[prep.in_gap] = np.nan
    return err


def _load(number, root) -> _SetCache:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataRepairWarning)  # counted in prep.repairs, shown in the readout
        prep = prepare(load_dataset(number, root))
    est = run_estimators(prep, alpha=DEFAULT_ALPHA)
    curve = np.array([np.nanmean(_tilt_series(complementary_from_gyro(prep.t, est["gyro"], prep.accel, tau=tau),
                                              prep)) for tau in CURVE_TAUS])
    est["vicon"] = prep.truth
    euler = {k: euler_degrees(v) for k, v in est.items()}
    tilt = {k: _tilt_series(est[k], prep) for k in ("gyro", "accel", "complementary")}
    return _SetCache(prep, est, euler, tilt, curve)


class Explorer:
    """Interactive complementary-filter explorer over the training sets of a data root.

    Parameters
    ----------
    root : path, optional
        Data folder (see :func:`alohamora_lib.data.resolve_root`).
    numbers : list of int, optional
        Training sets to offer; all sets with Vicon by default.

    Attributes
    ----------
    set_select, tau_slider, time_slider, play : ipywidgets controls
    readout : ipywidgets.HTML
        Alpha, time constant and mean tilt errors of the current setting.
    fig, boxes_fig : matplotlib figures (plots; four rotplot boxes)
    widget : ipywidgets.VBox
        Everything, to display in a notebook.
    """

    def __init__(self, root=None, numbers=None):
        infos = [d.number for d in find_datasets(root) if d.has_vicon]
        numbers = infos if numbers is None else list(numbers)
        if not numbers:
            raise ValueError("the explorer needs at least one training set (with Vicon)")
        self.sets = {n: _load(n, root) for n in numbers}
        self.set_select = w.Dropdown(options=[(f"set {n}", n) for n in numbers], value=numbers[0],
                                     description="data set")
        self.tau_slider = w.FloatLogSlider(value=time_constant(DEFAULT_ALPHA, DT), base=10, min=-1.7, max=0.7,
                                           step=0.05, description="tau (s)", readout_format=".3f",
                                           continuous_update=True)
        self.time_slider = w.IntSlider(value=0, min=0, max=1, description="sample", continuous_update=True,
                                       layout=w.Layout(width="60%"))
        self.play = w.Play(value=0, min=0, max=1, step=10, interval=100, description="play")
        w.jslink((self.play, "value"), (self.time_slider, "value"))
        self.readout = w.HTML()
        self._outputs = {}
        self._build_figures()
        self.set_select.observe(lambda change: self.show_set(change["new"]), names="value")
        self.tau_slider.observe(lambda change: self.set_tau(change["new"]), names="value")
        self.time_slider.observe(lambda change: self.set_time(change["new"]), names="value")
        self._layout_frozen = False
        self.show_set(numbers[0])
        controls = w.VBox([w.HBox([self.set_select, self.tau_slider]), w.HBox([self.play, self.time_slider]),
                           self.readout])
        # An ipympl canvas draws when the browser shows it (a draw before that breaks its first
        # image); any other canvas shows a static image, drawn now.
        self.widget = w.VBox([controls, self._view(self.fig), self._view(self.boxes_fig)])

    # -- figures ---------------------------------------------------------------------------
    def _build_figures(self):
        with plt.ioff():
            self.fig = plt.figure(figsize=(9.0, 6.4), layout="constrained")  # fits a notebook's width
            self.boxes_fig, self.boxes = rotplot({LABELS[n] if n != "vicon" else "Vicon": Rotation.identity()
                                                  for n in PANELS}, panel_size=2.2)
        self.clock = self.boxes_fig.text(0.01, 0.03, "", fontsize=10, family="monospace")
        grid = self.fig.add_gridspec(4, 3)
        self.axes = [self.fig.add_subplot(grid[i, :2]) for i in range(4)]
        for ax in self.axes[1:]:
            ax.sharex(self.axes[0])
        self.curve_ax = self.fig.add_subplot(grid[:, 2])
        self.lines = {}
        for i, (ax, angle) in enumerate(zip(self.axes, ANGLES)):
            for name in PANELS:
                self.lines[name, i] = ax.plot([], [], color=COLORS[name], label=LABELS[name],
                                              lw=2.0 if name == "vicon" else 1.0,
                                              alpha=0.6 if name == "vicon" else 0.9)[0]
            ax.set_ylabel(f"{angle} (deg)")
        for name in ("gyro", "accel", "complementary"):
            self.lines[name, "tilt"] = self.axes[3].plot([], [], color=COLORS[name], lw=1.0)[0]
        self.axes[3].set_ylabel("tilt error (deg)")
        self.axes[3].set_xlabel("time (s)")
        self.axes[0].legend(loc="upper left", ncol=4, fontsize=7)
        self.cursors = [ax.axvline(0, color="0.3", lw=0.8, ls="--", animated=True) for ax in self.axes]
        for ax in self.axes + [self.curve_ax]:
            ax.grid(alpha=0.3)
        self.curve_lines = {n: self.curve_ax.plot(CURVE_TAUS, c.curve, color="0.75", lw=1)[0]
                            for n, c in self.sets.items()}
        self.curve_ax.set_xscale("log")
        self.curve_ax.set_xlabel("time constant tau (s)")
        self.curve_ax.set_ylabel("mean tilt error (deg)")
        self.curve_marker = self.curve_ax.axvline(self.tau_slider.value, color=COLORS["complementary"], lw=1.5,
                                                  animated=True)
        self.curve_dot, = self.curve_ax.plot([], [], "o", color=COLORS["complementary"], animated=True)
        self.curve_ax.set_title("error vs time constant\n(grey: other sets)", fontsize=9)
        # what alpha and time move is drawn over a cached background (blitting): no full redraw
        self.animated = [self.lines["complementary", i] for i in (0, 1, 2, "tilt")]
        self.animated += [self.curve_marker, self.curve_dot, *self.cursors]
        for artist in self.animated:
            artist.set_animated(True)
        self._background = None
        self.fig.canvas.mpl_connect("draw_event", self._on_draw)

    def _view(self, fig):
        canvas = fig.canvas
        if isinstance(canvas, w.DOMWidget):  # ipympl: the canvas itself is the widget
            canvas.header_visible = False
            canvas.toolbar_visible = False
            canvas.resizable = False
            return canvas
        out = w.Output()  # any other backend: show a static image, re-displayed on change
        self._outputs[fig] = out
        fig.canvas.draw()
        self._show_in_output(fig)
        return out

    def _show_in_output(self, fig):
        from IPython.display import display
        out = self._outputs[fig]
        out.clear_output(wait=True)
        with out:
            display(fig)

    def _on_draw(self, event):
        """After every full draw: keep the background, then draw the moving artists on it.

        The first draw lays the figure out (constrained layout); the layout is then frozen,
        which makes every later draw several times cheaper.
        """
        if not self._layout_frozen:
            self.fig.set_layout_engine("none")
            self._layout_frozen = True
        self._background = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        for artist in self.animated:
            self.fig.draw_artist(artist)

    def _redraw(self, fig, fast=False):
        """Full draw, or (``fast``, plots figure) restore the background and redraw only what moves."""
        if getattr(fig.canvas, "syncing_data_url", False):
            # an ipympl canvas whose browser view has not started yet (or never will, as under
            # nbval): drawing now would break its first image; the view asks for a draw itself
            return
        if fast and fig is self.fig and self._background is not None and fig not in self._outputs:
            fig.canvas.restore_region(self._background)
            for artist in self.animated:
                fig.draw_artist(artist)
            fig.canvas.blit(fig.bbox)
            return
        fig.canvas.draw()
        if fig in self._outputs:
            self._show_in_output(fig)

    # -- state -----------------------------------------------------------------------------
    @property
    def current(self) -> _SetCache:
        return self.sets[self.set_select.value]

    @property
    def alpha(self) -> float:
        return alpha_for(self.tau_slider.value, DT)

    def show_set(self, number):
        """Show set ``number``: all lines, limits, the time range and the current alpha."""
        cache = self.sets[number]
        t = cache.prep.t
        for (name, i), line in self.lines.items():
            if i == "tilt":
                continue
            line.set_data(t, cache.euler[name][:, i])
        for ax in self.axes:
            ax.set_xlim(t[0], t[-1])
        for i, ax in enumerate(self.axes[:3]):
            shown = np.concatenate([cache.euler["vicon"][:, i], cache.euler["gyro"][:, i]])
            lo, hi = np.nanmin(shown), np.nanmax(shown)
            pad = 0.15 * (hi - lo) + 5
            ax.set_ylim(lo - pad, hi + pad)
        for n, line in self.curve_lines.items():
            line.set_color(COLORS["complementary"] if n == number else "0.8")
            line.set_linewidth(2.0 if n == number else 1.0)
            line.set_zorder(3 if n == number else 2)
        self.time_slider.max = self.play.max = len(t) - 1
        self.axes[3].set_ylim(0, min(45.0, 1.2 * np.nanpercentile(cache.tilt["accel"], 99.5) + 1))
        self.set_tau(self.tau_slider.value, redraw=False)
        self.set_time(min(self.time_slider.value, len(t) - 1), redraw=False)
        self._background = None
        if hasattr(self, "widget"):
            self._redraw(self.fig)
            self._redraw(self.boxes_fig)

    def set_tau(self, tau, redraw=True):
        """Recompute the complementary filter for time constant ``tau`` (s) and update its artists."""
        cache = self.current
        prep = cache.prep
        comp = complementary_from_gyro(prep.t, cache.estimates["gyro"], prep.accel, tau=tau)
        cache.estimates["complementary"] = comp
        cache.euler["complementary"] = euler_degrees(comp)
        cache.tilt["complementary"] = _tilt_series(comp, prep)
        for i in range(3):
            self.lines["complementary", i].set_data(prep.t, cache.euler["complementary"][:, i])
        for name in ("gyro", "accel", "complementary"):
            self.lines[name, "tilt"].set_data(prep.t, cache.tilt[name])
        mean = {k: np.nanmean(v) for k, v in cache.tilt.items()}
        self.curve_marker.set_xdata([tau, tau])
        self.curve_dot.set_data([tau], [mean["complementary"]])
        self.readout.value = (
            f"<b>alpha = {self.alpha:.4f}</b> (tau = {tau:.3f} s at {1 / DT:.0f} Hz) &nbsp;|&nbsp; mean tilt error: "
            f"<b style='color:{COLORS['complementary']}'>complementary {mean['complementary']:.2f}°</b>, "
            f"<span style='color:{COLORS['gyro']}'>gyro {mean['gyro']:.2f}°</span>, "
            f"<span style='color:{COLORS['accel']}'>accel {mean['accel']:.2f}°</span>"
            f" &nbsp;|&nbsp; set {prep.number}: {len(prep)} samples, {prep.repairs['in_gap']} in Vicon gaps (not scored)")
        self.mean_tilt = mean["complementary"]
        self.set_time(self.time_slider.value, redraw=False)
        if redraw:
            self._redraw(self.fig, fast=True)
            self._redraw(self.boxes_fig)

    def set_time(self, index, redraw=True):
        """Move the cursor to sample ``index`` and turn the four boxes to that instant."""
        cache = self.current
        index = int(np.clip(index, 0, len(cache.prep) - 1))
        when = cache.prep.t[index]
        for cursor in self.cursors:
            cursor.set_xdata([when, when])
        for name, box in zip(PANELS, self.boxes.values()):
            update_box(box, cache.estimates[name][index])
        self.clock.set_text(f"t = {when:.2f} s")
        if redraw:
            self._redraw(self.fig, fast=True)
            self._redraw(self.boxes_fig)
