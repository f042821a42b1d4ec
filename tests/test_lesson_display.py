"""What the lessons show: warnings as one line each, animations that need no internet."""
import base64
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
                          DataRepairWarning)
        warnings.warn("set 2: 5 glitches", DataRepairWarning)
    out = capsys.readouterr()
    assert out.out.splitlines() == ["warning: viconRot6.mat: dropped 129 of 3210 Vicon frames (2 times)",
                                    "warning: set 2: 5 glitches"]
    assert out.err == "" and len(caught) == 3


def test_show_warnings_lets_other_categories_through():
    with warnings.catch_warnings(record=True) as outer:
        warnings.simplefilter("always")
        with show_warnings(DataRepairWarning):
            warnings.warn("not a repair", UserWarning)
    assert [str(w.message) for w in outer] == ["not a repair"]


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
