"""The explorer under Voilà, as on a projector in class: the dashboard notebook renders the
explorer alone, and its alpha slider redraws the figure and the readout."""
import pytest

from audit import audit, report
from harness import HANG, CANVAS, EXPLORER, Lab, move_alpha, readout, slider, tab_through, wait_for_explorer
from paths import DEFAULT_DATA

PROJECTOR = (1280, 720)
pytestmark = pytest.mark.slow  # a Voilà server and a browser: the full tier, not the quick check


@pytest.fixture(scope="module")
def voila():
    with Lab(env={"ALOHAMORA_DATA": str(DEFAULT_DATA)}, voila=True) as server:
        yield server


def test_the_dashboard_shows_the_explorer_under_voila_and_it_answers_alpha(voila, artifacts):
    with voila.page(PROJECTOR) as page:
        page.goto(f"{voila.base}/voila/render/explorer-dashboard.ipynb", wait_until="domcontentloaded",
                  timeout=HANG * 1000)
        wait_for_explorer(page)
        page.wait_for_timeout(1500)
        assert not page.locator(".jp-RenderedText[data-mime-type='application/vnd.jupyter.stderr']").count()
        figure = page.locator(CANVAS).first
        box = figure.bounding_box()  # the whole explorer on one projector screen, no scrolling
        assert box["width"] > 800 and box["x"] + box["width"] <= PROJECTOR[0], box
        assert box["y"] + box["height"] <= PROJECTOR[1], box
        page.screenshot(path=str(artifacts / "voila-1280x720-before.png"))
        violations = audit(page)  # the whole page: Voilà renders only the dashboard's outputs
        stops = tab_through(page, f"{EXPLORER} select", 9)  # the keyboard alone: through the explorer and out
        title, heading = page.title(), page.locator("h1").first.inner_text()
        before_text, before_png = readout(page), figure.evaluate("c => c.toDataURL()")
        move_alpha(page, "ArrowLeft", 3)
        after_text, after_png = readout(page), figure.evaluate("c => c.toDataURL()")
        page.screenshot(path=str(artifacts / "voila-1280x720-after.png"))
        # ▶ plays (the browser's Play ticks, the kernel turns the boxes), ■ pauses where it is
        clock = slider(page, "time").locator(".widget-readout")
        button = page.locator(f"{EXPLORER} .widget-toggle-button").first
        button.click()
        page.wait_for_timeout(2000)
        assert "pause" in button.inner_text()
        button.click()
        page.wait_for_timeout(500)
        paused = float(clock.inner_text())
        page.wait_for_timeout(1000)
        still = float(clock.inner_text())
        playing_png = figure.evaluate("c => c.toDataURL()")
    print(report("the explorer dashboard under Voilà", violations))
    assert not violations
    print("Voilà, Tab order:", " → ".join(f"{s['name'][:24]} ({s['role'] or s['tag']})" for s in stops))
    inside = [s for s in stops if s["explorer"]]
    assert len(inside) == 9 and inside[-1]["role"] == "img" and not stops[9]["explorer"], stops  # no trap
    assert title == heading == "The complementary-filter explorer", (title, heading)
    assert "alpha = 0.960" in before_text and "alpha = 0.930" in after_text
    assert after_png != before_png
    assert paused > 0.5 and still == paused, (paused, still)
    assert playing_png != after_png


def test_scale_in_the_address_makes_the_figure_fill_a_1080p_screen(voila, artifacts):
    screen = (1920, 1080)
    with voila.page(screen) as page:
        page.goto(f"{voila.base}/voila/render/explorer-dashboard.ipynb?scale=1.7", wait_until="domcontentloaded",
                  timeout=HANG * 1000)
        wait_for_explorer(page)
        page.wait_for_timeout(1500)
        box = page.locator(CANVAS).first.bounding_box()
        page.screenshot(path=str(artifacts / "voila-1920x1080-scale-1.7.png"))
    assert 1500 <= box["width"] and box["x"] + box["width"] <= screen[0], box  # 1530 px: 900 x 1.7
    assert box["y"] + box["height"] <= screen[1], box
