"""The estimators' palette under simulated colour-vision deficiencies, and the contrast of what we colour.

Every pair of method colours (Vicon's black included) must differ by at least
:data:`MIN_DELTA_E` (CIEDE2000) for normal vision and for deuteranopia, protanopia and
tritanopia simulated at full severity (colorspacious, Machado et al. 2009). Lines need a
3:1 contrast against the white background (WCAG 2.1, 1.4.11), text 4.5:1 (1.4.3).
"""
import itertools
import re

import numpy as np
import pytest
from matplotlib.colors import to_rgb

colorspacious = pytest.importorskip("colorspacious")

from alohamora_lib.viz.plotting import COLORS, LINESTYLES, MARKERS, set_style  # noqa: E402

#: The smallest CIEDE2000 difference allowed between two method colours, under each vision.
MIN_DELTA_E = 15.0
DEFICIENCIES = ("deuteranomaly", "protanomaly", "tritanomaly")


def simulate(rgb: np.ndarray, kind: str | None) -> np.ndarray:
    """sRGB in [0, 1], as seen with deficiency ``kind`` at severity 100 (None: as is)."""
    if kind is None:
        return rgb
    cvd = {"name": "sRGB1+CVD", "cvd_type": kind, "severity": 100}
    return np.clip(colorspacious.cspace_convert(rgb, cvd, "sRGB1"), 0, 1)


def min_delta_e(colors: dict) -> dict:
    """``{vision: (smallest ΔE, the pair)}`` over every pair of ``colors``."""
    names = list(colors)
    rgb = np.array([to_rgb(c) for c in colors.values()])
    out = {}
    for kind in (None, *DEFICIENCIES):
        seen = simulate(rgb, kind)
        pairs = {(a, b): float(colorspacious.deltaE(seen[i], seen[j], input_space="sRGB1"))
                 for (i, a), (j, b) in itertools.combinations(enumerate(names), 2)}
        pair = min(pairs, key=pairs.get)
        out[kind or "normal"] = (pairs[pair], pair)
    return out


def relative_luminance(color) -> float:
    c = np.array(to_rgb(color))
    c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(c @ [0.2126, 0.7152, 0.0722])


def contrast(fg, bg="white") -> float:
    """WCAG contrast ratio of two colours (1 to 21)."""
    a, b = sorted((relative_luminance(fg), relative_luminance(bg)), reverse=True)
    return (a + 0.05) / (b + 0.05)


def test_every_pair_of_method_colours_stays_apart_under_simulated_colour_blindness():
    found = min_delta_e(COLORS)
    for vision, (delta, pair) in found.items():
        print(f"{vision}: smallest CIEDE2000 difference {delta:.1f} ({pair[0]} / {pair[1]})")
    low = {v: d for v, d in found.items() if d[0] < MIN_DELTA_E}
    assert not low, f"method colours closer than ΔE {MIN_DELTA_E}: {low}"


def test_the_simulation_does_blur_colours_it_should():
    # red and green, far apart for normal vision, nearly merge for deuteranopia: the check can fail
    found = min_delta_e({"red": "#d62728", "green": "#2ca02c"})
    assert found["normal"][0] > 40 and found["deuteranomaly"][0] < MIN_DELTA_E


def test_colour_is_never_alone_every_method_has_its_own_line_style_or_marker():
    looks = [(repr(LINESTYLES[n]), MARKERS[n]) for n in COLORS]
    assert len(set(looks)) == len(looks)
    assert len({MARKERS[n] for n in COLORS if n != "vicon"}) == len(COLORS) - 1


def test_method_lines_and_data_set_lines_stand_out_from_the_white_background():
    for name, color in COLORS.items():
        assert contrast(color) >= 3.0, (name, color, contrast(color))
    sets = [set_style(n) for n in range(1, 7)]
    assert all(contrast(s["color"]) >= 3.0 for s in sets)
    assert len({s["marker"] for s in sets}) == 6
    assert not {s["color"] for s in sets} & {c.lower() for c in COLORS.values()}


def test_the_letters_of_the_rigs_world_axes_read_as_text():
    from alohamora_lib.viz.rotplot import AXIS_COLORS

    assert all(contrast(c) >= 4.5 for c in AXIS_COLORS), [round(contrast(c), 2) for c in AXIS_COLORS]


def test_contrast_ratio_matches_wcag_examples():
    assert contrast("black") == pytest.approx(21.0) and contrast("white") == pytest.approx(1.0)
    assert contrast("#767676") == pytest.approx(4.54, abs=0.01)  # the lightest grey passing AA on white


def test_text_colours_the_explorer_readout_sets_pass_aa(default_root):
    from alohamora_lib.viz.widgets import Explorer

    readout = Explorer(default_root).readout.value
    colours = re.findall(r"color:\s*(#[0-9a-fA-F]{6})", readout)
    assert all(contrast(c) >= 4.5 for c in colours), colours
