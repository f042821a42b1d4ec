"""The explorer driven headless through its controls (ipympl canvas, no browser)."""
import matplotlib
import numpy as np
import pytest

from alohamora_lib import alpha_for


@pytest.fixture(scope="module")
def explorer(default_root):
    matplotlib.use("module://ipympl.backend_nbagg")
    from alohamora_lib.viz.widgets import Explorer
    try:
        yield Explorer(default_root)
    finally:
        matplotlib.use("Agg")


def canvas_png(fig):
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_the_widget_holds_the_controls_and_two_live_canvases(explorer):
    import ipywidgets as w
    kids = explorer.widget.children
    assert isinstance(kids[1], w.DOMWidget) and kids[1] is explorer.fig.canvas
    assert kids[2] is explorer.boxes_fig.canvas
    assert explorer.set_select.options == (("set 1", 1), ("set 2", 2))


def test_moving_alpha_recomputes_the_filter_and_updates_plots_and_readout(explorer):
    explorer.tau_slider.value = 0.1
    before_line = explorer.lines["complementary", 0].get_ydata().copy()
    before_text, before_err = explorer.readout.value, explorer.mean_tilt
    before_png = canvas_png(explorer.fig)
    explorer.tau_slider.value = 2.0
    assert explorer.alpha == pytest.approx(alpha_for(2.0, 0.01))
    assert not np.allclose(explorer.lines["complementary", 0].get_ydata(), before_line)
    assert explorer.mean_tilt != before_err and explorer.readout.value != before_text
    assert f"alpha = {explorer.alpha:.4f}" in explorer.readout.value
    assert explorer.curve_marker.get_xdata()[0] == pytest.approx(2.0)
    assert not np.array_equal(canvas_png(explorer.fig), before_png)


def test_a_longer_time_constant_leans_on_the_gyro(explorer):
    def distance_to_gyro():
        cache = explorer.current
        return np.nanmean(np.abs(cache.tilt["complementary"] - cache.tilt["gyro"]))

    explorer.tau_slider.value = 0.05
    short = distance_to_gyro()
    explorer.tau_slider.value = 10 ** explorer.tau_slider.max
    assert distance_to_gyro() < short


def test_the_time_scrubber_moves_the_cursor_and_turns_the_boxes(explorer):
    explorer.time_slider.value = 100
    before = canvas_png(explorer.boxes_fig)
    explorer.time_slider.value = 2000
    t = explorer.current.prep.t[2000]
    assert all(c.get_xdata()[0] == pytest.approx(t) for c in explorer.cursors)
    assert explorer.clock.get_text() == f"t = {t:.2f} s"
    assert not np.array_equal(canvas_png(explorer.boxes_fig), before)


def test_switching_sets_replaces_the_data(explorer):
    explorer.set_select.value = 2
    n = len(explorer.current.prep)
    assert explorer.lines["vicon", 0].get_xdata().size == n
    assert explorer.time_slider.max == n - 1 and explorer.play.max == n - 1
    assert "set 2" in explorer.readout.value
    explorer.set_select.value = 1
