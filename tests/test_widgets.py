"""The explorer driven headless through its controls (ipympl canvas, no browser)."""
import matplotlib
import numpy as np
import pytest

from alohamora_lib import COURSE_ALPHA, time_constant


@pytest.fixture(scope="module")
def explorer(default_root):
    matplotlib.use("module://ipympl.backend_nbagg")
    from alohamora_lib.viz.widgets import Explorer
    try:
        explorer = Explorer(default_root)
        explorer.fig.canvas.syncing_data_url = False  # act as if a browser showed the canvas
        yield explorer
    finally:
        matplotlib.use("Agg")


def canvas_png(fig):
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_the_widget_holds_the_controls_and_one_live_canvas(explorer):
    import ipywidgets as w
    kids = explorer.widget.children
    assert isinstance(kids[1], w.DOMWidget) and kids[1] is explorer.fig.canvas
    assert explorer.set_select.options == (("set 1", 1), ("set 2", 2))


def test_a_notebook_gets_the_static_view_and_the_live_widget_as_two_outputs(explorer, monkeypatch):
    """Reopened without its kernel, a widget's output shows an error, whatever else it carries: the static view
    is an output of its own, with the CSS that shows it until the live explorer is drawn."""
    import IPython.display

    from alohamora_lib.viz import a11y

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda bundle, raw=False: shown.append(bundle))
    # the static view itself (its image and alt) is tests/test_accessibility.py's: here, where it goes
    drawn = []  # each static view drawn: a figure rendered, which delays the live one
    monkeypatch.setattr(explorer, "static_html",
                        lambda: drawn.append(1) or f'<div class="alohamora-explorer-static">{explorer.alt}</div>')
    explorer.widget._ipython_display_()
    static, live = shown
    assert len(drawn) == 1
    monkeypatch.setenv("SERVER_SOFTWARE", "voila/0.5.13")  # a Voilà page, never saved: the live widget alone
    explorer.widget._ipython_display_()
    assert shown[2:] == [live]
    assert len(drawn) == 1  # and no static view drawn for it
    assert set(static) == {"text/html", "text/plain"} and static["text/html"].startswith(a11y.STATIC_STYLE)
    assert explorer.alt in static["text/html"] and "alohamora-explorer-static" in static["text/html"]
    assert f'class="{a11y.STATIC}"' in static["text/html"] and a11y.LIVE in explorer.widget._dom_classes
    assert live["application/vnd.jupyter.widget-view+json"]["model_id"] == explorer.widget.model_id
    assert live["text/html"] == live["text/plain"] == ""  # a page without widgets shows the static view once


def test_the_script_knows_the_values_of_the_alpha_and_tau_boxes(explorer):
    """A number typed into a selection slider's box is matched to these labels (in the browser)."""
    import json
    import re

    from alohamora_lib.viz import a11y

    code = explorer.widget.children[0].children[-1].outputs[0]["data"]["application/javascript"]
    assert code == a11y.script(explorer._choices())
    choices = json.loads(re.search(r"const CHOICES = (\{.*?\});", code).group(1))
    assert choices["alpha (gyro weight)"] == [label for label, _ in explorer.alpha_slider.options]
    assert choices["tau"][explorer.tau_slider.index] == explorer.tau_slider.label == "0.245 s"


def test_it_opens_on_the_set_without_gimbal_lock(explorer):
    from alohamora_lib.viz.widgets import opening_set
    pitch = {n: c.max_pitch for n, c in explorer.sets.items()}
    assert opening_set(explorer.sets) == min(pitch, key=pitch.get) == explorer.set_select.value
    assert max(pitch.values()) > pitch[explorer.set_select.value] + 10


def test_the_default_alpha_is_on_the_slider_and_tau_moves_with_alpha(explorer):
    assert explorer.alpha_slider.value == COURSE_ALPHA and explorer.alpha_slider.label == f"{COURSE_ALPHA:.3f}"
    assert explorer.tau_slider.value == pytest.approx(time_constant(COURSE_ALPHA, 0.01))
    explorer.alpha_slider.value = 0.99
    assert explorer.tau_slider.value == pytest.approx(-0.01 / np.log(0.99))   # tau = -dt / ln(alpha), 0.995 s
    explorer.tau_slider.index = explorer.tau_slider.options.index(explorer.tau_slider.options[3])
    assert explorer.alpha_slider.index == 3 and explorer.alpha == explorer.alpha_slider.options[3][1]
    explorer.alpha_slider.value = COURSE_ALPHA


def test_moving_alpha_recomputes_the_filter_and_updates_plot_and_readout(explorer):
    explorer.alpha_slider.value = 0.9
    before_line = explorer.lines["complementary", "tilt"].get_ydata().copy()
    before_text, before_err = explorer.readout.value, explorer.mean_tilt
    before_png = canvas_png(explorer.fig)
    explorer.alpha_slider.value = 0.995
    assert explorer.tau == pytest.approx(time_constant(0.995, 0.01))
    assert not np.allclose(explorer.lines["complementary", "tilt"].get_ydata(), before_line, equal_nan=True)
    assert explorer.mean_tilt != before_err and explorer.readout.value != before_text
    assert "alpha = 0.995" in explorer.readout.value
    assert explorer.curve_marker.get_xdata()[0] == pytest.approx(explorer.tau)
    after_png = canvas_png(explorer.fig)
    changed = np.any(after_png != before_png, axis=-1).mean()
    assert changed > 0.01, f"one alpha change alters only {changed:.1%} of the figure"
    # the comparison line stays at the default
    assert np.nanmean(explorer.default_line.get_ydata()) == pytest.approx(
        np.nanmean(explorer.current.default_tilt))
    explorer.alpha_slider.value = COURSE_ALPHA


def test_an_alpha_off_the_grid_is_refused(explorer):
    from traitlets import TraitError
    with pytest.raises(TraitError):
        explorer.alpha_slider.value = 0.9617


def test_a_larger_alpha_leans_on_the_gyro(explorer):
    def distance_to_gyro():
        cache = explorer.current
        return np.nanmean(np.abs(cache.tilt["complementary"] - cache.tilt["gyro"]))

    explorer.alpha_slider.value = 0.8
    short = distance_to_gyro()
    explorer.alpha_slider.value = explorer.alpha_slider.options[-1][1]
    assert distance_to_gyro() < short
    explorer.alpha_slider.value = COURSE_ALPHA


def test_the_time_slider_is_in_seconds_and_turns_the_boxes_and_the_ghosts(explorer):
    explorer.time_slider.value = 1.0
    before = canvas_png(explorer.fig)
    explorer.time_slider.value = 20.0
    t = explorer.current.prep.t
    i = explorer.index
    assert t[i] - t[0] <= 20.0 < t[i + 1] - t[0]
    assert all(c.get_xdata()[0] == pytest.approx(t[i]) for c in explorer.cursors)
    assert explorer.play.value == 200                        # play resumes from 20 s in 0.1 s ticks
    assert not np.array_equal(canvas_png(explorer.fig), before)


def test_playing_advances_time_and_pausing_keeps_it(explorer):
    explorer.time_slider.value = 3.0
    explorer.play.value += 5                                 # five ticks of the browser's Play
    assert explorer.time_slider.value == pytest.approx(3.5)
    explorer.play_button.value = True
    assert explorer.play_button.description == "pause"     # its name says what a press does (▶ ■ by CSS)
    explorer.play_button.value = False                       # pause: time stays where it is
    assert explorer.play_button.description == "play" and explorer.time_slider.value == pytest.approx(3.5)


def test_every_estimate_box_carries_vicon_as_a_ghost(explorer):
    from alohamora_lib.viz.widgets import _ghost_segments
    explorer.time_slider.value = 10.0
    truth = explorer.current.estimates["vicon"][explorer.index]
    assert set(explorer.ghosts) == {"gyro", "accel", "complementary"}
    for ghost in explorer.ghosts.values():
        np.testing.assert_allclose(ghost._segments3d, _ghost_segments(truth))


def test_switching_sets_replaces_the_data(explorer):
    explorer.set_select.value = 1
    n = len(explorer.current.prep)
    t = explorer.current.prep.t
    assert np.isfinite(explorer.lines["vicon", 0].get_xdata()).sum() == n  # (a NaN at each ±180° wrap)
    assert explorer.time_slider.max == pytest.approx(t[-1] - t[0])
    assert np.isfinite(explorer.lines["complementary", 0].get_xdata()).sum() == n
    explorer.set_select.value = 2


def test_no_euler_line_of_the_explorer_is_drawn_across_a_wrap(explorer):
    for number in (1, 2):
        explorer.set_select.value = number
        explorer.alpha_slider.value = 0.99
        for (name, i), line in explorer.lines.items():
            if i != "tilt":
                assert not (np.abs(np.diff(line.get_ydata())) > 180).any(), (number, name, i)
    explorer.alpha_slider.value = COURSE_ALPHA


def test_the_browser_gets_whole_frames_so_a_skipped_one_leaves_nothing_behind(explorer, monkeypatch):
    """Under play frames come faster than a browser decodes them; a skipped difference frame left stale cursors."""
    canvas, modes = explorer.fig.canvas, []
    monkeypatch.setattr(canvas, "send_binary", lambda data: modes.append(canvas._current_image_mode))
    explorer.play.value = 5              # a tick of play
    explorer.alpha_slider.value = 0.99   # an alpha step
    explorer.play.value = 8
    explorer.set_select.value = 1        # a set change: a full draw
    explorer.play.value = 3
    assert len(modes) >= 4 and set(modes) == {"full"}, modes
    explorer.alpha_slider.value = COURSE_ALPHA


def test_a_draw_the_page_asks_for_draws_the_figure_only_if_it_changed(explorer, monkeypatch):
    """An ipympl page asks for a draw twice on opening: the second, nothing changed, resends the last frame."""
    canvas, sent, draws = explorer.fig.canvas, [], []
    monkeypatch.setattr(canvas, "send_binary", lambda data: sent.append(bytes(data)))
    cid = canvas.mpl_connect("draw_event", lambda event: draws.append(1))
    try:
        canvas.draw()
        canvas.manager.handle_json({"type": "draw"})  # the page's request, nothing changed
        assert len(sent) == 2 and sent[1] == sent[0] and len(draws) == 1, (len(sent), len(draws))
        explorer.alpha_slider.value = 0.9  # a step (blitted): the frame sent again is the new picture
        canvas.manager.handle_json({"type": "draw"})
        assert len(sent) == 4 and sent[3] == sent[2] != sent[1] and len(draws) == 1
        explorer.fig.set_size_inches(*explorer.fig.get_size_inches())  # as a resize from the page: drawn again
        canvas.manager.handle_json({"type": "draw"})
        assert len(sent) == 5 and len(draws) == 2
    finally:
        canvas.mpl_disconnect(cid)
        explorer.alpha_slider.value = COURSE_ALPHA


def test_steps_redraw_only_their_axes_and_leave_the_picture_a_full_draw_makes(explorer, monkeypatch):
    """Alpha and time steps redraw only the axes they change (:mod:`alohamora_lib.viz.layers`), in small frames."""
    import io

    from PIL import Image

    from alohamora_lib.viz.frames import frame_png

    sent = []
    monkeypatch.setattr(explorer.fig.canvas, "send_binary", lambda data: sent.append(data))
    for seconds, alpha in ((12.0, 0.99), (20.0, 0.9), (3.0, 0.5)):  # the last an alpha step: the filter's box too
        explorer.time_slider.value = seconds
        explorer.alpha_slider.value = alpha
    blitted, steps = np.asarray(explorer.fig.canvas.buffer_rgba()).astype(int), len(sent)
    assert steps == 6 and max(map(len, sent)) < 80_000, [len(d) for d in sent]  # ipympl's own: ~160 kB
    assert np.abs(blitted - canvas_png(explorer.fig)).max() == 0  # stale pixels left by a region would show
    shown = np.asarray(Image.open(io.BytesIO(frame_png(blitted.astype(np.uint8)))).convert("RGBA")).astype(int)
    assert (np.abs(shown - blitted).max(axis=2) > 40).mean() < 1e-4  # what the browser gets is the figure
    explorer.alpha_slider.value = COURSE_ALPHA


def test_at_alpha_near_1_the_error_dot_stays_on_its_panel(explorer):
    explorer.alpha_slider.value = 0.999
    (y,), top = explorer.curve_dot.get_ydata(), explorer.curve_ax.get_ylim()[1]
    assert explorer.mean_tilt > top and y == top and explorer.curve_dot.get_marker() == "^"
    explorer.alpha_slider.value = COURSE_ALPHA
    assert explorer.curve_dot.get_marker() == "o" and explorer.curve_dot.get_ydata()[0] == explorer.mean_tilt


def test_a_larger_scale_draws_the_same_figure_bigger_and_the_page_address_gives_it(default_root, monkeypatch):
    from matplotlib import pyplot as plt

    from alohamora_lib.viz.widgets import Explorer, scale_from_address

    big = Explorer(default_root, numbers=[1], scale=1.4)
    try:
        assert canvas_png(big.fig).shape[:2] == (686, 1260)  # 490 x 900 px at scale 1
        assert big.fig.get_size_inches().tolist() == [9.0, 4.9]  # the same layout, text included, bigger
    finally:
        plt.close(big.fig)
    with pytest.raises(ValueError, match="scale must be from 0.5 to 3.0, not 5"):
        Explorer(default_root, numbers=[1], scale=5)
    monkeypatch.delenv("QUERY_STRING", raising=False)
    assert scale_from_address() == 1.0
    monkeypatch.setenv("QUERY_STRING", "scale=1.4&theme=dark")
    assert scale_from_address() == 1.4
    for bad in ("scale=big", "scale=0.1", "scale=nan"):
        monkeypatch.setenv("QUERY_STRING", bad)
        with pytest.raises(ValueError, match="page address's scale must be a number from 0.5 to 3.0"):
            scale_from_address()


def test_a_slider_figure_redraws_its_image_without_an_output_widget(monkeypatch):
    """Lesson 05's toy: the slider's observer redraws an HTML image (nbclient can stall on Output widgets)."""
    import IPython.display
    import ipywidgets as w
    import matplotlib.pyplot as plt
    from alohamora_lib.viz.widgets import slider_figure

    matplotlib.use("Agg")

    def draw(value):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, value])
        return fig, f"a line rising to {value}"

    open_before = set(plt.get_fignums())
    slider = w.IntSlider(value=1, min=0, max=5)
    box = slider_figure(slider, draw)
    before = box.children[1].value
    slider.value = 4
    assert box.children[0] is slider and isinstance(box.children[1], w.HTML)
    assert 'alt="a line rising to 4"' in box.children[1].value and box.children[1].value != before
    assert not any(isinstance(c, w.Output) for c in box.children)
    bundle = box._repr_mimebundle_()
    assert bundle["text/html"] == box.children[1].value and "rising to 4" in bundle["text/plain"]
    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda bundle, raw=False: shown.append(bundle))
    box._ipython_display_()  # in a notebook: the image on its own, then the live widget (as the explorer)
    assert box.children[1].value in shown[0]["text/html"] and set(shown[1]) == {
        "application/vnd.jupyter.widget-view+json", "text/html", "text/plain"} and not shown[1]["text/html"]
    assert set(plt.get_fignums()) == open_before  # each redraw closes its figure


def test_no_lesson_shows_a_widget_through_an_output_widget():
    """``interact``/``interactive`` and ``widgets.Output`` capture output in an Output widget, on which a headless
    run (``jupyter nbconvert --execute``) can wait forever (nbclient issue 312)."""
    import json
    from pathlib import Path

    found = []
    for path in sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb")):
        for i, cell in enumerate(json.loads(path.read_text(encoding="utf-8"))["cells"]):
            code = "".join(cell["source"]) if cell["cell_type"] == "code" else ""
            if any(word in code for word in ("interact(", "interactive(", "Output(", "interact_manual(")):
                found.append(f"{path.name} cell {i}")
    assert not found, found
