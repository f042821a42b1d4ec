"""The complementary-filter explorer: tune alpha, scrub time, watch the error and the rig.

In a notebook::

    %matplotlib widget
    from alohamora_lib.viz.widgets import Explorer
    Explorer().widget

Controls: a set selector, a slider on **alpha** (the gyro weight per 100 Hz sample, as the
handout names it) with the time constant tau it means on a second slider kept in step,
a time slider in seconds and a play/pause button. One figure, sized for a 1366×768
laptop screen: roll, pitch and yaw against Vicon, each estimate's tilt error (zoomed on
the complementary filter's), the mean error against alpha, and four boxes (gyro,
accelerometer, complementary, Vicon) with Vicon's attitude drawn as a wireframe ghost
over every estimate's box.

Moving alpha recomputes the filter from the cached gyro integration (``python
benchmarks/explorer_latency.py`` times it); what
alpha and time move is drawn over a cached background (blitting), never a full redraw.

Every control works from the keyboard (Tab, the arrow keys, Space, Enter), with a name and
a focus ring (:mod:`.a11y`); the readout is plain text a screen reader reads. Where widgets
cannot run (a static page), the explorer shows its readout and its figure with a text
alternative (:meth:`Explorer.static_html`).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import ipywidgets as w
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Line3DCollection
from scipy.spatial.transform import Rotation

from .. import metrics
from ..constants import COURSE_DT
from ..data import find_datasets, load_dataset
from ..prepared import Prepared
from ..errors import DataRepairWarning
from ..estimators import COURSE_ALPHA, COURSE_PARAMS, complementary_from_gyro, time_constant
from ..pipeline import euler_degrees, run_estimators
from ..preparation import prepare
from . import a11y
from .frames import send_small_frames
from .layers import Layers
from .notebook import figure_html, show_live
from .plotting import ANGLES, COLORS, LABELS, break_at_wraps, style
from .rotplot import HALF_SIZE, CORNERS, draw_box, update_box

#: The course's sample period (s), at which the handout's alpha is meant.
DT = COURSE_DT
#: The alpha slider's values: gyro weight per 100 Hz sample, tau = 0.01 s ... 10 s
#: (about evenly spaced in log tau); :data:`COURSE_ALPHA` is one of them.
ALPHA_GRID = (0.5, 0.7, 0.8, 0.85, 0.9, 0.93, 0.94, 0.95, 0.96, 0.97, 0.98, 0.985, 0.99, 0.993, 0.995, 0.997,
              0.998, 0.999)
#: The smallest and largest :class:`Explorer` scale (its figure's size times this).
SCALES = (0.5, 3.0)
#: Time constants (s) of :data:`ALPHA_GRID` at 100 Hz.
TAU_GRID = tuple(time_constant(a, DT) for a in ALPHA_GRID)
#: Seconds the play button advances per tick (one tick every :data:`PLAY_INTERVAL` ms: real time).
PLAY_STEP = 0.1
PLAY_INTERVAL = 100
PANELS = ("gyro", "accel", "complementary", "vicon")
ESTIMATES = ("gyro", "accel", "complementary")
#: The figure's small print (axis labels, ticks, titles), points.
SMALL = 7.5
#: The 12 edges of the box as pairs of corner indices (corners differ in one sign).
_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.sum(CORNERS[i] != CORNERS[j]) == 1]

assert COURSE_ALPHA in ALPHA_GRID


@dataclass
class _SetCache:
    prep: Prepared
    estimates: dict          # gyro, accel, vicon (Rotations); complementary recomputed per alpha
    euler: dict              # name -> (N, 3) deg
    tilt: dict               # name -> (N,) deg, NaN in Vicon gaps
    default_tilt: np.ndarray # complementary at COURSE_ALPHA, (N,) deg
    curve: np.ndarray        # mean tilt error per ALPHA_GRID, deg
    max_pitch: float         # Vicon's largest |pitch|, deg
    wraps: int               # jumps across ±180° of Vicon's roll and yaw


def _tilt_series(est, prep):
    err = metrics.tilt_error(est, prep.truth)
    err[prep.in_gap] = np.nan
    return err


def _load(number, root) -> _SetCache:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataRepairWarning)  # counted in prep.repairs, shown in the readout
        prep = prepare(load_dataset(number, root))
    est = run_estimators(prep, params=COURSE_PARAMS)
    curve = np.array([np.nanmean(_tilt_series(complementary_from_gyro(prep.t, est["gyro"], prep.accel,
                                                                             params=COURSE_PARAMS.replace(tau=tau)),
                                              prep)) for tau in TAU_GRID])
    est = {k: est[k] for k in ESTIMATES}
    est["vicon"] = prep.truth
    euler = {k: euler_degrees(v) for k, v in est.items()}
    tilt = {k: _tilt_series(est[k], prep) for k in ESTIMATES}
    vicon = euler["vicon"][np.isfinite(euler["vicon"]).all(axis=1)]
    wraps = int((np.abs(np.diff(vicon[:, [0, 2]], axis=0)) > 180).sum())
    return _SetCache(prep, est, euler, tilt, tilt["complementary"].copy(), curve,
                     float(np.max(np.abs(vicon[:, 1]))), wraps)


class _ExplorerBox(w.VBox):
    """The explorer's box; where widgets cannot be shown (a static page), its readout and figure."""

    def _repr_mimebundle_(self, **kwargs):
        bundle = super()._repr_mimebundle_(**kwargs)
        bundle["text/html"] = self.explorer.static_html()
        return bundle

    def _ipython_display_(self):
        """In a notebook: the static view, then the live explorer (:func:`.notebook.show_live`)."""
        show_live(self, self.explorer.static_html, f"<Figure: {self.explorer.alt}>")


class _FigureBox(w.VBox):
    """A slider and its figure (:func:`slider_figure`); where widgets cannot be shown (a static page), the figure."""

    alt = ""  # the text alternative of the figure shown

    def _repr_mimebundle_(self, **kwargs):
        bundle = super()._repr_mimebundle_(**kwargs)
        bundle["text/html"] = self.children[-1].value
        bundle["text/plain"] = f"<Figure: {self.alt}>"
        return bundle

    def _ipython_display_(self):
        """In a notebook: the figure as an image, then the live slider and figure (:func:`.notebook.show_live`)."""
        show_live(self, lambda: self.children[-1].value, f"<Figure: {self.alt}>")


def slider_figure(slider: w.ValueWidget, draw) -> w.VBox:
    """``slider`` above a figure that ``draw(value) -> (fig, alt)`` redraws whenever the slider moves.

    The figure is an ``<img>`` with ``alt`` in an ``ipywidgets.HTML``, not in an Output widget as
    ``ipywidgets.interact`` makes: a headless run (``jupyter nbconvert --execute``, nbclient) can wait
    forever on an Output widget's reply (nbclient issue 312). The box's children: the slider, the HTML.
    """
    box = _FigureBox(children=[slider, w.HTML(layout=w.Layout(width="100%"))])

    def redraw(change=None):
        fig, box.alt = draw(slider.value)
        box.children[1].value = figure_html(fig, box.alt)
        plt.close(fig)

    slider.observe(redraw, names="value")
    redraw()
    return box


def opening_set(sets: dict) -> int:
    """The set to open on: fewest ±180° wraps of Vicon's roll and yaw, then the smallest max |pitch|.

    Near pitch ±90° (gimbal lock) roll and yaw swing and wrap, which hides alpha's effect.
    """
    return min(sets, key=lambda n: (sets[n].wraps, sets[n].max_pitch))


def _ghost_segments(rot: Rotation) -> np.ndarray:
    """``(12, 2, 3)`` world coordinates of the box's edges at attitude ``rot``."""
    corners = rot.apply(CORNERS * HALF_SIZE)
    return corners[np.array(_EDGES)]


def scale_from_address(default: float = 1.0) -> float:
    """The ``scale`` in a Voilà page's address (``.../explorer-dashboard.ipynb?scale=1.7``), else ``default``.

    Voilà hands each page's query string to its kernel as ``$QUERY_STRING``; a value that is not a
    number within :data:`SCALES` raises ValueError naming it."""
    import os
    from urllib.parse import parse_qs

    from ..errors import clipped

    given = parse_qs(os.environ.get("QUERY_STRING", "")).get("scale")
    if not given:
        return default
    try:
        scale = float(given[-1])
    except ValueError:
        scale = float("nan")
    if not SCALES[0] <= scale <= SCALES[1]:
        raise ValueError(f"the page address's scale must be a number from {SCALES[0]} to {SCALES[1]}, "
                         f"not {clipped(given[-1])!r}")
    return scale


class Explorer:
    """Interactive complementary-filter explorer over the training sets of a data root.

    Parameters
    ----------
    root : path, optional
        Data folder (see :func:`alohamora_lib.data.resolve_root`).
    numbers : list of int, optional
        Training sets to offer; all sets with Vicon by default.
    number : int, optional
        Set to open on; by default :func:`opening_set` (no gimbal lock if there is a choice).
    scale : float
        The figure's size, its text included, times this (:data:`SCALES`): 1 (900 x 490 px below
        about 190 px of controls) fits JupyterLab on a laptop and a 1280 x 720 page, 1.7 a 1920 x 1080 one.

    Attributes
    ----------
    set_select, alpha_slider, tau_slider, time_slider, play_button : ipywidgets controls
        ``alpha_slider`` takes the values of :data:`ALPHA_GRID`; ``tau_slider`` moves with it
        (tau = -dt / ln(alpha) at 100 Hz, dt = 0.01 s); ``time_slider`` is in seconds from the set's start.
    readout : ipywidgets.HTML
        One line: alpha, tau and the mean tilt errors of the current setting.
    fig : matplotlib figure (plots and the four boxes)
    widget : ipywidgets.VBox
        Everything, to display in a notebook.
    """

    def __init__(self, root=None, numbers=None, number=None, scale: float = 1.0):
        if not SCALES[0] <= scale <= SCALES[1]:
            raise ValueError(f"the explorer's scale must be from {SCALES[0]} to {SCALES[1]}, not {scale}")
        self.scale = float(scale)
        infos = [d.number for d in find_datasets(root) if d.has_vicon]
        numbers = infos if numbers is None else list(numbers)
        if not numbers:
            raise ValueError("the explorer needs at least one training set (with Vicon)")
        self.sets = {n: _load(n, root) for n in numbers}
        first = opening_set(self.sets) if number is None else number
        narrow = w.Layout(width="auto")
        self.set_select = w.Dropdown(options=[(f"set {n}", n) for n in numbers], value=first,
                                     description="data", layout=w.Layout(width="130px"),
                                     style={"description_width": "34px"})
        self.alpha_slider = w.SelectionSlider(options=[(f"{a:.3f}", a) for a in ALPHA_GRID], value=COURSE_ALPHA,
                                              description="alpha (gyro weight)", continuous_update=True,
                                              layout=w.Layout(width="400px"), style={"description_width": "132px"})
        self.tau_slider = w.SelectionSlider(options=[(f"{t:.3g} s", t) for t in TAU_GRID],
                                            value=time_constant(COURSE_ALPHA, DT), description="tau",
                                            continuous_update=True, layout=w.Layout(width="290px"),
                                            style={"description_width": "30px"})
        w.link((self.alpha_slider, "index"), (self.tau_slider, "index"))
        self.time_slider = w.FloatSlider(value=0.0, min=0.0, max=1.0, step=0.05, description="time (s)",
                                         readout_format=".2f", continuous_update=True,
                                         layout=w.Layout(width="640px"), style={"description_width": "60px"})
        # The Play widget ticks in the browser; its own stop button would rewind, so it stays
        # hidden and one toggle button (linked in the browser) plays and pauses where it is.
        self.play = w.Play(value=0, min=0, max=1, step=1, interval=PLAY_INTERVAL, layout=w.Layout(display="none"))
        # the button's name says what a press does; its symbol (▶, ■) is drawn by CSS, not read (a11y.STYLE)
        self.play_button = w.ToggleButton(value=False, description="play", tooltip="play / pause",
                                          layout=w.Layout(width="90px"))
        self.play_button.add_class(a11y.PLAY)
        w.jslink((self.play_button, "value"), (self.play, "playing"))
        self.readout = w.HTML(layout=narrow)
        self._outputs = {}
        self._syncing_time = False
        self._layout_frozen = False
        self._build_figure()
        self.set_select.observe(lambda change: self.show_set(change["new"]), names="value")
        self.alpha_slider.observe(lambda change: self.set_alpha(change["new"]), names="value")
        self.time_slider.observe(lambda change: self._time_moved(change["new"]), names="value")
        self.play.observe(lambda change: self._play_ticked(change["new"]), names="value")
        self.play_button.observe(lambda change: setattr(self.play_button, "description",
                                                        "pause" if change["new"] else "play"), names="value")
        self.show_set(first)
        controls = w.VBox([w.HBox([self.set_select, self.alpha_slider, self.tau_slider]),
                           w.HBox([self.play_button, self.time_slider, self.play, a11y.message_line()]),
                           self.readout, *a11y.helpers(self._choices())],
                          layout=w.Layout(margin="0 0 2px 0"))
        # An ipympl canvas draws when the browser shows it (a draw before that breaks its first
        # image); any other canvas shows a static image, drawn now.
        self.widget = _ExplorerBox([controls, self._view(self.fig)])
        self.widget.explorer = self
        self.widget.add_class("alohamora-explorer")  # a handle for pages and tests

    def _choices(self) -> dict:
        """The selection sliders' values as the page shows them: what a number typed into their boxes is matched to."""
        return {s.description: [label for label, _ in s.options] for s in (self.alpha_slider, self.tau_slider)}

    # -- static view ------------------------------------------------------------------------
    @property
    def alt(self) -> str:
        """The figure's text alternative at the current set, alpha and time."""
        return (f"The complementary-filter explorer on set {self.set_select.value} at alpha {self.alpha:.3f} "
                f"(tau {self.tau:.3g} s): left, roll, pitch and yaw of gyro integration, accelerometer tilt, "
                "the complementary filter and Vicon against time, and each estimate's tilt error; right, the "
                "mean tilt error against alpha for every set, and the rig as four boxes (gyro, accelerometer, "
                f"complementary, Vicon) at t = {self.time_slider.value:.2f} s.")

    def static_html(self) -> str:
        """The explorer without a kernel: its readout and its figure as an image with :attr:`alt`."""
        from .notebook import figure_html

        kept = self.layers.kept()
        try:  # a draw for the image: the blitting backgrounds of the live canvas stay as they were
            image = figure_html(self.fig, self.alt, tight=False)
        finally:
            self.layers.restore(kept)
        readout = self.readout.value.replace("white-space:nowrap", "white-space:normal")  # the page's width
        return (f'<div class="alohamora-explorer-static"><p>{readout}</p>{image}'
                "<p>Run the notebook (in JupyterLab) to move alpha and time.</p></div>")

    # -- figure ----------------------------------------------------------------------------
    def _build_figure(self):
        with plt.ioff():
            # 900 x 490 px at 100 dpi: below the controls, inside JupyterLab on a 1366x768 laptop screen
            # with the file browser open
            self.fig = plt.figure(figsize=(9.0, 4.9), dpi=100 * self.scale, layout="constrained")
        left, right = self.fig.subfigures(1, 2, width_ratios=[1.75, 1], wspace=0.0)
        self.axes = list(left.subplots(4, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1, 1, 1.5]}))
        right_grid = right.add_gridspec(3, 2, height_ratios=[1, 1, 0.75], hspace=0.0, wspace=0.0)
        self.curve_ax = right.add_subplot(right_grid[2, :])
        self._build_time_plots()
        self._build_curve()
        self._build_boxes(right, right_grid)
        self._prepare_blitting()

    def _build_time_plots(self):
        """Left: roll, pitch and yaw of every estimate and Vicon, and the tilt errors, against time."""
        self.lines = {}
        for i, (ax, angle) in enumerate(zip(self.axes, ANGLES)):
            for name in PANELS:
                # opaque: the palette's colours as drawn (a line at 90 % fell below 3:1 on white)
                self.lines[name, i] = ax.plot([], [], **style(name), lw=1.6 if name == "vicon" else 0.9,
                                              zorder=1.9 if name == "vicon" else 2)[0]
            ax.set_ylabel(f"{angle} (°)", fontsize=SMALL, labelpad=1)
            ax.tick_params(labelsize=SMALL, labelbottom=False, pad=1)
        tilt_ax = self.axes[3]
        # black, dashed: Vicon's colour, which the palette keeps apart from every estimate's (no Vicon line here)
        self.default_line, = tilt_ax.plot([], [], color=COLORS["vicon"], lw=0.9, ls=(0, (2, 1.5)),
                                          label=f"complementary at alpha = {COURSE_ALPHA}")
        for name in ESTIMATES:
            self.lines[name, "tilt"] = tilt_ax.plot([], [], **style(name, markers=False),  # noisy: line styles only
                                                    lw=1.3 if name == "complementary" else 0.7)[0]
        tilt_ax.set_ylabel("tilt error (°)", fontsize=SMALL, labelpad=1)
        tilt_ax.set_xlabel("time (s)", fontsize=SMALL, labelpad=1)
        tilt_ax.tick_params(labelsize=SMALL, pad=1)
        tilt_ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=6.5, handlelength=1.6,
                       borderaxespad=0.1, frameon=False)
        self.axes[0].legend(loc="lower left", bbox_to_anchor=(0, 1.0), ncol=4, fontsize=SMALL, frameon=False,
                            borderaxespad=0.1, handlelength=1.5, columnspacing=1.0)
        self.cursors = [ax.axvline(0, color="0.3", lw=0.8, ls="--") for ax in self.axes]
        for ax in self.axes:
            ax.grid(alpha=0.3)

    def _build_curve(self):
        """Right, below: the mean tilt error against alpha (tau) of every set, the current one marked."""
        self.curve_ax.grid(alpha=0.3)
        taus = np.array(TAU_GRID)
        self.curve_lines = {n: self.curve_ax.plot(taus, c.curve, color="0.55", lw=0.9)[0]
                            for n, c in self.sets.items()}
        self.curve_ax.set_xscale("log")
        ticks = [a for a in (0.5, 0.8, 0.96, 0.99, 0.998) if a in ALPHA_GRID]
        self.curve_ax.set_xticks([time_constant(a, DT) for a in ticks], [f"{a:g}" for a in ticks])
        self.curve_ax.minorticks_off()
        self.curve_ax.set_xlabel("alpha", fontsize=SMALL, labelpad=1)
        self.curve_ax.set_ylabel("mean tilt\nerror (°)", fontsize=SMALL, labelpad=1)
        self.curve_ax.set_title("by alpha (grey: the other sets)", fontsize=SMALL, pad=2)
        self.curve_ax.tick_params(labelsize=6.5, pad=1)
        self.curve_marker = self.curve_ax.axvline(1.0, color=COLORS["complementary"], lw=1.2)
        self.curve_dot, = self.curve_ax.plot([], [], "o", ms=4, color=COLORS["complementary"])

    def _build_boxes(self, right, right_grid):
        """Right, above: the rig as four boxes (gyro, accelerometer, complementary, Vicon), Vicon dashed over each."""
        self.boxes, self.ghosts = {}, {}
        box_axes = [right.add_subplot(right_grid[i // 2, i % 2], projection="3d") for i in range(4)]
        for ax, name in zip(box_axes, PANELS):
            title = "Vicon (truth)" if name == "vicon" else LABELS[name]
            self.boxes[name] = draw_box(ax, Rotation.identity(), "")
            # on a white ground, drawn last: the world's z axis runs up behind the title
            ax.text2D(0.5, 0.97, title, transform=ax.transAxes, ha="center", va="top", fontsize=8.5, color="0.1",
                      bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.5}, zorder=20)
            ax.set(xlim=(-0.85, 0.85), ylim=(-0.85, 0.85), zlim=(-0.85, 0.85))
            if name != "vicon":
                self.ghosts[name] = Line3DCollection(_ghost_segments(Rotation.identity()), colors="k",
                                                     linewidths=1.1, linestyles=(0, (3, 2)), zorder=10)
                ax.add_collection3d(self.ghosts[name])
        self.box_axes = dict(zip(PANELS, box_axes))
        self.box_axes["vicon"].text2D(0.5, 0.03, "(dashed over the others)", transform=self.box_axes["vicon"].transAxes,
                                      ha="center", va="bottom", fontsize=7.5, color="0.3")

    def _prepare_blitting(self):
        """What alpha and time move is drawn over cached backgrounds, axes by axes (:mod:`.layers`)."""
        slow = {ax: [self.lines["complementary", i]] for ax, i in zip(self.axes, (0, 1, 2, "tilt"))}
        slow[self.curve_ax] = [self.curve_marker, self.curve_dot]
        fast = {ax: [cursor] for ax, cursor in zip(self.axes, self.cursors)}
        for name, ax in self.box_axes.items():
            fast[ax] = [self.boxes[name]] + ([self.ghosts[name]] if name in self.ghosts else [])
        self.layers = Layers(self.fig, slow, fast)
        #: the axes an alpha step redraws (the complementary filter's box turns with it) and a time step's
        self._steps = {"alpha": ([*self.axes, self.curve_ax], [self.box_axes["complementary"]]),
                       "time": ([], [*self.axes, *self.box_axes.values()])}
        self.fig.canvas.mpl_connect("draw_event", self._on_draw)
        # pyplot redraws a stale figure in full when interactive (as under %matplotlib widget): a
        # second, full draw after every blit. The explorer redraws itself; a view change (dragging
        # a box) still asks for a draw.
        self.fig.stale_callback = None

    def _view(self, fig):
        canvas = fig.canvas
        if isinstance(canvas, w.DOMWidget):  # ipympl: the canvas itself is the widget
            canvas.header_visible = False
            canvas.toolbar_visible = False
            canvas.resizable = False
            canvas.footer_visible = False
            send_small_frames(canvas)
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
        self.layers.after_full_draw()

    def _redraw(self, fast=None):
        """Full draw, or (``fast`` = ``"alpha"`` or ``"time"``) restore a background and redraw only what moves.

        The browser gets the whole image every time, never a difference to the previous one:
        ipympl's page replaces an image that has not finished loading by the next one, so under
        play (frames faster than the page decodes them) a difference was drawn over a frame it
        never showed, leaving stale time cursors and box faces, and a set change drawn over them
        showed two sets at once. Whole frames are sent small (:mod:`.frames`).
        """
        fig = self.fig
        if getattr(fig.canvas, "syncing_data_url", False):
            # an ipympl canvas whose browser view has not started yet (or never will, as under
            # nbval): drawing now would break its first image; the view asks for a draw itself
            return
        if fast and self.layers.ready and fig not in self._outputs:
            self.layers.step(*self._steps[fast])
            fig.canvas.blit(fig.bbox)
            # drawn: else pyplot's post-execute hook (run after every widget message) draws it in full again
            fig.stale = False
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
        """Gyro weight per 100 Hz sample."""
        return self.alpha_slider.value

    @property
    def tau(self) -> float:
        """Time constant (s) of :attr:`alpha`."""
        return time_constant(self.alpha, DT)

    @property
    def index(self) -> int:
        """Sample shown: the last one at or before the time slider's value."""
        t = self.current.prep.t
        return int(np.clip(np.searchsorted(t - t[0], self.time_slider.value + 1e-9) - 1, 0, len(t) - 1))

    def show_set(self, number):
        """Show set ``number``: all lines, limits, the time range and the current alpha."""
        cache = self.sets[number]
        t = cache.prep.t
        for (name, i), line in self.lines.items():
            if i == "tilt":
                continue
            line.set_data(*break_at_wraps(t, cache.euler[name][:, i]))  # a wrap at ±180° is a gap
        for ax in self.axes:
            ax.set_xlim(t[0], t[-1])
        for i, ax in enumerate(self.axes[:3]):
            shown = np.concatenate([cache.euler["vicon"][:, i], cache.euler["complementary"][:, i]])
            lo, hi = np.nanmin(shown), np.nanmax(shown)
            pad = 0.12 * (hi - lo) + 4
            ax.set_ylim(lo - pad, hi + pad)
        self.default_line.set_data(t, cache.default_tilt)
        for name in ("gyro", "accel"):
            self.lines[name, "tilt"].set_data(t, cache.tilt[name])
        # zoomed on the complementary filter's error: the accelerometer's spikes and the gyro's drift run off the top
        top = max(2.5 * np.nanpercentile(cache.default_tilt, 95), np.nanpercentile(cache.tilt["accel"], 75), 2.0)
        self.axes[3].set_ylim(0, top)
        for n, line in self.curve_lines.items():
            line.set_color(COLORS["complementary"] if n == number else "0.55")
            line.set_linewidth(1.8 if n == number else 0.9)
            line.set_zorder(3 if n == number else 2)
        self.curve_ax.relim()
        self.curve_ax.autoscale_view()
        lo, hi = min(np.nanmin(c.curve) for c in self.sets.values()), cache.curve.max()
        self.curve_ax.set_ylim(0.9 * lo, min(hi, 4 * cache.curve.min()) * 1.05)
        duration = float(t[-1] - t[0])
        self._syncing_time = True
        self.time_slider.max = duration
        self.play.max = int(np.ceil(duration / PLAY_STEP))
        self.time_slider.value = min(self.time_slider.value, duration)
        self._syncing_time = False
        self.set_alpha(self.alpha, redraw=False)
        self.layers.forget()
        if hasattr(self, "widget"):
            self._redraw()

    def set_alpha(self, alpha, redraw=True):
        """Recompute the complementary filter for gyro weight ``alpha`` (per 100 Hz sample) and update its artists."""
        if alpha != self.alpha_slider.value:
            self.alpha_slider.value = alpha  # a value off the grid is refused by the slider; its observer calls back
            return
        cache = self.current
        prep = cache.prep
        tau = time_constant(alpha, DT)
        comp = complementary_from_gyro(prep.t, cache.estimates["gyro"], prep.accel, params=COURSE_PARAMS.replace(tau=tau))
        cache.estimates["complementary"] = comp
        cache.euler["complementary"] = euler_degrees(comp)
        cache.tilt["complementary"] = _tilt_series(comp, prep)
        for i in range(3):
            self.lines["complementary", i].set_data(*break_at_wraps(prep.t, cache.euler["complementary"][:, i]))
        self.lines["complementary", "tilt"].set_data(prep.t, cache.tilt["complementary"])
        mean = {k: np.nanmean(v) for k, v in cache.tilt.items()}
        self.curve_marker.set_xdata([tau, tau])
        top = self.curve_ax.get_ylim()[1]  # off the scale (alpha near 1): a triangle on the panel's top edge
        self.curve_dot.set_data([tau], [min(mean["complementary"], top)])
        self.curve_dot.set_marker("o" if mean["complementary"] <= top else "^")
        gaps = prep.repairs["in_gap"]
        # plain text in the page's own colour (a screen reader reads it; no colour carries meaning)
        self.readout.value = (
            f"<span role='status' aria-live='polite' style='font-size:12px; white-space:nowrap'>"
            f"<b>alpha = {alpha:.3f}</b>, tau = {tau:.3g} s &nbsp;·&nbsp; mean tilt error: "
            f"<b>complementary {mean['complementary']:.2f}°</b> ({np.nanmean(cache.default_tilt):.2f}° at "
            f"{COURSE_ALPHA}), gyro {mean['gyro']:.1f}°, accel {mean['accel']:.2f}°"
            + (f" &nbsp;·&nbsp; {gaps} samples in Vicon gaps unscored" if gaps else "") + "</span>")
        self.mean_tilt = mean["complementary"]
        self.set_time(self.time_slider.value, redraw=False)
        if redraw:
            self._redraw(fast="alpha")

    def _time_moved(self, seconds):
        self._follow(self.play, int(round(seconds / PLAY_STEP)))  # play resumes from here

    def _play_ticked(self, tick):
        self._follow(self.time_slider, min(tick * PLAY_STEP, self.time_slider.max))

    def _follow(self, other, value):
        """One time control moved: set the ``other`` to ``value`` (without its echo) and go to the slider's time."""
        if self._syncing_time:
            return
        self._syncing_time = True
        other.value = value
        self._syncing_time = False
        self.set_time(self.time_slider.value)

    def set_time(self, seconds, redraw=True):
        """Move the cursor to ``seconds`` after the set's start and turn the four boxes to that instant."""
        cache = self.current
        if seconds != self.time_slider.value:
            self._syncing_time = True
            self.time_slider.value = seconds
            self.play.value = int(round(self.time_slider.value / PLAY_STEP))
            self._syncing_time = False
        index = self.index
        when = cache.prep.t[index]
        for cursor in self.cursors:
            cursor.set_xdata([when, when])
        truth = cache.estimates["vicon"][index]
        for name, box in self.boxes.items():
            update_box(box, cache.estimates[name][index])
            if name in self.ghosts:
                self.ghosts[name].set_segments(_ghost_segments(truth))
        if redraw:
            self._redraw(fast="time")
