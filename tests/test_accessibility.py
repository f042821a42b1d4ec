"""Text alternatives, quick tier: every lesson figure goes through show_figure with an alt, the
helpers put it into the HTML, animations are described and the explorer has a static view.

The browser audit (axe-core) and the built site's images are checked in tests/browser/."""
import json
import re

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from alt_text import Images, specific
from paths import REPO

LESSONS = sorted((REPO / "notebooks").glob("[0-9][0-9]*-*.ipynb"))
#: A code cell that makes a figure.
MAKES_FIGURE = re.compile(r"plt\.(subplots|figure)\(|\brotplot\(|\bplot_euler\(|\bplot_tilt_error\(")


def code_cells(path):
    for i, cell in enumerate(json.loads(path.read_text())["cells"]):
        if cell["cell_type"] == "code":
            yield i, "".join(cell["source"])


@pytest.mark.parametrize("path", LESSONS, ids=[p.stem for p in LESSONS])
def test_every_figure_a_lesson_makes_is_shown_with_a_text_alternative(path):
    missing = [i for i, src in code_cells(path) if MAKES_FIGURE.search(src) and "show_figure(" not in src]
    bare = [i for i, src in code_cells(path) if "plt.show()" in src]
    assert not missing, f"{path.name}: cells {missing} make a figure but never call show_figure(fig, alt)"
    assert not bare, f"{path.name}: cells {bare} call plt.show(): an image without a text alternative"


def test_show_figure_displays_an_img_with_the_alt_and_closes_the_figure(monkeypatch):
    from alohamora_lib.viz import notebook

    shown = []
    monkeypatch.setattr("IPython.display.display", lambda obj, raw=False: shown.append(obj))
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [1, 0])
    notebook.show_figure(fig, 'A line falling from 1 to 0, "quoted"')
    (bundle,) = shown
    (img,) = Images(bundle["text/html"]).images
    assert img["alt"] == 'A line falling from 1 to 0, "quoted"' and img["src"].startswith("data:image/png;base64,")
    assert not plt.fignum_exists(fig.number)
    with pytest.raises(ValueError, match="text alternative"):
        notebook.show_figure(plt.figure(), "  ")


def test_library_figures_leave_a_specific_default_alt():
    from alohamora_lib.viz.plotting import alt_text, plot_euler, plot_tilt_error

    t = np.linspace(0, 20, 50)
    fig = plot_euler(t, {"vicon": np.zeros((50, 3)), "complementary": np.ones((50, 3))}, title="Set 3")
    assert alt_text(fig).startswith("Set 3: roll, pitch and yaw") and "complementary filter" in alt_text(fig)
    ax = plot_tilt_error(t, {"gyro": np.full(50, 2.0)})
    assert "gyro integration 2.00°" in alt_text(ax.figure) and specific(alt_text(ax.figure))
    plt.close("all")


def test_an_inline_animation_is_described_named_and_can_be_paused():
    from alohamora_lib.viz.animation import animate, inline

    t = np.linspace(0, 3, 301)
    rot = Rotation.from_rotvec(np.outer(t, [0, 0, 1]))
    anim = animate(t, {"gyro": rot, "Vicon": rot}, fps=2, speed=2, panel_size=1, dpi=20)
    page = inline(anim, min_width_px=60).data
    assert "gyro and Vicon" in anim.description and anim.description in page
    (img,) = Images(page).images
    assert specific(img["alt"])
    assert 'aria-label="frame"' in page and 'aria-label="Pause"' in page and "font-awesome" not in page


def test_the_explorer_without_a_kernel_shows_its_numbers_and_its_figure_with_an_alt(default_root):
    from alohamora_lib.viz.widgets import Explorer

    explorer = Explorer(default_root)
    bundle = explorer.widget._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle  # live front ends still get the widget
    page = bundle["text/html"]
    (img,) = Images(page).images
    assert specific(img["alt"]) and f"set {explorer.set_select.value}" in img["alt"]
    assert re.search(r"alpha = 0\.960.*complementary \d+\.\d\d°", page)
    plt.close("all")


def test_every_exception_of_the_browser_audit_is_listed_with_its_reason_in_the_doc():
    from audit import EXCEPTIONS

    doc = (REPO / "docs" / "accessibility.md").read_text()
    assert EXCEPTIONS and all(f"**{name}**" in doc for name in EXCEPTIONS), [n for n in EXCEPTIONS if n not in doc]


def test_the_report_writes_each_figure_with_its_text_alternative(tmp_path, default_root):
    from alohamora_lib.report import make_report

    make_report(tmp_path, default_root, progress=False, animation=False, numbers=[1])
    page = (tmp_path / "figures.md").read_text()
    (alt,) = re.findall(r"!\[([^\]]+)\]\(set1-euler\.png\)", page)
    assert alt.startswith("Set 1 (training set") and "Vicon (truth)" in alt and specific(alt)
