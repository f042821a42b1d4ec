"""What the lessons show: warnings as one line each, animations that need no internet."""
import base64
import io
import re
import struct
import warnings

import matplotlib
import numpy as np
from scipy.spatial.transform import Rotation

from alohamora_lib import DataRepairWarning
from alohamora_lib.viz import animation
from alohamora_lib.viz.messages import one_line, show_warnings

matplotlib.use("Agg")


def test_show_warnings_prints_one_line_per_warning_with_its_count(capsys):
    with show_warnings(DataRepairWarning) as caught:
        for _ in range(2):
            warnings.warn("/some/folder/Train/Vicon/viconRot6.mat: dropped 129 of 3210\nVicon frames",
                          DataRepairWarning, stacklevel=1)
        warnings.warn("set 2: 5 glitches", DataRepairWarning, stacklevel=1)
    out = capsys.readouterr()
    assert out.out.splitlines() == ["warning: viconRot6.mat: dropped 129 of 3210 Vicon frames (2 times)",
                                    "warning: set 2: 5 glitches"]
    assert out.err == "" and len(caught) == 3


def test_show_warnings_lets_other_categories_through():
    with warnings.catch_warnings(record=True) as outer:
        warnings.simplefilter("always")
        with show_warnings(DataRepairWarning):
            warnings.warn("not a repair", UserWarning, stacklevel=1)
    assert [str(w.message) for w in outer] == ["not a repair"]


def test_show_warnings_quiet_catches_without_printing(capsys):
    with show_warnings(DataRepairWarning, quiet=True) as caught:
        warnings.warn("set 1: dropped 3 Vicon frames", DataRepairWarning, stacklevel=1)
    assert capsys.readouterr().out == "" and len(caught) == 1


def test_one_line_keeps_relative_names():
    assert one_line("C:\\data\\imuRaw1.mat: bad") == "imuRaw1.mat: bad"
    assert one_line("data/imuRaw1.mat:  two\n lines") == "data/imuRaw1.mat: two lines"


def test_inline_animation_is_offline_and_wide():
    t = np.arange(100) * 0.01
    rot = Rotation.from_rotvec(np.c_[t, 0 * t, 0 * t])
    anim = animation.animate(t, {"a": rot, "b": rot}, fps=5, panel_size=2.0, dpi=60)
    html = animation.inline(anim, min_width_px=800).data
    assert "http" not in html and "fa fa-" not in html
    assert "width: 100%" in html and "▶" in html
    frames = re.findall(r'data:image/png;base64,(.*?)"', html, re.S)
    assert len(frames) == len(anim.frame_samples)
    png = base64.b64decode(re.sub(r"\\\n|\\n|\s", "", frames[0]))
    assert struct.unpack(">I", png[16:20])[0] >= 800                 # frame width, px
    assert png[25] == 3                                               # colour type 3: on a palette


def test_palette_frames_keep_the_picture_at_a_fraction_of_the_bytes():
    from PIL import Image

    t = np.arange(100) * 0.01
    rot = Rotation.from_rotvec(np.c_[t, 0.5 * t, 0 * t])

    def frames(colors):
        html = animation.inline(animation.animate(t, {"a": rot}, fps=5, panel_size=2.0, dpi=60), colors=colors).data
        found = re.findall(r'data:image/png;base64,(.*?)"', html, re.S)
        return len(html), [Image.open(io.BytesIO(base64.b64decode(re.sub(r"\\\n|\\n|\s", "", f)))) for f in found]

    (full, before), (small, after) = frames(None), frames(animation.FRAME_COLORS)
    assert len(before) == len(after) and small < 0.6 * full
    a, b = (np.asarray(im.convert("RGB"), float) for im in (before[-1], after[-1]))
    assert a.shape == b.shape and np.abs(a - b).mean() < 2.0           # mean difference per channel, of 255


def test_euler_lines_break_where_an_angle_wraps_and_nowhere_else():
    from alohamora_lib.viz.plotting import break_at_wraps, plot_euler

    t = np.arange(6) * 0.01
    yaw = np.array([170.0, 178.0, -179.0, 179.0, -175.0, -170.0])  # three wraps, each a short turn
    bt, by = break_at_wraps(t, yaw)
    assert np.isnan(by).sum() == 3 and np.array_equal(by[~np.isnan(by)], yaw)
    assert np.array_equal(np.isnan(bt), np.isnan(by))
    assert np.nanmax(np.abs(np.diff(by))) <= 180  # no drawn segment crosses the panel
    smooth = np.linspace(-170, 170, 50)  # a fast turn, never wrapping: one unbroken line
    assert not np.isnan(break_at_wraps(np.arange(50), smooth)[1]).any()
    fig = plot_euler(t, {"vicon": np.column_stack([yaw, np.zeros(6), yaw])})
    assert np.isnan(fig.axes[0].lines[0].get_ydata()).sum() == 3


def test_one_line_cuts_paths_but_leaves_units_alone():
    text = "/tmp/x1/rec.csv: state the gyro unit (e.g. 'gyro_x[rad/s]') or pass gyro_unit=rad/s|deg/s"
    assert one_line(text) == "rec.csv: state the gyro unit (e.g. 'gyro_x[rad/s]') or pass gyro_unit=rad/s|deg/s"
    assert one_line("C:\\Users\\me\\viconRot1.mat: 3 frames") == "viconRot1.mat: 3 frames"
