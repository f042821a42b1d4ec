"""The explorer in a real JupyterLab, in headless Chromium: run lesson 05, move the slider,
see the plot and the readout change. Skipped when Chromium or Playwright is missing
(``.ci/run`` installs both and sets ALOHAMORA_REQUIRE_BROWSER)."""
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from paths import REPO

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _missing():
    try:
        import playwright  # noqa: F401  (only whether it imports)
    except ImportError:
        return "playwright is not installed"
    if not Path(CHROMIUM).exists():
        return "chromium is not installed"
    return None


reason = _missing()
pytestmark = pytest.mark.skipif(reason is not None and not os.environ.get("ALOHAMORA_REQUIRE_BROWSER"),
                                reason=f"browser test: {reason}")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    assert reason is None, reason
    tmp = tmp_path_factory.mktemp("lab")
    work = tmp / "work"
    shutil.copytree(REPO / "notebooks", work)
    env = dict(os.environ)
    for name in ("JUPYTER_CONFIG_DIR", "JUPYTER_RUNTIME_DIR", "JUPYTERLAB_SETTINGS_DIR", "JUPYTERLAB_WORKSPACES_DIR",
                 "IPYTHONDIR", "MPLCONFIGDIR"):
        env[name] = str(tmp / name.lower())
    env.pop("MPLBACKEND", None)
    settings = Path(env["JUPYTERLAB_SETTINGS_DIR"]) / "@jupyterlab" / "apputils-extension"
    settings.mkdir(parents=True)
    (settings / "notification.jupyterlab-settings").write_text(json.dumps({"fetchNews": "false",
                                                                           "checkForUpdates": False}))
    tracker = Path(env["JUPYTERLAB_SETTINGS_DIR"]) / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True)  # render every cell, not only those in view, so that locators find them
    (tracker / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    port, token = free_port(), "alohamora-test"
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--ServerApp.ip=127.0.0.1",
         f"--ServerApp.port={port}", "--allow-root", f"--IdentityProvider.token={token}",
         f"--ServerApp.root_dir={work}", "--LabApp.expose_app_in_browser=True"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    for _ in range(120):
        try:
            urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=1)
            break
        except OSError:
            time.sleep(0.5)
    else:
        server.kill()
        pytest.fail("JupyterLab did not start")
    yield base, token
    server.terminate()
    server.wait(10)


def test_the_explorer_responds_to_its_slider_in_jupyterlab(lab, tmp_path):
    from playwright.sync_api import sync_playwright

    base, token = lab
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        page = browser.new_context(viewport={"width": 1400, "height": 1000}).new_page()
        page.goto(f"{base}/lab/tree/05-complementary-filter.ipynb?token={token}")
        page.wait_for_selector(".jp-Notebook", timeout=60_000)
        page.wait_for_function("document.body.innerText.includes('| Idle')", timeout=90_000)
        page.evaluate("window.jupyterapp.commands.execute('notebook:run-all-cells')")
        # ipympl draws into a canvas inside .jupyter-matplotlib-canvas-div (the first is the plots figure)
        page.wait_for_function("[...document.querySelectorAll('.jupyter-matplotlib-canvas-div canvas')]"
                               ".some(c => c.width > 0)", timeout=120_000)
        canvas = page.locator(".jupyter-matplotlib-canvas-div canvas >> nth=0")
        canvas.scroll_into_view_if_needed(timeout=60_000)
        readout = page.locator(".widget-html-content", has_text="alpha =").first
        readout.wait_for(timeout=60_000)
        page.wait_for_function("document.body.innerText.includes('| Idle')", timeout=120_000)
        readout.scroll_into_view_if_needed()
        time.sleep(1.5)
        before_text = readout.inner_text()
        before_png = canvas.evaluate("c => c.toDataURL()")
        page.screenshot(path=str(tmp_path / "before.png"))
        handle = page.locator(".widget-slider .noUi-handle").first  # the time-constant slider
        handle.focus()
        for _ in range(6):
            page.keyboard.press("ArrowRight")
        page.wait_for_function("t => ![...document.querySelectorAll('.widget-html-content')]"
                               ".some(e => e.innerText === t)", arg=before_text, timeout=30_000)
        time.sleep(1.5)
        after_text = readout.inner_text()
        after_png = canvas.evaluate("c => c.toDataURL()")
        shot = os.environ.get("ALOHAMORA_SCREENSHOT")
        page.screenshot(path=shot or str(tmp_path / "after.png"))
        browser.close()
    assert after_text != before_text and "alpha =" in after_text
    assert after_png != before_png
