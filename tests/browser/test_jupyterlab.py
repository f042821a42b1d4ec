"""Every lesson in a real JupyterLab, in headless Chromium at a laptop's 1366×768: Run All, no
error output, no stderr other than the library's own warnings; then the explorer of lesson 05:
controls, plots and boxes on screen together, alpha moving it, key press to redraw timed.

One JupyterLab server for the module, on the generated default data. Screenshots and the
measured latency go to the artifacts folder (``$ALOHAMORA_ARTIFACTS``)."""
import json
import re
import statistics

import pytest

from audit import audit, report
from harness import (HANG, CANVAS, EXPLORER, Lab, explorer_latency, focused, move_alpha, open_notebook, readout,
                     run_all, scroll_to, slider, slider_handle, tab_through, wait_for_explorer)
from paths import DEFAULT_DATA, REPO, course_data_root

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("jupyterlab")]  # one server for the module

LAPTOP = (1366, 768)
LESSONS = sorted(p.name for p in (REPO / "notebooks").glob("[0-9][0-9]*-*.ipynb"))
#: The library's warnings a lesson may show: its data repairs, and the animation export's
#: fallback where no ffmpeg is installed (alohamora_lib.viz.animation.export).
WARNING = re.compile(r"\bDataRepairWarning: |\bUserWarning: no ffmpeg found: writing a GIF instead")


@pytest.fixture(scope="module")
def lab():
    # the course data where it is found (each lesson runs once on it, here rather than under nbval as well;
    # tests/test_notebooks.py), else the default data (which nbval runs in the quick tier anyway)
    with Lab(env={"ALOHAMORA_DATA": str(course_data_root() or DEFAULT_DATA)}) as server:
        yield server


def library_warning(text: str) -> bool:
    """Whether a stderr text is only the library's warning lines (each maybe followed by its source line)."""
    lines = [line for line in text.splitlines() if line.strip()]
    previous_was_warning = False
    for line in lines:
        if WARNING.search(line):
            previous_was_warning = True
        elif previous_was_warning and line.startswith(" "):
            previous_was_warning = False  # the source line Python's warnings module echoes after the message
        else:
            return False
    return bool(lines)


def problems(state: list) -> list:
    """Error outputs, stderr that is not the library's warning, and cells that never ran."""
    found = []
    for cell in state:
        head = cell["source"].strip().splitlines()[0][:60] if cell["source"].strip() else ""
        for out in cell["outputs"]:
            if out["type"] == "error":
                found.append(f"cell {cell['index']} ({head}): {out['ename']}: {out['evalue']}")
            elif out["type"] == "stream" and out["name"] == "stderr" and not library_warning(out["text"]):
                found.append(f"cell {cell['index']} ({head}): stderr: {out['text'][:300]!r}")
        if cell["count"] is None and cell["source"].strip():
            found.append(f"cell {cell['index']} ({head}) did not run")
    return found


def test_library_warning_recognises_only_the_warning_lines():
    text = ("preparation.py:80: DataRepairWarning: set 2: dropped 3 invalid Vicon frames\n"
            "  warnings.warn(message, DataRepairWarning)\n")
    assert library_warning(text) and library_warning("DataRepairWarning: set 2: 3 frames\n")
    assert library_warning("cell.py:8: UserWarning: no ffmpeg found: writing a GIF instead of an MP4\n"
                           "  path = export(anim, 'clip.mp4')\n")
    assert not library_warning("cell.py:8: UserWarning: something else\n")
    assert not library_warning("Traceback (most recent call last):\n") and not library_warning("")
    assert not library_warning(text + "100%|#####| 6/6 [00:01<00:00]\n")


@pytest.mark.parametrize("name", [n for n in LESSONS if not n.startswith("05-")])
def test_the_lesson_runs_clean_in_jupyterlab(lab, artifacts, name):
    """Run All in JupyterLab as it is by default (cells out of view rendered lazily); every animation shows its
    frame."""
    with lab.default_windowing(), lab.page(LAPTOP) as page:
        open_notebook(page, lab, name)
        state = run_all(page)
        page.screenshot(path=str(artifacts / f"lesson-{name.split('-')[0]}-end.png"))
        if page.locator(".jp-OutputArea-output img").count():
            scroll_to(page, ".jp-OutputArea-output img")
            page.screenshot(path=str(artifacts / f"lesson-{name.split('-')[0]}-first-figure.png"))
        frames = []
        for k in range(page.locator(".alohamora-anim img").count()):
            scroll_to(page, ".alohamora-anim", k)
            page.wait_for_timeout(300)
            frames.append(page.evaluate("""k => { const i = document.querySelectorAll('.alohamora-anim img')[k];
                const r = i.getBoundingClientRect(); return [i.naturalWidth, i.naturalHeight, r.width, r.height];
                }""", k))
        lab.shutdown_kernels()
    assert not problems(state), "\n".join(problems(state))
    for k, (nat_w, nat_h, w, h) in enumerate(frames):  # drawn at the cell's width, in the frame's own proportions
        assert nat_w > 0 and w > 300 and abs(h / w - nat_h / nat_w) < 0.01, f"animation {k}: {frames[k]}"
    if name.startswith(("03-", "06-")):
        assert frames, "the lesson's animations are missing"


def test_lesson_05_runs_clean_and_its_explorer_fits_a_laptop_and_answers_alpha(lab, artifacts):
    with lab.page(LAPTOP) as page:
        open_notebook(page, lab, "05-complementary-filter.ipynb")
        state = run_all(page)
        assert not problems(state), "\n".join(problems(state))
        wait_for_explorer(page)
        scroll_to(page, f".jp-OutputArea-output:has({EXPLORER})")
        page.wait_for_timeout(1000)
        view = page.locator(".jp-NotebookPanel .jp-WindowedPanel-outer, .jp-NotebookPanel .jp-Notebook").first \
            .bounding_box()
        parts = {"alpha slider": slider_handle(page, "alpha"), "tau slider": slider_handle(page, "tau"),
                 "time slider": slider_handle(page, "time"),
                 "play button": page.locator(f"{EXPLORER} .widget-toggle-button", has_text="play").first,
                 "readout": page.locator(f"{EXPLORER} .widget-html-content", has_text="alpha =").first,
                 "figure": page.locator(CANVAS).first}
        boxes = {k: v.bounding_box() for k, v in parts.items()}
        track = slider(page, "time").locator(".noUi-target")
        track.click(position={"x": 0.45 * track.bounding_box()["width"], "y": 3})  # time jumps to ~45 %
        clock = slider(page, "time").locator(".widget-readout")
        for _ in range(50):
            if clock.inner_text().strip() not in ("", "0.00"):
                break
            page.wait_for_timeout(200)
        page.wait_for_timeout(1500)
        assert float(clock.inner_text()) > 5, clock.inner_text()
        page.screenshot(path=str(artifacts / "explorer-1366x768-before.png"))
        before_text, before_png = readout(page), page.locator(CANVAS).first.evaluate("c => c.toDataURL()")
        ms = explorer_latency(page, steps=10)
        move_alpha(page, "ArrowRight", 4)
        after_text, after_png = readout(page), page.locator(CANVAS).first.evaluate("c => c.toDataURL()")
        page.screenshot(path=str(artifacts / "explorer-1366x768-after.png"))
        violations = audit(page, include=[".jp-Notebook .jp-OutputArea-output"])  # the lesson's outputs, not Lab
        tour = keyboard_tour(page)
        page.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
        page.wait_for_function("() => !window.jupyterapp.shell.currentWidget.context.model.dirty")
        lab.shutdown_kernels()
    reopened = reopen(lab, "05-complementary-filter.ipynb", artifacts)
    print(report("lesson 05 in JupyterLab, its outputs and the explorer", violations))
    assert not violations
    (artifacts / "explorer-latency.json").write_text(json.dumps(
        {"what": "ms from an arrow key on the alpha slider to the canvas drawing the new image, JupyterLab, "
                 "Chromium, default data", "ms": ms, "median": statistics.median(ms)}, indent=1))
    print(f"explorer: key press to redraw, median {statistics.median(ms):.0f} ms, max {max(ms):.0f} ms")
    for part, box in boxes.items():  # everything on screen together, inside the notebook's view
        assert box is not None, f"{part} is not shown"
        assert box["x"] >= view["x"] - 1 and box["x"] + box["width"] <= view["x"] + view["width"] + 1, (part, box)
        assert box["y"] >= view["y"] - 1 and box["y"] + box["height"] <= view["y"] + view["height"] + 1, (part, box)
    assert "alpha = 0.960" in before_text and after_text != before_text and "alpha = 0.990" in after_text
    assert after_png != before_png
    check_keyboard_tour(tour)
    print("lesson 05 saved and reopened:", reopened)
    assert not reopened["errors"], reopened  # no "Error displaying widget: model not found"
    assert reopened["static"] and "complementary-filter explorer on set" in reopened["alt"], reopened


def reopen(lab, name: str, artifacts) -> dict:
    """Open a saved notebook again, without running it: the widget errors shown, and the explorer's static view."""
    with lab.page(LAPTOP) as page:
        open_notebook(page, lab, name)
        static = page.locator(".alohamora-explorer-static img").first
        static.wait_for(timeout=HANG * 1000)
        scroll_to(page, ".alohamora-explorer-static")
        page.wait_for_timeout(1500)  # the widget manager gives up on the models it cannot find
        page.screenshot(path=str(artifacts / "lesson-05-reopened.png"))
        errors = [e.inner_text() for e in page.get_by_text("Error displaying widget").all() if e.is_visible()]
        found = {"errors": errors, "static": static.is_visible(), "alt": static.get_attribute("alt") or ""}
        lab.shutdown_kernels()
    return found


#: The explorer's controls in Tab order, by accessible name (each slider's readout, a text box, follows it).
CONTROLS = ["data", "alpha (gyro weight)", "tau", "play", "time (s)"]
CHANGED = ("t => ![...document.querySelectorAll('.alohamora-explorer .widget-html-content')]"
           ".some(e => e.innerText === t)")


def keyboard_tour(page) -> dict:
    """The explorer from the keyboard alone: Tab through it and out past the figure, Shift+Tab back; alpha by
    arrow keys, play and pause by Space, another data set by an arrow key on the list (no Space, no Enter:
    the arrows alone, which JupyterLab's notebook must not take); a value typed into each number box."""
    first = f"{EXPLORER} select"
    stops = tab_through(page, first, 9)  # 8 stops in the explorer (three readouts), then out
    back = []
    for _ in range(4):  # Shift+Tab: back from the page (the next cell) to the figure, then on to the time box
        page.keyboard.press("Shift+Tab")
        back.append(focused(page))
        if back[-1]["explorer"]:
            break
    page.keyboard.press("Shift+Tab")
    back.append(focused(page))
    tour = {"stops": stops, "back": back}
    page.locator(first).first.focus()
    for _ in range(CONTROLS.index("alpha (gyro weight)")):
        page.keyboard.press("Tab")
    before = readout(page)
    tour["alpha_focus"] = focused(page)["name"]
    page.keyboard.press("ArrowLeft")
    page.wait_for_function(CHANGED, arg=before, timeout=HANG * 1000)
    tour["alpha"] = (before, readout(page))
    for _ in range(6):  # on with Tab (alpha's readout, tau, tau's readout) to the play button
        page.keyboard.press("Tab")
        if focused(page)["tag"] == "button":
            break
    tour["play_focus"] = focused(page)["name"]
    page.keyboard.press("Space")
    page.wait_for_timeout(1200)
    playing = focused(page)["name"]
    page.keyboard.press("Space")
    page.wait_for_timeout(300)
    tour["play"] = (playing, focused(page)["name"])
    before = readout(page)
    page.locator(first).first.focus()
    page.keyboard.press("ArrowUp" if page.locator(first).first.evaluate("s => s.selectedIndex") > 0 else "ArrowDown")
    page.wait_for_function(CHANGED, arg=before, timeout=HANG * 1000)
    tour["set"] = (before, readout(page), focused(page))
    tour["typed"] = type_into_boxes(page)
    return tour


def type_into(page, description: str, text: str) -> dict:
    """Type ``text`` into the number box of the slider ``description`` and press Enter: the box, the slider's
    value text, the readout and the explorer's message, once the readout (or the message) has changed."""
    before = readout(page)
    box = slider(page, description).locator(".widget-readout")
    box.focus()
    page.keyboard.press("Control+A")
    page.keyboard.type(text)
    page.keyboard.press("Enter")
    message = page.locator(f"{EXPLORER} .alohamora-message")
    for _ in range(100):  # the readout (alpha, tau) or the box (time) shows the new value, or the message speaks
        if message.inner_text() or readout(page) != before or (description == "time" and box.inner_text() != text):
            break
        page.wait_for_timeout(100)
    page.wait_for_timeout(500)
    return {"box": box.inner_text().strip(), "value": slider_handle(page, description).get_attribute("aria-valuetext"),
            "readout": readout(page), "message": message.inner_text()}


def type_into_boxes(page) -> list[tuple[str, str, dict]]:
    """A value in range, one between the slider's values and one out of range or not a number, into each box."""
    cases = [("alpha", "0.99"), ("alpha", "1.5"), ("tau", "2"), ("tau", "ten"), ("time", "12"), ("time", "999")]
    return [(d, text, type_into(page, d, text)) for d, text in cases]


def check_keyboard_tour(tour: dict) -> None:
    stops, names = tour["stops"], [s["name"] for s in tour["stops"]]
    print("explorer, Tab order:", " → ".join(f"{s['name'][:30]} ({s['role'] or s['tag']})" for s in stops))
    assert [n for n in names if n in CONTROLS] == CONTROLS, names  # every control reached, in order
    inside = [s for s in stops if s["explorer"]]
    assert stops[:len(inside)] == inside and inside[-1]["role"] == "img", names  # the figure last, then out
    assert not stops[len(inside)]["explorer"], stops[len(inside)]  # Tab leaves the figure: no keyboard trap
    assert tour["back"][-2]["role"] == "img" and tour["back"][-1]["name"].startswith("time (s)"), tour["back"]
    for stop in inside:
        assert stop["name"], stop  # each with an accessible name
        assert stop["outline"] not in ("none", "") and stop["outlineWidth"] >= 2, stop  # a visible focus
    sliders = [s for s in stops if s["role"] == "slider"]
    assert [s["value"] for s in sliders][:2] == ["0.990", "0.995 s"], sliders  # values, not indices
    assert tour["alpha_focus"] == "alpha (gyro weight)" and "alpha = 0.985" in tour["alpha"][1], tour["alpha"]
    assert tour["play_focus"] == "play" and tour["play"] == ("pause", "play"), tour["play"]
    before, after, where = tour["set"]
    assert before != after and where["tag"] == "select" and where["explorer"], tour["set"]  # the arrow changed it
    (a1, a2, t1, t2, s1, s2) = [result for _, _, result in tour["typed"]]
    print("explorer, typed:", "; ".join(f"{d} {text!r}: {r['box']} {r['message']!r}" for d, text, r in tour["typed"]))
    assert "alpha = 0.990" in a1["readout"] and a1["box"] == a1["value"] == "0.990" and not a1["message"], a1
    assert a2["readout"] == a1["readout"] and a2["box"] == a2["value"] == "0.990", a2  # refused, in words:
    assert '"1.5" refused: type a number from 0.500 to 0.999' in a2["message"], a2
    assert "tau = 1.99 s" in t1["readout"] and t1["box"] == t1["value"] == "1.99 s", t1  # the nearest value
    assert "nearest value, 1.99 s" in t1["message"], t1
    assert t2["box"] == t2["value"] == "1.99 s" and '"ten" refused' in t2["message"], t2
    assert s1["box"] == s1["value"] == "12.00" and not s1["message"], s1
    assert s2["box"] == s2["value"] == "12.00" and '"999" refused: type a number from 0 to' in s2["message"], s2


KERNEL_JS = """async (code) => { const kernel = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
  await kernel.requestExecute({code}).done; }"""


def test_play_pause_and_a_set_change_leave_the_browsers_canvas_equal_to_the_kernels(lab, artifacts):
    """What the browser shows after ▶ play, pause and another set is what the kernel drew, pixel for pixel."""
    import base64
    import io

    import numpy as np
    from PIL import Image

    with lab.page(LAPTOP) as page:
        open_notebook(page, lab, "explorer-dashboard.ipynb")
        assert not problems(run_all(page))
        wait_for_explorer(page)
        play = page.locator(f"{EXPLORER} .widget-toggle-button").first  # ▶ play, then ■ pause
        play.click()
        page.wait_for_timeout(4000)
        play.click()
        page.wait_for_function("b => b.innerText.includes('play')", arg=play.element_handle())
        page.wait_for_timeout(1000)
        choose = page.locator(f"{EXPLORER} select").first
        choose.select_option(index=choose.evaluate("s => (s.selectedIndex + 1) % s.options.length"))  # another set
        page.wait_for_function("() => document.body.innerText.includes('| Idle')")
        page.wait_for_timeout(2500)
        url = page.locator(CANVAS).first.evaluate("c => c.toDataURL()")
        page.evaluate(KERNEL_JS, "from PIL import Image as _Image; import numpy as _np\n"
                                 "_Image.fromarray(_np.asarray(explorer.fig.canvas.buffer_rgba())[..., :3])"
                                 ".save('kernel-canvas.png')")
        page.screenshot(path=str(artifacts / "explorer-after-play-pause-set.png"))
        kernel = np.asarray(Image.open(lab.work / "kernel-canvas.png").convert("RGB"), dtype=int)
        lab.shutdown_kernels()
    browser = np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"), dtype=int)
    assert browser.shape == kernel.shape, (browser.shape, kernel.shape)
    differ = int((np.abs(browser - kernel).max(axis=2) > 40).sum())
    print(f"explorer after play, pause and a set change: {differ} of {browser.size // 3}"
          " pixels differ between the browser's canvas and the kernel's figure")
    assert differ < 0.001 * kernel.shape[0] * kernel.shape[1], differ
