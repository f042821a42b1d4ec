"""The lessons' figure functions (``viz.figures``): on small made-up input each returns its
figure, with the panels, lines and bars the lesson's text describes, drawn from the input."""
import warnings

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy.spatial.transform import Rotation

from alohamora_lib import DataRepairWarning, load_dataset, prepare
from alohamora_lib.diagnostics import DROPOUT_LEVEL, gyro_dropouts, vicon_body_rate
from alohamora_lib.viz import figures
from alohamora_lib.viz.plotting import COLORS, style
from paths import REPO

matplotlib.use("Agg")

RNG = np.random.default_rng(3)
T = np.arange(300) * 0.01                       # s
XYZ = RNG.normal(size=(300, 3))


@pytest.fixture(autouse=True)
def close_figures():
    yield
    matplotlib.pyplot.close("all")


def labels(ax):
    return [line.get_label() for line in ax.get_lines()]


def test_raw_to_physical_figures_draw_the_input():
    a_g = 1 + 0.01 * XYZ
    fig = figures.gravity_check(T, a_g, {1: np.full(5, 0.99), 2: np.full(5, 1.01)}, 1234.0, 1, rest=200)
    left, right = fig.axes
    assert isinstance(fig, Figure) and np.allclose(left.lines[0].get_ydata(), np.linalg.norm(a_g, axis=1))
    assert "1,234 g" in left.get_title() and len(right.containers) == 2  # one error bar per set
    counts = 370 + XYZ
    fig = figures.rest_bias(T, counts, counts[:100].mean(axis=0), 120, 100, 0.97, 1)
    assert labels(fig.axes[0])[:3] == ["wx", "wy", "wz"] and fig.axes[1].child_axes  # + its deg/s axis
    fig = figures.bias_in_motion(T, np.cumsum(XYZ, axis=0), 2 * np.cumsum(XYZ, axis=0), [1.0, -2.0, 0.5], 1)
    assert len(fig.axes[0].lines) == 6 and "+1.0 deg/s" in labels(fig.axes[0])[1]


def test_alignment_figures_draw_the_input():
    fig = figures.start_stop({1: -0.5, 2: -0.2}, {1: 0.3, 2: 0.1}, np.full(50, 10.0), np.full(50, 10.0), 1)
    assert len(fig.axes) == 3 and [p.get_height() for p in fig.axes[0].patches] == [-0.5, -0.2]
    fig = figures.slerp_close_up(np.arange(4.0), XYZ[:4], np.arange(6.0), XYZ[:6], 300, 2)
    assert len(fig.axes[0].lines) == 6 and "300 deg/s" in fig.axes[0].get_title()
    s = np.linspace(0, 1, 11)
    fig = figures.interpolation_pitfalls(np.arange(5.0), np.ones(5), {"a": (1.0, 1.0)}, s, s, s)
    assert labels(fig.axes[0])[1] == "a" and len(fig.axes[1].lines) == 2
    vicon_t = np.arange(10) * 0.01
    vicon = Rotation.from_rotvec(np.c_[vicon_t, 0 * vicon_t, 0 * vicon_t])
    tg = np.linspace(0.04, 0.05, 3)
    fig = figures.gaps_bridged(vicon, vicon_t, {4: (tg, vicon[[4, 4, 5]])},
                               lambda t: vicon[4] * Rotation.identity(len(t)), 1)
    ax, = fig.axes
    assert labels(ax) == ["Vicon frames", "SLERP across the gap", "gyro, integrated from the gap's start"]
    assert np.allclose(ax.lines[2].get_ydata(), [0, 0, np.degrees(0.01)])  # deg from the frame before the gap


def test_the_dropout_figure_shows_the_stuck_counts_the_rates_and_the_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataRepairWarning)
        ds = load_dataset(2, root=REPO / "data")
        prep = prepare(ds)
    run = max(gyro_dropouts(ds.vals, ds.imu_ts), key=lambda r: r.samples)
    rate = vicon_body_rate(prep)
    fig = figures.dropout(ds, prep, run, rate)
    assert len(fig.axes) == 2 and f"{run.samples} samples" in fig.axes[0].get_title()
    band = [p for p in fig.axes[0].patches if p.get_label().startswith(f"{DROPOUT_LEVEL} ± 1")]
    assert band  # the dropout level, from the library's constant
    stuck = fig.axes[0].lines[0].get_ydata()
    assert np.sum(np.abs(stuck - DROPOUT_LEVEL) <= 1) >= run.samples * 0.9  # the raw counts sit there
    est = Rotation.identity(len(prep))
    fig = figures.dropout(ds, prep, run, rate, estimate=est)
    assert len(fig.axes) == 3 and labels(fig.axes[2])[:2] == ["rotation error (heading included)", "tilt error"]


def test_gyro_and_tilt_figures_draw_the_input():
    drift = {"a": T, "b": 2 * T}
    fig = figures.bias_drift(T, drift, {"a": 1.0, "b": 2.0}, {"ref": T, "a": T, "b": T}, 1)
    assert len(fig.axes[0].lines) == 4 and len(fig.axes[1].lines) == 3
    fig = figures.rate_scale(XYZ, 0.9 * XYZ, [0.9, 0.95, 1.0], title="t", lim=250)
    assert len(fig.axes) == 3 and fig.axes[0].get_xlim() == (-250, 250) and fig.get_suptitle() == "t"
    assert "0.900" in labels(fig.axes[0])[2]
    fig = figures.yaw_held(T, T, 0 * T, 1)
    assert len(fig.axes[0].lines) == 2 and len(fig.axes[0].collections) == 1  # the shaded yaw error
    edges = np.array([0, 0.1, 0.2])
    fig = figures.tilt_vs_acceleration(T, T, edges, {1: [1, 2], 2: [2, 3]}, 1)
    assert labels(fig.axes[1]) == ["set 1", "set 2"]
    fig = figures.roll_noise(np.array([0.0, 60, 89]), np.array([0.6, 1.2, 30]), 0.01, 2000)
    assert np.allclose(fig.axes[0].lines[1].get_ydata(), np.degrees(0.01 / np.cos(np.radians([0, 60]))))
    fig = figures.gimbal_lock(T, XYZ, XYZ, T, np.ones(300), 1.0, 1)
    assert len(fig.axes) == 5  # roll, pitch, yaw, tilt error and its twin axis
    fig = figures.smoothing_tradeoff(T, T, T, T, [1, 5], {"trailing": [1, 2], "centred": [1, 1.5]}, 1)
    assert len(fig.axes[0].lines) == 3 and len(fig.axes[1].lines) == 2


def test_filter_and_results_figures_draw_the_input():
    fig = figures.toy_fusion(T, T, T, T, T, 0.96, "title")
    assert len(fig.axes[0].lines) == 4 and fig.axes[0].get_title() == "title"
    f = np.geomspace(0.1, 10, 5)
    fig = figures.path_gains(f, 0.5 + 0j * f, 0.5 + 0j * f, 1.0, 0.24, 0.96)
    assert np.allclose(fig.axes[0].lines[2].get_ydata(), 1.0)  # |low + high|
    taus = np.geomspace(0.1, 1, 4)
    fig = figures.tau_sweep(taus, {1: taus, 2: taus}, taus, 0.24, "course")
    assert labels(fig.axes[0])[-1] == "course" and fig.axes[0].get_xscale() == "log"
    tilt = np.array([[5.0, 3.0, 1.0], [6.0, 4.0, 2.0]])
    fig = figures.tilt_bars(tilt, [1, 2], ("gyro", "accel", "complementary"), "t")
    assert sorted(p.get_height() for p in fig.axes[0].patches) == sorted(tilt.ravel())
    fig = figures.gaps_on_test_sets({7: T}, {7: {"accel": T, "gyro": T}})
    assert [line.get_color() for line in fig.axes[0].lines] == [COLORS["accel"], COLORS["gyro"]]


def test_beyond_and_own_imu_figures_draw_the_input():
    means = {"roll": 50.0, "pitch": 1.0, "yaw": 60.0, "tilt": 2.0, "rotation": 3.0}
    fig = figures.gimbal_errors(T, XYZ, T, T, T, 1.5, means, 4)
    assert [p.get_height() for p in fig.axes[1].patches] == [50, 1, 60, 2, 3] and len(fig.axes[0].lines) == 6
    fig = figures.body_rates(T, XYZ, XYZ, "t")
    assert len(fig.axes) == 3 and labels(fig.axes[0]) == ["Vicon-derived", "gyro (handout scale)"]
    ax = figures.grouped_bars(["a", "b"], {"x": [1, 2], "y": [3, 4]}, {"x": "k", "y": "r"}, "deg")
    assert [p.get_height() for p in ax.patches] == [1, 2, 3, 4] and len(ax.get_legend().texts) == 2
    fig = figures.repair_worth(["set 1", "mean"], {"raw": [1, 1], "all": [0.5, 0.5]}, {"raw": [10, 10], "all": [2, 2]},
                               {"raw": "0.5", "all": "k"})
    assert fig.axes[1].get_yscale() == "log" and len(fig.axes[0].patches) == 4 + 1  # + the shaded mean
    fig = figures.alpha_sweep(taus := [0.2, 0.5], {"raw": [2, 1]}, {"raw": 0.98})
    assert labels(fig.axes[0]) == ["raw: best alpha 0.98"] and list(fig.axes[0].lines[0].get_xdata()) == taus
    fig = figures.resampled_accel(T[:10], XYZ[:10], T[:5], XYZ[:5])
    assert len(fig.axes[0].lines) == 6
    fig = figures.every_estimator(T, {"gyro": T, "accel": T}, {"accel": T + 1}, truth_roll=T)
    assert labels(fig.axes[0])[-1] == "truth" and fig.axes[0].lines[-1].get_zorder() > fig.axes[0].lines[0].get_zorder()
    (gap,) = fig.axes[1].lines  # each estimator's own line style and marker, named in a legend
    assert (gap.get_linestyle(), gap.get_marker()) == (style("accel")["linestyle"], style("accel")["marker"])
    assert [t.get_text() for t in fig.axes[1].get_legend().texts] == [style("accel")["label"]]
    fig = figures.tau_with_bias(taus, [1, 2], [2, 3], {"default": 0.3}, "t")
    assert len(fig.axes[0].lines) == 3 and fig.axes[0].texts[0].get_text() == "default"
    fig = figures.rate_lines((50, 100), {"tau": ([1, 1], "complementary", "o-")}, "deg", "t")
    assert list(fig.axes[0].get_xticks()) == [50, 100]
