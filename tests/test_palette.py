"""The estimators' palette under simulated colour-vision deficiencies and in greyscale, and the contrast of
the lines as drawn.

Differences are CIEDE2000 (:func:`alohamora_lib.viz.palette.ciede2000`, checked here against
Sharma, Wu and Dalal's 2005 test pairs). Every pair of method colours (Vicon's black included)
must differ by at least :data:`MIN_DELTA_E` for normal vision and for deuteranopia, protanopia
and tritanopia simulated at full severity (colorspacious, Machado et al. 2009); the explorer's
four (gyro, accelerometer, complementary, Vicon) in greyscale too. Only four greys 15 apart fit
below the 3:1 ceiling (:func:`test_only_four_greys_fit_between_black_and_the_lightest_line_colour`),
so greyscale cannot hold for all ten. Lines need a 3:1 contrast against the white background
(WCAG 2.1, 1.4.11) as drawn, their opacity included; text 4.5:1 (1.4.3).
"""
import itertools
import re

import matplotlib
import numpy as np
import pytest
from matplotlib.colors import to_rgb

colorspacious = pytest.importorskip("colorspacious")

from alohamora_lib.estimators import ESTIMATORS, METHODS  # noqa: E402
from alohamora_lib.viz.palette import ciede2000, contrast, delta_e, drawn, grey  # noqa: E402
from alohamora_lib.viz.plotting import COLORS, LINESTYLES, MARKERS, set_style, style  # noqa: E402

#: The smallest CIEDE2000 difference allowed between two method colours, under each vision.
MIN_DELTA_E = 15.0
DEFICIENCIES = ("deuteranomaly", "protanomaly", "tritanomaly")
#: What the explorer draws together: the assignment's three methods and the truth.
EXPLORER = ("vicon", *METHODS)

#: Sharma, Wu and Dalal (2005), Table 1: L1 a1 b1, L2 a2 b2, ΔE00 (all 34 pairs).
SHARMA = """
50.0000 2.6772 -79.7751 50.0000 0.0000 -82.7485 2.0425
50.0000 3.1571 -77.2803 50.0000 0.0000 -82.7485 2.8615
50.0000 2.8361 -74.0200 50.0000 0.0000 -82.7485 3.4412
50.0000 -1.3802 -84.2814 50.0000 0.0000 -82.7485 1.0000
50.0000 -1.1848 -84.8006 50.0000 0.0000 -82.7485 1.0000
50.0000 -0.9009 -85.5211 50.0000 0.0000 -82.7485 1.0000
50.0000 0.0000 0.0000 50.0000 -1.0000 2.0000 2.3669
50.0000 -1.0000 2.0000 50.0000 0.0000 0.0000 2.3669
50.0000 2.4900 -0.0010 50.0000 -2.4900 0.0009 7.1792
50.0000 2.4900 -0.0010 50.0000 -2.4900 0.0010 7.1792
50.0000 2.4900 -0.0010 50.0000 -2.4900 0.0011 7.2195
50.0000 2.4900 -0.0010 50.0000 -2.4900 0.0012 7.2195
50.0000 -0.0010 2.4900 50.0000 0.0009 -2.4900 4.8045
50.0000 -0.0010 2.4900 50.0000 0.0010 -2.4900 4.8045
50.0000 -0.0010 2.4900 50.0000 0.0011 -2.4900 4.7461
50.0000 2.5000 0.0000 50.0000 0.0000 -2.5000 4.3065
50.0000 2.5000 0.0000 73.0000 25.0000 -18.0000 27.1492
50.0000 2.5000 0.0000 61.0000 -5.0000 29.0000 22.8977
50.0000 2.5000 0.0000 56.0000 -27.0000 -3.0000 31.9030
50.0000 2.5000 0.0000 58.0000 24.0000 15.0000 19.4535
50.0000 2.5000 0.0000 50.0000 3.1736 0.5854 1.0000
50.0000 2.5000 0.0000 50.0000 3.2972 0.0000 1.0000
50.0000 2.5000 0.0000 50.0000 1.8634 0.5757 1.0000
50.0000 2.5000 0.0000 50.0000 3.2592 0.3350 1.0000
60.2574 -34.0099 36.2677 60.4626 -34.1751 39.4387 1.2644
63.0109 -31.0961 -5.8663 62.8187 -29.7946 -4.0864 1.2630
61.2901 3.7196 -5.3901 61.4292 2.2480 -4.9620 1.8731
35.0831 -44.1164 3.7933 35.0232 -40.0716 1.5901 1.8645
22.7233 20.0904 -46.6940 23.0331 14.9730 -42.5619 2.0373
36.4612 47.8580 18.3852 36.2715 50.5065 21.2231 1.4146
90.8027 -2.0831 1.4410 91.1528 -1.6435 0.0447 1.4441
90.9257 -0.5406 -0.9208 88.6381 -0.8985 -0.7239 1.5381
6.7747 -0.2908 -2.4247 5.8714 -0.0985 -2.2286 0.6377
2.0776 0.0795 -1.1350 0.9033 -0.0636 -0.5514 0.9082
"""


def simulate(rgb: np.ndarray, kind: str | None) -> np.ndarray:
    """sRGB ``(N, 3)`` in [0, 1], as seen with deficiency ``kind`` at severity 100, or in greyscale (None: as is)."""
    if kind is None:
        return rgb
    if kind == "greyscale":
        return np.array([grey(c) for c in rgb])
    cvd = {"name": "sRGB1+CVD", "cvd_type": kind, "severity": 100}
    return np.clip(colorspacious.cspace_convert(rgb, cvd, "sRGB1"), 0, 1)


def min_delta_e(colors: dict, visions=(None, *DEFICIENCIES)) -> dict:
    """``{vision: (smallest CIEDE2000 difference, the pair)}`` over every pair of ``colors`` (name -> colour)."""
    names = list(colors)
    rgb = np.array([to_rgb(c) for c in colors.values()])
    out = {}
    for kind in visions:
        seen = simulate(rgb, kind)
        pairs = {(a, b): float(delta_e(seen[i], seen[j]))
                 for (i, a), (j, b) in itertools.combinations(enumerate(names), 2)}
        pair = min(pairs, key=pairs.get)
        out[kind or "normal"] = (pairs[pair], pair)
    return out


def test_ciede2000_gives_the_published_differences_of_sharma_wu_and_dalals_34_test_pairs():
    table = np.array([[float(x) for x in line.split()] for line in SHARMA.strip().splitlines()])
    assert table.shape == (34, 7)
    got = ciede2000(table[:, :3], table[:, 3:6])
    np.testing.assert_allclose(got, table[:, 6], atol=1e-4)  # the table's four decimals
    np.testing.assert_allclose(ciede2000(table[:, 3:6], table[:, :3]), got, atol=1e-9)  # symmetric


def test_every_pair_of_method_colours_stays_apart_under_simulated_colour_blindness():
    found = min_delta_e(COLORS)
    for vision, (delta, pair) in found.items():
        print(f"{vision}: smallest CIEDE2000 difference {delta:.1f} ({pair[0]} / {pair[1]})")
    low = {v: d for v, d in found.items() if d[0] < MIN_DELTA_E}
    assert not low, f"method colours closer than ΔE {MIN_DELTA_E}: {low}"


def test_the_explorers_four_stay_apart_in_greyscale_too():
    (delta, pair), = min_delta_e({n: COLORS[n] for n in EXPLORER}, visions=("greyscale",)).values()
    print(f"greyscale, {', '.join(EXPLORER)}: smallest CIEDE2000 difference {delta:.1f} ({pair[0]} / {pair[1]})")
    assert delta >= MIN_DELTA_E, (delta, pair)


def test_only_four_greys_fit_between_black_and_the_lightest_line_colour():
    """Why greyscale holds for the explorer's four only: greys ΔE 15 apart, from black up to 3:1 on white."""
    levels = [0.0]
    for value in np.linspace(0, 1, 1001):
        if contrast(np.repeat(value, 3)) < 3.0:
            break
        if delta_e(np.repeat(levels[-1], 3), np.repeat(value, 3)) >= MIN_DELTA_E:
            levels.append(value)
    assert len(levels) == len(EXPLORER) < len(COLORS), levels


def test_the_simulation_does_blur_colours_it_should():
    # red and green, far apart for normal vision, nearly merge for deuteranopia: the check can fail
    found = min_delta_e({"red": "#d62728", "green": "#2ca02c"})
    assert found["normal"][0] > 40 and found["deuteranomaly"][0] < MIN_DELTA_E


def test_every_estimator_is_drawn_in_a_colour_of_its_own():
    """Each registered estimator's plot style has a real colour (not matplotlib's cycle), none shared."""
    colours = {name: style(name)["color"] for name in ESTIMATORS}
    missing = [name for name, colour in colours.items() if not colour]
    assert not missing, f"estimators without a colour: {missing}"
    rgb = {name: to_rgb(colour) for name, colour in colours.items()}  # raises on a colour matplotlib cannot read
    assert len(set(rgb.values()) | {to_rgb(COLORS["vicon"])}) == len(rgb) + 1, rgb
    labels = [style(name)["label"] for name in ESTIMATORS]  # and a legend entry that is not its key
    assert all(labels) and len(set(labels)) == len(labels), labels


def test_colour_is_never_alone_every_method_has_its_own_line_style_or_marker():
    looks = [(repr(LINESTYLES[n]), MARKERS[n]) for n in COLORS]
    assert len(set(looks)) == len(looks)
    assert len({MARKERS[n] for n in COLORS if n != "vicon"}) == len(COLORS) - 1


def line_colours(fig) -> list[tuple[str, str, np.ndarray]]:
    """``(axes title or label, line label, colour as drawn on white)`` of every visible line with data."""
    found = []
    for ax in fig.axes:
        where = ax.get_title() or ax.get_ylabel() or ax.get_xlabel()
        for line in ax.get_lines():
            if line.get_visible() and len(line.get_xdata()):
                alpha = line.get_alpha()
                found.append((where, line.get_label(), drawn(line.get_color(), 1.0 if alpha is None else alpha)))
    return found


@pytest.fixture(scope="module")
def explorer(default_root):
    import matplotlib.pyplot as plt

    matplotlib.use("Agg")
    from alohamora_lib.viz.widgets import Explorer

    yield Explorer(default_root)
    plt.close("all")


def drawn_lines(explorer):
    """The explorer's figure and the report's Euler and tilt-error figures, every estimator in them."""
    from alohamora_lib.viz.plotting import plot_euler, plot_tilt_error

    t = np.linspace(0, 10, 200)
    series = {name: np.column_stack([np.sin(t + k)] * 3) for k, name in enumerate(COLORS)}
    figures = {"explorer": explorer.fig, "plot_euler": plot_euler(t, series),
               "plot_tilt_error": plot_tilt_error(t, {n: s[:, 0] for n, s in series.items() if n != "vicon"}).figure}
    return {name: line_colours(fig) for name, fig in figures.items()}


def test_lines_as_drawn_opacity_included_stand_out_and_stay_apart(explorer):
    figures = drawn_lines(explorer)
    low, close = [], []
    for figure, lines in figures.items():
        for where, label, colour in lines:
            if contrast(colour) < 3.0:
                low.append(f"{figure}, {where}: {label} {contrast(colour):.2f}:1")
        for where in {w for w, _, _ in lines}:
            here = {label: colour for w, label, colour in lines if w == where and not label.startswith("_")}
            if len(here) < 2:
                continue
            visions = (None, *DEFICIENCIES, "greyscale") if figure == "explorer" else (None, *DEFICIENCIES)
            for vision, (delta, pair) in min_delta_e(here, visions).items():
                if delta < MIN_DELTA_E:
                    close.append(f"{figure}, {where}, {vision}: {pair} {delta:.1f}")
    print(f"lines as drawn: {sum(map(len, figures.values()))} in {len(figures)} figures")
    assert not low, f"lines under 3:1 on white as drawn: {low}"
    assert not close, f"lines closer than ΔE {MIN_DELTA_E} as drawn: {close}"


def test_data_set_lines_stand_out_from_the_white_background_in_colours_of_their_own():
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
    assert contrast(drawn("black", 0.5)) == pytest.approx(contrast("#808080"), abs=0.05)  # opacity counts


def test_text_colours_the_explorer_readout_sets_pass_aa(explorer):
    readout = explorer.readout.value
    colours = re.findall(r"color:\s*(#[0-9a-fA-F]{6})", readout)
    assert all(contrast(c) >= 4.5 for c in colours), colours
